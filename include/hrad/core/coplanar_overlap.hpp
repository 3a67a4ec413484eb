// Faces that overlap in one plane, facing the same way: two copies of a floor, a decal laid on a
// wall without an offset. Radiosity cannot say which of the two is seen (a renderer's z-fighting),
// and the solver lights both, so the light falling on the overlap is received, reflected and
// absorbed twice: measured on two unit squares overlapping by half under a lamp, absorbed plus
// escaped came to 106 % of the emitted power. SceneBuilder reports them (SceneReport), so a user
// hears of it rather than getting a silently wrong balance.
#pragma once

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <utility>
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
/// coordinate, of the other's plane) and share more than `min_share` of the smaller one's area,
/// ordered by (a, b). Faces must be convex (InputFace's are: the scene builder splits the others).
///
/// Candidates come from a hierarchy of uniform grids (a spatial hash per level, level L's cells
/// 2^L times the finest, which is 2⁻¹⁹ of the scene's size): each face goes in the finest grid
/// whose cells are at least as large as its bounds, so it touches at most two cells per axis
/// there, and meets the faces of its own grid in those cells and those of every coarser grid in
/// use in the cells its bounds touch there. A pair is tested once, in the first cell (per axis)
/// that both touch at the larger face's level. So a tessellated floor costs linear time whatever
/// its shape (one grid over the scene's bounds put a 10⁶-triangle terrain, a surface, 100 faces a
/// cell: 5·10⁷ candidate pairs and 3.6 s), and a wall among small props is met only by the faces
/// near it.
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
  auto test = [&](std::uint32_t i, std::uint32_t j) {
    const InputFace &a = faces[i], &b = faces[j];
    if (glm::dot(glm::dvec3(a.normal), glm::dvec3(b.normal)) < std::cos(1e-3)) return;
    const glm::dvec3 n(a.normal), o(a.vertex[0]);
    for (const glm::vec3& p : b.vertices())
      if (std::abs(glm::dot(n, glm::dvec3(p) - o)) > tol) return;
    const double shared = detail::convex_overlap_area(a.vertices(), b.vertices(), n);
    if (shared > min_share * std::min(double(a.area), double(b.area))) out.push_back({i, j, shared});
  };

  // Each face's bounds, grown by the plane tolerance (two coplanar floor faces tol apart in
  // height are in one cell), and its level.
  constexpr int kBits = 19, kLevels = kBits + 1;
  const glm::dvec3 origin = glm::dvec3(all.lo) - glm::dvec3(2.0 * tol);
  const double finest = (size + 4.0 * tol) / double(1 << kBits);
  std::array<double, kLevels> side{}, top{};  // per level: its cells' side, its last cell
  for (int L = 0; L < kLevels; ++L) {
    side[std::size_t(L)] = std::ldexp(finest, L);
    top[std::size_t(L)] = std::ldexp(1.0, kBits - L) - 1.0;
  }
  const auto n = static_cast<std::uint32_t>(faces.size());
  std::vector<glm::dvec3> lo(n), hi(n);
  std::vector<int> level(n, 0);
  std::array<bool, kLevels> used{};
  for (std::uint32_t i = 0; i < n; ++i) {
    Bounds b;
    for (const glm::vec3& p : faces[i].vertices()) b.extend(p);
    lo[i] = glm::dvec3(b.lo) - glm::dvec3(tol);
    hi[i] = glm::dvec3(b.hi) + glm::dvec3(tol);
    const glm::dvec3 e = hi[i] - lo[i];
    const double extent = std::max({e.x, e.y, e.z});
    while (level[i] < kLevels - 1 && side[std::size_t(level[i])] < extent) ++level[i];
    used[std::size_t(level[i])] = true;
  }
  // The cells of level L that face i's grown bounds touch, per axis, first and last.
  struct Cells {
    std::array<std::uint32_t, 3> first, last;
  };
  auto cells_of = [&](std::uint32_t i, int L) {
    Cells c;
    const double h = side[std::size_t(L)], last = top[std::size_t(L)];
    for (int k = 0; k < 3; ++k) {
      c.first[k] = std::uint32_t(std::clamp(std::floor((lo[i][k] - origin[k]) / h), 0.0, last));
      c.last[k] = std::uint32_t(std::clamp(std::floor((hi[i][k] - origin[k]) / h), 0.0, last));
    }
    return c;
  };
  auto key_of = [](int L, std::uint32_t x, std::uint32_t y, std::uint32_t z) {
    return (std::uint64_t(L) << (3 * kBits)) | (std::uint64_t(x) << (2 * kBits)) |
           (std::uint64_t(y) << kBits) | std::uint64_t(z);
  };
  // Every (cell, face) of the faces at their own levels, sorted by cell then face.
  struct Entry {
    std::uint64_t key;
    std::uint32_t face;
  };
  std::vector<Entry> entries;
  entries.reserve(std::size_t(n) * 4);
  std::vector<Cells> own(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    own[i] = cells_of(i, level[i]);
    const Cells& c = own[i];
    for (std::uint32_t x = c.first[0]; x <= c.last[0]; ++x)
      for (std::uint32_t y = c.first[1]; y <= c.last[1]; ++y)
        for (std::uint32_t z = c.first[2]; z <= c.last[2]; ++z)
          entries.push_back({key_of(level[i], x, y, z), i});
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.key != b.key ? a.key < b.key : a.face < b.face;
  });
  // Whether (x, y, z) is the pair's first common cell: per axis the later of their first cells.
  auto first_common = [](const Cells& a, const Cells& b, std::uint32_t x, std::uint32_t y,
                         std::uint32_t z) {
    return std::max(a.first[0], b.first[0]) == x && std::max(a.first[1], b.first[1]) == y &&
           std::max(a.first[2], b.first[2]) == z;
  };
  // Pairs of one level, cell by cell; and where each cell of a level above the finest in use
  // lies in `entries`, for the pairs across levels (a tessellated surface, all of one level,
  // needs no such index).
  const int finest_used = int(std::find(used.begin(), used.end(), true) - used.begin());
  std::unordered_map<std::uint64_t, std::pair<std::size_t, std::size_t>> coarse;
  constexpr std::uint64_t mask = (std::uint64_t(1) << kBits) - 1;
  for (std::size_t a = 0; a < entries.size();) {
    const std::uint64_t key = entries[a].key;
    std::size_t b = a;
    while (b < entries.size() && entries[b].key == key) ++b;
    const auto x = std::uint32_t((key >> (2 * kBits)) & mask),
               y = std::uint32_t((key >> kBits) & mask), z = std::uint32_t(key & mask);
    for (std::size_t p = a; p < b; ++p)
      for (std::size_t q = p + 1; q < b; ++q) {
        const std::uint32_t i = entries[p].face, j = entries[q].face;
        if (first_common(own[i], own[j], x, y, z)) test(i, j);
      }
    if (int(key >> (3 * kBits)) > finest_used) coarse.emplace(key, std::make_pair(a, b));
    a = b;
  }
  // Pairs across levels, from the smaller face: the cells its bounds touch in each coarser grid.
  for (std::uint32_t i = 0; i < n; ++i)
    for (int L = level[i] + 1; L < kLevels; ++L) {
      if (!used[std::size_t(L)]) continue;
      const Cells c = cells_of(i, L);
      for (std::uint32_t x = c.first[0]; x <= c.last[0]; ++x)
        for (std::uint32_t y = c.first[1]; y <= c.last[1]; ++y)
          for (std::uint32_t z = c.first[2]; z <= c.last[2]; ++z) {
            const auto it = coarse.find(key_of(L, x, y, z));
            if (it == coarse.end()) continue;
            for (std::size_t q = it->second.first; q < it->second.second; ++q) {
              const std::uint32_t j = entries[q].face;
              if (first_common(c, own[j], x, y, z)) test(std::min(i, j), std::max(i, j));
            }
          }
    }
  std::sort(out.begin(), out.end(), [](const CoplanarOverlap& x, const CoplanarOverlap& y) {
    return x.a != y.a ? x.a < y.a : x.b < y.b;
  });
  return out;
}

}  // namespace hrad
