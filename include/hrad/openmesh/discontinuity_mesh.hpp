// A discontinuity mesh of a scene: each receiver face cut along its heaviest discontinuity
// segments (discontinuity/cut_polygon.hpp, a 2D BSP per face; Lischinski, Tampieri and
// Greenberg 1993) into convex pieces, each a face of its own in a new Scene whose meshes carry
// them, so that everything downstream (the solver, the pictures, the glTF export, the lightmaps)
// sees element edges along the shadow boundaries and contact lines. The pieces are marked
// InputFace::keep_apart, so the solver's coplanar merge does not join them again, and the
// hierarchy refines inside each (Drettakis and Sillion 1996).
//
// Only what the light asks for: a segment lighter than `eps` (its weight, discontinuity/
// segment.hpp, on the BF oracle's scale) is not cut along, nor one that would leave a piece
// smaller than `min_area` of the scene's area, nor any past `max_pieces` pieces on a face; the
// report counts each.
#pragma once

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "hrad/discontinuity/cut_polygon.hpp"
#include "hrad/discontinuity/segment.hpp"
#include "hrad/openmesh/scene.hpp"
#include "hrad/openmesh/scene_builder.hpp"

namespace hrad {

/// How discontinuity_mesh cuts (the header's comment).
struct DiscontinuityMeshOptions {
  /// Segments lighter than this are not cut along (the BF oracle's default ε).
  double eps = 1e-5;
  /// The smallest piece, as a share of the scene's area (the BF oracle's smallest element is
  /// 1e-5 of it: a piece should hold a few).
  double min_area = 1e-4;
  /// The most pieces one face is cut into.
  std::size_t max_pieces = 64;
};

/// What discontinuity_mesh did.
struct DiscontinuityMeshReport {
  std::size_t segments = 0;        ///< segments given
  std::size_t light = 0;           ///< of those, lighter than eps
  std::size_t used = 0;            ///< cut at least one piece
  std::size_t limited = 0;         ///< would have cut but for min_area or max_pieces
  std::size_t faces_cut = 0;       ///< input faces cut into two or more pieces
  std::size_t pieces = 0;          ///< the pieces they were cut into
  double seconds = 0.0;
};

struct DiscontinuityMesh {
  Scene scene;
  DiscontinuityMeshReport report;
  /// Per face of `scene`: the face of the scene it was cut from (or is, when not cut), so that
  /// what was said of an input face (a sample point, a selection) can be said of its pieces.
  std::vector<std::uint32_t> input_face;
};

namespace detail {
// Whether x lies in convex `poly` (normal n), within `tol` of its plane and of its edges.
inline bool in_convex(std::span<const glm::vec3> poly, const glm::vec3& n, const glm::dvec3& x,
                      double tol) {
  if (!(std::abs(glm::dot(glm::dvec3(n), x - glm::dvec3(poly[0]))) <= tol)) return false;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const glm::dvec3 a(poly[i]), b(poly[(i + 1) % poly.size()]);
    const glm::dvec3 k = glm::cross(glm::dvec3(n), b - a);
    const double l = glm::length(k);
    if (l > 0.0 && glm::dot(k, x - a) / l < -tol) return false;
  }
  return true;
}
}  // namespace detail

/// `scene` with its faces cut along `set`'s segments (see the header's comment). The new scene
/// has the same surfaces (in order, with their names), materials, cameras and origin; a face not
/// cut is as it was, and its vertices keep their lightmap coordinates; a new vertex gets the
/// coordinates its face's affine map gives it. Its source is the scene's.
inline DiscontinuityMesh discontinuity_mesh(const Scene& scene, const DiscontinuitySet& set,
                                            const DiscontinuityMeshOptions& options = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  DiscontinuityMeshReport report;
  const std::span<const InputFace> faces = scene.faces();
  // Each face's segments, heaviest first (the set's order).
  std::vector<std::vector<WedgeTrace>> cuts(faces.size());
  for (const DiscontinuitySegment& s : set.segments) {
    ++report.segments;
    HRAD_CHECK_LT(s.receiver, faces.size());
    if (!(s.weight >= options.eps)) {
      ++report.light;
      continue;
    }
    cuts[s.receiver].push_back({s.a, s.b});
  }
  CutOptions co;
  co.min_area = options.min_area * scene.area();
  co.tolerance = 1e-9 * double(scene.size());
  co.max_pieces = options.max_pieces;

  SceneBuilder b(scene.source());
  b.set_origin(scene.origin());
  for (const Material& m : scene.materials()) b.add_material(m);
  for (const Camera& c : scene.cameras()) b.add_camera(c, scene.origin() + glm::dvec3(c.position));
  std::size_t fi = 0;  // scene.faces() is in surface order, then mesh face order
  for (std::uint32_t si = 0; si < scene.surfaces().size(); ++si) {
    const Surface& s = scene.surfaces()[si];
    std::vector<glm::dvec3> positions;
    std::vector<glm::vec2> uv1;
    std::map<std::array<double, 3>, std::uint32_t> index;  // a position's vertex
    for (Mesh::VertexHandle v : s.mesh.vertices()) {
      const auto& p = s.mesh.point(v);
      const glm::dvec3 q(p[0], p[1], p[2]);
      index.emplace(std::array<double, 3>{q.x, q.y, q.z}, std::uint32_t(positions.size()));
      positions.push_back(scene.origin() + q);
      if (s.has_uv1) {
        const auto& t = s.mesh.property(s.uv1, v);
        uv1.emplace_back(t[0], t[1]);
      }
    }
    std::vector<std::uint32_t> indices, sizes, materials;
    std::vector<std::uint8_t> apart;
    for (Mesh::FaceHandle fh : s.mesh.faces()) {
      HRAD_CHECK(fi < faces.size() && faces[fi].surface == si &&
                 faces[fi].face == std::uint32_t(fh.idx()));
      const InputFace& f = faces[fi];
      std::vector<std::uint32_t> corners;
      for (Mesh::VertexHandle v : s.mesh.fv_range(fh)) corners.push_back(std::uint32_t(v.idx()));
      std::vector<glm::dvec3> poly;
      for (const glm::vec3& p : f.vertices()) poly.emplace_back(p);
      CutPolygonResult cut;
      if (!cuts[fi].empty()) cut = cut_polygon(poly, glm::dvec3(f.normal), cuts[fi], co);
      report.used += cut.segments_used;
      report.limited += cut.segments_skipped;
      if (cut.pieces.size() < 2) {
        indices.insert(indices.end(), corners.begin(), corners.end());
        sizes.push_back(std::uint32_t(corners.size()));
        materials.push_back(f.material);
        apart.push_back(f.keep_apart ? 1 : 0);
        ++fi;
        continue;
      }
      ++report.faces_cut;
      report.pieces += cut.pieces.size();
      // The face's affine map to its lightmap coordinates, from its first three corners.
      const glm::dvec3 p0 = poly[0], e1 = poly[1] - poly[0], e2 = poly[2] - poly[0];
      const double d11 = glm::dot(e1, e1), d12 = glm::dot(e1, e2), d22 = glm::dot(e2, e2);
      const double det = d11 * d22 - d12 * d12;
      auto uv_at = [&](const glm::dvec3& x) {
        const glm::dvec3 r = x - p0;
        const double r1 = glm::dot(r, e1), r2 = glm::dot(r, e2);
        const double v = (d22 * r1 - d12 * r2) / det, w = (d11 * r2 - d12 * r1) / det;
        const glm::dvec2 t0(uv1[corners[0]]), t1(uv1[corners[1]]), t2(uv1[corners[2]]);
        return glm::vec2(t0 + v * (t1 - t0) + w * (t2 - t0));
      };
      for (const std::vector<glm::dvec3>& piece : cut.pieces) {
        for (const glm::dvec3& q : piece) {
          const auto [it, made] = index.emplace(std::array<double, 3>{q.x, q.y, q.z},
                                                std::uint32_t(positions.size()));
          if (made) {
            positions.push_back(scene.origin() + q);
            if (s.has_uv1) uv1.push_back(uv_at(q));
          }
          indices.push_back(it->second);
        }
        sizes.push_back(std::uint32_t(piece.size()));
        materials.push_back(f.material);
        apart.push_back(1);
      }
      ++fi;
    }
    MeshInputDouble in;
    in.name = s.name;
    in.positions = positions;
    in.indices = indices;
    in.face_sizes = sizes;
    in.materials = materials;
    in.uv1 = uv1;
    b.add_mesh(in, apart);
  }
  DiscontinuityMesh out{std::move(b).build(scene.name()), report, {}};
  // The new faces come in the order of the faces they were cut from (pieces in order, each a
  // face or the triangles the builder made of it, a degenerate one dropped): a walk matches
  // each to the first input face, from the last one's on, that holds its centroid.
  const std::span<const InputFace> made = out.scene.faces();
  out.input_face.resize(made.size());
  std::size_t from = 0;
  for (std::size_t g = 0; g < made.size(); ++g) {
    glm::dvec3 c(0.0);
    for (const glm::vec3& p : made[g].vertices()) c += glm::dvec3(p);
    c /= double(made[g].vertex_count);
    while (from < faces.size() &&
           !(faces[from].surface == made[g].surface &&
             detail::in_convex(faces[from].vertices(), faces[from].normal, c, co.tolerance * 1e3)))
      ++from;
    HRAD_CHECK_MSG(from < faces.size(), "piece " << g << " of the discontinuity mesh lies in no "
                                                 "input face");
    out.input_face[g] = std::uint32_t(from);
  }
  out.report.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace hrad
