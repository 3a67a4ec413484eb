// The shaft between two axis-aligned boxes (Haines and Wallace, "Shaft culling for efficient
// ray-cast radiosity", Eurographics Workshop on Rendering 1991): the box around both, cut by the
// planes that join the two boxes' edges where one box alone reaches a face of that box and the
// other box alone the adjacent face. It holds the convex hull of the two boxes, so every segment
// from a point of one box to a point of the other; an object whose box lies outside the shaft
// cannot meet such a segment. The hierarchical solver skips the rays of a link whose shaft no
// other surface enters (HierarchicalOptions::shaft_culling). Depends on GLM only.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/bounds.hpp"
#include "hrad/core/polygon.hpp"

namespace hrad {

class Shaft {
 public:
  /// The shaft between boxes a and b (neither empty).
  Shaft(const Bounds& a, const Bounds& b) {
    box_ = a;
    box_.extend(b.lo);
    box_.extend(b.hi);
    // Which box alone reaches each face of the joint box: +1 a, −1 b, 0 both (or neither
    // alone). Face (axis i, side s): s = 0 the low face, 1 the high one.
    int owner[3][2];
    for (int i = 0; i < 3; ++i) {
      owner[i][0] = a.lo[i] < b.lo[i] ? 1 : (b.lo[i] < a.lo[i] ? -1 : 0);
      owner[i][1] = a.hi[i] > b.hi[i] ? 1 : (b.hi[i] > a.hi[i] ? -1 : 0);
    }
    // Two adjacent faces owned by different boxes: the plane through a's edge where its two faces
    // meet and b's same edge, parallel to the third axis.
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j)
        for (int si = 0; si < 2; ++si)
          for (int sj = 0; sj < 2; ++sj) {
            if (owner[i][si] == 0 || owner[j][sj] == 0 || owner[i][si] == owner[j][sj]) continue;
            const glm::dvec2 p(si ? a.hi[i] : a.lo[i], sj ? a.hi[j] : a.lo[j]);
            const glm::dvec2 q(si ? b.hi[i] : b.lo[i], sj ? b.hi[j] : b.lo[j]);
            const glm::dvec2 d = q - p;
            glm::dvec2 n(d.y, -d.x);
            // Outward: towards the corner the two faces make.
            const glm::dvec2 corner(si ? 1.0 : -1.0, sj ? 1.0 : -1.0);
            if (glm::dot(n, corner) < 0.0) n = -n;
            const double len = glm::length(n);
            if (!(len > 0.0)) continue;
            Plane& pl = planes_[count_++];
            pl.normal = glm::dvec3(0.0);
            pl.normal[i] = n.x / len;
            pl.normal[j] = n.y / len;
            pl.offset = glm::dot(n / len, p);
          }
  }

  /// True when box o lies outside the shaft, touching its boundary within `tolerance` counting
  /// as outside (a surface flush with a face of the shaft, a wall beside a floor, cannot meet a
  /// segment between points inside the two boxes' hull but on that face).
  bool misses(const Bounds& o, double tolerance) const {
    for (int i = 0; i < 3; ++i)
      if (double(o.hi[i]) <= double(box_.lo[i]) + tolerance ||
          double(o.lo[i]) >= double(box_.hi[i]) - tolerance)
        return true;
    for (int k = 0; k < count_; ++k) {
      const Plane& pl = planes_[k];
      // The corner of o furthest inside the plane.
      double h = -pl.offset;
      for (int i = 0; i < 3; ++i)
        h += pl.normal[i] * (pl.normal[i] > 0.0 ? double(o.lo[i]) : double(o.hi[i]));
      if (h >= -tolerance) return true;
    }
    return false;
  }

  /// The box around both, and the planes that cut it (at most twelve).
  const Bounds& box() const { return box_; }
  int plane_count() const { return count_; }

 private:
  struct Plane {
    glm::dvec3 normal{0.0};  ///< unit, outward
    double offset = 0.0;     ///< normal · x = offset on the plane; inside where it is less
  };
  Bounds box_;
  std::array<Plane, 12> planes_{};
  int count_ = 0;
};

/// True when the convex polygon `occluder` cuts every segment from a point of box a to a point of
/// box b: its plane lies between the boxes, further than `margin` from both, and every segment
/// joining a corner of a to a corner of b crosses that plane inside the polygon, further than
/// `margin` from its edges. The part of the two boxes' hull on the plane is the convex hull of
/// those 64 crossings (a point of the hull on the plane is a convex combination of corners on
/// both sides, and so of crossings of corner-to-corner segments), so the polygon, being convex,
/// holds it all, and no segment gets past. The hierarchical solver drops a link so blocked
/// without tracing its rays (HierarchicalOptions::shaft_blocking). A polygon of fewer than three
/// corners or of no area blocks nothing.
inline bool blocks(std::span<const glm::vec3> occluder, const Bounds& a, const Bounds& b,
                   double margin) {
  if (occluder.size() < 3) return false;
  const glm::dvec3 newell = newell_normal(occluder);
  const double len = glm::length(newell);
  if (!(len > 0.0)) return false;
  const glm::dvec3 n = newell / len, o(occluder[0]);
  auto corner = [](const Bounds& x, int k) {
    return glm::dvec3(k & 1 ? x.hi.x : x.lo.x, k & 2 ? x.hi.y : x.lo.y, k & 4 ? x.hi.z : x.lo.z);
  };
  std::array<double, 8> ha, hb;
  constexpr double inf = std::numeric_limits<double>::infinity();
  double a_lo = inf, a_hi = -inf, b_lo = inf, b_hi = -inf;
  for (int k = 0; k < 8; ++k) {
    ha[k] = glm::dot(n, corner(a, k) - o);
    hb[k] = glm::dot(n, corner(b, k) - o);
    a_lo = std::min(a_lo, ha[k]);
    a_hi = std::max(a_hi, ha[k]);
    b_lo = std::min(b_lo, hb[k]);
    b_hi = std::max(b_hi, hb[k]);
  }
  if (!((a_hi < -margin && b_lo > margin) || (a_lo > margin && b_hi < -margin))) return false;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) {
      const glm::dvec3 p = corner(a, i), q = corner(b, j);
      const glm::dvec3 x = p + (ha[i] / (ha[i] - hb[j])) * (q - p);
      for (std::size_t e = 0; e < occluder.size(); ++e) {
        const glm::dvec3 v(occluder[e]), w(occluder[e + 1 == occluder.size() ? 0 : e + 1]);
        const glm::dvec3 inward = glm::cross(n, w - v);
        const double il = glm::length(inward);
        if (!(il > 0.0) || !(glm::dot(x - v, inward) / il > margin)) return false;
      }
    }
  return true;
}

}  // namespace hrad
