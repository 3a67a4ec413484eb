// The hemisphere over a surface point: two unit tangents of its normal, and cosine-weighted
// directions by Malley's method (a uniform point of the unit disk, lifted to the hemisphere).
// What hemisphere form factors, the Monte Carlo reference, the enclosure test and fits in the
// tangent plane share; deterministic (the same normal, the same frame).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace hrad {

/// {t0, t1} with t0 = normalize(a × n) for a = +y when |n.x| > 0.5, else +x (never near n), and
/// t1 = n × t0: (t0, t1, n) is right-handed and orthonormal for a unit n.
template <class T>
std::array<glm::vec<3, T>, 2> tangent_frame(const glm::vec<3, T>& n) {
  using V = glm::vec<3, T>;
  const V a = std::abs(n.x) > T(0.5) ? V(0, 1, 0) : V(1, 0, 0);
  const V t0 = glm::normalize(glm::cross(a, n));
  return {t0, glm::cross(n, t0)};
}

/// The direction about unit normal n, in the frame `t` (tangent_frame(n)), for (u1, u2) ∈ [0, 1)²:
/// the disk point at radius √u1 and angle 2πu2, lifted to the hemisphere (Malley's method), so
/// uniform (u1, u2) give directions of density cos θ / π. Unit up to rounding.
inline glm::vec3 cosine_direction(const glm::vec3& n, const std::array<glm::vec3, 2>& t, float u1,
                                  float u2) {
  const float r = std::sqrt(u1), phi = 2.0f * std::numbers::pi_v<float> * u2;
  return r * std::cos(phi) * t[0] + r * std::sin(phi) * t[1] +
         std::sqrt(std::max(0.0f, 1.0f - u1)) * n;
}

}  // namespace hrad
