// Planar-polygon geometry shared by the scene (which faces stay quads, which are triangulated) and
// the form factors: Newell's normal, area, planarity, convexity and ear-clipping triangulation.
// Computed in double from float vertices, so that the decisions do not depend on rounding.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace hrad {

/// Newell's normal of a polygon (Sutherland, Sproull, Schumacker 1974): the sum of the cross
/// products of consecutive vertices. Its direction follows the counter-clockwise winding and its
/// length is twice the area of the polygon projected on the plane it is normal to, so it is robust
/// for slightly non-planar and nearly degenerate polygons.
template <class Vec>
glm::dvec3 newell_normal(std::span<const Vec> v) {
  glm::dvec3 n(0.0);
  const std::size_t k = v.size();
  for (std::size_t i = 0; i < k; ++i) {
    const glm::dvec3 a(v[i]), b(v[(i + 1) % k]);
    n.x += (a.y - b.y) * (a.z + b.z);
    n.y += (a.z - b.z) * (a.x + b.x);
    n.z += (a.x - b.x) * (a.y + b.y);
  }
  return n;
}

/// Area of a planar polygon (half the length of Newell's normal).
template <class Vec>
double polygon_area(std::span<const Vec> v) {
  return 0.5 * glm::length(newell_normal(v));
}

/// Largest edge length of a polygon.
template <class Vec>
double longest_edge(std::span<const Vec> v) {
  double l = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i)
    l = std::max(l, glm::distance(glm::dvec3(v[i]), glm::dvec3(v[(i + 1) % v.size()])));
  return l;
}

/// Largest distance of a vertex from the plane through the centroid with Newell's normal.
/// Zero for a planar polygon; the Cornell box's red wall gives about 0.8 mm.
template <class Vec>
double planarity_deviation(std::span<const Vec> v) {
  glm::dvec3 n = newell_normal(v);
  const double len = glm::length(n);
  if (len == 0.0) return 0.0;
  n /= len;
  glm::dvec3 c(0.0);
  for (const auto& p : v) c += glm::dvec3(p);
  c /= double(v.size());
  double d = 0.0;
  for (const auto& p : v) d = std::max(d, std::abs(glm::dot(glm::dvec3(p) - c, n)));
  return d;
}

/// True when every corner of the polygon turns the same way about `normal` (strictly convex: no
/// straight or reflex corner).
template <class Vec>
bool is_strictly_convex(std::span<const Vec> v, const glm::dvec3& normal) {
  const std::size_t k = v.size();
  for (std::size_t i = 0; i < k; ++i) {
    const glm::dvec3 a(v[i]), b(v[(i + 1) % k]), c(v[(i + 2) % k]);
    if (glm::dot(glm::cross(b - a, c - b), normal) <= 0.0) return false;
  }
  return true;
}

/// Triangulates a simple polygon (convex or not) by ear clipping in the plane normal to `normal`
/// (Meisters 1975). Returns triangles as indices into `v`, wound like the polygon. A polygon with
/// fewer than three vertices gives no triangle. O(k³) at worst, meant for input faces of a few
/// sides; a polygon that is not simple still yields k - 2 triangles (the ear test relaxes).
template <class Vec>
std::vector<std::array<std::uint32_t, 3>> triangulate_polygon(std::span<const Vec> v,
                                                              const glm::dvec3& normal) {
  std::vector<std::array<std::uint32_t, 3>> tris;
  if (v.size() < 3) return tris;
  std::vector<std::uint32_t> left(v.size());
  for (std::uint32_t i = 0; i < left.size(); ++i) left[i] = i;
  auto p = [&](std::uint32_t i) { return glm::dvec3(v[i]); };
  auto turn = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    return glm::dot(glm::cross(p(b) - p(a), p(c) - p(b)), normal);
  };
  auto inside = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t q) {
    return turn(a, b, q) >= 0.0 && turn(b, c, q) >= 0.0 && turn(c, a, q) >= 0.0;
  };
  bool strict = true;
  while (left.size() > 3) {
    bool clipped = false;
    for (std::size_t i = 0; i < left.size() && !clipped; ++i) {
      const std::uint32_t a = left[(i + left.size() - 1) % left.size()], b = left[i],
                          c = left[(i + 1) % left.size()];
      if (strict && turn(a, b, c) <= 0.0) continue;  // reflex or straight: not an ear
      bool empty = true;
      for (std::uint32_t q : left)
        if (q != a && q != b && q != c && inside(a, b, c, q)) { empty = false; break; }
      if (!empty && strict) continue;
      tris.push_back({a, b, c});
      left.erase(left.begin() + std::ptrdiff_t(i));
      clipped = true;
    }
    if (!clipped) strict = false;  // not a simple polygon: clip any corner rather than loop
  }
  tris.push_back({left[0], left[1], left[2]});
  return tris;
}

}  // namespace hrad
