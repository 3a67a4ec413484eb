// The core's view of one input face: what the patch hierarchy, the form factors and the visibility
// need of a surface, with no mesh library behind it. The OpenMesh Scene produces these
// (hrad/openmesh/scene.hpp); a lightmapper that takes only hrad::core can fill them itself.
#pragma once

#include <array>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/check.hpp"
#include "hrad/core/polygon.hpp"

namespace hrad {

/// A planar triangle or convex planar quad, wound counter-clockwise about `normal` (the side it
/// emits, reflects and receives on).
struct InputFace {
  std::array<glm::vec3, 4> vertex{};  ///< the first `vertex_count` are used
  std::uint32_t vertex_count = 3;     ///< 3 or 4
  glm::vec3 normal{0.0f};             ///< unit
  float area = 0.0f;
  std::uint32_t material = 0;  ///< index into the scene's materials
  std::uint32_t surface = 0;   ///< which surface (mesh) of the scene it came from
  std::uint32_t face = 0;      ///< its face index in that surface's mesh
  /// A piece of a discontinuity mesh (openmesh/discontinuity_mesh.hpp): a root of its own, never
  /// merged with its coplanar neighbours (core/coplanar_merge.hpp), so that the discontinuities
  /// it was cut along stay element edges.
  bool keep_apart = false;

  std::span<const glm::vec3> vertices() const { return {vertex.data(), vertex_count}; }
};

/// An InputFace from 3 or 4 corners (a planar convex quad), with its normal and area from Newell's
/// normal: for building faces by hand, as a lightmapper or a test does.
inline InputFace make_input_face(std::initializer_list<glm::vec3> corners,
                                 std::uint32_t material = 0) {
  HRAD_CHECK_MSG(corners.size() == 3 || corners.size() == 4,
                 "an InputFace has 3 or 4 corners, not " << corners.size());
  InputFace f;
  f.vertex_count = 0;
  for (const glm::vec3& c : corners) f.vertex[f.vertex_count++] = c;
  const glm::dvec3 n = newell_normal(f.vertices());
  f.area = float(0.5 * glm::length(n));
  f.normal = glm::vec3(glm::normalize(n));
  f.material = material;
  return f;
}

/// Triangles over a set of faces, as a ray tracer wants them: shared positions, three indices per
/// triangle, and the input face each triangle belongs to.
struct TriangleSoup {
  std::vector<glm::vec3> positions;
  std::vector<std::uint32_t> indices;         ///< 3 per triangle
  std::vector<std::uint32_t> face_of_triangle;  ///< index into the faces it was made from

  std::size_t triangle_count() const { return face_of_triangle.size(); }
};

/// Splits each face into triangles (a quad along its 0-2 diagonal), keeping the winding.
inline TriangleSoup triangulate(std::span<const InputFace> faces) {
  TriangleSoup soup;
  for (std::uint32_t f = 0; f < faces.size(); ++f) {
    const InputFace& face = faces[f];
    const auto base = static_cast<std::uint32_t>(soup.positions.size());
    for (std::uint32_t i = 0; i < face.vertex_count; ++i) soup.positions.push_back(face.vertex[i]);
    for (std::uint32_t t = 0; t + 2 < face.vertex_count; ++t) {
      soup.indices.insert(soup.indices.end(), {base, base + t + 1, base + t + 2});
      soup.face_of_triangle.push_back(f);
    }
  }
  return soup;
}

}  // namespace hrad
