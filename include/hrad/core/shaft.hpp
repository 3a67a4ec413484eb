// The shaft between two axis-aligned boxes (Haines and Wallace, "Shaft culling for efficient
// ray-cast radiosity", Eurographics Workshop on Rendering 1991): the box around both, cut by the
// planes that join the two boxes' edges where one box alone reaches a face of that box and the
// other box alone the adjacent face. It holds the convex hull of the two boxes, so every segment
// from a point of one box to a point of the other; an object whose box lies outside the shaft
// cannot meet such a segment. The hierarchical solver skips the rays of a link whose shaft no
// other surface enters (HierarchicalOptions::shaft_culling). Depends on GLM only.
#pragma once

#include <array>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/bounds.hpp"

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

}  // namespace hrad
