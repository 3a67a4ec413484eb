// Faces that overlap in one plane, facing the same way: two copies of a floor, a decal laid on a
// wall without an offset. Radiosity cannot say which of the two is seen (a renderer's z-fighting),
// and the solver lights both, so the light falling on the overlap is received, reflected and
// absorbed twice: measured on two unit squares overlapping by half under a lamp, absorbed plus
// escaped came to 106 % of the emitted power. SceneBuilder reports them (SceneReport), so a user
// hears of it rather than getting a silently wrong balance.
#pragma once

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/bounds.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/clip_polygon_to_halfspace.hpp"

namespace hrad {

/// Two faces (indices into the span given) that overlap in one plane and face the same way, and
/// the area they share.
struct CoplanarOverlap {
  std::uint32_t a = 0, b = 0;
  double area = 0.0;
};

namespace detail {

// The area of the intersection of two convex polygons in one plane with normal n: b clipped by
// each edge of a (Sutherland–Hodgman), in double.
inline double convex_overlap_area(std::span<const glm::vec3> a, std::span<const glm::vec3> b,
                                  const glm::dvec3& n) {
  std::vector<glm::dvec3> poly(b.begin(), b.end()), next;
  const bool ccw = glm::dot(newell_normal(a), n) > 0.0;
  for (std::size_t e = 0; e < a.size() && !poly.empty(); ++e) {
    const glm::dvec3 p(a[e]), q(a[(e + 1) % a.size()]);
    const glm::dvec3 inward = (ccw ? 1.0 : -1.0) * glm::cross(n, q - p);
    next.clear();
    clip_to_halfspace_stream(
        poly.size(), [&](std::size_t i) { return poly[i] - p; }, inward,
        [&](const glm::dvec3& v) { next.push_back(v + p); });
    poly.swap(next);
  }
  if (poly.size() < 3) return 0.0;
  glm::dvec3 s(0.0);
  for (std::size_t i = 1; i + 1 < poly.size(); ++i)
    s += glm::cross(poly[i] - poly[0], poly[i + 1] - poly[0]);
  return 0.5 * std::abs(glm::dot(s, n));
}

}  // namespace detail

/// Every pair of faces that face the same way (normals within 1e-3 rad), lie in one plane (each
/// corner of one within `plane_tolerance` × the scene's size, plus four ulps of the largest
/// coordinate, of the other's plane) and share more
/// than `min_share` of the smaller one's area. Faces must be convex (InputFace's are: the scene
/// builder splits the others). Candidates come from a uniform grid over the faces' bounds (about
/// one cell per face), so a tessellated floor costs about linear time, not quadratic.
inline std::vector<CoplanarOverlap> coplanar_overlaps(std::span<const InputFace> faces,
                                                      double plane_tolerance = 1e-6,
                                                      double min_share = 1e-4) {
  std::vector<CoplanarOverlap> out;
  if (faces.size() < 2) return out;
  Bounds all;
  for (const InputFace& f : faces)
    for (const glm::vec3& p : f.vertices()) all.extend(p);
  const double size = all.diagonal();
  if (!(size > 0.0)) return out;
  // Float corners far from the origin are known only to an ulp of their coordinates.
  const double tol = plane_tolerance * size + 4.0 * double(FLT_EPSILON) * all.max_abs_coordinate();
  // Cells of about size / cbrt(faces) a side; a face goes in every cell its bounds touch, at most
  // `cap` per axis (a face larger than that many cells is in the coarse list below instead).
  const int res = std::clamp(int(std::cbrt(double(faces.size()))), 1, 1024);
  const glm::dvec3 lo(all.lo), extent = glm::max(glm::dvec3(all.hi) - lo, glm::dvec3(size * 1e-9));
  auto cell_of = [&](const glm::vec3& p, int axis) {
    return std::clamp(int((double(p[axis]) - lo[axis]) / extent[axis] * res), 0, res - 1);
  };
  constexpr int cap = 8;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells;
  std::vector<std::uint32_t> large;
  for (std::uint32_t i = 0; i < faces.size(); ++i) {
    Bounds b;
    for (const glm::vec3& p : faces[i].vertices()) b.extend(p);
    int c0[3], c1[3];
    bool big = false;
    for (int k = 0; k < 3; ++k) {
      c0[k] = cell_of(b.lo, k);
      c1[k] = cell_of(b.hi, k);
      big = big || c1[k] - c0[k] >= cap;
    }
    if (big) {
      large.push_back(i);
      continue;
    }
    for (int x = c0[0]; x <= c1[0]; ++x)
      for (int y = c0[1]; y <= c1[1]; ++y)
        for (int z = c0[2]; z <= c1[2]; ++z)
          cells[(std::uint64_t(x) << 40) | (std::uint64_t(y) << 20) | std::uint64_t(z)].push_back(i);
  }
  auto test = [&](std::uint32_t i, std::uint32_t j) {
    const InputFace &a = faces[i], &b = faces[j];
    if (glm::dot(glm::dvec3(a.normal), glm::dvec3(b.normal)) < std::cos(1e-3)) return;
    const glm::dvec3 n(a.normal), o(a.vertex[0]);
    for (const glm::vec3& p : b.vertices())
      if (std::abs(glm::dot(n, glm::dvec3(p) - o)) > tol) return;
    const double shared = detail::convex_overlap_area(a.vertices(), b.vertices(), n);
    if (shared > min_share * std::min(double(a.area), double(b.area))) out.push_back({i, j, shared});
  };
  // Pairs sharing a cell, each once however many cells they share.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (const auto& [key, list] : cells)
    for (std::size_t i = 0; i < list.size(); ++i)
      for (std::size_t j = i + 1; j < list.size(); ++j) pairs.push_back({list[i], list[j]});
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  for (const auto& [i, j] : pairs) test(i, j);
  // A large face against every other (each pair of large faces once), tested as it is met rather
  // than stored: a few large walls of a big scene would otherwise make a list of n pairs each.
  std::vector<std::uint8_t> is_large(faces.size(), 0);
  for (const std::uint32_t i : large) is_large[i] = 1;
  for (const std::uint32_t i : large)
    for (std::uint32_t j = 0; j < faces.size(); ++j)
      if (j != i && !(is_large[j] && j < i)) test(std::min(i, j), std::max(i, j));
  std::sort(out.begin(), out.end(), [](const CoplanarOverlap& x, const CoplanarOverlap& y) {
    return x.a != y.a ? x.a < y.a : x.b < y.b;
  });
  return out;
}

}  // namespace hrad
