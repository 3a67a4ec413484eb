// Smooth reconstruction of a radiosity solution (Cohen & Wallace, "Radiosity and Realistic Image
// Synthesis", 1993, ch. 9): a radiosity and a gradient per leaf corner, then a C¹ cubic patch
// through them over each leaf (cubic_patch.hpp), or Gouraud's bilinear interpolation of the
// values (ReconstructionOptions::interpolation).
//
// Corner values from the leaves' own gradients. When the solver gave each leaf a linear field
// (PatchForest::slope: the hierarchical solver's linear irradiance), the value at corner v is the
// area-weighted mean of what the compatible leaves that have v as a corner say B is at v, each
// its own linear field there, and its gradient the mean of theirs. A linear field is reproduced
// exactly, and nothing is extrapolated: a corner on a face's boundary takes its leaves'
// gradients, which come from the kernel, not from centroids on one side of it. On the Cornell
// box at the default ε the picture's error in 2 × 2 blocks was 1.9 % this way against 3.5 % with
// the fit below on the same solution. A corner of a leaf that a solid's edge crosses
// (LeafEnclosure) is fitted as below instead: the leaf's light lands on its open part at one
// value, and its neighbours' B says how it falls off towards the solid (a penumbra the leaves'
// gradients, which leave visibility out, do not see).
//
// Corner values without gradients. The value at corner v of leaf L is a least-squares linear
// fit, weighted by area, of the B of the leaves around v (those with v as a corner, and the leaves
// around their corners: two rings, so that a vertex on a boundary, whose first ring of centroids
// lies on a line, is extrapolated rather than averaged), evaluated at v, and its gradient the
// fit's slope. It reproduces a linear field exactly and is the plain area-weighted average where
// the neighbourhood is symmetric. Only leaves of the same material whose normals lie within
// `crease_degrees` of L's take part, so light does not bleed across a crease or between
// materials; values are clamped at 0 (a fit can overshoot below it at a sharp shadow), and the
// gradients limited (Barth and Jespersen's limiter, `limit`) so that a cubic patch does not
// overshoot its leaves' values.
//
// The leaves' means. Corners so made are off by the light's curvature: at a corner of square
// leaves of side h in light of curvature k, the mean of the leaves' linear fields is off by
// −k·h²/6, and the display with it, so that the display's mean over a leaf is not the leaf's B.
// `mean_sweeps` (2) Jacobi sweeps move every corner by the area-weighted mean of its leaves'
// B − (the display's mean over the leaf), exact integrals of the patches (shown_mean). The
// display then shows the solution's own means: on the Cornell box at ε 1e-6 the picture's
// error in 2 × 2 blocks falls from 0.80 % to 0.73 % (Gouraud's), and with classic gathering's
// 4 000 elements from 5.0 % to 2.8 %, below its constant elements' 4.4 % (docs/decisions.md).
//
// T-vertices. A corner v that lies inside an edge (a, b) of a larger compatible leaf N (quadtrees
// of different depths side by side, within a face or across a shared edge of two faces) takes
// the value N's interpolation gives there along the edge (the cubic's, with a gradient to match;
// or lerp(value_N(a), value_N(b), t)), larger edges first, so the reconstructed surface has no
// cracks; after each mean sweep again.
//
// Sampling: value(leaf, p) evaluates the leaf's patch at p: in barycentric coordinates on a
// triangle, inverse bilinear ones on a quad.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <unordered_map>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/check.hpp"
#include "hrad/core/color.hpp"
#include "hrad/core/executor.hpp"
#include "hrad/core/hemisphere.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/patch_forest.hpp"
#include "hrad/reconstruction/cubic_patch.hpp"
#include "hrad/reconstruction/leaf_enclosure.hpp"
#include "hrad/reconstruction/policy.hpp"

namespace hrad {

struct ReconstructionOptions {
  double crease_degrees = 30.0;  ///< normals further apart than this are not smoothed across
  /// How the corners' values fill a leaf: `linear` is Gouraud's (bilinear on a quad,
  /// barycentric on a triangle; C⁰, so each element edge is a kink the eye sees as a Mach band);
  /// `cubic` takes a gradient at each corner as well and fills the leaf with a C¹ cubic patch
  /// (reconstruction/cubic_patch.hpp).
  enum class Interpolation { linear, cubic };
  Interpolation interpolation = Interpolation::cubic;
  /// Sweeps towards a display whose mean over each leaf is the leaf's B, the solution's own
  /// value (0: the corners as fitted, whose display is off the leaves' means by the light's
  /// curvature). Each moves every corner by the mean of its leaves' differences.
  int mean_sweeps = 2;
};

template <class Traits = DefaultTraits>
class VertexRadiosity {
 public:
  using Color = typename Traits::Color;
  using Accum = typename ColorTraits<Color>::Accum;

  /// Computes the corner values of every leaf of `forest` from its leaves' B. `faces` are those
  /// the forest was built from (for the materials). `enclosure`, when not empty, has one entry per
  /// node of the forest (Enclosure::leaf_enclosure gives it), and stops leaks at solids standing
  /// on a surface:
  /// - leaves inside a solid (LeafEnclosure::enclosed) are smoothed only among themselves, so
  ///   their darkness does not leak into the lit leaves beside them, nor the light into them;
  /// - a lit leaf that a solid's edge crosses takes part in its neighbours' fits with the B of
  ///   its open part, (B − (1 − a)·E) / a for open fraction a, placed at that part's centroid
  ///   and weighted by its area: its light lands on the open part only (open_part_radiosity);
  ///   the enclosed leaves' fits take their E (no light reaches inside a solid).
  /// `exec` fits the leaves' corners in parallel (each leaf writes only its own corners, so the
  /// values are the same for any executor).
  template <class Exec = SerialExecutor>
  VertexRadiosity(const PatchForest<Traits>& forest, std::span<const InputFace> faces,
                  ReconstructionOptions options = {},
                  std::span<const LeafEnclosure> enclosure = {}, const Exec& exec = {})
      : VertexRadiosity(Unbuilt{}, forest, faces, options, enclosure) {
    build(exec, {});
    enclosure_ = {};  // read only while the corners are computed: the caller's may now go
  }

  /// As the constructor, telling `progress` the share done (in [0, 1]: the corners' index, the
  /// fits in slices of at least 16 384 leaves, each T-vertex walk in sixteenths, each mean sweep
  /// (ReconstructionOptions::mean_sweeps); at 10⁶ leaves the whole takes seconds); nothing when
  /// progress returned false. The values do not depend on the slicing.
  template <class Exec = SerialExecutor, class Progress>
  static std::optional<VertexRadiosity> make(const PatchForest<Traits>& forest,
                                             std::span<const InputFace> faces,
                                             ReconstructionOptions options,
                                             std::span<const LeafEnclosure> enclosure,
                                             const Exec& exec, Progress&& progress) {
    std::optional<VertexRadiosity> out(
        VertexRadiosity(Unbuilt{}, forest, faces, options, enclosure));
    if (!out->build(exec, std::function<bool(double)>(std::forward<Progress>(progress))))
      return std::nullopt;
    out->enclosure_ = {};
    return out;
  }

  /// The value at corner k of leaf `node`.
  const Color& corner(std::uint32_t node, std::uint32_t k) const {
    return values_[std::size_t(index_[node]) * 4 + k];
  }

  /// The field's derivatives at corner k of leaf `node` along the leaf's edges to corner k+1
  /// and to corner k−1 (the gradient dotted with each edge vector); only with the cubic
  /// interpolation (ReconstructionOptions::Interpolation::cubic).
  CubicCorner<Color> cubic_corner(std::uint32_t node, std::uint32_t k) const {
    HRAD_CHECK(!derivatives_.empty());
    const std::size_t at = std::size_t(index_[node]) * 4 + k;
    return {values_[at], derivatives_[2 * at], derivatives_[2 * at + 1]};
  }

  /// The reconstructed radiosity at point p of leaf `node` (p on the leaf's plane).
  Color value(std::uint32_t node, const glm::vec3& p) const {
    const PatchNode& n = forest_->node(node);
    const std::array<double, 4> w = corner_weights(n.polygon(), p);
    if (!derivatives_.empty()) {
      auto data = [&](std::uint32_t k) {
        const CubicCorner<Color> c = cubic_corner(node, k);
        return CubicCorner<Accum>{Accum(c.value), Accum(c.next), Accum(c.previous)};
      };
      const Accum s =
          n.count == 3
              ? cubic_triangle<Accum>({data(0), data(1), data(2)},
                                      clough_tocher_shape(n.corner[0], n.corner[1], n.corner[2]),
                                      w[0], w[1], w[2])
              : cubic_quad<Accum>({data(0), data(1), data(2), data(3)}, w[1] + w[2], w[2] + w[3]);
      return Color(glm::max(s, Accum(0.0)));
    }
    Accum s{};
    for (std::uint32_t k = 0; k < n.count; ++k) s += w[k] * Accum(corner(node, k));
    return Color(glm::max(s, Accum(0.0)));
  }

  /// The reconstructed radiosity at point p of root `root` (its leaf found by locate).
  Color at(RootIndex root, const glm::vec3& p) const {
    return value(forest_->locate(root, p), p);
  }

 private:
  // The members, without the corners yet (build makes them).
  struct Unbuilt {};
  VertexRadiosity(Unbuilt, const PatchForest<Traits>& forest, std::span<const InputFace> faces,
                  ReconstructionOptions options, std::span<const LeafEnclosure> enclosure)
      : forest_(&forest), faces_(faces), options_(options), enclosure_(enclosure) {
    HRAD_CHECK(options.mean_sweeps >= 0);
    HRAD_CHECK_MSG(enclosure.empty() || enclosure.size() == forest.nodes().size(),
                   "VertexRadiosity: " << enclosure.size() << " enclosure entries for "
                                       << forest.nodes().size() << " nodes");
  }

  struct Key {
    std::uint32_t x, y, z;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = k.x * 0x9e3779b97f4a7c15ull;
      h ^= (k.y + 0x7f4a7c15ull) * 0xbf58476d1ce4e5b9ull;
      h ^= (k.z + 0x1ce4e5b9ull) * 0x94d049bb133111ebull;
      return std::size_t(h ^ (h >> 31));
    }
  };
  // Corner positions of leaves meet bit for bit: subdivision takes midpoints as 0.5f · (a + b),
  // the same for either order of a and b, and faces that share an edge share its vertices.
  static Key key(const glm::vec3& p) {
    auto bits = [](float f) { return std::bit_cast<std::uint32_t>(f == 0.0f ? 0.0f : f); };
    return {bits(p.x), bits(p.y), bits(p.z)};
  }

  bool compatible(std::uint32_t a, std::uint32_t b) const {
    if (!enclosure_.empty() && enclosure_[a].enclosed() != enclosure_[b].enclosed()) return false;
    const auto& ra = forest_->root_of(a);
    const auto& rb = forest_->root_of(b);
    if (faces_[ra.face].material != faces_[rb.face].material) return false;
    return double(glm::dot(ra.normal, rb.normal)) >= cos_crease_;
  }

  // Computes the corners; false when `progress` (if any) returned false.
  template <class Exec>
  bool build(const Exec& exec, const std::function<bool(double)>& progress) {
    auto go_on = [&](double done) { return !progress || progress(done); };
    cos_crease_ = std::cos(options_.crease_degrees * std::numbers::pi / 180.0);
    const auto& f = *forest_;
    index_.assign(f.nodes().size(), PatchNode::none);
    f.for_each_leaf([&](std::uint32_t i) {
      index_[i] = static_cast<std::uint32_t>(leaves_.size());
      leaves_.push_back(i);
    });
    // Which leaves have each position as a corner.
    std::unordered_map<Key, std::vector<std::uint32_t>, KeyHash> star;
    for (const std::uint32_t i : leaves_) {
      const PatchNode& n = f.node(i);
      for (std::uint32_t k = 0; k < n.count; ++k) star[key(n.corner[k])].push_back(i);
    }
    // Each leaf corner's entry, looked up once: the rings below visit every corner of every leaf
    // around a corner, about 25 lookups a corner (10⁸ at 10⁶ leaves) if each were hashed again.
    std::vector<const std::vector<std::uint32_t>*> corner_star(leaves_.size() * 4, nullptr);
    for (std::size_t x = 0; x < leaves_.size(); ++x) {
      const PatchNode& n = f.node(leaves_[x]);
      for (std::uint32_t k = 0; k < n.count; ++k)
        corner_star[x * 4 + k] = &star.find(key(n.corner[k]))->second;
    }
    // The shares by weights near the phases' times, so that the share rises evenly and a cancel
    // is heard in the mean sweeps too (they ran after 100 % was said, 40 % of the whole).
    // Measured on 655 360 leaves of a floor with T-vertices, 2 threads: the index 0.7 s, the
    // fits 2.0 s, a T-vertex walk 0.9 s, a sweep's mean correction 0.2 s.
    const double sweeps = options_.mean_sweeps;
    const double total = 2.5 + 7.0 + 3.0 * (1.0 + sweeps) + 0.6 * sweeps;
    auto share = [&](double weight_done) {  // 1 at the end exactly, not by the weights' rounding
      return weight_done < total - 1e-9 ? weight_done / total : 1.0;
    };
    if (!go_on(share(2.5))) return false;
    values_.assign(leaves_.size() * 4, Color{});
    if (cubic()) gradients_.assign(leaves_.size() * 4, Gradient{});
    // The fits, in slices: each leaf writes only its own corners.
    const std::size_t slice = std::max<std::size_t>(16384, (leaves_.size() + 63) / 64);
    for (std::size_t begin = 0; begin < leaves_.size(); begin += slice) {
      const std::size_t end = std::min(leaves_.size(), begin + slice);
      exec.for_each(end - begin,
                    [&](std::size_t offset) { fit_corners(begin + offset, corner_star); });
      if (!go_on(share(2.5 + 7.0 * double(end) / double(leaves_.size())))) return false;
    }
    double done = 9.5;
    auto walk = [&] {
      const bool on = fix_t_vertices(star, [&](double d) { return go_on(share(done + 3.0 * d)); });
      done += 3.0;
      return on;
    };
    if (!walk()) return false;
    for (int sweep = 0; sweep < options_.mean_sweeps; ++sweep) {
      preserve_means(exec, corner_star);
      done += 0.6;
      if (!go_on(share(done)) || !walk()) return false;
    }
    if (cubic()) {
      // Each corner's gradient as the two derivatives the patches take (cubic_patch.hpp).
      derivatives_.assign(leaves_.size() * 8, Color{});
      for (std::size_t x = 0; x < leaves_.size(); ++x) {
        const PatchNode& n = f.node(leaves_[x]);
        for (std::uint32_t k = 0; k < n.count; ++k) {
          const Gradient& g = gradients_[x * 4 + k];
          derivatives_[8 * x + 2 * k] = along(g, n.corner[(k + 1) % n.count] - n.corner[k]);
          derivatives_[8 * x + 2 * k + 1] =
              along(g, n.corner[(k + n.count - 1) % n.count] - n.corner[k]);
        }
      }
      gradients_ = {};
    }
    return true;
  }

  // The mean over leaf leaves_[x] of what value() shows (without its clamp at 0): the corners'
  // weights' integrals, exact on triangles and parallelograms.
  Accum shown_mean(std::size_t x) const {
    const PatchNode& n = forest_->node(leaves_[x]);
    auto v = [&](std::uint32_t k) { return Accum(values_[x * 4 + k]); };
    if (!cubic()) {
      Accum s{};
      for (std::uint32_t k = 0; k < n.count; ++k) s += v(k);
      return s / double(n.count);
    }
    auto d = [&](std::uint32_t k, const glm::vec3& to) {
      return Accum(along(gradients_[x * 4 + k], to - n.corner[k]));
    };
    if (n.count == 3) {
      std::array<CubicCorner<Accum>, 3> c;
      for (std::uint32_t k = 0; k < 3; ++k)
        c[k] = {v(k), d(k, n.corner[(k + 1) % 3]), d(k, n.corner[(k + 2) % 3])};
      return cubic_triangle_mean(c, clough_tocher_shape(n.corner[0], n.corner[1], n.corner[2]));
    }
    // Bicubic Hermite: ∫h0 = ∫h1 = ½, ∫d0 = 1/12, ∫d1 = −1/12 (cubic_patch.hpp's fu, fv).
    const Accum fu0 = d(0, n.corner[1]), fu1 = -d(1, n.corner[0]), fu2 = -d(2, n.corner[3]),
                fu3 = d(3, n.corner[2]);
    const Accum fv0 = d(0, n.corner[3]), fv1 = d(1, n.corner[2]), fv2 = -d(2, n.corner[1]),
                fv3 = -d(3, n.corner[0]);
    return (v(0) + v(1) + v(2) + v(3)) / 4.0 + (fu0 - fu1 - fu2 + fu3) / 24.0 +
           (fv0 + fv1 - fv2 - fv3) / 24.0;
  }

  // One Jacobi sweep towards a display whose mean over each leaf is the leaf's B: each corner
  // moves by the area-weighted mean of B − shown_mean over the compatible leaves around it.
  // A corner of a leaf that a solid's edge crosses, or inside one, stays as fitted (so that the
  // leaves around it keep one value there).
  template <class Exec>
  void preserve_means(const Exec& exec,
                      const std::vector<const std::vector<std::uint32_t>*>& corner_star) {
    const auto& f = *forest_;
    auto takes_part = [&](std::uint32_t j) {
      return enclosure_.empty() || enclosure_[j].open_fraction >= 1.0f;
    };
    std::vector<Accum> residual(leaves_.size());
    exec.for_each(leaves_.size(), [&](std::size_t x) {
      residual[x] = Accum(f.radiosity()[leaves_[x]]) - shown_mean(x);
    });
    std::vector<Color> moved(values_);
    exec.for_each(leaves_.size(), [&](std::size_t x) {
      const std::uint32_t i = leaves_[x];
      for (std::uint32_t k = 0; k < f.node(i).count; ++k) {
        Accum sum{};
        double weight = 0.0;
        bool fixed = false;
        for (const std::uint32_t j : *corner_star[x * 4 + k]) {
          if (!compatible(i, j)) continue;
          fixed = fixed || !takes_part(j);
          sum += double(f.node(j).area) * residual[index_[j]];
          weight += f.node(j).area;
        }
        if (!fixed && weight > 0.0)
          moved[x * 4 + k] = Color(glm::max(Accum(values_[x * 4 + k]) + sum / weight, Accum(0.0)));
      }
    });
    values_ = std::move(moved);
  }

  bool cubic() const {
    return options_.interpolation == ReconstructionOptions::Interpolation::cubic;
  }

  // A gradient in space, per channel: ∂B/∂x, ∂B/∂y, ∂B/∂z.
  using Gradient = std::array<Color, 3>;
  static Color along(const Gradient& g, const glm::vec3& e) {
    return Color(Accum(g[0]) * double(e.x) + Accum(g[1]) * double(e.y) +
                 Accum(g[2]) * double(e.z));
  }
  // g0·t0 + g1·t1, for two in-plane derivatives along the tangent axes t0, t1.
  static Gradient in_space(const Accum& g0, const Accum& g1, const glm::dvec3& t0,
                           const glm::dvec3& t1) {
    Gradient g;
    for (int a = 0; a < 3; ++a) g[a] = Color(g0 * t0[a] + g1 * t1[a]);
    return g;
  }

  // The corner values of leaf leaves_[x]: each the mean of the leaves' own fields around the
  // corner (average), or a fit over the compatible leaves of two rings around it (fit).
  void fit_corners(std::size_t x,
                   const std::vector<const std::vector<std::uint32_t>*>& corner_star) {
    const auto& f = *forest_;
    const std::uint32_t i = leaves_[x];
    const PatchNode& n = f.node(i);
    std::vector<std::uint32_t> ring, first_ring;
    for (std::uint32_t k = 0; k < n.count; ++k) {
      // The compatible leaves with this corner, then those around their corners.
      ring.clear();
      for (const std::uint32_t j : *corner_star[std::size_t(index_[i]) * 4 + k])
        if (compatible(i, j)) ring.push_back(j);
      const std::size_t first = ring.size();
      bool by_solid = false;
      if (!enclosure_.empty())
        for (std::size_t r = 0; r < first; ++r)
          by_solid = by_solid || enclosure_[ring[r]].open_fraction < 1.0f;
      Gradient* gradient = cubic() ? &gradients_[x * 4 + k] : nullptr;
      if (f.has_slopes() && !by_solid) {
        values_[x * 4 + k] = average(n.corner[k], ring, gradient);
        if (gradient) limit(values_[x * 4 + k], *gradient, n.corner[k], ring);
        continue;
      }
      if (gradient) first_ring.assign(ring.begin(), ring.begin() + std::ptrdiff_t(first));
      for (std::size_t r = 0; r < first; ++r) {
        const PatchNode& m = f.node(ring[r]);
        for (std::uint32_t c = 0; c < m.count; ++c)
          for (const std::uint32_t j : *corner_star[std::size_t(index_[ring[r]]) * 4 + c])
            if (compatible(i, j)) ring.push_back(j);
      }
      std::sort(ring.begin(), ring.end());
      ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
      values_[x * 4 + k] = fit(i, n.corner[k], ring, gradient);
      if (gradient) limit(values_[x * 4 + k], *gradient, n.corner[k], first_ring);
    }
  }

  // Barth and Jespersen's limiter (AIAA 89-0366, 1989), at a corner: each channel of the
  // gradient g at corner v (value a) is scaled by the largest φ in [0, 1] for which
  // a + φ·g·(c − v) lies within the range of the B of the leaves around v (widened below) at
  // each one's centre c. Where the light is smooth φ is 1 or near it; at a shadow's edge it
  // stops the cubic patches from overshooting the leaves' values, and from dipping below 0
  // (without it the cubic edges of some Cornell box leaves went to −0.003 where the leaf's B was
  // 0.016). It changes the gradient at the corner, which every leaf around it shares, so the
  // patches stay C¹.
  void limit(const Color& value, Gradient& g, const glm::vec3& v,
             std::span<const std::uint32_t> ring) const {
    if (ring.empty()) return;
    Accum lo(std::numeric_limits<double>::infinity()), hi(-lo);
    for (const std::uint32_t j : ring) {
      const Sample q = sample_of(j);
      lo = glm::min(lo, q.b);
      hi = glm::max(hi, q.b);
    }
    // The range widened by a quarter of itself (not below 0): the plain range clips smooth
    // light too, where the leaves' B are means and a corner near a peak lies outside them.
    const Accum spread = hi - lo;
    lo = glm::max(lo - 0.25 * spread, Accum(0.0));
    hi = hi + 0.25 * spread;
    const Accum a(value);
    Accum phi(1.0);
    for (const std::uint32_t j : ring) {
      const Accum change(along(g, sample_of(j).centre - v));
      for (int ch = 0; ch < Accum::length(); ++ch) {
        if (change[ch] > 0.0)
          phi[ch] = std::min(phi[ch], std::max(0.0, hi[ch] - a[ch]) / change[ch]);
        else if (change[ch] < 0.0)
          phi[ch] = std::min(phi[ch], std::min(0.0, lo[ch] - a[ch]) / change[ch]);
      }
    }
    for (int axis = 0; axis < 3; ++axis) g[axis] = Color(Accum(g[axis]) * phi);
  }

  // What a leaf tells the fits: its B at its centre, by its area; inside a solid its E, and for a
  // leaf a solid's edge crosses, its open part's B at that part's centre, by that part's area
  // (LeafEnclosure).
  struct Sample {
    glm::vec3 centre;
    Accum b;
    double w;
  };
  Sample sample_of(std::uint32_t j) const {
    const auto& f = *forest_;
    const PatchNode& n = f.node(j);
    if (!enclosure_.empty() && enclosure_[j].enclosed())
      return {n.centre, Accum(f.root_of(j).emission), double(n.area)};  // no light inside
    if (!enclosure_.empty() && enclosure_[j].open_fraction < 1.0f)
      return {enclosure_[j].open_centre, open_part_radiosity(f, j, enclosure_[j]),
              double(n.area) * enclosure_[j].open_fraction};
    return {n.centre, Accum(f.radiosity()[j]), double(n.area)};
  }

  // With the leaves' own gradients (PatchForest::slope): the area-weighted mean of what the
  // leaves around corner v say B is at v, each its own linear field there. Nothing is
  // extrapolated from centroids, so a corner on a face's boundary is what its leaves give it.
  // (A ring with a leaf that a solid's edge crosses is fitted instead: fit_corners.) With
  // `gradient`, the area-weighted mean of the leaves' gradients there too.
  Color average(const glm::vec3& v, std::span<const std::uint32_t> ring,
                Gradient* gradient) const {
    const auto& f = *forest_;
    Accum sum{};
    std::array<Accum, 3> slope{};
    double weight = 0.0;
    for (const std::uint32_t j : ring) {
      const double w = f.node(j).area;
      sum += w * Accum(f.linear_radiosity(j, v));
      weight += w;
      if (!gradient) continue;
      const auto t = tangent_frame(f.root_of(j).normal);
      const auto sj = f.slope_at(j, v);  // its slope, and H·(v − c) with curvatures
      for (int a = 0; a < 3; ++a)
        slope[a] += w * (Accum(sj[0]) * double(t[0][a]) + Accum(sj[1]) * double(t[1][a]));
    }
    HRAD_CHECK(weight > 0.0);
    if (gradient)
      for (int a = 0; a < 3; ++a) (*gradient)[a] = Color(slope[a] / weight);
    return Color(glm::max(sum / weight, Accum(0.0)));
  }

  // The area-weighted least-squares plane B = a + g·(x − v) through the leaves' centroids, in
  // the tangent plane of leaf i, evaluated at v (a); the weighted mean when the centroids do not
  // span the plane. With `gradient`, the plane's slope g too (0 for the mean).
  Color fit(std::uint32_t i, const glm::vec3& v, const std::vector<std::uint32_t>& ring,
            Gradient* gradient) const {
    const auto& f = *forest_;
    const glm::dvec3 normal(f.root_of(i).normal);
    const auto [t0, t1] = tangent_frame(normal);
    // Normal equations of [1 x y] with weights w.
    double m[3][3] = {};
    Accum r[3] = {};
    for (const std::uint32_t j : ring) {
      const auto [centre, b, w] = sample_of(j);
      const glm::dvec3 d = glm::dvec3(centre) - glm::dvec3(v);
      const double row[3] = {1.0, glm::dot(d, t0), glm::dot(d, t1)};
      for (int a = 0; a < 3; ++a) {
        for (int c = 0; c < 3; ++c) m[a][c] += w * row[a] * row[c];
        r[a] += w * row[a] * b;
      }
    }
    HRAD_CHECK(m[0][0] > 0.0);
    const Accum mean = r[0] / m[0][0];
    // Solve by Cramer's rule; fall back to the mean when the system is near singular.
    auto det3 = [](const double a[3][3]) {
      return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
             a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
             a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    };
    const double det = det3(m);
    const double scale = m[0][0] * m[1][1] * m[2][2];
    if (!(std::abs(det) > 1e-9 * std::abs(scale)) || !(scale > 0.0)) {
      if (gradient) *gradient = Gradient{};
      return Color(glm::max(mean, Accum(0.0)));
    }
    // Coefficient c = det(M with column c replaced by r) / det, per channel.
    Accum coefficient[3] = {};
    for (int column = 0; column < (gradient ? 3 : 1); ++column)
      for (int ch = 0; ch < Accum::length(); ++ch) {
        double mc[3][3];
        for (int p = 0; p < 3; ++p)
          for (int q = 0; q < 3; ++q) mc[p][q] = q == column ? r[p][ch] : m[p][q];
        coefficient[column][ch] = det3(mc) / det;
      }
    if (gradient) *gradient = in_space(coefficient[1], coefficient[2], t0, t1);
    return Color(glm::max(coefficient[0], Accum(0.0)));
  }

  // A corner of a leaf that lies inside an edge of a larger compatible leaf takes that leaf's
  // interpolated value there: found by walking each leaf edge's midpoints (the positions the
  // finer neighbour's subdivision made) while they are some leaf's corner; larger edges first.
  // With the cubic interpolation it takes the edge's cubic there, and a gradient whose part along
  // the edge is the cubic's derivative and whose part across it is the mean of the ends' (the
  // patch's cross derivative halfway): the finer leaves' edges are then pieces of the same cubic,
  // so there is no crack.
  // `progress(done)` after each sixteenth of the leaves (false stops: returns false).
  template <class Star, class Progress>
  bool fix_t_vertices(const Star& star, Progress&& progress) {
    const auto& f = *forest_;
    std::vector<std::uint32_t> order = leaves_;
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
      return f.node(a).area > f.node(b).area;
    });
    struct Segment {
      glm::vec3 a, b;
      Color va, vb;
      Gradient ga, gb;  // with the cubic interpolation
    };
    const bool c = cubic();
    std::vector<Segment> stack;
    const std::size_t step = std::max<std::size_t>(16384, (order.size() + 15) / 16);
    for (std::size_t o = 0; o < order.size(); ++o) {
      if (o > 0 && o % step == 0 && !progress(double(o) / double(order.size()))) return false;
      const std::uint32_t big = order[o];
      const PatchNode& n = f.node(big);
      for (std::uint32_t k = 0; k < n.count; ++k) {
        const std::uint32_t k1 = (k + 1) % n.count;
        stack.clear();
        const std::size_t x = std::size_t(index_[big]) * 4;
        stack.push_back({n.corner[k], n.corner[k1], corner(big, k), corner(big, k1),
                         c ? gradients_[x + k] : Gradient{}, c ? gradients_[x + k1] : Gradient{}});
        while (!stack.empty()) {
          const Segment s = stack.back();
          stack.pop_back();
          const glm::vec3 mid = 0.5f * (s.a + s.b);
          const auto it = star.find(key(mid));
          if (it == star.end()) continue;
          Color vm = Color(0.5 * (Accum(s.va) + Accum(s.vb)));
          Gradient gm{};
          if (c) {
            const glm::vec3 e = s.b - s.a;
            const auto [value, derivative] =
                cubic_edge(Accum(s.va), Accum(along(s.ga, e)), Accum(s.vb), Accum(along(s.gb, e)),
                           0.5);
            vm = Color(value);  // not clamped: the finer edges must be pieces of this cubic
            Gradient mean;
            for (int a = 0; a < 3; ++a) mean[a] = Color(0.5 * (Accum(s.ga[a]) + Accum(s.gb[a])));
            const Accum fix = (derivative - Accum(along(mean, e))) / double(glm::dot(e, e));
            for (int a = 0; a < 3; ++a) gm[a] = Color(Accum(mean[a]) + fix * double(e[a]));
          }
          bool any = false;
          for (const std::uint32_t j : it->second) {
            if (j == big || !compatible(big, j) || f.node(j).area >= n.area) continue;
            const PatchNode& m = f.node(j);
            for (std::uint32_t q = 0; q < m.count; ++q)
              if (key(m.corner[q]) == key(mid)) {
                // Clamped, as every corner value (the glTF export writes them); the walk goes
                // on with the cubic's own value.
                values_[std::size_t(index_[j]) * 4 + q] = Color(glm::max(Accum(vm), Accum(0.0)));
                if (c) gradients_[std::size_t(index_[j]) * 4 + q] = gm;
              }
            any = true;
          }
          if (!any) continue;
          stack.push_back({s.a, mid, s.va, vm, s.ga, gm});
          stack.push_back({mid, s.b, vm, s.vb, gm, s.gb});
        }
      }
    }
    return progress(1.0);
  }

  const PatchForest<Traits>* forest_;
  std::span<const InputFace> faces_;
  ReconstructionOptions options_;
  std::span<const LeafEnclosure> enclosure_;  ///< per node, or empty; only during build()
  double cos_crease_ = 0.0;
  std::vector<std::uint32_t> leaves_, index_;
  std::vector<Color> values_;  ///< 4 per leaf, in leaf order
  std::vector<Gradient> gradients_;  ///< 4 per leaf while the corners are built (cubic)
  std::vector<Color> derivatives_;   ///< cubic: 8 per leaf, the next and previous of each corner
};

static_assert(Reconstruction<VertexRadiosity<>, Rgb>);
static_assert(Reconstruction<ConstantRadiosity<>, Rgb>);

}  // namespace hrad
