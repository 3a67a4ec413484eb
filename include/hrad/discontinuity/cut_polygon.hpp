// Cutting a face along its discontinuity segments: a two-dimensional BSP of the face (Lischinski,
// Tampieri and Greenberg, "Combining hierarchical radiosity and discontinuity meshing", 1993),
// each segment, most important first, splitting every piece whose inside it crosses along the
// segment's line, so that every piece stays convex and each segment runs along piece edges. A
// piece is split only where the segment is: its line is not drawn across the whole face, and a
// segment that ends inside a piece still cuts that piece through (the BSP's price: an edge
// beyond the segment's end, within one piece). The hierarchy then refines inside each piece as
// in any face (Drettakis and Sillion 1996 take the same view of pieces as roots).
//
// The crossing of an edge is computed from its ends in a fixed order, so that the two pieces on
// either side of an edge a line crosses get the same point, to the bit: their meshes share it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/discontinuity/wedge.hpp"

namespace hrad {

/// How cut_polygon cuts.
struct CutOptions {
  /// A split that would leave a piece smaller than this (absolute area) is not made.
  double min_area = 0.0;
  /// A piece whose vertices all lie within this distance of a segment's line is not crossed by
  /// it; a segment shorter than this inside a piece does not cut it.
  double tolerance = 1e-9;
  /// The most pieces a face is cut into; segments after that are not used.
  std::size_t max_pieces = 64;
};

/// What cut_polygon made.
struct CutPolygonResult {
  std::vector<std::vector<glm::dvec3>> pieces;  ///< convex, wound as the face
  std::size_t segments_used = 0;    ///< segments that split at least one piece
  std::size_t segments_skipped = 0; ///< segments that would have split one but for the limits
};

namespace detail {

inline double polygon_area(std::span<const glm::dvec3> p, const glm::dvec3& n) {
  glm::dvec3 s(0.0);
  for (std::size_t i = 0; i < p.size(); ++i) s += glm::cross(p[i], p[(i + 1) % p.size()]);
  return 0.5 * std::abs(glm::dot(s, n));
}

inline bool lexicographic_less(const glm::dvec3& a, const glm::dvec3& b) {
  if (a.x != b.x) return a.x < b.x;
  if (a.y != b.y) return a.y < b.y;
  return a.z < b.z;
}

// The two sides of convex `poly` by the plane dot(m, x − q) = 0: {≥ 0} first, then {≤ 0}.
// Vertices within `tol` of the plane go to both; crossings from the edge's ends in lexicographic
// order (the header's comment).
inline void split_polygon(std::span<const glm::dvec3> poly, const glm::dvec3& q,
                          const glm::dvec3& m, double tol, std::vector<glm::dvec3>& above,
                          std::vector<glm::dvec3>& below) {
  above.clear();
  below.clear();
  const std::size_t k = poly.size();
  auto side = [&](const glm::dvec3& p) {
    const double d = glm::dot(m, p - q);
    return std::abs(d) <= tol ? 0 : (d > 0.0 ? 1 : -1);
  };
  for (std::size_t i = 0; i < k; ++i) {
    const glm::dvec3 &p = poly[i], &r = poly[(i + 1) % k];
    const int sp = side(p), sr = side(r);
    if (sp >= 0) above.push_back(p);
    if (sp <= 0) below.push_back(p);
    if (sp * sr < 0) {
      const bool flip = lexicographic_less(r, p);
      const glm::dvec3& u = flip ? r : p;
      const glm::dvec3& v = flip ? p : r;
      const double du = glm::dot(m, u - q), dv = glm::dot(m, v - q);
      const glm::dvec3 x = u + (v - u) * (du / (du - dv));
      above.push_back(x);
      below.push_back(x);
    }
  }
}

}  // namespace detail

/// Cuts the convex planar polygon `face` (unit normal `normal`) along `segments` (each [a, b] on
/// it; taken in the order given, so most important first) into convex pieces (the header's
/// comment). A segment splits a piece when the part of it inside the piece is longer than the
/// tolerance and the piece has vertices beyond the tolerance on both sides of its line; not when
/// a piece it would leave is smaller than `min_area`, nor once there are `max_pieces` pieces.
inline CutPolygonResult cut_polygon(std::span<const glm::dvec3> face, const glm::dvec3& normal,
                                    std::span<const WedgeTrace> segments,
                                    const CutOptions& options = {}) {
  CutPolygonResult out;
  out.pieces.emplace_back(face.begin(), face.end());
  std::vector<glm::dvec3> above, below;
  const double tol = options.tolerance;
  for (const WedgeTrace& s : segments) {
    const glm::dvec3 d = s.b - s.a;
    const double len = glm::length(d);
    if (!(len > tol)) continue;
    const glm::dvec3 m = glm::normalize(glm::cross(normal, d));
    bool used = false, skipped = false;
    const std::size_t count = out.pieces.size();
    for (std::size_t i = 0; i < count; ++i) {
      const std::vector<glm::dvec3>& piece = out.pieces[i];
      double lo = 0.0, hi = 0.0;
      for (const glm::dvec3& p : piece) {
        lo = std::min(lo, glm::dot(m, p - s.a));
        hi = std::max(hi, glm::dot(m, p - s.a));
      }
      if (!(lo < -tol && hi > tol)) continue;  // the line misses its inside
      detail::LineClip line{s.a, d / len};
      line.lo = 0.0;
      line.hi = len;
      line.clip_to(piece, normal);
      if (!(line.hi - line.lo > tol)) continue;  // the segment does not reach inside it
      if (out.pieces.size() >= options.max_pieces) {
        skipped = true;
        continue;
      }
      detail::split_polygon(piece, s.a, m, tol, above, below);
      if (above.size() < 3 || below.size() < 3 ||
          detail::polygon_area(above, normal) < options.min_area ||
          detail::polygon_area(below, normal) < options.min_area) {
        skipped = true;
        continue;
      }
      out.pieces[i] = above;
      out.pieces.push_back(below);
      used = true;
    }
    if (used)
      ++out.segments_used;
    else if (skipped)
      ++out.segments_skipped;
  }
  return out;
}

}  // namespace hrad
