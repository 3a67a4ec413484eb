// Merging adjacent coplanar faces into the polygons their union is, before the patch hierarchies
// are built: a wall exported as 2 000 triangles becomes the one quad it was, so it costs what one
// quad costs (one root, one hierarchy refined where the light asks) instead of 2 000 roots whose
// pairs each need a link or a cluster. Triangle soups are what glTF gives and what game levels are
// made of (issue 14, "Triangle soups"; the idea of Willmott, Heckbert and Garland's face clusters,
// "Face cluster radiosity", EGWR 1999, restricted here to the case where it is exact).
//
// Only where it is exact: a group of faces becomes one root when they share edges, have one
// material and one surface, lie in one plane facing one way, and their union is a convex triangle
// or quad (the union's area equals the area of the convex hull of the faces' corners, which has
// three or four corners). Otherwise two triangles that make a convex quad across the longest edge
// of both are merged into that quad (a grid of quads cut along their diagonals gets its quads
// back), and any other face stays a root of its own. A face marked InputFace::keep_apart (a piece
// of a discontinuity mesh) is never merged.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/bounds.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/polygon.hpp"

namespace hrad {

/// What merging made of a set of faces: groups of faces, each one root patch of the hierarchy.
struct FaceMerge {
  /// Per input face: the group it belongs to.
  std::vector<std::uint32_t> group_of_face;
  /// Per group, in the order of their first faces: the polygon its root is built on (the faces'
  /// union; a face of its own is that face), with the material, surface, mesh face and normal of
  /// its first member, which all members share but the mesh face.
  std::vector<InputFace> groups;
  /// Per group: its first (lowest) member's index in the faces given.
  std::vector<std::uint32_t> first_face;
  std::size_t merged_faces = 0;   ///< faces in groups of two or more
  std::size_t merged_groups = 0;  ///< groups of two or more faces
  /// Coplanar edge-connected regions of two or more faces whose union is not a convex triangle or
  /// quad (an L-shaped floor, a floor with a hole): only pairs of their triangles were merged.
  std::size_t regions_not_convex = 0;
};

/// Every face its own group: no merging.
inline FaceMerge unmerged_faces(std::span<const InputFace> faces) {
  FaceMerge m;
  m.group_of_face.resize(faces.size());
  m.groups.assign(faces.begin(), faces.end());
  m.first_face.resize(faces.size());
  for (std::uint32_t f = 0; f < faces.size(); ++f) m.group_of_face[f] = m.first_face[f] = f;
  return m;
}

namespace detail {

// An edge of a face by the exact bits of its two end points, smaller end first, so that the two
// faces sharing it give the same key whichever way they run along it.
struct MergeEdge {
  std::array<std::uint32_t, 6> bits{};
  std::uint32_t face = 0;
  std::uint8_t side = 0;  // edge i runs from corner i to corner i + 1
};

inline std::array<std::uint32_t, 3> float_bits(const glm::vec3& p) {
  // +0 and −0 are one point.
  auto b = [](float x) { return std::bit_cast<std::uint32_t>(x == 0.0f ? 0.0f : x); };
  return {b(p.x), b(p.y), b(p.z)};
}

// The convex hull of 2-D points (Andrew's monotone chain, 1979), counter-clockwise, as indices.
inline std::vector<std::uint32_t> convex_hull_2d(std::span<const glm::dvec2> p) {
  std::vector<std::uint32_t> order(p.size());
  for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return p[a].x < p[b].x || (p[a].x == p[b].x && (p[a].y < p[b].y || (p[a].y == p[b].y && a < b)));
  });
  if (order.size() < 3) return order;
  auto cross = [&](std::uint32_t o, std::uint32_t a, std::uint32_t b) {
    return (p[a].x - p[o].x) * (p[b].y - p[o].y) - (p[a].y - p[o].y) * (p[b].x - p[o].x);
  };
  std::vector<std::uint32_t> h(2 * order.size());
  std::size_t k = 0;
  for (std::uint32_t i : order) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], i) <= 0.0) --k;
    h[k++] = i;
  }
  for (std::size_t j = order.size() - 1, t = k + 1; j-- > 0;) {
    const std::uint32_t i = order[j];
    while (k >= t && cross(h[k - 2], h[k - 1], i) <= 0.0) --k;
    h[k++] = i;
  }
  h.resize(k - 1);
  return h;
}

// Drops hull corners within `tol` of the line through their neighbours (float rounding leaves
// the corners along a cut edge a hair off it).
inline void drop_straight_corners(std::vector<std::uint32_t>& hull, std::span<const glm::dvec2> p,
                                  double tol) {
  bool dropped = true;
  while (dropped && hull.size() > 3) {
    dropped = false;
    for (std::size_t i = 0; i < hull.size() && hull.size() > 3; ++i) {
      const glm::dvec2 a = p[hull[(i + hull.size() - 1) % hull.size()]], b = p[hull[i]],
                       c = p[hull[(i + 1) % hull.size()]];
      const glm::dvec2 e = c - a;
      const double len = glm::length(e);
      const double d = len > 0.0 ? std::abs(e.x * (b.y - a.y) - e.y * (b.x - a.x)) / len : 0.0;
      if (d <= tol) {
        hull.erase(hull.begin() + std::ptrdiff_t(i));
        dropped = true;
        --i;
      }
    }
  }
}

inline double area_2d(std::span<const glm::dvec2> p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const glm::dvec2 u = p[i], v = p[(i + 1) % p.size()];
    a += u.x * v.y - u.y * v.x;
  }
  return 0.5 * a;
}

}  // namespace detail

/// Tolerances of merge_coplanar_faces, relative to the scene's size (its bounding box's diagonal).
struct CoplanarMergeOptions {
  /// Two faces face one way when their unit normals' dot product is at least 1 − this. Loose,
  /// since the plane test below decides: far from the origin a small face's normal is only as
  /// good as its float corners (0.09 m triangles 55 km out: 0.04 rad of noise).
  double normal_tolerance = 1e-2;
  /// A corner is in the region's plane within this times the size (plus float rounding of the
  /// largest coordinate); the union is convex when its corners are this close to the hull's.
  double distance_tolerance = 1e-6;
  /// The union fills its convex hull when their areas differ by at most this times the hull's
  /// (plus the band of the distance tolerance along its boundary).
  double area_tolerance = 1e-6;
};

/// Groups `faces` into the polygons their exact unions are (see the top of this file). O(n log n)
/// in the faces; deterministic (the faces' order decides every tie).
inline FaceMerge merge_coplanar_faces(std::span<const InputFace> faces,
                                      const CoplanarMergeOptions& options = {}) {
  const std::uint32_t n = static_cast<std::uint32_t>(faces.size());
  Bounds bounds;
  for (const InputFace& f : faces)
    for (const glm::vec3& p : f.vertices()) bounds.extend(p);
  const double size = double(bounds.diagonal());
  const double dist_tol = options.distance_tolerance * size +
                          4.0 * double(FLT_EPSILON) * double(bounds.max_abs_coordinate());

  // Shared edges: sort every edge by its end points' bits; equal neighbours are one edge.
  std::vector<detail::MergeEdge> edges;
  edges.reserve(std::size_t(n) * 4);
  for (std::uint32_t f = 0; f < n; ++f) {
    const InputFace& face = faces[f];
    if (!(face.area > 0.0f)) continue;
    for (std::uint32_t i = 0; i < face.vertex_count; ++i) {
      auto a = detail::float_bits(face.vertex[i]);
      auto b = detail::float_bits(face.vertex[(i + 1) % face.vertex_count]);
      if (b < a) std::swap(a, b);
      detail::MergeEdge e;
      std::copy(a.begin(), a.end(), e.bits.begin());
      std::copy(b.begin(), b.end(), e.bits.begin() + 3);
      e.face = f;
      e.side = std::uint8_t(i);
      edges.push_back(e);
    }
  }
  std::sort(edges.begin(), edges.end(), [](const detail::MergeEdge& a, const detail::MergeEdge& b) {
    return a.bits < b.bits || (a.bits == b.bits && a.face < b.face);
  });
  auto compatible = [&](std::uint32_t a, std::uint32_t b) {
    const InputFace &fa = faces[a], &fb = faces[b];
    return !fa.keep_apart && !fb.keep_apart && fa.material == fb.material &&
           fa.surface == fb.surface &&
           double(glm::dot(fa.normal, fb.normal)) >= 1.0 - options.normal_tolerance;
  };
  // Adjacency in compressed rows: (face, neighbour across its edge `side`), for compatible pairs
  // of an edge that exactly two faces share (an edge of three or more faces joins nothing).
  std::vector<std::uint32_t> degree(n + 1, 0);
  struct Pair {
    std::uint32_t a, b;
    std::uint8_t side_a, side_b;
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j].bits == edges[i].bits) ++j;
    if (j == i + 2 && edges[i].face != edges[i + 1].face &&
        compatible(edges[i].face, edges[i + 1].face)) {
      pairs.push_back({edges[i].face, edges[i + 1].face, edges[i].side, edges[i + 1].side});
      ++degree[edges[i].face];
      ++degree[edges[i + 1].face];
    }
    i = j;
  }
  edges = {};
  std::vector<std::uint32_t> start(n + 1, 0);
  for (std::uint32_t f = 0; f < n; ++f) start[f + 1] = start[f] + degree[f];
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1), neighbour(start[n]);
  std::vector<std::uint8_t> side(start[n]);
  for (const Pair& p : pairs) {
    side[fill[p.a]] = p.side_a;
    neighbour[fill[p.a]++] = p.b;
    side[fill[p.b]] = p.side_b;
    neighbour[fill[p.b]++] = p.a;
  }
  pairs = {};

  FaceMerge m;
  std::vector<std::uint32_t> label(n, 0xffffffffu);  // the first face of a face's group
  std::vector<InputFace> shape_of_label;               // merged regions' polygons, by label order
  std::vector<std::uint32_t> shape_index(n, 0xffffffffu);
  std::vector<std::uint32_t> region, in_region(n, 0xffffffffu);  // in_region: its region's seed
  std::vector<glm::dvec2> pts;
  std::vector<glm::vec3> pts3;
  for (std::uint32_t seed = 0; seed < n; ++seed) {
    if (label[seed] != 0xffffffffu) continue;
    // The edge-connected region of faces compatible with the seed, each in the plane of the face
    // it was reached from (a small face's own plane is as noisy as its float corners, so the
    // region's plane is fitted after, from all of them).
    const InputFace& s = faces[seed];
    auto in_plane_of = [&](const InputFace& f, const glm::dvec3& n, const glm::dvec3& o) {
      for (const glm::vec3& p : f.vertices())
        if (std::abs(glm::dot(glm::dvec3(p) - o, n)) > dist_tol) return false;
      return true;
    };
    region.assign(1, seed);
    label[seed] = seed;
    in_region[seed] = seed;
    for (std::size_t q = 0; q < region.size(); ++q) {
      const std::uint32_t f = region[q];
      const glm::dvec3 nf = glm::normalize(glm::dvec3(faces[f].normal)), of(faces[f].vertex[0]);
      for (std::uint32_t k = start[f]; k < start[f + 1]; ++k) {
        const std::uint32_t g = neighbour[k];
        if (label[g] != 0xffffffffu || !compatible(seed, g) || !in_plane_of(faces[g], nf, of))
          continue;
        label[g] = seed;
        in_region[g] = seed;
        region.push_back(g);
      }
    }
    if (region.size() == 1) continue;
    // The region's plane: the sum of its faces' Newell normals, through their area centroid.
    glm::dvec3 nsum(0.0), csum(0.0);
    double asum = 0.0;
    for (const std::uint32_t f : region) {
      const glm::dvec3 nn = newell_normal(faces[f].vertices());
      const double a = 0.5 * glm::length(nn);
      glm::dvec3 c(0.0);
      for (const glm::vec3& p : faces[f].vertices()) c += glm::dvec3(p);
      nsum += nn;
      csum += a * c / double(faces[f].vertex_count);
      asum += a;
    }
    const glm::dvec3 normal = glm::normalize(nsum), origin = csum / asum;
    bool planar = true;
    for (const std::uint32_t f : region) planar = planar && in_plane_of(faces[f], normal, origin);

    // Its union is convex with 3 or 4 corners when the hull of its corners is, and fills it.
    const glm::dvec3 t1 = glm::normalize(std::abs(normal.x) < 0.9
                                             ? glm::cross(normal, glm::dvec3(1, 0, 0))
                                             : glm::cross(normal, glm::dvec3(0, 1, 0)));
    const glm::dvec3 t2 = glm::cross(normal, t1);
    pts.clear();
    pts3.clear();
    double area_sum = 0.0;
    for (const std::uint32_t f : region) {
      const std::size_t first = pts.size();
      for (const glm::vec3& p : faces[f].vertices()) {
        const glm::dvec3 d = glm::dvec3(p) - origin;
        pts.push_back({glm::dot(d, t1), glm::dot(d, t2)});
        pts3.push_back(p);
      }
      area_sum += detail::area_2d(std::span<const glm::dvec2>(pts).subspan(first));
    }
    std::vector<std::uint32_t> hull = detail::convex_hull_2d(pts);
    detail::drop_straight_corners(hull, pts, dist_tol);
    std::vector<glm::dvec2> hull_pts;
    for (const std::uint32_t h : hull) hull_pts.push_back(pts[h]);
    const double hull_area = detail::area_2d(hull_pts);
    double perimeter = 0.0;
    for (std::size_t k = 0; k < hull_pts.size(); ++k)
      perimeter += glm::distance(hull_pts[k], hull_pts[(k + 1) % hull_pts.size()]);
    // Filled up to a band of the distance tolerance along the boundary (rounded corners bulge).
    if (planar && (hull.size() == 3 || hull.size() == 4) &&
        std::abs(hull_area - area_sum) <= options.area_tolerance * hull_area + dist_tol * perimeter) {
      // Starting at the corner nearest the first face's first corner: a face cut up and merged
      // back is then the face as it was, corner for corner, and so is its hierarchy (children
      // and their keys, which seed the visibility rays, follow the corners' order). Another
      // start gives another sample of the same solution: the Cornell box's 15 quads, each cut in
      // two triangles and merged with the hull's own start, solved 1.0 % (RMS of B) from the box.
      std::size_t start_at = 0;
      double nearest = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < hull.size(); ++k) {
        const double d = glm::distance(glm::dvec3(pts3[hull[k]]), glm::dvec3(s.vertex[0]));
        if (d < nearest) nearest = d, start_at = k;
      }
      std::rotate(hull.begin(), hull.begin() + std::ptrdiff_t(start_at), hull.end());
      InputFace u = s;
      u.vertex_count = std::uint32_t(hull.size());
      for (std::uint32_t k = 0; k < u.vertex_count; ++k) u.vertex[k] = pts3[hull[k]];
      u.area = float(hull_area);
      shape_index[seed] = std::uint32_t(shape_of_label.size());
      shape_of_label.push_back(u);
      continue;
    }
    // Not convex: each face on its own again, then triangles paired across the longest edge of
    // both when the two make a convex quad.
    ++m.regions_not_convex;
    for (const std::uint32_t f : region) label[f] = f;
    auto longest = [&](std::uint32_t f) {
      const InputFace& t = faces[f];
      std::uint32_t best = 0;
      double len = -1.0;
      for (std::uint32_t i = 0; i < 3; ++i) {
        const double l = glm::distance(glm::dvec3(t.vertex[i]), glm::dvec3(t.vertex[(i + 1) % 3]));
        if (l > len) len = l, best = i;
      }
      return best;
    };
    auto single = [&](std::uint32_t f) {  // not yet paired
      return label[f] == f && shape_index[f] == 0xffffffffu && faces[f].vertex_count == 3;
    };
    for (const std::uint32_t f : region) {
      if (!single(f)) continue;
      const std::uint32_t e = longest(f);
      for (std::uint32_t k = start[f]; k < start[f + 1]; ++k) {
        const std::uint32_t g = neighbour[k];
        if (side[k] != e || g == f || in_region[g] != seed || !single(g)) continue;
        // g's side across the shared edge must be its longest too.
        std::uint32_t ge = 0xff;
        for (std::uint32_t kk = start[g]; kk < start[g + 1]; ++kk)
          if (neighbour[kk] == f) ge = side[kk];
        if (ge != longest(g)) continue;
        // The quad: f's corners from the end of the shared edge round, with g's far corner
        // between the shared edge's ends.
        const InputFace &a = faces[f], &b = faces[g];
        const glm::vec3 apex_b = b.vertex[(ge + 2) % 3];
        InputFace q = a;
        q.vertex_count = 4;
        q.vertex[0] = a.vertex[e];
        q.vertex[1] = apex_b;
        q.vertex[2] = a.vertex[(e + 1) % 3];
        q.vertex[3] = a.vertex[(e + 2) % 3];
        if (!is_strictly_convex(q.vertices(), glm::dvec3(a.normal)) ||
            !in_plane_of(b, glm::normalize(glm::dvec3(a.normal)), glm::dvec3(a.vertex[0])))
          continue;
        const std::uint32_t first = std::min(f, g);
        q.face = faces[first].face;
        q.area = a.area + b.area;
        label[f] = label[g] = first;
        shape_index[first] = std::uint32_t(shape_of_label.size());
        shape_of_label.push_back(q);
        break;
      }
    }
  }

  // Groups in the order of their first faces.
  m.group_of_face.assign(n, 0);
  std::vector<std::uint32_t> group_of_label(n, 0xffffffffu);
  std::vector<std::uint32_t> members;
  for (std::uint32_t f = 0; f < n; ++f) {
    const std::uint32_t l = label[f] == 0xffffffffu ? f : label[f];
    if (group_of_label[l] == 0xffffffffu) {
      group_of_label[l] = std::uint32_t(m.groups.size());
      if (shape_index[l] != 0xffffffffu) {
        m.groups.push_back(shape_of_label[shape_index[l]]);
        ++m.merged_groups;
      } else {
        m.groups.push_back(faces[f]);
      }
      m.first_face.push_back(f);
      members.push_back(0);
    }
    m.group_of_face[f] = group_of_label[l];
    ++members[group_of_label[l]];
  }
  for (const std::uint32_t c : members)
    if (c > 1) m.merged_faces += c;
  return m;
}

}  // namespace hrad
