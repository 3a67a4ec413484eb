// An axis-aligned bounding box, and the scene size that every relative threshold is measured in.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace hrad {

struct Bounds {
  glm::vec3 lo{std::numeric_limits<float>::infinity()};
  glm::vec3 hi{-std::numeric_limits<float>::infinity()};

  void extend(const glm::vec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  bool empty() const { return !(lo.x <= hi.x); }
  /// Length of the diagonal: "the scene's size" of docs/design.md, the unit of relative thresholds.
  float diagonal() const { return empty() ? 0.0f : glm::distance(lo, hi); }
  /// The largest absolute coordinate: with float geometry, positions are only as precise as
  /// this times FLT_EPSILON, which matters for a scene translated far from the origin.
  float max_abs_coordinate() const {
    if (empty()) return 0.0f;
    const glm::vec3 m = glm::max(glm::abs(lo), glm::abs(hi));
    return std::max({m.x, m.y, m.z});
  }
};

}  // namespace hrad
