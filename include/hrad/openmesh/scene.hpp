// A scene: surfaces held as OpenMesh meshes, their materials and cameras (docs/design.md, "The data
// flow"). A Scene is immutable once built; SceneBuilder (scene_builder.hpp) is the only way to make
// one, whether from a glTF file, the built-in Cornell box or a user's own arrays.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "hrad/core/bounds.hpp"
#include "hrad/core/camera.hpp"
#include "hrad/core/error.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/material.hpp"
#include "hrad/openmesh/mesh.hpp"

namespace hrad {

/// One surface: a mesh of planar quads and triangles, with per-face material indices and, when the
/// input had them, per-vertex lightmap coordinates (glTF TEXCOORD_1).
struct Surface {
  std::string name;
  Mesh mesh;
  OpenMesh::FPropHandleT<std::uint32_t> material;  ///< per face: index into Scene::materials()
  OpenMesh::VPropHandleT<OpenMesh::Vec2f> uv1;     ///< per vertex; valid only when has_uv1
  bool has_uv1 = false;
  /// Per face: 1 for a piece of a discontinuity mesh (InputFace::keep_apart); valid only when
  /// has_keep_apart.
  OpenMesh::FPropHandleT<std::uint8_t> keep_apart;
  bool has_keep_apart = false;

  std::uint32_t face_material(Mesh::FaceHandle f) const { return mesh.property(material, f); }
};

/// What building the scene did to its input, for the user to read (the command line prints it).
struct SceneReport {
  std::size_t input_polygons = 0;       ///< polygons given
  std::size_t quads = 0;                ///< kept as quads
  std::size_t triangles = 0;            ///< triangles, given or made
  std::size_t triangulated = 0;         ///< polygons split: >4 sides, non-planar or non-convex quads
  std::size_t degenerate_dropped = 0;   ///< zero-area or degenerate polygons dropped
  std::size_t nonsimple = 0;            ///< self-crossing polygons, their backward triangles dropped
  std::size_t nonmanifold_detached = 0; ///< faces given their own vertices to keep the mesh manifold
  std::size_t emitting_faces = 0;
  std::size_t coplanar_overlaps = 0;    ///< face pairs overlapping in one plane (core/coplanar_overlap.hpp)
  std::vector<std::string> warnings;    ///< one line each, e.g. "dropped 3 degenerate faces"
};

class SceneBuilder;

class Scene {
 public:
  const std::string& name() const { return name_; }
  /// Where the scene came from, as its errors name it: a file's path, "cornell" for the built-in
  /// box, or what a SceneBuilder was given.
  const std::string& source() const { return source_; }
  std::span<const Surface> surfaces() const { return surfaces_; }
  std::span<const Material> materials() const { return materials_; }
  std::span<const Camera> cameras() const { return cameras_; }
  /// Every face of every surface, in surface order then mesh face order: the core's view
  /// (InputFace::surface and ::face lead back to the mesh face).
  std::span<const InputFace> faces() const { return faces_; }
  const SceneReport& report() const { return report_; }
  /// The floating origin: where the scene's coordinates have their zero, in the coordinates of
  /// its input (a glTF file's, a user's arrays'), in double. A point p of faces(), surfaces(),
  /// cameras() or bounds() is origin() + p there. 0 (so the two are one) unless the scene lies
  /// far from the origin for its size (core/floating_origin.hpp) or SceneBuilder::set_origin
  /// gave one; outputs in the input's coordinates add it back (export_gltf does).
  const glm::dvec3& origin() const { return origin_; }
  const Bounds& bounds() const { return bounds_; }
  /// The diagonal of the bounding box: relative thresholds are fractions of it.
  float size() const { return bounds_.diagonal(); }
  bool has_emitter() const { return report_.emitting_faces > 0; }
  const Material& material_of(const InputFace& f) const { return materials_[f.material]; }
  /// The lightmap coordinates (TEXCOORD_1) of face f's corners, in its corner order; zeros when
  /// its surface has none (Surface::has_uv1).
  std::array<glm::vec2, 4> uv1_of(const InputFace& f) const {
    std::array<glm::vec2, 4> uv{};
    const Surface& s = surfaces_[f.surface];
    if (!s.has_uv1) return uv;
    std::uint32_t k = 0;
    for (Mesh::VertexHandle v : s.mesh.fv_range(s.mesh.face_handle(int(f.face)))) {
      const auto& t = s.mesh.property(s.uv1, v);
      if (k < 4) uv[k++] = glm::vec2(t[0], t[1]);
    }
    return uv;
  }

  /// Emitted power Σ A·E per channel, in W (E = π·L_e).
  glm::dvec3 emitted_power() const {
    glm::dvec3 p(0.0);
    for (const InputFace& f : faces_) {
      const Material& m = materials_[f.material];
      p += double(f.area) * glm::dvec3(m.emission()) * (m.double_sided ? 2.0 : 1.0);
    }
    return p;
  }
  /// Total area of the faces, counting each face once.
  double area() const {
    double a = 0.0;
    for (const InputFace& f : faces_) a += f.area;
    return a;
  }

  /// The surface named `name`, or whose glTF node is (a node's surface is named "NODE:MESH",
  /// io/gltf.hpp). Throws InputError naming the scene's source when no surface or more than one
  /// answers to it.
  std::uint32_t surface_named(const std::string& name) const {
    std::vector<std::uint32_t> hits;
    for (std::uint32_t i = 0; i < surfaces_.size(); ++i) {
      const std::string& n = surfaces_[i].name;
      if (n == name || (n.size() > name.size() && n.compare(0, name.size(), name) == 0 &&
                        n[name.size()] == ':'))
        hits.push_back(i);
    }
    if (hits.size() == 1) return hits[0];
    std::string known;
    for (std::size_t i = 0; i < surfaces_.size() && i < 12; ++i)
      known += (i ? ", " : "") + surfaces_[i].name;
    if (surfaces_.size() > 12) known += ", ...";
    if (hits.empty())
      throw InputError(source_, "no node or surface is named '" + name + "' (it has: " + known +
                                    ")");
    throw InputError(source_, "'" + name + "' names " + std::to_string(hits.size()) +
                                  " surfaces; give the whole NODE:MESH name (" + known + ")");
  }

  /// A copy of the scene with surface `surface` placed by `m`, an affine map of positive
  /// determinant from where it is here: its mesh points, faces (normals by m's inverse
  /// transpose, areas again) and the bounds follow; materials, cameras and origin stay. What a
  /// full solve of a moved scene starts from (HierarchicalSolver::set_transform moves a solved
  /// one instead).
  Scene with_transform(std::uint32_t surface, const glm::mat4& m) const {
    HRAD_CHECK_LT(surface, surfaces_.size());
    Scene out = *this;
    auto place = [&](const glm::vec3& p) { return glm::vec3(m * glm::vec4(p, 1.0f)); };
    Surface& s = out.surfaces_[surface];
    for (Mesh::VertexHandle v : s.mesh.vertices()) {
      const OpenMesh::Vec3f p = s.mesh.point(v);
      const glm::vec3 q = place(glm::vec3(p[0], p[1], p[2]));
      s.mesh.set_point(v, OpenMesh::Vec3f(q.x, q.y, q.z));
    }
    s.mesh.update_face_normals();
    const glm::mat3 nm = glm::transpose(glm::inverse(glm::mat3(m)));
    out.bounds_ = Bounds{};
    for (InputFace& f : out.faces_) {
      if (f.surface == surface) {
        for (std::uint32_t k = 0; k < f.vertex_count; ++k) f.vertex[k] = place(f.vertex[k]);
        f.normal = glm::normalize(nm * f.normal);
        f.area = float(polygon_area(f.vertices()));
      }
      for (const glm::vec3& p : f.vertices()) out.bounds_.extend(p);
    }
    return out;
  }

 private:
  friend class SceneBuilder;
  std::string name_;
  std::string source_;
  std::vector<Surface> surfaces_;
  std::vector<Material> materials_;
  std::vector<Camera> cameras_;
  std::vector<InputFace> faces_;
  SceneReport report_;
  glm::dvec3 origin_{0.0};
  Bounds bounds_;
};

}  // namespace hrad
