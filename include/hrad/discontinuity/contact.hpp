// Where an occluder meets a receiver: the line along which a surface touches or pierces another
// (a block standing on a floor), across which the irradiance itself jumps, lit on one side and
// not on the other (a D⁰ discontinuity; Heckbert 1992; Lischinski, Tampieri and Greenberg 1992).
// No wedge finds it: the occluder's edge lies in the receiver, and every critical surface through
// it meets the receiver on that edge alone.
#pragma once

#include <cmath>
#include <optional>
#include <span>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/discontinuity/wedge.hpp"

namespace hrad {

/// The segment where the convex planar polygon `occluder` meets the plane of the convex polygon
/// `receiver` (normal `receiver_normal`), within the receiver: an edge of the occluder that lies
/// in the plane (its ends within `tolerance` of it), or the chord along which the occluder
/// crosses it; nothing when it stays on one side, lies in the plane (coplanar: no line), or meets
/// the receiver in less than `tolerance`.
inline std::optional<WedgeTrace> contact(std::span<const glm::dvec3> occluder,
                                         std::span<const glm::dvec3> receiver,
                                         const glm::dvec3& receiver_normal, double tolerance) {
  if (occluder.size() < 3 || receiver.size() < 3) return std::nullopt;
  const glm::dvec3 n = glm::normalize(receiver_normal);
  const glm::dvec3 r0 = receiver[0];
  // The points of the occluder's boundary on the plane: its vertices within tolerance of it, and
  // where an edge crosses it from one side to the other. A convex polygon meets a plane in one
  // chord, between the two farthest apart.
  std::vector<glm::dvec3> on;
  std::size_t vertices_on = 0;
  const std::size_t k = occluder.size();
  for (std::size_t i = 0; i < k; ++i) {
    const glm::dvec3 &p = occluder[i], &q = occluder[(i + 1) % k];
    const double dp = glm::dot(n, p - r0), dq = glm::dot(n, q - r0);
    if (std::abs(dp) <= tolerance) {
      on.push_back(p);
      ++vertices_on;
    } else if (std::abs(dq) > tolerance && (dp < 0.0) != (dq < 0.0)) {
      on.push_back(p + (q - p) * (dp / (dp - dq)));
    }
  }
  if (vertices_on == k) return std::nullopt;  // in the plane: no line
  glm::dvec3 first(0.0), last(0.0);
  double len = 0.0;
  for (std::size_t i = 0; i < on.size(); ++i)
    for (std::size_t j = i + 1; j < on.size(); ++j)
      if (glm::distance(on[i], on[j]) > len) {
        len = glm::distance(on[i], on[j]);
        first = on[i];
        last = on[j];
      }
  if (!(len > tolerance)) return std::nullopt;  // not across it, or touching at a point
  detail::LineClip line{first, (last - first) / len};
  line.lo = 0.0;
  line.hi = len;
  line.clip_to(receiver, n);
  if (!(line.hi - line.lo > tolerance)) return std::nullopt;
  return WedgeTrace{line.x0 + line.lo * line.along, line.x0 + line.hi * line.along};
}

}  // namespace hrad
