// Tests of hrad/embree (Device, RegionSampler, EmbreeVisibility) and of the RNG they use
// (hrad/core/random.hpp). Every check compares with a number found independently: a closed form,
// a brute-force segment test in double, or the same query on a transformed scene.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <tbb/parallel_for.h>

#include "hrad/core/polygon.hpp"
#include "hrad/embree.hpp"
#include "hrad/form_factor/area_quadrature.hpp"
#include "hrad/openmesh/cornell_box.hpp"

namespace {

using glm::dvec3;
using glm::vec3;

// ---- geometry helpers (all in double, rounded to float only when handed to hrad) ----

/// A rectangle (parallelogram) o + u·e1 + v·e2, u, v ∈ [0, 1]; its face normal is e1 × e2.
struct Rect {
  dvec3 o, e1, e2;
  dvec3 at(double u, double v) const { return o + u * e1 + v * e2; }
};

/// A similarity transform x ↦ R(s·x) + t (R a rotation by `angle` about `axis`, Rodrigues).
struct Transform {
  double scale = 1.0;
  dvec3 axis{0.0, 0.0, 1.0};
  double angle = 0.0;
  dvec3 shift{0.0};
  std::string name = "identity";

  static dvec3 rotate(const dvec3& v, const dvec3& axis, double angle) {
    const dvec3 k = glm::normalize(axis);
    return v * std::cos(angle) + glm::cross(k, v) * std::sin(angle) +
           k * glm::dot(k, v) * (1.0 - std::cos(angle));
  }
  vec3 operator()(const dvec3& local) const {
    return vec3(rotate(scale * local, axis, angle) + shift);
  }
  dvec3 inverse(const vec3& world) const {
    return rotate(dvec3(world) - shift, axis, -angle) / scale;
  }
};

hrad::InputFace make_face(std::initializer_list<vec3> corners) {
  return hrad::make_input_face(corners);
}

hrad::InputFace make_face(const Rect& r, const Transform& xf = {}) {
  return make_face({xf(r.o), xf(r.o + r.e1), xf(r.o + r.e1 + r.e2), xf(r.o + r.e2)});
}

/// The six walls of the box [lo, hi], normals outward or inward. Wall k is the side `k % 2`
/// (0: lo, 1: hi) of axis `k / 2`.
std::vector<Rect> box_rects(dvec3 lo, dvec3 hi, bool inward) {
  std::vector<Rect> r;
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    dvec3 eb(0.0), ec(0.0);
    eb[b] = hi[b] - lo[b];
    ec[c] = hi[c] - lo[c];
    for (int side = 0; side < 2; ++side) {
      dvec3 o = lo;
      if (side == 1) o[a] = hi[a];
      // e_b × e_c = +axis a: outward on the hi side.
      const bool plus = (side == 1) != inward;
      r.push_back(plus ? Rect{o, eb, ec} : Rect{o, ec, eb});
    }
  }
  return r;
}

std::vector<hrad::InputFace> faces_of(const std::vector<Rect>& rects, const Transform& xf) {
  std::vector<hrad::InputFace> f;
  for (const Rect& r : rects) f.push_back(make_face(r, xf));
  return f;
}

/// A convex solid as half-spaces n·x ≤ d; `hits` clips the segment p→q against them (Cyrus and
/// Beck 1978), with every plane moved out by `grow` (negative: in). The brute-force reference.
struct ConvexSolid {
  std::vector<std::pair<dvec3, double>> planes;

  static ConvexSolid box(dvec3 lo, dvec3 hi) {
    ConvexSolid s;
    for (int a = 0; a < 3; ++a) {
      dvec3 n(0.0);
      n[a] = 1.0;
      s.planes.push_back({n, hi[a]});
      s.planes.push_back({-n, -lo[a]});
    }
    return s;
  }
  bool hits(const dvec3& p, const dvec3& q, double grow) const {
    double t0 = 0.0, t1 = 1.0;
    const dvec3 d = q - p;
    for (const auto& [n, off] : planes) {
      const double den = glm::dot(n, d), num = off + grow - glm::dot(n, p);
      if (den == 0.0) {
        if (num < 0.0) return false;
      } else if (den > 0.0) {
        t1 = std::min(t1, num / den);
      } else {
        t0 = std::max(t0, num / den);
      }
      if (t0 > t1) return false;
    }
    return true;
  }
  /// 1: surely occluded, 0: surely not, -1: within `margin` of the boundary (ambiguous).
  int classify(const dvec3& p, const dvec3& q, double margin) const {
    if (hits(p, q, -margin)) return 1;
    if (!hits(p, q, margin)) return 0;
    return -1;
  }
};

double diagonal(dvec3 lo, dvec3 hi) { return glm::length(hi - lo); }

// ---- the parallel squares of the convergence test ----

// Squares z = 0 (facing +z) and z = 2 (facing −z) over [0, 1]²; a blocker in z = 1 covering
// x < 0.25 and wide in y, or the whole plane, or nothing.
enum class Blocker { none, partial, full };

std::vector<hrad::InputFace> squares_scene(Blocker blocker, const Transform& xf = {}) {
  std::vector<hrad::InputFace> f;
  f.push_back(make_face(Rect{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, xf));
  f.push_back(make_face(Rect{{0, 0, 2}, {0, 1, 0}, {1, 0, 0}}, xf));
  if (blocker == Blocker::partial)
    f.push_back(make_face(Rect{{-1, -2, 1}, {1.25, 0, 0}, {0, 5, 0}}, xf));
  if (blocker == Blocker::full) f.push_back(make_face(Rect{{-1, -2, 1}, {3, 0, 0}, {0, 5, 0}}, xf));
  return f;
}

struct SeedStats {
  double mean_error = 0.0, rms = 0.0, max_abs = 0.0;
};

SeedStats fraction_stats(const hrad::EmbreeVisibility& vis, const hrad::InputFace& a,
                         const hrad::InputFace& b, int n, int seeds, double exact) {
  SeedStats s;
  for (int k = 0; k < seeds; ++k) {
    const auto est = vis.fraction(a, b, n, hrad::pair_seed(0, 1, std::uint64_t(k)));
    const double e = est.fraction - exact;
    s.mean_error += e;
    s.rms += e * e;
    s.max_abs = std::max(s.max_abs, std::abs(e));
  }
  s.mean_error /= seeds;
  s.rms = std::sqrt(s.rms / seeds);
  return s;
}

}  // namespace

// ------------------------------------------------------------------------------------------------

TEST_CASE("fraction: two parallel squares and a blocker converge to 7/8", "[fraction]") {
  // The pair (p, q) is blocked when the segment crosses z = 1 at x = (px + qx)/2 < 1/4. With px, qx
  // uniform on [0, 1]: P(px + qx < 1/2) = (1/2)²/2, so the exact fraction is 1 − 1/8 = 0.875.
  const double exact = 0.875;
  const auto faces = squares_scene(Blocker::partial);
  const hrad::EmbreeVisibility vis(faces);
  const int seeds = 256;
  // Variance of one pair: p(1−p) = 0.109. A Latin hypercube never does worse than n/(n−1) times
  // independent pairs (Owen 1997; asserted here for our pairing of 2-D strata), and asymptotically
  // removes the part of the variance that depends on px or on qx alone (2 × 0.0260, from
  // E[f | px] = min(1, 1/2 + px)),
  // leaving the interaction 0.0573: an RMS error near √(0.0573/n) for large n (printed, not
  // asserted: at small n the higher-order terms still show).
  double previous_rms = 1.0;
  for (int n : {16, 64, 256, 1024}) {
    const SeedStats s = fraction_stats(vis, faces[0], faces[1], n, seeds, exact);
    const double predicted = std::sqrt(0.0573 / n), independent = std::sqrt(0.109375 / n);
    const double single = vis.fraction(faces[0], faces[1], n, hrad::pair_seed(0, 1)).fraction;
    WARN("n = " << n << ": error of one estimate " << single - exact << "; over " << seeds
                << " seeds: mean error " << s.mean_error << ", RMS " << s.rms
                << " (asymptotic prediction " << predicted << ", independent pairs " << independent
                << "), max " << s.max_abs);
    // The mean of 256 estimates: within 4 standard errors of the exact value.
    CHECK(std::abs(s.mean_error) < 4.0 * independent / std::sqrt(double(seeds)));
    // Owen's bound, with 15% for the RMS's own noise over 256 seeds (±4.4%).
    CHECK(s.rms < 1.15 * std::sqrt(n / (n - 1.0)) * independent);
    CHECK(s.rms < previous_rms);
    previous_rms = s.rms;
    if (n == 1024) {
      // At 1024 pairs the RMS is about 0.008, so one estimate is within 0.03 (> 3.5 RMS).
      CHECK(std::abs(single - exact) < 0.03);
      CHECK(s.rms < independent);  // the stratification pays
    }
  }
}

TEST_CASE("fraction: triangles and trapezoids match their closed forms", "[fraction]") {
  // The same blocker (x < 1/4 at z = 1) between two regions that are not parallelograms, testing
  // the triangle map and the trapezoid split. P(visible) = 1 − P(px + qx < 1/2) with px, qx drawn
  // from the region's x-density f: 1 − ∫₀^½ f(x) F(½ − x) dx.
  // - triangle (0,0) (1,0) (0,1): f = 2(1 − x); the integral is 11/32, so 21/32 = 0.65625.
  // - trapezoid (0,0) (1,0) (1,½) (0,1): f = (1 − x/2)/(3/4), F(t) = (t − t²/4)/(3/4); the
  //   integral by the midpoint rule below.
  auto trapezoid_exact = [] {
    const int m = 200000;
    double s = 0.0;
    for (int i = 0; i < m; ++i) {
      const double x = (i + 0.5) * 0.5 / m, t = 0.5 - x;
      s += (1.0 - 0.5 * x) / 0.75 * (t - 0.25 * t * t) / 0.75;
    }
    return 1.0 - s * 0.5 / m;
  };
  struct Case {
    const char* name;
    hrad::InputFace a, b;
    double exact;
  };
  const Case cases[] = {
      {"triangles", make_face({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}),
       make_face({{0, 0, 2}, {0, 1, 2}, {1, 0, 2}}), 21.0 / 32.0},
      {"trapezoids", make_face({{0, 0, 0}, {1, 0, 0}, {1, 0.5f, 0}, {0, 1, 0}}),
       make_face({{0, 0, 2}, {0, 1, 2}, {1, 0.5f, 2}, {1, 0, 2}}), trapezoid_exact()}};
  for (const Case& c : cases) {
    std::vector<hrad::InputFace> faces = {c.a, c.b,
                                          make_face(Rect{{-1, -2, 1}, {1.25, 0, 0}, {0, 5, 0}})};
    const hrad::EmbreeVisibility vis(faces);
    const int n = 1024, seeds = 64;
    const SeedStats s = fraction_stats(vis, faces[0], faces[1], n, seeds, c.exact);
    const double independent = std::sqrt(c.exact * (1.0 - c.exact) / n);
    WARN(c.name << ": exact " << c.exact << ", n = " << n << " over " << seeds
                << " seeds: mean error " << s.mean_error << ", RMS " << s.rms
                << " (independent pairs " << independent << ")");
    CHECK(std::abs(s.mean_error) < 4.0 * independent / std::sqrt(double(seeds)));
    CHECK(s.rms < independent);
  }
}

TEST_CASE("fraction: weighted by the kernel, a small patch over a long, half-hidden strip",
          "[fraction]") {
  // A 4 cm square 40 cm above the near end of a floor strip 2 m long, facing it, and a wall
  // across the strip at its middle (x = 1): every ray to the far half is blocked, none to the
  // near half. The area average is the near half's area share, 1/2; what the square gets is the
  // kernel-weighted visibility F(square → near half) / F(square → strip), which the near half
  // dominates (the factors by a 16-point Gauss-Legendre rule over the square, exact point
  // factors over the strip: area_form_factor). A chair leg's side over the floor of a hall is the
  // case (benchmarks/CLUSTERS.md).
  const hrad::InputFace square =
      make_face(Rect{{0.08, 0.4, -0.02}, {0.04, 0, 0}, {0, 0, 0.04}});  // normal -y
  const hrad::InputFace strip = make_face(Rect{{0, 0, -0.1}, {0, 0, 0.2}, {2, 0, 0}});  // +y
  const hrad::InputFace near_half = make_face(Rect{{0, 0, -0.1}, {0, 0, 0.2}, {1, 0, 0}});
  REQUIRE(square.normal.y < -0.99f);
  REQUIRE(strip.normal.y > 0.99f);
  const std::vector<hrad::InputFace> faces = {
      square, strip, make_face(Rect{{1, -0.01, -1}, {0, 0, 2}, {0, 1, 0}})};
  const hrad::EmbreeVisibility vis(faces);
  const double want = hrad::area_form_factor<double>(square, near_half, 16) /
                      hrad::area_form_factor<double>(square, strip, 16);
  CHECK(want > 0.95);  // the near half is nearly all of it (0.979)
  for (int n : {16, 256}) {
    const int seeds = 64;
    double mean_area = 0.0, mean_weighted = 0.0, worst = 0.0;
    for (int k = 0; k < seeds; ++k) {
      const auto e = vis.fraction(square, strip, n, hrad::pair_seed(0, 1, std::uint64_t(k)));
      const auto swapped = vis.fraction(strip, square, n, hrad::pair_seed(0, 1, std::uint64_t(k)));
      CHECK(swapped.weighted == e.weighted);  // symmetric, as the area average is
      CHECK(e.transfer_fraction() == e.weighted);
      REQUIRE(e.weighted > 0.0f);
      REQUIRE(e.weighted < 1.0f);  // partial: some pairs are blocked
      mean_area += e.fraction / seeds;
      mean_weighted += e.weighted / seeds;
      worst = std::max(worst, std::abs(e.weighted - want));
    }
    CAPTURE(n, want, mean_area, mean_weighted, worst);
    // Stratified halves: the area average is 1/2 within a few of its standard errors.
    CHECK(std::abs(mean_area - 0.5) < 4.0 * 0.5 / std::sqrt(double(n) * seeds));
    // The ratio estimator (the pairs' kernels differ 500-fold along the strip): within 0.5 % of
    // the weighted visibility on average, even at the solver's 16 pairs; one estimate within 5 %
    // at 16 pairs (0.027 measured) and 0.5 % at 256 (0.0008).
    CHECK(std::abs(mean_weighted - want) < 0.005);
    CHECK(worst < (n == 16 ? 0.05 : 0.005));
  }
}

TEST_CASE("fraction: the visibility's gradient over the first region, a strip half behind a wall",
          "[fraction]") {
  // The scene of the test above. From the square every point of the strip with x < 1 is seen and
  // none beyond, so over the strip (x in [0, 2]) v is a step, whose least-squares plane falls by
  // cov(x, v) / var(x) = (−1/4) / (1/3) = −3/4 per metre along x and not at all across it. Over
  // the square v does not depend on where a ray starts (every point sees the near half): no
  // slope, but for the noise of pairing each point with one strip point.
  const hrad::InputFace square =
      make_face(Rect{{0.08, 0.4, -0.02}, {0.04, 0, 0}, {0, 0, 0.04}});
  const hrad::InputFace strip = make_face(Rect{{0, 0, -0.1}, {0, 0, 0.2}, {2, 0, 0}});
  const std::vector<hrad::InputFace> faces = {
      square, strip, make_face(Rect{{1, -0.01, -1}, {0, 0, 2}, {0, 1, 0}})};
  const hrad::EmbreeVisibility vis(faces);
  for (int n : {16, 256}) {
    const int seeds = 64;
    double mean_x = 0.0, worst_x = 0.0, worst_across = 0.0, worst_centre = 0.0, square_drop = 0.0;
    for (int k = 0; k < seeds; ++k) {
      const std::uint64_t seed = hrad::pair_seed(0, 1, std::uint64_t(k));
      const auto e = vis.fraction(strip, square, n, seed);
      REQUIRE(e.visible_pairs > 0);
      REQUIRE(e.visible_pairs < std::uint32_t(n));
      mean_x += e.gradient.x / seeds;
      worst_x = std::max(worst_x, std::abs(double(e.gradient.x) + 0.75));
      worst_across = std::max({worst_across, std::abs(double(e.gradient.y)),
                               std::abs(double(e.gradient.z))});
      worst_centre = std::max(worst_centre, double(glm::length(e.centre - vec3(1, 0, 0))));
      // The same pairs seen from the square: the gradient is over the first region passed.
      const auto back = vis.fraction(square, strip, n, seed);
      CHECK(back.fraction == e.fraction);
      CHECK(std::abs(back.gradient.y) < 1e-4f * glm::length(back.gradient) + 1e-6f);
      CHECK(glm::length(back.centre - vec3(0.1f, 0.4f, 0.0f)) < 0.01f);
      square_drop += double(glm::length(back.gradient)) * 0.04 / seeds;
    }
    CAPTURE(n, mean_x, worst_x, worst_across, worst_centre, square_drop);
    // Measured: the mean −0.769 (16 pairs) and −0.749 (256); the worst estimate 0.18 and 0.007
    // off along x, and 1.4 and 0.08 per metre across (over the strip's 20 cm, 0.27 and 0.015:
    // every pair's v is exact, as the strata's edges fall on x = 1, but the jittered points'
    // own spread correlates x with z a little); the centres within 0.10 and 0.006 of the strip's.
    CHECK(std::abs(mean_x + 0.75) < 0.04);
    CHECK(worst_x < (n == 16 ? 0.3 : 0.02));
    CHECK(worst_across < (n == 16 ? 2.5 : 0.15));
    CHECK(worst_centre < (n == 16 ? 0.15 : 0.01));
    // Over the square the slope is noise: what it changes across the square's 4 cm, on average
    // (measured 0.54 of V at 16 pairs, 0.14 at 256).
    CHECK(square_drop < (n == 16 ? 0.8 : 0.25));
  }
  // Pairs that all agree give no gradient: the near half, all seen, and the far half, all hidden.
  const auto near = vis.fraction(make_face(Rect{{0, 0, -0.1}, {0, 0, 0.2}, {1, 0, 0}}), square, 16, 7);
  const auto far = vis.fraction(make_face(Rect{{1.01, 0, -0.1}, {0, 0, 0.2}, {0.99, 0, 0}}), square,
                                16, 7);
  CHECK(near.fraction == 1.0f);
  CHECK(far.fraction == 0.0f);
  CHECK(near.gradient == vec3(0.0f));
  CHECK(far.gradient == vec3(0.0f));
}

TEST_CASE("fraction: no blocker gives exactly 1, a full blocker exactly 0", "[fraction]") {
  const auto open = squares_scene(Blocker::none);
  const auto closed = squares_scene(Blocker::full);
  const hrad::EmbreeVisibility vo(open), vc(closed);
  for (int n : {1, 7, 16, 64, 256}) {
    for (std::uint64_t seed = 0; seed < 8; ++seed) {
      const auto eo = vo.fraction(open[0], open[1], n, seed);
      const auto ec = vc.fraction(closed[0], closed[1], n, seed);
      CAPTURE(n, seed, eo.fraction, eo.shadow_rays, ec.fraction, ec.shadow_rays);
      CHECK(eo.fraction == 1.0f);
      CHECK(ec.fraction == 0.0f);
      CHECK(eo.weighted == 1.0f);  // exactly, as a link wholly seen or wholly hidden must be
      CHECK(ec.weighted == 0.0f);
      CHECK(eo.shadow_rays == std::uint32_t(n));
      CHECK(ec.shadow_rays == std::uint32_t(n));
    }
  }
}

TEST_CASE("closed empty box: no self-shadowing, no leaks, at edges and grazing", "[box]") {
  const dvec3 lo(0.0), hi(1.0, 0.8, 1.2);
  const auto walls = box_rects(lo, hi, /*inward=*/true);
  const double size = diagonal(lo, hi);
  // Far from the origin the offset is 8 float ulps of the coordinates, 1% of the size here; the
  // points by the edges and the grazing heights are then below it, and must still see each other.
  for (const Transform& xf :
       {Transform{}, Transform{1.0, {1.0, 2.0, 3.0}, 0.7, dvec3(0.0), "rotated"},
        Transform{1.0, {1.0, 2.0, 3.0}, 0.7, dvec3(1e4 * size), "rotated, 1e4 sizes away"}}) {
    const auto faces = faces_of(walls, xf);
    for (bool filter : {true, false}) {
      hrad::VisibilityOptions opt;
      opt.ignore_endpoint_planes = filter;
      const hrad::EmbreeVisibility vis(faces, opt);
      std::mt19937_64 gen(11);
      std::uniform_real_distribution<double> u01(0.0, 1.0);
      std::uniform_int_distribution<int> wall(0, 5);
      int pairs = 0, occluded_random = 0, occluded_edge = 0, occluded_coplanar = 0,
          occluded_grazing = 0;
      // Random points on two different walls.
      for (int k = 0; k < 4000; ++k) {
        const int i = wall(gen);
        int j = wall(gen);
        if (j == i) j = (i + 1) % 6;
        occluded_random +=
            !vis.visible(xf(walls[i].at(u01(gen), u01(gen))), xf(walls[j].at(u01(gen), u01(gen))));
        ++pairs;
      }
      // Points within δ of the edge that two walls share, one on each: the segment runs along
      // the corner, at 1e-3 (well above the ray offset) and at 1e-6 (below it) of the box's size.
      for (double delta : {1e-3, 1e-6}) {
        for (int k = 0; k < 2000; ++k) {
          // Walls i (axis a) and j (axis b ≠ a) share the edge where both coordinates are at
          // their walls' sides; step δ·size away from it on each wall.
          const int i = wall(gen);
          int j = wall(gen);
          if (j / 2 == i / 2) j = (j + 2) % 6;
          auto near_edge = [&](int w, int other) {
            dvec3 p = walls[w].at(u01(gen), u01(gen));
            const int axis = other / 2;
            const double side = other % 2 ? hi[axis] : lo[axis];
            p[axis] = side + (other % 2 ? -1.0 : 1.0) * delta * size;
            return p;
          };
          occluded_edge += !vis.visible(xf(near_edge(i, j)), xf(near_edge(j, i)));
        }
      }
      // Coplanar pairs: two points on the same wall (the segment lies in the wall's plane).
      for (int k = 0; k < 2000; ++k) {
        const int i = wall(gen);
        occluded_coplanar +=
            !vis.visible(xf(walls[i].at(u01(gen), u01(gen))), xf(walls[i].at(u01(gen), u01(gen))));
      }
      // Grazing pairs: a point on the floor (wall 2, y = lo) and a point on another wall at a
      // height h from 1e-5 to 1e-1 of the size, so the ray leaves the floor at angles down to
      // about 1e-5 rad.
      for (int k = 0; k < 2000; ++k) {
        int j = wall(gen);
        if (j / 2 == 1) j = (j + 2) % 6;
        dvec3 q = walls[j].at(u01(gen), u01(gen));
        q.y = lo.y + std::pow(10.0, -5.0 + 4.0 * u01(gen)) * size;
        occluded_grazing += !vis.visible(xf(walls[2].at(u01(gen), u01(gen))), xf(q));
      }
      if (filter) {
        INFO(xf.name << ": occluded pairs (expected 0): random " << occluded_random << "/" << pairs
                     << ", along edges " << occluded_edge << "/4000, coplanar " << occluded_coplanar
                     << "/2000, grazing " << occluded_grazing << "/2000; ray offset "
                     << vis.ray_offset() / size << " of the size");
        CHECK(occluded_random == 0);
        CHECK(occluded_edge == 0);
        CHECK(occluded_coplanar == 0);
        CHECK(occluded_grazing == 0);
        // fraction() between every two walls, neighbours sharing an edge included (their sample
        // pairs near the edge are grazing), and of each wall with itself (coplanar): exactly 1.
        int not_one = 0;
        float worst = 1.0f;
        for (int i = 0; i < 6; ++i)
          for (int j = 0; j < 6; ++j) {
            const float f = vis.fraction(faces[i], faces[j], 256, hrad::pair_seed(i, j)).fraction;
            not_one += f != 1.0f;
            worst = std::min(worst, f);
          }
        INFO(xf.name << ": wall pairs whose fraction() is not 1: " << not_one << " of 36, lowest "
                     << worst);
        CHECK(not_one == 0);
      } else {
        // Without the endpoint-plane test: what the offset along the segment alone achieves.
        WARN(xf.name << ", offset along the segment only: falsely occluded: random "
                     << occluded_random << ", along edges " << occluded_edge << "/4000, coplanar "
                     << occluded_coplanar << "/2000, grazing " << occluded_grazing << "/2000");
        if (xf.angle == 0.0) {
          // Axis-aligned walls are exact in float, so a segment meets a wall's plane only at its
          // ends, and shortening the segment by the offset is enough (without it, the pairs by
          // the edges hit the walls they end on). Tilted walls are rounded, and then it is not:
          // printed, not asserted.
          CHECK(occluded_random + occluded_edge + occluded_coplanar + occluded_grazing == 0);
        }
      }
    }
  }
}

TEST_CASE("box with a closed inner cube agrees with a brute-force segment test", "[box]") {
  const dvec3 lo(0.0), hi(1.0), clo(0.35), chi(0.65);
  const auto walls = box_rects(lo, hi, true);
  auto rects = walls;
  for (const Rect& r : box_rects(clo, chi, false)) rects.push_back(r);
  const ConvexSolid cube = ConvexSolid::box(clo, chi);
  for (const Transform& xf :
       {Transform{}, Transform{1.0, {1.0, 2.0, 3.0}, 0.7, dvec3(0.0), "rotated"}}) {
    const hrad::EmbreeVisibility vis(faces_of(rects, xf));
    std::mt19937_64 gen(3);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    std::uniform_int_distribution<int> wall(0, 5);
    int disagree = 0, ambiguous = 0, blocked = 0;
    const int pairs = 20000;
    for (int k = 0; k < pairs; ++k) {
      const int i = wall(gen);
      int j = wall(gen);
      if (j == i) j = (i + 1) % 6;
      const vec3 p = xf(walls[i].at(u01(gen), u01(gen))), q = xf(walls[j].at(u01(gen), u01(gen)));
      // The reference on the float points mapped back; within 1e-6 of the cube's surface the
      // float geometry may decide either way.
      const int ref = cube.classify(xf.inverse(p), xf.inverse(q), 1e-6);
      if (ref < 0) {
        ++ambiguous;
        continue;
      }
      blocked += ref;
      disagree += vis.visible(p, q) != (ref == 0);
    }
    // Rays through the cube's edges, corners and the diagonals its quads were split along, where
    // a non-watertight test leaks: from (x, y, 0) to (x, y, 1) with (x, y) on the diagonal of the
    // front face, on its edges, at its corners.
    int leaks = 0, through = 0;
    for (int k = 0; k <= 100; ++k) {
      const double s = 0.35 + 0.3 * k / 100.0;
      const dvec3 xy[] = {{s, s, 0}, {s, 1.0 - s, 0}, {s, 0.35, 0}, {0.65, s, 0}, {0.35, 0.35, 0}};
      for (const dvec3& o : xy) {
        leaks += vis.visible(xf(o), xf(o + dvec3(0, 0, 1)));
        ++through;
      }
    }
    INFO(xf.name << ": " << pairs << " random pairs, " << blocked << " blocked by the reference, "
                 << disagree << " disagreements, " << ambiguous
                 << " ambiguous (within 1e-6 of the cube); rays through edges/diagonals leaked: "
                 << leaks << "/" << through);
    CHECK(blocked > 1000);  // the test has teeth: the cube blocks many pairs
    CHECK(disagree == 0);
    CHECK(ambiguous < 5);
    CHECK(leaks == 0);
  }
}

namespace {

// A thin wall (a closed box of thickness 2w, open at the bottom) standing on a floor at y = 0.
struct WallScene {
  static constexpr double w = 0.005;
  dvec3 lo{-1.0, 0.0, -1.0}, hi{1.0, 0.5, 1.0};
  double size() const { return diagonal(lo, hi); }
  std::vector<Rect> rects() const {
    std::vector<Rect> r = {Rect{{-1, 0, -1}, {0, 0, 2}, {2, 0, 0}}};  // floor, normal +y
    const auto wall = box_rects({-w, 0.0, -0.8}, {w, 0.5, 0.8}, false);
    for (int k = 0; k < 6; ++k)
      if (k != 2) r.push_back(wall[k]);  // no bottom (axis y, side lo)
    return r;
  }
};

// The pairs of the touching-surfaces test, in local coordinates, and the answer each must get.
struct Pair {
  dvec3 p, q;
  bool visible;
  int kind;
};

std::vector<Pair> wall_pairs(const WallScene& sc, int per_kind) {
  const double w = WallScene::w, d = 1e-4 * sc.size();
  std::mt19937_64 gen(17);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto z = [&](double a, double b) { return a + (b - a) * u01(gen); };
  std::vector<Pair> pairs;
  for (int k = 0; k < per_kind; ++k) {
    const dvec3 p(-w - d, 0.0, z(-0.7, 0.7));
    // 0: floor points on either side, d from the wall: blocked.
    pairs.push_back({p, {w + d, 0.0, z(-0.7, 0.7)}, false, 0});
    // 1: the same beyond the wall's end (z > 0.8): visible (the control of kind 0).
    pairs.push_back({{-w - d, 0.0, z(0.85, 0.95)}, {w + d, 0.0, z(0.85, 0.95)}, true, 1});
    // 2: floor point in front of the wall to the wall's near face, down to 1e-4 of the size above
    // the floor (grazing): visible.
    const double h = std::pow(10.0, z(-4.0, std::log10(0.5 / sc.size()))) * sc.size();
    pairs.push_back({p, {-w, h, z(-0.8, 0.8)}, true, 2});
    // 3: the same point to the wall's far face: blocked.
    pairs.push_back({p, {w, z(0.0, 0.5), z(-0.8, 0.8)}, false, 3});
    // 4: to a point above the floor behind the wall: blocked.
    pairs.push_back({p, {z(0.2, 1.0), z(0.01, 0.4), z(-0.5, 0.5)}, false, 4});
    // 5: to floor points on the same side: visible (coplanar).
    pairs.push_back({p, {z(-1.0, -w - d), 0.0, z(-1.0, 1.0)}, true, 5});
  }
  return pairs;
}

}  // namespace

TEST_CASE("touching surfaces: a thin wall standing on a floor", "[touching]") {
  const WallScene sc;
  const auto pairs = wall_pairs(sc, 300);
  const char* kinds[] = {"floor|floor across (blocked)",  "floor|floor around the end (visible)",
                         "floor -> near face (visible)", "floor -> far face (blocked)",
                         "floor -> behind (blocked)",     "floor -> floor same side (visible)"};
  for (const Transform& xf :
       {Transform{}, Transform{1.0, {1.0, 2.0, 3.0}, 0.7, dvec3(0.0), "rotated"}}) {
    const hrad::EmbreeVisibility vis(faces_of(sc.rects(), xf));
    int wrong[6] = {};
    for (const Pair& pr : pairs) wrong[pr.kind] += vis.visible(xf(pr.p), xf(pr.q)) != pr.visible;
    for (int k = 0; k < 6; ++k) {
      INFO(xf.name << ": " << kinds[k] << ": " << wrong[k] << " of 300 wrong; points 1e-4 of the "
                   << "size from the wall, ray offset " << vis.ray_offset() / sc.size()
                   << " of the size");
      // In the rotated scene a segment that lies in the floor plane (kind 0) meets the wall only
      // on the wall's bottom edge, which rounding puts on either side: it is asserted in the
      // axis-aligned scene and reported in the rotated one (for radiosity such a pair has a zero
      // form factor anyway: its cosines are 0).
      if (k == 0 && xf.angle != 0.0) {
        WARN(xf.name << ": " << kinds[k] << ": " << wrong[k] << " of 300 leak");
        continue;
      }
      CHECK(wrong[k] == 0);
    }
  }
}

TEST_CASE("scale invariance: scaled by 1e-4 and 1e4, translated 1e4 sizes away", "[scale]") {
  const double far = 1e4;
  SECTION("box with an inner cube") {
    const dvec3 lo(0.0), hi(1.0), clo(0.35), chi(0.65);
    const double size = diagonal(lo, hi);
    const auto walls = box_rects(lo, hi, true);
    auto rects = walls;
    for (const Rect& r : box_rects(clo, chi, false)) rects.push_back(r);
    const ConvexSolid cube = ConvexSolid::box(clo, chi);
    std::mt19937_64 gen(5);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    std::uniform_int_distribution<int> wall(0, 5);
    std::vector<std::pair<dvec3, dvec3>> pairs;
    for (int k = 0; k < 5000; ++k) {
      const int i = wall(gen);
      int j = wall(gen);
      if (j == i) j = (i + 1) % 6;
      pairs.push_back({walls[i].at(u01(gen), u01(gen)), walls[j].at(u01(gen), u01(gen))});
    }
    const hrad::EmbreeVisibility base(faces_of(rects, {}));
    std::vector<bool> base_answer;
    for (const auto& [p, q] : pairs) base_answer.push_back(base.visible(vec3(p), vec3(q)));
    for (const Transform& xf :
         {Transform{1e-4, {0, 0, 1}, 0.0, dvec3(0.0), "scaled 1e-4"},
          Transform{1e4, {0, 0, 1}, 0.0, dvec3(0.0), "scaled 1e4"},
          Transform{1.0, {0, 0, 1}, 0.0, dvec3(far * size), "translated 1e4 sizes"}}) {
      const hrad::EmbreeVisibility vis(faces_of(rects, xf));
      // Far from the origin a float is only good to about 1e4·size·FLT_EPSILON ≈ 1.2e-3 of the
      // size: pairs whose segment passes that close to the cube may change answer; others may not.
      const double margin = 4.0 * (xf.shift.x / size) * 1.2e-7 + 1e-6;
      int differ = 0, differ_clear = 0, near = 0;
      for (std::size_t k = 0; k < pairs.size(); ++k) {
        const bool a = vis.visible(xf(pairs[k].first), xf(pairs[k].second));
        const bool ambiguous = cube.classify(pairs[k].first, pairs[k].second, margin) < 0;
        near += ambiguous;
        differ += a != base_answer[k];
        differ_clear += a != base_answer[k] && !ambiguous;
      }
      INFO(xf.name << ": " << differ << " of " << pairs.size()
                   << " answers differ from the unscaled scene, " << differ_clear
                   << " of them for pairs clear of the cube by " << margin << " of the size (" << near << " pairs are not); ray offset "
                   << vis.ray_offset() / (xf.scale * size) << " of the size");
      CHECK(differ_clear == 0);
      if (xf.shift.x == 0.0) CHECK(differ == 0);
    }
  }
  // Scaled only: 1e4 sizes away, 1e-4 of the size is below a float's resolution.
  SECTION("a thin wall on a floor, scaled") {
    const WallScene sc;
    const auto pairs = wall_pairs(sc, 100);
    for (double s : {1e-4, 1.0, 1e4}) {
      const Transform xf{s, {0, 0, 1}, 0.0, dvec3(0.0), "scaled"};
      const hrad::EmbreeVisibility vis(faces_of(sc.rects(), xf));
      int wrong = 0;
      for (const Pair& pr : pairs) wrong += vis.visible(xf(pr.p), xf(pr.q)) != pr.visible;
      INFO("scale " << s << ": " << wrong << " of " << pairs.size() << " wrong");
      CHECK(wrong == 0);
    }
  }
  SECTION("fraction() between the parallel squares") {
    const auto base_faces = squares_scene(Blocker::partial);
    const hrad::EmbreeVisibility base(base_faces);
    const double size = base.bounds().diagonal();
    for (const Transform& xf :
         {Transform{1e-4, {0, 0, 1}, 0.0, dvec3(0.0), "scaled 1e-4"},
          Transform{1e4, {0, 0, 1}, 0.0, dvec3(0.0), "scaled 1e4"},
          Transform{1.0, {0, 0, 1}, 0.0, dvec3(far * size), "translated 1e4 sizes"}}) {
      const auto faces = squares_scene(Blocker::partial, xf);
      const hrad::EmbreeVisibility vis(faces);
      int differ = 0;
      std::uint32_t pairs_changed = 0;
      for (std::uint64_t seed = 0; seed < 32; ++seed) {
        const auto a = base.fraction(base_faces[0], base_faces[1], 64, seed);
        const auto b = vis.fraction(faces[0], faces[1], 64, seed);
        differ += a.fraction != b.fraction;
        pairs_changed += a.visible_pairs > b.visible_pairs ? a.visible_pairs - b.visible_pairs
                                                           : b.visible_pairs - a.visible_pairs;
      }
      INFO(xf.name << ": " << differ << " of 32 estimates (64 pairs each) differ; net visible-pair "
                   << "changes " << pairs_changed << " of 2048");
      if (xf.shift.x == 0.0) {
        CHECK(differ == 0);
      } else {
        // 1e4 sizes away the sample points are rounded to ~1.2e-3 of the size, and a pair changes
        // answer when its segment crosses the blocker's plane within that of the edge: about
        // 2 × 1.2e-3 × 2 (the density of (px + qx)/2 at 1/4) ≈ 0.5% of pairs, ≈ 10 of 2048.
        CHECK(pairs_changed <= 40);
      }
    }
  }
}

TEST_CASE("determinism: serial and parallel agree, seeds, symmetry", "[determinism]") {
  const hrad::Scene scene = hrad::cornell_box();
  const auto faces = scene.faces();
  const hrad::EmbreeVisibility vis(faces);
  const std::size_t nf = faces.size();
  const int n = 64;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::uint32_t i = 0; i < nf; ++i)
    for (std::uint32_t j = 0; j < nf; ++j)
      if (i != j) pairs.push_back({i, j});
  auto run = [&](std::uint64_t salt, bool parallel) {
    std::vector<hrad::VisibilityEstimate> out(pairs.size());
    auto one = [&](std::size_t k) {
      const auto [i, j] = pairs[k];
      out[k] = vis.fraction(faces[i], faces[j], n, hrad::pair_seed(i, j, salt));
    };
    if (parallel)
      tbb::parallel_for(std::size_t(0), pairs.size(), one);
    else
      for (std::size_t k = 0; k < pairs.size(); ++k) one(k);
    return out;
  };
  const auto serial = run(0, false), parallel = run(0, true), again = run(0, false),
             other = run(1, false);
  int same_parallel = 0, same_again = 0, partial = 0, differ_other = 0, symmetric = 0;
  double max_other = 0.0;
  std::uint64_t rays = 0;
  std::vector<std::size_t> index(nf * nf);
  for (std::size_t k = 0; k < pairs.size(); ++k) index[pairs[k].first * nf + pairs[k].second] = k;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    same_parallel += serial[k].fraction == parallel[k].fraction &&
                     serial[k].shadow_rays == parallel[k].shadow_rays;
    same_again += serial[k].fraction == again[k].fraction;
    const auto [i, j] = pairs[k];
    symmetric += serial[k].fraction == serial[index[j * nf + i]].fraction;
    rays += serial[k].shadow_rays;
    if (serial[k].fraction > 0.0f && serial[k].fraction < 1.0f) {
      ++partial;
      differ_other += serial[k].fraction != other[k].fraction;
      max_other = std::max(max_other, double(std::abs(serial[k].fraction - other[k].fraction)));
    }
  }
  INFO(pairs.size() << " face pairs of the Cornell box at " << n << " samples (" << rays
                    << " shadow rays): parallel = serial for " << same_parallel
                    << ", rerun = serial for " << same_again << ", (a,b) = (b,a) for "
                    << symmetric << "; of " << partial << " partly visible pairs, " << differ_other
                    << " change with another seed, by at most " << max_other);
  CHECK(same_parallel == int(pairs.size()));
  CHECK(same_again == int(pairs.size()));
  CHECK(symmetric == int(pairs.size()));
  CHECK(rays == std::uint64_t(pairs.size()) * n);
  CHECK(partial > 10);
  CHECK(differ_other > partial / 2);
  CHECK(max_other < 0.35);
}

TEST_CASE("Embree errors become hrad::Error", "[errors]") {
  SECTION("a device Embree cannot create") {
    try {
      hrad::Device d("threads=abc");
      FAIL("no exception");
    } catch (const hrad::Error& e) {
      const std::string what = e.what();
      INFO(what);
      CHECK(what.find("rtcNewDevice") != std::string::npos);
      CHECK(what.find("threads=abc") != std::string::npos);
    }
  }
  SECTION("errors reported through the error function, with Embree's message") {
    hrad::Device d;
    CHECK_NOTHROW(d.check("nothing"));
    // An invalid property: Embree says "unknown readable property".
    (void)rtcGetDeviceProperty(d.get(), static_cast<RTCDeviceProperty>(12345));
    try {
      d.check("rtcGetDeviceProperty");
      FAIL("no exception");
    } catch (const hrad::Error& e) {
      const std::string what = e.what();
      INFO(what);
      CHECK(what.find("rtcGetDeviceProperty") != std::string::npos);
      CHECK(what.find("invalid argument") != std::string::npos);
      CHECK(what.find("unknown readable property") != std::string::npos);
    }
    CHECK_NOTHROW(d.check("cleared after the throw"));
    // A buffer allocation Embree refuses, as EmbreeVisibility's build would meet it.
    RTCGeometry g = rtcNewGeometry(d.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
    void* buf = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12,
                                        std::size_t(1) << 60);
    CHECK(buf == nullptr);
    try {
      d.check("rtcSetNewGeometryBuffer");
      FAIL("no exception");
    } catch (const hrad::Error& e) {
      const std::string what = e.what();
      INFO(what);
      CHECK(what.find("buffer too large") != std::string::npos);
    }
    // A commit Embree refuses: a scene holding a geometry that was not committed.
    RTCScene s = rtcNewScene(d.get());
    rtcAttachGeometry(s, g);
    rtcCommitScene(s);
    try {
      d.check("rtcCommitScene");
      FAIL("no exception");
    } catch (const hrad::Error& e) {
      const std::string what = e.what();
      INFO(what);
      CHECK(what.find("invalid operation") != std::string::npos);
      CHECK(what.find("not committed") != std::string::npos);
    }
    rtcReleaseScene(s);
    rtcReleaseGeometry(g);
  }
  SECTION("an EmbreeVisibility on a device with a pending error, and bad input") {
    auto dev = std::make_shared<hrad::Device>();
    (void)rtcGetDeviceProperty(dev->get(), static_cast<RTCDeviceProperty>(12345));
    const auto faces = squares_scene(Blocker::none);
    CHECK_THROWS_AS(hrad::EmbreeVisibility(dev, faces), hrad::Error);
    CHECK_NOTHROW(hrad::EmbreeVisibility(dev, faces));  // the error was reported once and cleared
    auto bad = faces;
    bad[0].vertex[1].x = std::nanf("");
    CHECK_THROWS_AS(hrad::EmbreeVisibility(bad), hrad::InputError);
    bad = faces;
    bad[0].vertex_count = 5;
    CHECK_THROWS_AS(hrad::EmbreeVisibility(bad), hrad::InputError);
  }
}

TEST_CASE("Cornell box: the light, the back wall, the ceiling and the floor", "[cornell]") {
  const hrad::Scene scene = hrad::cornell_box();
  const auto faces = scene.faces();
  const hrad::EmbreeVisibility vis(faces);
  auto surface_face = [&](const std::string& name) -> const hrad::InputFace& {
    for (const hrad::InputFace& f : faces)
      if (scene.surfaces()[f.surface].name == name) return f;
    FAIL("no surface " << name);
    return faces[0];
  };
  const hrad::InputFace& light = surface_face("light");
  const hrad::InputFace& floor = surface_face("floor");

  // The reference: both blocks as convex solids (their five faces and the floor plane), clipped
  // against in double.
  std::vector<ConvexSolid> blocks(2);
  for (const hrad::InputFace& f : faces) {
    const std::string& name = scene.surfaces()[f.surface].name;
    const int b = name == "short_block" ? 0 : name == "tall_block" ? 1 : -1;
    if (b < 0) continue;
    const dvec3 n = glm::normalize(hrad::newell_normal(f.vertices()));
    blocks[b].planes.push_back({n, glm::dot(n, dvec3(f.vertex[0]))});
  }
  for (ConvexSolid& s : blocks) s.planes.push_back({dvec3(0, -1, 0), 0.0});
  auto reference = [&](const vec3& p, const vec3& q) {
    int r = 0;  // 0 visible, 1 blocked, -1 ambiguous (within 1e-6 m of a block)
    for (const ConvexSolid& s : blocks) {
      const int c = s.classify(dvec3(p), dvec3(q), 1e-6);
      if (c == 1) return 1;
      if (c < 0) r = -1;
    }
    return r;
  };

  SECTION("the light sees the upper back wall and the ceiling entirely") {
    // Above y = 0.35 m nothing stands between the light (y = 0.5483) and the back wall (the tall
    // block's top is at 0.33); the ceiling is 0.5 mm above the light, a grazing pair at ~1e-3 rad.
    const hrad::InputFace upper_back =
        make_face({{0.5496f, 0.35f, 0.5592f}, {0.0f, 0.35f, 0.5592f}, {0.0f, 0.5488f, 0.5592f},
                   {0.5496f, 0.5488f, 0.5592f}});
    const hrad::InputFace& ceiling = surface_face("ceiling");
    for (int n : {16, 256}) {
      const auto eb = vis.fraction(light, upper_back, n, 1);
      const auto ec = vis.fraction(light, ceiling, n, 2);
      CAPTURE(n, eb.fraction, ec.fraction);
      CHECK(eb.fraction == 1.0f);
      CHECK(ec.fraction == 1.0f);
    }
  }
  SECTION("the floor under the tall block does not see the light") {
    // A square of ±40 mm about the centre (368.5, 351.25) mm of the block's 166 mm footprint.
    const float cx = 0.3685f, cz = 0.35125f, h = 0.04f;
    const hrad::InputFace under = make_face(
        {{cx + h, 0, cz - h}, {cx - h, 0, cz - h}, {cx - h, 0, cz + h}, {cx + h, 0, cz + h}});
    const auto e = vis.fraction(light, under, 256, 3);
    CAPTURE(e.fraction, e.shadow_rays);
    CHECK(e.fraction == 0.0f);
  }
  SECTION("light to floor: visible() and fraction() against the brute-force reference") {
    std::mt19937_64 gen(23);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    const hrad::RegionSampler sl(light.vertices()), sf(floor.vertices());
    int disagree = 0, ambiguous = 0, ref_visible = 0;
    const int pairs = 100000;
    for (int k = 0; k < pairs; ++k) {
      const vec3 p = sl.map({u01(gen), u01(gen)}), q = sf.map({u01(gen), u01(gen)});
      const int r = reference(p, q);
      if (r < 0) {
        ++ambiguous;
        continue;
      }
      ref_visible += r == 0;
      disagree += vis.visible(p, q) != (r == 0);
    }
    const double ref_fraction = double(ref_visible) / (pairs - ambiguous);
    // The estimator: the mean of 32 estimates of 256 pairs against the reference's 1e5 pairs.
    double mean = 0.0;
    const int seeds = 32, n = 256;
    for (int s = 0; s < seeds; ++s)
      mean += vis.fraction(light, floor, n, std::uint64_t(s)).fraction;
    mean /= seeds;
    const double sigma = std::sqrt(ref_fraction * (1.0 - ref_fraction) / (seeds * n) +
                                   ref_fraction * (1.0 - ref_fraction) / pairs);
    INFO("light-floor: " << disagree << " of " << pairs << " pairs disagree with the reference ("
                         << ambiguous << " ambiguous); reference fraction " << ref_fraction
                         << ", fraction() mean " << mean << " (4 sigma = " << 4 * sigma << ")");
    CHECK(disagree == 0);
    CHECK(ambiguous < 10);
    // The blocks and their shadows cover part of the floor, not all of it.
    CHECK(ref_fraction > 0.3);
    CHECK(ref_fraction < 0.9);
    CHECK(std::abs(mean - ref_fraction) < 4 * sigma);
  }
  SECTION("a floor region by the front that the blocks do not shadow sees all of the light") {
    const hrad::InputFace front =
        make_face({{0.55f, 0, 0.0f}, {0.45f, 0, 0.0f}, {0.45f, 0, 0.06f}, {0.55f, 0, 0.06f}});
    // The reference confirms the blocks leave it alone.
    std::mt19937_64 gen(29);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    const hrad::RegionSampler sl(light.vertices()), sf(front.vertices());
    int ref_blocked = 0;
    for (int k = 0; k < 20000; ++k)
      ref_blocked += reference(sl.map({u01(gen), u01(gen)}), sf.map({u01(gen), u01(gen)})) != 0;
    const auto e = vis.fraction(light, front, 256, 4);
    CAPTURE(ref_blocked, e.fraction);
    REQUIRE(ref_blocked == 0);
    CHECK(e.fraction == 1.0f);
  }
}

TEST_CASE("movable surfaces: instanced, moved and moved back, as a BVH built anew",
          "[visibility][embree][dynamic]") {
  const hrad::Scene scene = hrad::cornell_box();
  const std::vector<hrad::InputFace> faces(scene.faces().begin(), scene.faces().end());
  hrad::VisibilityOptions mo;
  mo.movable_surfaces = true;
  const hrad::EmbreeVisibility fixed(faces);
  hrad::EmbreeVisibility movable(faces, mo);
  CHECK(movable.movable());
  CHECK_FALSE(fixed.movable());
  std::uint32_t tall = 0;
  for (std::uint32_t s = 0; s < scene.surfaces().size(); ++s)
    if (scene.surfaces()[s].name == "tall_block") tall = s;
  // Random segments inside the box, a third of them blocked.
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0.0f, 0.55f);
  std::vector<std::pair<glm::vec3, glm::vec3>> segments(20000);
  for (auto& [p, q] : segments) {
    p = {u(rng), u(rng), u(rng)};
    q = {u(rng), u(rng), u(rng)};
  }
  auto differing = [&](const hrad::EmbreeVisibility& a, const hrad::EmbreeVisibility& b) {
    std::size_t n = 0;
    for (const auto& [p, q] : segments) n += a.visible(p, q) != b.visible(p, q);
    return n;
  };
  std::size_t blocked = 0;
  for (const auto& [p, q] : segments) blocked += !fixed.visible(p, q);
  CHECK(blocked > segments.size() / 5);
  CHECK(differing(fixed, movable) == 0);
  // Moved: as a BVH built over the moved faces.
  const glm::mat4 m = glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(-0.1f, 0.0f, 0.05f)),
                                  0.3f, glm::vec3(0.0f, 1.0f, 0.0f));
  std::vector<hrad::InputFace> moved_faces = faces;
  for (hrad::InputFace& f : moved_faces)
    if (f.surface == tall)
      for (glm::vec3& v : f.vertex) v = glm::vec3(m * glm::vec4(v, 1.0f));
  const hrad::EmbreeVisibility rebuilt(moved_faces);
  movable.set_transform(tall, m);
  const std::size_t changed = differing(fixed, movable);
  // Rays through the instance's inverse transform round differently from rays against moved
  // triangles: a handful of grazing segments at most.
  const std::size_t off = differing(rebuilt, movable);
  WARN("the move changed " << changed << " of " << segments.size() << " segments; against a BVH "
                           << "built anew " << off << " differ");
  CHECK(changed > 1000);
  CHECK(off <= 5);
  CHECK(movable.bounds().lo == rebuilt.bounds().lo);
  CHECK(movable.bounds().hi == rebuilt.bounds().hi);
  // The nearest hit names the triangle of the soup (the moved faces'), as the rebuilt BVH does.
  std::size_t hits = 0, same = 0;
  for (std::size_t i = 0; i < 2000; ++i) {
    const auto& [p, q] = segments[i];
    const auto a = rebuilt.nearest_hit(p, q - p), b = movable.nearest_hit(p, q - p);
    if (!a || !b) continue;
    ++hits;
    same += a->triangle == b->triangle;
  }
  CHECK(hits > 500);
  CHECK(same >= hits - 2);
  // Moved back: the BVH as it was built, to the ray.
  movable.set_transform(tall, glm::mat4(1.0f));
  CHECK(differing(fixed, movable) == 0);
  CHECK(movable.bounds().lo == fixed.bounds().lo);
  CHECK(movable.bounds().hi == fixed.bounds().hi);
}
