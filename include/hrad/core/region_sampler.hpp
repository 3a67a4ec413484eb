// Stratified, jittered points on a convex planar polygon (a triangle, a quad, or a patch clipped
// to another's front half-space), uniform by area: the sample points of
// EmbreeVisibility::fraction. Depends on GLM and hrad/core/random.hpp only (no Embree).
#pragma once

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/check.hpp"
#include "hrad/core/random.hpp"

namespace hrad {

/// Maps the unit square onto a convex planar polygon of 3 to 8 corners so that a uniform point of
/// the square lands uniformly (by area) on the polygon, and lays out `n` equal-area strata of the
/// square for stratified sampling.
///
/// The maps, each measure-preserving up to a constant (so strata of the square stay equal-area on
/// the polygon):
/// - triangle (v0, v1, v2): the low-distortion square-to-triangle map of Heitz ("A Low-Distortion
///   Map Between Triangle and Square", 2019), which keeps strata compact where Shirley's
///   square-root map stretches them into slivers at one corner;
/// - parallelogram quad: the affine map v0 + u (v1 − v0) + v (v3 − v0), so a √n × √n grid of the
///   square is a √n × √n grid of the quad;
/// - any other convex quad (a trapezoid, the Cornell box's floor): the square is cut at u = A0/A
///   into the two triangles (v0, v1, v2) and (v0, v2, v3) of the 0-2 diagonal (the split of
///   hrad::triangulate, so points lie on the very triangles the ray tracer holds), each stretched
///   back to a square and mapped as a triangle. A bilinear map would not be uniform by area;
/// - a polygon of five corners or more (a quad clipped by a plane, as the part of one patch in front
///   of another): the same cut, into the fan (v0, v_k, v_k+1) of triangles, each taking the share
///   of u that its area has.
///
/// A quad counts as a parallelogram when |v0 + v2 − v1 − v3| is within 1e-5 of its longer diagonal
/// plus 8 float ulps of its largest coordinate (so a rectangle stays one far from the origin, where
/// its corners are rounded).
///
/// A value type holding a copy of the corners; const methods are thread-safe.
class RegionSampler {
 public:
  /// The most corners a region may have: a convex polygon clipped by one plane gains one, and
  /// SmallPolygon's default capacity is 8.
  static constexpr std::size_t kMaxCorners = 8;

  /// `polygon`: 3 to kMaxCorners corners of a planar convex polygon, in order.
  explicit RegionSampler(std::span<const glm::vec3> polygon) : count_(polygon.size()) {
    HRAD_CHECK_MSG(count_ >= 3 && count_ <= kMaxCorners,
                   "a sampled region is a convex polygon of 3 to " << kMaxCorners << " corners, not "
                                                                    << count_);
    std::copy(polygon.begin(), polygon.end(), v_);
    if (count_ >= 5) {
      // The fan's cumulative area shares; equal shares for a polygon of no area.
      double total = 0.0;
      for (std::size_t k = 0; k + 2 < count_; ++k)
        total += triangle_area(v_[0], v_[k + 1], v_[k + 2]);
      double sum = 0.0;
      for (std::size_t k = 0; k + 2 < count_; ++k) {
        sum += total > 0.0 ? triangle_area(v_[0], v_[k + 1], v_[k + 2]) : 1.0;
        fan_[k] = float(sum / (total > 0.0 ? total : double(count_ - 2)));
      }
      fan_[count_ - 3] = 1.0f;
    }
    if (count_ == 4) {
      const float diag = std::max(glm::distance(v_[0], v_[2]), glm::distance(v_[1], v_[3]));
      float max_abs = 0.0f;
      for (const glm::vec3& p : v_)
        max_abs = std::max({max_abs, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
      const float skew = glm::length((v_[0] - v_[1]) + (v_[2] - v_[3]));
      parallelogram_ = skew <= 1e-5f * diag + 8.0f * FLT_EPSILON * max_abs;
      if (!parallelogram_) {
        const double a0 = triangle_area(v_[0], v_[1], v_[2]);
        const double a1 = triangle_area(v_[0], v_[2], v_[3]);
        split_ = a0 + a1 > 0.0 ? float(a0 / (a0 + a1)) : 0.5f;
      }
    }
  }

  /// The point of the polygon that the point `u` of [0, 1)² maps to.
  glm::vec3 map(glm::vec2 u) const {
    if (count_ == 3) return triangle(v_[0], v_[1], v_[2], u);
    if (count_ >= 5) {
      // The first fan triangle whose cumulative share passes u.x. One of no area has
      // fan_[k] == fan_[k - 1], so no u.x stops there.
      std::size_t k = 0;
      while (k + 3 < count_ && !(u.x < fan_[k])) ++k;
      const float lo = k == 0 ? 0.0f : fan_[k - 1];
      return triangle(v_[0], v_[k + 1], v_[k + 2], {below_one((u.x - lo) / (fan_[k] - lo)), u.y});
    }
    if (parallelogram_) return v_[0] + u.x * (v_[1] - v_[0]) + u.y * (v_[3] - v_[0]);
    if (u.x < split_) return triangle(v_[0], v_[1], v_[2], {below_one(u.x / split_), u.y});
    return triangle(v_[0], v_[2], v_[3], {below_one((u.x - split_) / (1.0f - split_)), u.y});
  }

  /// The point of [0, 1)² in stratum `i` of `n`, at `jitter` ∈ [0, 1)² within it. The n strata are
  /// equal-area cells for any n: r = round(√n) rows, row k holding n_k = ⌊(k+1)n/r⌋ − ⌊kn/r⌋
  /// cells of width 1/n_k and height n_k/n (a √n × √n grid when n is a square, near-square cells
  /// otherwise).
  static glm::vec2 stratum(std::uint32_t i, std::uint32_t n, glm::vec2 jitter) {
    HRAD_CHECK_LT(i, n);
    const std::uint64_t r = rows(n);
    const std::uint64_t k = ((std::uint64_t(i) + 1) * r - 1) / n;  // the largest k with c_k <= i
    const std::uint64_t c0 = k * n / r, c1 = (k + 1) * n / r;
    const double nk = double(c1 - c0);
    const double u = (double(i - c0) + double(jitter.x)) / nk;
    const double v = (double(c0) + double(jitter.y) * nk) / double(n);
    return {below_one(float(u)), below_one(float(v))};
  }

  /// Fills `out` with one jittered point in each of its size() strata, in stratum order, drawing
  /// two numbers from `rng` per point.
  /// The same points as map(stratum(i, n, jitter)) for i = 0 .. n − 1, walking the rows once
  /// (the visibility of every link samples this: no square root or division per point).
  void stratified(Pcg32& rng, std::span<glm::vec3> out) const {
    const auto n = static_cast<std::uint32_t>(out.size());
    if (n == 0) return;
    const auto r = rows(n);
    std::uint32_t i = 0;
    for (std::uint64_t k = 0; k < r; ++k) {
      const std::uint64_t c0 = k * n / r, c1 = (k + 1) * n / r;
      const double nk = double(c1 - c0);
      for (; i < c1; ++i) {
        const float jx = rng.uniform_float();
        const float jy = rng.uniform_float();
        const double u = (double(i - c0) + double(jx)) / nk;
        const double v = (double(c0) + double(jy) * nk) / double(n);
        out[i] = map({below_one(float(u)), below_one(float(v))});
      }
    }
  }

  std::span<const glm::vec3> corners() const { return {v_, count_}; }
  bool is_parallelogram() const { return count_ == 4 && parallelogram_; }

 private:
  static float below_one(float x) { return std::min(x, 0x1.fffffep-1f); }
  static std::uint64_t rows(std::uint32_t n) {
    return std::max<std::uint64_t>(1, std::uint64_t(std::lround(std::sqrt(double(n)))));
  }

  static double triangle_area(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
    const glm::dvec3 ab = glm::dvec3(b) - glm::dvec3(a), ac = glm::dvec3(c) - glm::dvec3(a);
    return 0.5 * glm::length(glm::cross(ab, ac));
  }

  // Heitz 2019: the square's halves above and below its diagonal each map linearly onto half of
  // the triangle (Jacobian 1/2 everywhere), giving barycentrics (b0, b1) of v0 and v1.
  static glm::vec3 triangle(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c,
                            glm::vec2 u) {
    float b0, b1;
    if (u.y > u.x) {
      b0 = 0.5f * u.x;
      b1 = u.y - b0;
    } else {
      b1 = 0.5f * u.y;
      b0 = u.x - b1;
    }
    // Offsets from one corner, so a polygon far from the origin loses no more than its rounding.
    return c + b0 * (a - c) + b1 * (b - c);
  }

  glm::vec3 v_[kMaxCorners]{};
  float fan_[kMaxCorners - 2]{};  ///< five corners or more: the fan's cumulative area shares
  std::size_t count_ = 0;
  bool parallelogram_ = false;
  float split_ = 0.5f;
};

}  // namespace hrad
