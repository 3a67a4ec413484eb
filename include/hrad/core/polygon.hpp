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
#include <glm/vec2.hpp>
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

/// Interpolation weights of the corners of a triangle or convex quad at p, a point of its plane
/// (they sum to 1): barycentric on a triangle, the inverse of the bilinear map on a quad, clamped
/// to it.
inline std::array<double, 4> corner_weights(std::span<const glm::vec3> corner,
                                           const glm::vec3& p) {
  std::array<double, 4> w{};
  const glm::dvec3 c0(corner[0]), c1(corner[1]), c2(corner[2]), q(p);
  const glm::dvec3 normal = glm::cross(c1 - c0, c2 - c0);
  const glm::dvec3 e1 = glm::normalize(c1 - c0), e2 = glm::normalize(glm::cross(normal, e1));
  auto flat = [&](const glm::dvec3& x) {
    return glm::dvec2(glm::dot(x - c0, e1), glm::dot(x - c0, e2));
  };
  if (corner.size() == 3) {
    const glm::dvec2 a = flat(c0), b = flat(c1), c = flat(c2), x = flat(q);
    const double d = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
    w[1] = ((x.x - a.x) * (c.y - a.y) - (c.x - a.x) * (x.y - a.y)) / d;
    w[2] = ((b.x - a.x) * (x.y - a.y) - (x.x - a.x) * (b.y - a.y)) / d;
    w[0] = 1.0 - w[1] - w[2];
    return w;
  }
  // p = (1-u)(1-v) a + u(1-v) b + u v c + (1-u) v d: solve for (u, v) (Quilez's inverse
  // bilinear), then clamp to the quad.
  const glm::dvec2 a = flat(c0), b = flat(c1), c = flat(c2), d = flat(glm::dvec3(corner[3]));
  const glm::dvec2 x = flat(q);
  const glm::dvec2 e = b - a, f = d - a, g = a - b + c - d, h = x - a;
  auto cross2 = [](glm::dvec2 s, glm::dvec2 t) { return s.x * t.y - s.y * t.x; };
  const double k2 = cross2(g, f), k1 = cross2(e, f) + cross2(h, g), k0 = cross2(h, e);
  double v;
  if (std::abs(k2) < 1e-12 * std::max(1.0, std::abs(k1))) {
    v = -k0 / k1;
  } else {
    const double disc = std::sqrt(std::max(0.0, k1 * k1 - 4.0 * k0 * k2));
    v = (-k1 - disc) / (2.0 * k2);
    if (v < -1e-9 || v > 1.0 + 1e-9) v = (-k1 + disc) / (2.0 * k2);
  }
  const glm::dvec2 den = e + g * v;
  const double u = std::abs(den.x) > std::abs(den.y) ? (h.x - f.x * v) / den.x
                                                      : (h.y - f.y * v) / den.y;
  const double uu = std::clamp(u, 0.0, 1.0), vv = std::clamp(v, 0.0, 1.0);
  w = {(1 - uu) * (1 - vv), uu * (1 - vv), uu * vv, (1 - uu) * vv};
  return w;
}

}  // namespace hrad
