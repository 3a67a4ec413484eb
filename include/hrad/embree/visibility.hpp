// Visibility between points and between surface regions, by shadow rays on an Embree 3 BVH over
// the input faces (docs/design.md, "The hierarchical solver": visibility is a policy; this is the Embree
// one).
#pragma once

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <embree3/rtcore.h>
#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "hrad/core/bounds.hpp"
#include "hrad/core/check.hpp"
#include "hrad/core/error.hpp"
#include "hrad/core/hemisphere.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/polygon.hpp"
#include "hrad/core/random.hpp"
#include "hrad/core/visibility.hpp"
#include "hrad/embree/device.hpp"
#include "hrad/core/region_sampler.hpp"

namespace hrad {

/// How an EmbreeVisibility is built. The defaults suit any scene; the offsets are relative (docs/design.md,
/// "Units"), so they need no change when the scene is scaled.
struct VisibilityOptions {
  /// The ray offset's share of the scene's size (the bounding-box diagonal). 1e-5 is
  /// - about 80 float ulps of the scene's size (FLT_EPSILON ≈ 1.2e-7), well above the rounding of
  ///   a point computed on a face, so a ray does not hit the face it starts on;
  /// - well below any feature a radiosity solution resolves: 10 µm in the 1 m Cornell box. Two
  ///   surfaces closer than the offset (a wall standing on a floor, a point 1e-6 of the size from
  ///   a corner) count as touching: a point that near an occluder may see past it.
  float relative_offset = 1e-5f;
  /// The ray offset's absolute part, in float ulps of the largest coordinate: a float position at
  /// distance D from the origin is only known to about D·FLT_EPSILON, which for a scene placed far
  /// from the origin (10⁴ of its size away) is more than the relative part. A point computed on a
  /// face lies within about one such ulp of the face's plane. Measured on a tilted box 10⁴ sizes
  /// from the origin: 1 ulp still lets rounding occlude 1 pair in 1000, 2 suffice. More costs
  /// light: the offset is also how near an occluder a point may see past it, and the Cornell box
  /// 10⁴ sizes out (a 9.6 km coordinate) at 8 ulps (9 mm) lit a strip of the floor inside each
  /// block's footprint: the floor's mean B 3 % high, 0.6 % at 2 ulps (2.3 mm). (At 10⁶ sizes the
  /// offset is the size itself: float geometry that far out cannot resolve the scene, whatever
  /// the offset.)
  float coordinate_ulps = 2.0f;
  /// Ignore, for a segment p→q, the triangles whose plane passes within the offset of p or of q
  /// (see EmbreeVisibility). Off only to measure what it prevents.
  bool ignore_endpoint_planes = true;
  /// Every surface (InputFace::surface) its own Embree scene, instanced into the one traced, so
  /// that EmbreeVisibility::set_transform moves one surface by its instance's transform, with no
  /// BVH rebuilt but the top level's over the instances (dynamic radiosity,
  /// HierarchicalSolver::set_transform). Off, one BVH over every triangle, traced faster.
  bool movable_surfaces = false;
  /// Embree's BVH build quality: HIGH (spatial splits) builds slower and traces faster, the right
  /// trade for a BVH built once and queried millions of times.
  RTCBuildQuality build_quality = RTC_BUILD_QUALITY_HIGH;
};

// EmbreeVisibility::fraction returns a VisibilityEstimate (core/visibility.hpp); a pair closer than
// 2·ray_offset() needs no ray and counts as visible.

/// Point-to-point and region-to-region visibility among a set of faces, traced with Embree 3.
///
/// The faces become triangles (hrad::triangulate) in one Embree scene, built with
/// RTC_SCENE_FLAG_ROBUST: robust traversal and an edge-inclusive ray-triangle test without the
/// accuracy-reducing shortcuts, so that rays do not slip through an edge or a vertex shared by two
/// triangles (a quad's diagonal, the edges of a closed box). It is not the proven watertight test
/// of Woop, Benthin and Wald (JCGT 2013), and rare misses on edges are reported (embree issue
/// #387); the tests find none in 505 rays aimed at edges, corners and diagonals of a tilted cube,
/// where 158 leak without the flag. Both sides of a face occlude: visibility is about the open
/// segment between two points, and which side of a face receives is the form factor's cosine,
/// not this class's concern.
///
/// Points on surfaces. Rays start and end on faces, where float rounding would make a face occlude
/// the very points that lie on it. Two measures, both scaled by ray_offset() (ε below):
/// 1. the segment p→q is shortened by ε at both ends (so a hit within ε of p or q does not count:
///    an edge shared with the neighbouring face, the corner of a box);
/// 2. a hit on a triangle whose plane passes within ε of p or of q is ignored. A line meets a plane
///    at most once unless it lies in it, so such a triangle can only meet the segment at (within ε
///    of) its end, or contain it; neither is an occlusion. This is what makes grazing and coplanar
///    pairs robust at any angle (two points on one tilted floor, a light 0.5 mm below its ceiling),
///    where an offset along the segment alone fails once the angle to the surface is below about
///    (rounding / ε).
/// Measure 2 subsumes measure 1 (a hit within ε of p lies on a plane within ε of p), but 1 lets
/// Embree cull those hits without calling the filter, and it is all that is left with
/// VisibilityOptions::ignore_endpoint_planes off; the tests show what 1 alone leaves undone.
/// What this costs: two surfaces closer than ε are seen as touching, so a point within ε of a wall
/// may see past it. ε is 1e-5 of the scene's size (VisibilityOptions). p and q must be finite.
///
/// Thread-safety: construction is not; every query is const and may be called from any number of
/// threads at once (rtcOccluded1 on a committed scene), with no shared mutable state, so results do
/// not depend on the thread count or the order of calls.
///
/// Units: positions in scene units; ray_offset() in scene units.
class EmbreeVisibility {
 public:
  /// Every face occludes, on either side, beyond the ray offset from a segment's ends: so a
  /// surface that cuts a link's whole shaft hides the link (HierarchicalOptions::shaft_blocking).
  static constexpr bool faces_occlude = true;

  /// Builds the BVH over `faces` (triangles and planar quads, as Scene::faces() gives them) on a
  /// device of its own. Throws hrad::Error when Embree fails (out of memory, ...), hrad::InputError
  /// for a face with a non-finite corner or a corner count other than 3 or 4.
  explicit EmbreeVisibility(std::span<const InputFace> faces, VisibilityOptions options = {})
      : EmbreeVisibility(std::make_shared<const Device>(), faces, options) {}

  /// As above, on a device shared with other users (each Embree device starts its own
  /// configuration; one per process is enough).
  EmbreeVisibility(std::shared_ptr<const Device> device, std::span<const InputFace> faces,
             VisibilityOptions options = {})
      : EmbreeVisibility(std::move(device), checked_soup(faces), options,
                         options.movable_surfaces ? surfaces_of(faces) : Groups{}) {}

  /// Builds the BVH over a triangle soup (positions, three indices per triangle); one group
  /// (movable_surfaces needs the faces' surfaces: the constructors above).
  EmbreeVisibility(std::shared_ptr<const Device> device, const TriangleSoup& soup,
             VisibilityOptions options = {})
      : EmbreeVisibility(std::move(device), soup, options, Groups{}) {}

 private:
  // Per triangle of the soup, the surface it moves with; empty: one BVH, nothing moves.
  using Groups = std::vector<std::uint32_t>;
  static Groups surfaces_of(std::span<const InputFace> faces) {
    Groups g;
    for (const InputFace& f : faces)
      for (std::uint32_t t = 0; t + 2 < f.vertex_count; ++t) g.push_back(f.surface);
    return g;
  }

  EmbreeVisibility(std::shared_ptr<const Device> device, const TriangleSoup& soup,
                   VisibilityOptions options, const Groups& groups)
      : device_(std::move(device)), data_(std::make_unique<Data>()) {
    HRAD_CHECK(device_ != nullptr);
    HRAD_CHECK_MSG(options.relative_offset >= 0.0f && options.coordinate_ulps >= 0.0f,
                   "ray offsets must be non-negative");
    const std::size_t nt = soup.indices.size() / 3;
    if (soup.indices.size() != nt * 3)
      HRAD_THROW(InputError("EmbreeVisibility", std::to_string(soup.indices.size()) +
                                         " indices is not a whole number of triangles"));
    for (const glm::vec3& p : soup.positions) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        HRAD_THROW(InputError("EmbreeVisibility", "a vertex has a non-finite coordinate"));
      bounds_.extend(p);
    }
    for (std::uint32_t i : soup.indices)
      if (i >= soup.positions.size())
        HRAD_THROW(InputError("EmbreeVisibility", "vertex index " + std::to_string(i) + " is past the " +
                                           std::to_string(soup.positions.size()) + " positions"));
    data_->offset = options.relative_offset * bounds_.diagonal() +
                    options.coordinate_ulps * FLT_EPSILON * bounds_.max_abs_coordinate();
    data_->ignore_endpoint_planes = options.ignore_endpoint_planes;
    triangles_ = nt;

    // Each triangle's plane, for the endpoint test (plane_of). Movable: the triangles grouped
    // by surface, each group one instance whose slots (local primIDs) follow its first; the
    // planes are kept by slot.
    std::vector<std::uint32_t> order(nt);
    for (std::uint32_t t = 0; t < nt; ++t) order[t] = t;
    if (!groups.empty()) {
      HRAD_CHECK_EQ(groups.size(), nt);
      std::stable_sort(order.begin(), order.end(),
                       [&](std::uint32_t a, std::uint32_t b) { return groups[a] < groups[b]; });
      std::uint32_t most = 0;
      for (std::uint32_t g : groups) most = std::max(most, g + 1);
      instance_of_surface_.assign(most, RTC_INVALID_GEOMETRY_ID);
      for (std::uint32_t k = 0; k < nt; ++k) {
        const std::uint32_t g = groups[order[k]];
        if (instance_of_surface_[g] == RTC_INVALID_GEOMETRY_ID) {
          instance_of_surface_[g] = std::uint32_t(data_->slot_base.size());
          data_->slot_base.push_back(k);
        }
      }
      data_->slot_base.push_back(std::uint32_t(nt));
      data_->triangle_of_slot = order;
      rest_.resize(nt);
      for (std::uint32_t k = 0; k < nt; ++k)
        for (int v = 0; v < 3; ++v) rest_[k][v] = soup.positions[soup.indices[3 * order[k] + v]];
      instance_bounds_.resize(data_->slot_base.size() - 1);
      for (std::uint32_t i = 0; i + 1 < data_->slot_base.size(); ++i)
        for (std::uint32_t k = data_->slot_base[i]; k < data_->slot_base[i + 1]; ++k)
          for (const glm::vec3& p : rest_[k]) instance_bounds_[i].extend(p);
    }
    data_->planes.resize(nt);
    for (std::size_t k = 0; k < nt; ++k) {
      const std::uint32_t t = order[k];
      data_->planes[k] = plane_of(soup.positions[soup.indices[3 * t]],
                                  soup.positions[soup.indices[3 * t + 1]],
                                  soup.positions[soup.indices[3 * t + 2]]);
    }

    // The constructor's own cleanup: a throwing constructor gets no destructor call.
#if HRAD_EXCEPTIONS
    try {
      build(soup, options.build_quality);
    } catch (...) {
      release();
      throw;
    }
#else
    build(soup, options.build_quality);  // an error ends the program (core/error.hpp)
#endif
  }

 public:
  EmbreeVisibility(const EmbreeVisibility&) = delete;
  EmbreeVisibility& operator=(const EmbreeVisibility&) = delete;
  EmbreeVisibility(EmbreeVisibility&& o) noexcept
      : device_(std::move(o.device_)),
        data_(std::move(o.data_)),
        scene_(std::exchange(o.scene_, nullptr)),
        bounds_(o.bounds_),
        triangles_(o.triangles_),
        instance_of_surface_(std::move(o.instance_of_surface_)),
        rest_(std::move(o.rest_)),
        instance_bounds_(std::move(o.instance_bounds_)),
        instanced_(std::move(o.instanced_)) {}
  EmbreeVisibility& operator=(EmbreeVisibility&& o) noexcept {
    if (this != &o) {
      release();
      device_ = std::move(o.device_);
      data_ = std::move(o.data_);
      scene_ = std::exchange(o.scene_, nullptr);
      bounds_ = o.bounds_;
      triangles_ = o.triangles_;
      instance_of_surface_ = std::move(o.instance_of_surface_);
      rest_ = std::move(o.rest_);
      instance_bounds_ = std::move(o.instance_bounds_);
      instanced_ = std::move(o.instanced_);
    }
    return *this;
  }
  ~EmbreeVisibility() { release(); }

  /// True when nothing occludes the open segment between `p` and `q` (points on the faces, or
  /// anywhere), with the ends handled as the class comment says. Symmetric: visible(p, q) ==
  /// visible(q, p) exactly (the ray always goes from the lexicographically smaller point). Casts
  /// one shadow ray, or none when |q − p| ≤ 2·ray_offset() (then true: the points coincide at the
  /// resolution of the offset). Thread-safe, noexcept.
  bool visible(glm::vec3 p, glm::vec3 q) const noexcept {
    if (lexicographic_less(q, p)) std::swap(p, q);
    return segment_visible(p, q) != Segment::occluded;
  }

  /// The fraction of visibility between two regions (planar convex polygons of 3 to 8 corners on
  /// the faces: two patches, or the parts of two patches in front of each other), estimated from
  /// `samples` stratified, jittered point pairs (one shadow ray each):
  /// - each region's unit-square parameter domain is cut into `samples` equal-area strata
  ///   (RegionSampler: a √n × √n grid for a square n; strata of a triangle, trapezoid or
  ///   pentagon through an area-preserving map), one point jittered uniformly in each;
  /// - the strata of the two regions are paired by a random permutation (a Fisher-Yates shuffle):
  ///   Latin-hypercube sampling (McKay, Beckman, Conover 1979) with each region's 2-D strata in
  ///   place of intervals. Each region's points stay stratified, so the part of the variance that
  ///   depends on one end alone is removed; for Latin hypercubes proper the variance is never more
  ///   than n/(n−1) times that of independent pairs (Owen 1997), and the tests measure it below
  ///   that here (RMS 0.008 against 0.0103 for independent pairs at n = 1024).
  /// The estimate is unbiased for the area-averaged visibility between the regions: the point
  /// pairs are uniform by area, so it is the visibility term of an area-to-area form factor whose
  /// kernel varies slowly across the pair (Cohen & Wallace 1993, ch. 4; Hanrahan, Salzman,
  /// Aupperle 1991).
  ///
  /// `weighted` is the same pairs' visibility weighted by the kernel, Σ K_i·v_i / Σ K_i with
  /// K = |cos θ_a|·|cos θ_b| / d² (the regions' normals, either side): a ratio estimator, consistent
  /// for ∫∫K·v / ∫∫K, which times the unoccluded factor is the occluded one wherever the kernel
  /// varies. That is what a link between a small patch and a large one near it carries: a chair
  /// leg's side sees the clear floor around its foot at a large kernel and the floor far off,
  /// behind other tables, at a small one, and the area average (2 of 16 pairs) took 0.125 where
  /// the leg's light is mostly seen; a hall of 98 828 faces lost 5.3 % of its power so, 1.7 % with
  /// the weights (benchmarks/CLUSTERS.md). Exactly `fraction` when no pair or every pair sees the
  /// other, and strictly between 0 and 1 otherwise, in steps of 1/1024: the weights come from
  /// float points, which round differently when the scene is scaled, and the step keeps the
  /// oracle's decisions (and so the hierarchy) the same at every scale, as the area average's
  /// steps of 1/samples did. A pair's distance counts as at least a tenth of the smaller region's
  /// radius, so that no single pair near a shared edge takes all the weight.
  ///
  /// `gradient` and `centre` are the least-squares plane of the pairs' visibilities (0 or 1) over
  /// their points on the first region as passed (VisibilityEstimate::gradient), fitted in the same
  /// pass, no ray more; kept where its F statistic passes kGradientSignificance.
  ///
  /// Every random number comes from one Pcg32 seeded with `seed` (pair_seed(i, j) for elements i
  /// and j), so the result depends only on (a, b, samples, seed): the same on any thread, any
  /// thread count. Symmetric: the regions are first put in a canonical order (lexicographic on
  /// their corners), so fraction(a, b, n, s) == fraction(b, a, n, s) exactly, but for the gradient
  /// and centre, which are over a in the one and over b in the other.
  ///
  /// Cost: `samples` rays plus O(samples) work and two allocations. samples > 0.
  VisibilityEstimate fraction(std::span<const glm::vec3> a, std::span<const glm::vec3> b,
                              int samples, std::uint64_t seed) const {
    HRAD_CHECK_GT(samples, 0);
    const bool swapped = polygon_less(b, a);  // the caller's a is then b here
    if (swapped) std::swap(a, b);
    const RegionSampler sa(a), sb(b);
    const auto n = static_cast<std::uint32_t>(samples);
    Pcg32 rng(seed);
    // The sample points on the stack for the usual counts: this runs once per link (and once
    // per sample pair of a cluster link): two heap allocations each took 5 to 10 % of the solve
    // of a 10⁵-face terrain (21.4 to 22.7 s against 20.4 to 20.5 s).
    constexpr std::uint32_t kOnStack = 64;
    std::array<glm::vec3, kOnStack> stack_a, stack_b;
    std::vector<glm::vec3> heap_a, heap_b;
    if (n > kOnStack) {
      heap_a.resize(n);
      heap_b.resize(n);
    }
    const std::span<glm::vec3> pa = n > kOnStack ? std::span<glm::vec3>(heap_a)
                                                 : std::span<glm::vec3>(stack_a.data(), n);
    const std::span<glm::vec3> pb = n > kOnStack ? std::span<glm::vec3>(heap_b)
                                                 : std::span<glm::vec3>(stack_b.data(), n);
    sa.stratified(rng, pa);
    sb.stratified(rng, pb);
    for (std::uint32_t i = n - 1; i > 0; --i) std::swap(pb[i], pb[rng.uniform_below(i + 1)]);
    VisibilityEstimate e;
    if (n == 1) {  // one pair: the weights cannot differ (cluster links sample so)
      const Segment s = segment_visible(pa[0], pb[0]);
      e.shadow_rays = s != Segment::too_short;
      e.visible_pairs = s != Segment::occluded;
      e.fraction = e.weighted = float(e.visible_pairs);
      return e;
    }
    auto unit = [](const glm::dvec3& v) {
      const double l = glm::length(v);
      return l > 0.0 ? v / l : v;
    };
    const glm::dvec3 na = unit(newell_normal(a)), nb = unit(newell_normal(b));
    auto radius = [](std::span<const glm::vec3> p) {
      glm::dvec3 c(0.0);
      for (const glm::vec3& v : p) c += glm::dvec3(v);
      c /= double(p.size());
      double r = 0.0;
      for (const glm::vec3& v : p) r = std::max(r, glm::length(glm::dvec3(v) - c));
      return r;
    };
    const double near = 0.1 * std::min(radius(a), radius(b)), near2 = near * near;
    double kernel = 0.0, kernel_visible = 0.0;  // Σ K_i and Σ K_i·v_i
    // The plane fit of v over the caller's first region (VisibilityEstimate::gradient), as sums
    // over its points about its first corner (their mean, and the second moments in its tangent
    // frame); Σv is visible_pairs.
    const std::span<const glm::vec3> fit_region = swapped ? b : a;
    const std::span<const glm::vec3> fit_points = swapped ? pb : pa;
    const glm::dvec3 fit_origin(fit_region[0]);
    const auto fit_frame = tangent_frame(swapped ? nb : na);
    double suu[3] = {}, svu[2] = {};
    glm::dvec3 sx(0.0);
    for (std::uint32_t i = 0; i < n; ++i) {
      const Segment s = segment_visible(pa[i], pb[i]);
      e.shadow_rays += s != Segment::too_short;
      e.visible_pairs += s != Segment::occluded;
      const glm::dvec3 x = glm::dvec3(fit_points[i]) - fit_origin;
      const double u0 = glm::dot(x, fit_frame[0]), u1 = glm::dot(x, fit_frame[1]);
      const double vi = s != Segment::occluded ? 1.0 : 0.0;
      sx += x;
      suu[0] += u0 * u0;
      suu[1] += u0 * u1;
      suu[2] += u1 * u1;
      svu[0] += vi * u0;
      svu[1] += vi * u1;
      const glm::dvec3 d = glm::dvec3(pb[i]) - glm::dvec3(pa[i]);
      const double d2 = std::max(glm::dot(d, d), near2);
      if (!(d2 > 0.0)) continue;
      const double k = std::abs(glm::dot(na, d)) * std::abs(glm::dot(nb, d)) / (d2 * d2);
      kernel += k;
      if (s != Segment::occluded) kernel_visible += k;
    }
    e.fraction = float(double(e.visible_pairs) / double(n));
    if (e.visible_pairs == 0 || e.visible_pairs == n || !(kernel > 0.0))
      e.weighted = e.fraction;
    else  // strictly inside (0, 1), as the pairs say the visibility is partial
      e.weighted =
          float(std::clamp(std::round(1024.0 * kernel_visible / kernel), 1.0, 1023.0) / 1024.0);
    const double m = double(n), p = double(e.visible_pairs) / m;
    const double mu[2] = {glm::dot(sx, fit_frame[0]) / m, glm::dot(sx, fit_frame[1]) / m};
    e.centre = glm::vec3(fit_origin + sx / m);
    if (e.visible_pairs > 0 && e.visible_pairs < n) {
      // The normal equations of v − v̄ = g·(u − ū), centred: C g = c.
      const double c00 = suu[0] / m - mu[0] * mu[0], c01 = suu[1] / m - mu[0] * mu[1],
                   c11 = suu[2] / m - mu[1] * mu[1];
      const double r0 = svu[0] / m - p * mu[0], r1 = svu[1] / m - p * mu[1];
      const double det = c00 * c11 - c01 * c01;
      // Stratified points spread over the region; a degenerate spread (a sliver, or no plane:
      // the frame is then NaN and so is det) gives no slope.
      if (det > 1e-6 * (c00 + c11) * (c00 + c11)) {
        const double g0 = (c11 * r0 - c01 * r1) / det, g1 = (c00 * r1 - c01 * r0) / det;
        // Kept only where the pairs show it: one ray per point, each to its own point of the
        // other region, makes the fit noisy (over a receiver that sees half of a source from
        // everywhere, a slope of 0.5 of V across it at 16 pairs, all noise). The test is the
        // fit's F statistic: 2F = (n − 3)·explained / residual variance, about χ² with 2
        // degrees of freedom when v does not depend on x, and above 6 only 5 % of the time.
        // Measured on the study scenes the pictures are the same with it and without (within
        // 0.05 points), but without it the Cornell box's floor leaves along the back wall were
        // up to 18 % off the reference, against 4.7 % with it (test_linear_irradiance.cpp).
        const double explained = g0 * r0 + g1 * r1;
        const double residual = std::max(p * (1.0 - p) - explained, 0.0);
        if (n > 3 && (m - 3.0) * explained >= kGradientSignificance * residual)
          e.gradient = glm::vec3(g0 * fit_frame[0] + g1 * fit_frame[1]);
      }
    }
    return e;
  }

  /// The least 2F statistic of the visibility's plane fit (VisibilityEstimate::gradient) kept:
  /// the 95th percentile of χ² with 2 degrees of freedom.
  static constexpr double kGradientSignificance = 6.0;

  /// fraction() between two input faces.
  VisibilityEstimate fraction(const InputFace& a, const InputFace& b, int samples,
                              std::uint64_t seed) const {
    return fraction(a.vertices(), b.vertices(), samples, seed);
  }

  /// The nearest triangle a ray from `origin` along `direction` meets at a distance in (tnear,
  /// tfar) (in units of |direction|), either side, with Embree's raw answer (no endpoint-plane
  /// test): its index in the soup (hrad::triangulate's order) and the distance. None on a miss.
  /// For primary rays (images) and for rays leaving a surface (pass tnear = ray_offset()).
  /// Thread-safe, noexcept.
  struct RayHit {
    std::uint32_t triangle = 0;
    float t = 0.0f;
  };
  std::optional<RayHit> nearest_hit(const glm::vec3& origin, const glm::vec3& direction,
                                    float tnear = 0.0f,
                                    float tfar = std::numeric_limits<float>::infinity()) const
      noexcept {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh{};
    rh.ray.org_x = origin.x;
    rh.ray.org_y = origin.y;
    rh.ray.org_z = origin.z;
    rh.ray.dir_x = direction.x;
    rh.ray.dir_y = direction.y;
    rh.ray.dir_z = direction.z;
    rh.ray.tnear = tnear;
    rh.ray.tfar = tfar;
    rh.ray.mask = 0xffffffffu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene_, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
    if (data_->slot_base.empty()) return RayHit{rh.hit.primID, rh.ray.tfar};
    return RayHit{data_->triangle_of_slot[data_->slot_base[rh.hit.instID[0]] + rh.hit.primID],
                  rh.ray.tfar};
  }

  /// The distance ε by which rays are shortened at both ends, and within which of a point a plane
  /// counts as the point's own: relative_offset × bounds().diagonal() + coordinate_ulps ×
  /// FLT_EPSILON × bounds().max_abs_coordinate() (VisibilityOptions says why). Scene units.
  float ray_offset() const noexcept { return data_ ? data_->offset : 0.0f; }

  /// The bounds of the geometry: the scene size that the offset is relative to.
  const Bounds& bounds() const noexcept { return bounds_; }
  std::size_t triangle_count() const noexcept { return triangles_; }

  /// Places surface `surface`'s triangles by `m` from where they were built (movable_surfaces;
  /// `m` affine, finite and invertible: HierarchicalSolver::set_transform checks it). Only the
  /// top-level BVH over the instances is built again. Not thread-safe: no query may run
  /// meanwhile. The ray offset stays the one of the scene as built, so that moving a surface
  /// and moving it back traces the same rays.
  void set_transform(std::uint32_t surface, const glm::mat4& m) {
    HRAD_CHECK_MSG(!instance_of_surface_.empty(),
                   "EmbreeVisibility::set_transform needs VisibilityOptions::movable_surfaces");
    if (surface >= instance_of_surface_.size() ||
        instance_of_surface_[surface] == RTC_INVALID_GEOMETRY_ID)
      return;  // a surface without triangles here
    const std::uint32_t inst = instance_of_surface_[surface];
    RTCGeometry g = rtcGetGeometry(scene_, inst);
    rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, &m[0][0]);
    rtcCommitGeometry(g);
    Bounds& moved = instance_bounds_[inst];
    moved = Bounds{};
    for (std::uint32_t k = data_->slot_base[inst]; k < data_->slot_base[inst + 1]; ++k) {
      std::array<glm::vec3, 3> p;
      for (int v = 0; v < 3; ++v) {
        p[v] = glm::vec3(m * glm::vec4(rest_[k][v], 1.0f));
        moved.extend(p[v]);
      }
      data_->planes[k] = plane_of(p[0], p[1], p[2]);
    }
    rtcCommitScene(scene_);
    device_->check("rtcCommitScene (surface " + std::to_string(surface) + " moved)");
    bounds_ = Bounds{};
    for (const Bounds& b : instance_bounds_) {
      bounds_.extend(b.lo);
      bounds_.extend(b.hi);
    }
  }
  bool movable() const noexcept { return !instance_of_surface_.empty(); }

  /// The committed Embree scene, for batched queries of one's own (rtcOccluded1M, packets). A
  /// plain RTCIntersectContext gets Embree's raw answer, without the endpoint-plane test. With
  /// movable_surfaces it holds instances: a hit's primID is then local to its instance.
  RTCScene embree_scene() const noexcept { return scene_; }
  const Device& device() const noexcept { return *device_; }

 private:
  // A triangle's plane: a point of it and its unit normal.
  struct Plane {
    glm::vec3 point;
    glm::vec3 normal;
  };
  // What the filter needs; on the heap so that its address, given to Embree in every query's
  // context, stays valid if the EmbreeVisibility is moved.
  struct Data {
    std::vector<Plane> planes;  ///< per slot: triangle (primID), or instance's first + primID
    std::vector<std::uint32_t> slot_base;         ///< per instance, its first slot; then the count
    std::vector<std::uint32_t> triangle_of_slot;  ///< the soup's triangle in each slot
    float offset = 0.0f;
    bool ignore_endpoint_planes = true;
  };
  // Embree's intersection context extended with the segment (Embree's documented way to pass a
  // query's own data to its filter): the context must be the first member, so a pointer to it
  // is a pointer to the whole.
  struct SegmentContext {
    RTCIntersectContext context;
    const Data* data;
    glm::vec3 p, q;
  };
  static_assert(std::is_standard_layout_v<SegmentContext>);

  enum class Segment { visible, occluded, too_short };

  Segment segment_visible(const glm::vec3& p, const glm::vec3& q) const noexcept {
    const glm::vec3 d = q - p;
    const float len = glm::length(d);
    const float eps = data_->offset;
    if (!(len > 2.0f * eps)) return Segment::too_short;
    SegmentContext ctx;
    rtcInitIntersectContext(&ctx.context);
    if (data_->ignore_endpoint_planes) ctx.context.filter = &endpoint_plane_filter;
    ctx.data = data_.get();
    ctx.p = p;
    ctx.q = q;
    // The direction is q − p unnormalised, so t runs from 0 at p to 1 at q.
    RTCRay ray;
    ray.org_x = p.x;
    ray.org_y = p.y;
    ray.org_z = p.z;
    ray.dir_x = d.x;
    ray.dir_y = d.y;
    ray.dir_z = d.z;
    ray.tnear = eps / len;
    ray.tfar = 1.0f - eps / len;
    ray.time = 0.0f;
    ray.mask = 0xffffffffu;
    ray.id = 0;
    ray.flags = 0;
    rtcOccluded1(scene_, &ctx.context, &ray);
    // rtcOccluded1 sets tfar to -inf when it finds a hit.
    return ray.tfar >= 0.0f ? Segment::visible : Segment::occluded;
  }

  // The context filter (measure 2 of the class comment): rejects a hit on a triangle whose plane
  // passes within ε of either end of the segment. Called by Embree for candidate hits only, so a
  // ray that hits nothing pays nothing; noexcept and throws nothing.
  static void endpoint_plane_filter(const RTCFilterFunctionNArguments* args) noexcept {
    const auto* ctx = reinterpret_cast<const SegmentContext*>(args->context);
    const Data& data = *ctx->data;
    for (unsigned i = 0; i < args->N; ++i) {
      if (args->valid[i] == 0) continue;
      unsigned prim = RTCHitN_primID(args->hit, args->N, i);
      if (!data.slot_base.empty()) prim += data.slot_base[RTCHitN_instID(args->hit, args->N, i, 0)];
      const Plane& pl = data.planes[prim];
      const float dp = glm::dot(pl.normal, ctx->p - pl.point);
      const float dq = glm::dot(pl.normal, ctx->q - pl.point);
      if (std::abs(dp) <= data.offset || std::abs(dq) <= data.offset) args->valid[i] = 0;
    }
  }

  // A triangle's plane (its normal computed in double; a degenerate triangle gets a zero normal,
  // which Embree never hits anyway).
  static Plane plane_of(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
    const glm::dvec3 n = glm::cross(glm::dvec3(b) - glm::dvec3(a), glm::dvec3(c) - glm::dvec3(a));
    const double len = glm::length(n);
    return {a, len > 0.0 ? glm::vec3(n / len) : glm::vec3(0.0f)};
  }

  static bool lexicographic_less(const glm::vec3& a, const glm::vec3& b) noexcept {
    if (a.x != b.x) return a.x < b.x;
    if (a.y != b.y) return a.y < b.y;
    return a.z < b.z;
  }
  static bool polygon_less(std::span<const glm::vec3> a, std::span<const glm::vec3> b) noexcept {
    if (a.size() != b.size()) return a.size() < b.size();
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (lexicographic_less(a[i], b[i])) return true;
      if (lexicographic_less(b[i], a[i])) return false;
    }
    return false;
  }

  static TriangleSoup checked_soup(std::span<const InputFace> faces) {
    for (std::size_t f = 0; f < faces.size(); ++f)
      if (faces[f].vertex_count != 3 && faces[f].vertex_count != 4)
        HRAD_THROW(InputError("EmbreeVisibility", "face " + std::to_string(f) + " has " +
                                           std::to_string(faces[f].vertex_count) +
                                           " corners (3 or 4 are supported)"));
    return triangulate(faces);
  }

  void build(const TriangleSoup& soup, RTCBuildQuality quality) {
    const Device& dev = *device_;
    const std::size_t nt = triangles_;
    dev.check("before building the visibility scene (an earlier call on this device failed)");
    scene_ = new_scene(quality);
    if (nt == 0) {
    } else if (data_->slot_base.empty()) {
      attach_triangles(scene_, 0, soup, 0, nt, quality);
    } else {
      // One scene per surface, each instanced (by the identity at first) into scene_.
      for (std::uint32_t i = 0; i + 1 < data_->slot_base.size(); ++i) {
        RTCScene child = new_scene(quality);
        instanced_.push_back(child);
        attach_triangles(child, 0, soup, data_->slot_base[i], data_->slot_base[i + 1], quality);
        rtcCommitScene(child);
        dev.check("rtcCommitScene (surface instance)");
        RTCGeometry inst = rtcNewGeometry(dev.get(), RTC_GEOMETRY_TYPE_INSTANCE);
        if (inst == nullptr) {
          dev.check("rtcNewGeometry");
          HRAD_THROW(Error("Embree: rtcNewGeometry returned no instance"));
        }
        rtcSetGeometryInstancedScene(inst, child);
        const glm::mat4 identity(1.0f);
        rtcSetGeometryTransform(inst, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, &identity[0][0]);
        rtcCommitGeometry(inst);
        rtcAttachGeometryByID(scene_, inst, i);
        rtcReleaseGeometry(inst);  // the scene holds it
        dev.check("rtcAttachGeometryByID (instance " + std::to_string(i) + ")");
      }
    }
    rtcCommitScene(scene_);
    dev.check("rtcCommitScene (" + std::to_string(nt) + " triangles)");
  }

  RTCScene new_scene(RTCBuildQuality quality) {
    RTCScene sc = rtcNewScene(device_->get());
    device_->check("rtcNewScene");
    if (sc == nullptr) HRAD_THROW(Error("Embree: rtcNewScene returned no scene"));
    rtcSetSceneFlags(sc, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
    rtcSetSceneBuildQuality(sc, quality);
    return sc;
  }

  // The triangles in slots [first, last) as geometry `id` of `sc` (slot k is the soup's triangle
  // triangle_of_slot[k], or k itself when nothing moves).
  void attach_triangles(RTCScene sc, std::uint32_t id, const TriangleSoup& soup,
                        std::size_t first, std::size_t last, RTCBuildQuality quality) {
    const Device& dev = *device_;
    const std::size_t n = last - first;
    const bool all = data_->triangle_of_slot.empty();
    const std::size_t nv = all ? soup.positions.size() : 3 * n;
    RTCGeometry geom = rtcNewGeometry(dev.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
    if (geom == nullptr) {
      dev.check("rtcNewGeometry");
      HRAD_THROW(Error("Embree: rtcNewGeometry returned no geometry"));
    }
    // Embree owns these copies (aligned and padded as it needs), so the soup may go.
    auto* pos = static_cast<float*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
    auto* idx = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(std::uint32_t), n));
    if (pos == nullptr || idx == nullptr) {
      rtcReleaseGeometry(geom);
      dev.check("rtcSetNewGeometryBuffer (" + std::to_string(nv) + " vertices, " +
                std::to_string(n) + " triangles)");
      HRAD_THROW(Error("Embree: rtcSetNewGeometryBuffer returned no buffer"));
    }
    auto put = [&](std::size_t i, const glm::vec3& p) {
      pos[3 * i] = p.x;
      pos[3 * i + 1] = p.y;
      pos[3 * i + 2] = p.z;
    };
    if (all) {
      for (std::size_t i = 0; i < soup.positions.size(); ++i) put(i, soup.positions[i]);
      std::copy(soup.indices.begin(), soup.indices.end(), idx);
    } else {
      for (std::size_t k = 0; k < n; ++k)
        for (std::size_t v = 0; v < 3; ++v) {
          put(3 * k + v, rest_[first + k][v]);
          idx[3 * k + v] = std::uint32_t(3 * k + v);
        }
    }
    rtcSetGeometryBuildQuality(geom, quality);
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(sc, geom, id);
    rtcReleaseGeometry(geom);  // the scene holds it
    dev.check("rtcCommitGeometry");
  }

  void release() noexcept {
    if (scene_ != nullptr) rtcReleaseScene(scene_);
    scene_ = nullptr;
    for (RTCScene c : instanced_) rtcReleaseScene(c);
    instanced_.clear();
  }

  std::shared_ptr<const Device> device_;
  std::unique_ptr<Data> data_;
  RTCScene scene_ = nullptr;
  Bounds bounds_;
  std::size_t triangles_ = 0;
  std::vector<std::uint32_t> instance_of_surface_;  ///< movable: per surface, its instance
  std::vector<std::array<glm::vec3, 3>> rest_;      ///< movable: per slot, its corners as built
  std::vector<Bounds> instance_bounds_;             ///< movable: per instance, where it is now
  std::vector<RTCScene> instanced_;                 ///< movable: per instance, its scene
};

}  // namespace hrad
