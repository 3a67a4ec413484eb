// A floating origin: the point a scene's float coordinates are measured from. Geometry is float
// (docs/design.md), and a float coordinate x is known to |x|·2⁻²⁴: an open-world level kilometres
// from its file's origin would lose, in rounding, detail the file holds exactly (10 km out a float
// resolves 1 mm; 10⁴ km out, 1 m). Measured from a point inside the scene, its coordinates are
// as precise as those of the same scene at the origin, and every relative threshold (the solver's
// plane tolerance and ray offsets use the largest coordinate) sees the same numbers.
#pragma once

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace hrad {

/// A scene whose bounding box's centre lies within this many of its sizes (the box's diagonal)
/// of the origin keeps its coordinates: its largest is then at most 4.5 sizes, against at least
/// 0.5 measured from its centre, so re-centring would gain at most a factor of 9 (about 3 bits),
/// and a scene built near the origin keeps its every number.
inline constexpr double floating_origin_reach = 4.0;

/// The origin for a scene whose coordinates, in double, lie in [lo, hi] (a box with lo ≤ hi in
/// every axis; anything else, an empty box, gives 0): 0 when the box's centre is within
/// floating_origin_reach of its sizes of the origin, else the centre rounded to a multiple of q,
/// the smallest power of two at least the size (1 for a box of size 0). The coordinates measured
/// from it are then within 1.5 sizes of 0 in every axis, and are exact when the input is float
/// (the origin is a multiple of q, which is no finer than the input's rounding step unless the
/// scene is smaller than that step); a scene moved by a multiple of q gets the same coordinates,
/// bit for bit.
inline glm::dvec3 floating_origin(const glm::dvec3& lo, const glm::dvec3& hi) {
  if (!(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z)) return glm::dvec3(0.0);
  const glm::dvec3 centre = 0.5 * (lo + hi);
  const double size = glm::distance(lo, hi);
  const glm::dvec3 a = glm::abs(centre);
  if (!(std::max({a.x, a.y, a.z}) > floating_origin_reach * size)) return glm::dvec3(0.0);
  int e = 0;
  std::frexp(size, &e);  // size = m·2^e with m in [0.5, 1)
  const double q = size > 0.0 ? std::ldexp(1.0, e) : 1.0;
  return q * glm::round(centre / q);
}

}  // namespace hrad
