// Loading a glTF 2.0 scene (.gltf with external or data-URI buffers, or .glb) into a Scene: the
// node hierarchy, meshes, materials (gltf_material.hpp) and cameras, read from a file that
// gltf_guard.hpp has checked and tinygltf parsed (docs/design.md, "The data flow").
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <tiny_gltf.h>

#include "hrad/core/camera.hpp"
#include "hrad/core/error.hpp"
#include "hrad/core/solve_status.hpp"
#include "hrad/io/gltf_accessor.hpp"
#include "hrad/io/gltf_guard.hpp"
#include "hrad/io/gltf_material.hpp"
#include "hrad/openmesh/scene_builder.hpp"

namespace hrad {

namespace gltf {

/// Maps one parsed file to a Scene; behind hrad::load_gltf.
class Loader {
 public:
  explicit Loader(const GuardedFile& file)
      : file_(file),
        model_(file.model()),
        source_(file.source()),
        builder_(source_),
        reader_(model_, source_),
        materials_(file, builder_) {}

  /// The scene, or nothing when `progress` returned false (SceneBuilder::build with progress).
  std::optional<Scene> run(const ProgressCallback& progress) {
    for (const std::string& w : file_.warnings()) warn(w);
    check_hierarchy();
    traverse(roots());
    return std::move(builder_).build(file_.path().stem().string(), progress);
  }

 private:
  // One mesh's TRIANGLES primitives, gathered in the mesh's own frame.
  struct MeshData {
    std::vector<glm::vec3> positions;
    std::vector<std::uint32_t> indices;  // three per triangle, into positions
    std::vector<int> face_material;      // per triangle: glTF material index, -1 for none
    std::vector<glm::vec2> uv1;          // per position when has_uv1
    bool has_uv1 = false;
  };

  [[noreturn]] void fail(const std::string& detail) const { throw InputError(source_, detail); }
  void warn(const std::string& w) { builder_.add_warning(w); }

  std::string node_label(int i) const {
    return "node " + std::to_string(i) + name_note(model_.nodes[std::size_t(i)].name);
  }
  std::string mesh_label(int i) const {
    return "mesh " + std::to_string(i) + name_note(model_.meshes[std::size_t(i)].name);
  }

  // --- the node hierarchy -----------------------------------------------------------------------

  // glTF 2.0 §3.5.3: the nodes form disjoint strict trees. Checked over all nodes, before any
  // traversal, so that a cycle or a shared child is an error naming the node, never a hang.
  void check_hierarchy() {
    const std::size_t n = model_.nodes.size();
    parent_.assign(n, -1);
    for (std::size_t i = 0; i < n; ++i) {
      for (int c : model_.nodes[i].children) {
        const int ii = int(i);
        if (c < 0 || std::size_t(c) >= n)
          fail(node_label(ii) + ": child " + std::to_string(c) + " does not exist (the file has " +
               std::to_string(n) + " nodes)");
        if (c == ii) fail(node_label(ii) + " is its own child: a cycle in the node hierarchy");
        if (parent_[std::size_t(c)] == ii)
          fail(node_label(ii) + " lists child " + std::to_string(c) +
               " twice: the node hierarchy must be a tree");
        if (parent_[std::size_t(c)] != -1)
          fail(node_label(c) + " is a child of both node " +
               std::to_string(parent_[std::size_t(c)]) + " and node " + std::to_string(ii) +
               ": the node hierarchy must be a tree");
        parent_[std::size_t(c)] = ii;
      }
    }
    // Each node has at most one parent now, so walking up from any node either reaches a root or
    // comes back to a node of the same walk, which lies on a cycle.
    std::vector<unsigned char> state(n, 0);  // 0 unknown, 1 on this walk, 2 reaches a root
    std::vector<int> walk;
    for (std::size_t i = 0; i < n; ++i) {
      walk.clear();
      int j = int(i);
      while (j != -1 && state[std::size_t(j)] == 0) {
        state[std::size_t(j)] = 1;
        walk.push_back(j);
        j = parent_[std::size_t(j)];
      }
      if (j != -1 && state[std::size_t(j)] == 1) {
        std::string cycle = std::to_string(j);
        for (int k = parent_[std::size_t(j)]; k != j; k = parent_[std::size_t(k)])
          cycle += ", " + std::to_string(k);
        fail(node_label(j) + " is its own ancestor: a cycle in the node hierarchy (nodes " +
             cycle + ")");
      }
      for (int k : walk) state[std::size_t(k)] = 2;
    }
  }

  // The default scene, else scene 0, else (a file without scenes) every root node.
  std::vector<int> roots() {
    std::vector<int> r;
    if (model_.scenes.empty()) {
      for (std::size_t i = 0; i < model_.nodes.size(); ++i)
        if (parent_[i] == -1) r.push_back(int(i));
      return r;
    }
    int s = model_.defaultScene;
    if (s == -1) s = 0;
    if (s < 0 || std::size_t(s) >= model_.scenes.size())
      fail("the default scene is " + std::to_string(s) + " but the file has " +
           std::to_string(model_.scenes.size()) + " scenes");
    if (model_.scenes.size() > 1)
      warn("the file has " + std::to_string(model_.scenes.size()) + " scenes; scene " +
           std::to_string(s) + " is loaded");
    const std::string where =
        "scene " + std::to_string(s) + name_note(model_.scenes[std::size_t(s)].name);
    std::vector<unsigned char> listed(model_.nodes.size(), 0);
    for (int i : model_.scenes[std::size_t(s)].nodes) {
      if (i < 0 || std::size_t(i) >= model_.nodes.size())
        fail(where + " lists node " + std::to_string(i) + ", but the file has " +
             std::to_string(model_.nodes.size()) + " nodes");
      if (parent_[std::size_t(i)] != -1)
        fail(where + " lists " + node_label(i) + ", which is a child of node " +
             std::to_string(parent_[std::size_t(i)]) +
             " (it would be reached twice; a scene lists root nodes)");
      if (listed[std::size_t(i)])
        fail(where + " lists " + node_label(i) + " twice (it would be reached twice)");
      listed[std::size_t(i)] = 1;
      r.push_back(i);
    }
    return r;
  }

  glm::dmat4 local_transform(int i) const {
    const tinygltf::Node& n = model_.nodes[std::size_t(i)];
    auto check = [&](const std::vector<double>& v, const char* what, std::size_t len) {
      if (!v.empty() && v.size() != len)
        fail(node_label(i) + ": " + what + " has " + std::to_string(v.size()) +
             " numbers, not " + std::to_string(len));
      for (double d : v)
        if (!std::isfinite(d)) fail(node_label(i) + ": " + what + " is not finite");
    };
    check(n.matrix, "matrix", 16);
    if (!n.matrix.empty()) {
      glm::dmat4 m(1.0);
      for (int c = 0; c < 4; ++c)  // glTF matrices are column-major, as glm's
        for (int r = 0; r < 4; ++r) m[c][r] = n.matrix[std::size_t(4 * c + r)];
      if (std::abs(m[0][3]) > 1e-9 || std::abs(m[1][3]) > 1e-9 || std::abs(m[2][3]) > 1e-9 ||
          std::abs(m[3][3] - 1.0) > 1e-9)
        fail(node_label(i) + ": matrix is not affine (its last row is not 0 0 0 1)");
      return m;
    }
    check(n.translation, "translation", 3);
    check(n.rotation, "rotation", 4);
    check(n.scale, "scale", 3);
    glm::dvec3 t(0.0), s(1.0);
    if (!n.translation.empty()) t = {n.translation[0], n.translation[1], n.translation[2]};
    if (!n.scale.empty()) s = {n.scale[0], n.scale[1], n.scale[2]};
    double x = 0, y = 0, z = 0, w = 1;  // glTF stores the quaternion as (x, y, z, w)
    if (!n.rotation.empty()) {
      x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
      const double len = std::sqrt(x * x + y * y + z * z + w * w);
      if (!(len > 0.0)) fail(node_label(i) + ": rotation is the zero quaternion");
      // glTF asks for unit quaternions; writers round, so normalise rather than refuse.
      x /= len, y /= len, z /= len, w /= len;
    }
    // M = T·R·S; column j of R is the image of axis j.
    const glm::dmat3 r(1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y),
                       2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x),
                       2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y));
    glm::dmat4 m(1.0);
    for (int c = 0; c < 3; ++c) m[c] = glm::dvec4(r[c] * s[c], 0.0);
    m[3] = glm::dvec4(t, 1.0);
    return m;
  }

  // Depth first, children in file order, with an explicit stack (no recursion on file data).
  void traverse(const std::vector<int>& roots) {
    struct Item {
      int node;
      glm::dmat4 parent;
    };
    std::vector<Item> stack;
    for (auto it = roots.rbegin(); it != roots.rend(); ++it)
      stack.push_back({*it, glm::dmat4(1.0)});
    while (!stack.empty()) {
      const Item item = stack.back();
      stack.pop_back();
      const tinygltf::Node& n = model_.nodes[std::size_t(item.node)];
      const glm::dmat4 world = item.parent * local_transform(item.node);
      if (n.mesh != -1) add_instance(item.node, world);
      if (n.camera != -1) add_camera(item.node, world);
      for (auto it = n.children.rbegin(); it != n.children.rend(); ++it)
        stack.push_back({*it, world});
    }
  }

  // --- meshes -----------------------------------------------------------------------------------

  static std::string mode_name(int mode) {
    switch (mode) {
      case TINYGLTF_MODE_POINTS: return "0 (POINTS)";
      case TINYGLTF_MODE_LINE: return "1 (LINES)";
      case TINYGLTF_MODE_LINE_LOOP: return "2 (LINE_LOOP)";
      case TINYGLTF_MODE_LINE_STRIP: return "3 (LINE_STRIP)";
      case TINYGLTF_MODE_TRIANGLE_STRIP: return "5 (TRIANGLE_STRIP)";
      case TINYGLTF_MODE_TRIANGLE_FAN: return "6 (TRIANGLE_FAN)";
      default: return std::to_string(mode) + " (not a glTF mode)";
    }
  }

  const MeshData& mesh_data(int m) {
    if (auto it = meshes_.find(m); it != meshes_.end()) return it->second;
    const tinygltf::Mesh& mesh = model_.meshes[std::size_t(m)];
    MeshData d;
    std::size_t with_uv1 = 0, without_uv1 = 0;
    bool morph_warned = false;
    for (std::size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
      const tinygltf::Primitive& p = mesh.primitives[pi];
      const std::string where = mesh_label(m) + " primitive " + std::to_string(pi);
      if (p.mode != TINYGLTF_MODE_TRIANGLES)
        fail(where + ": mode " + mode_name(p.mode) +
             "; only TRIANGLES (4) primitives can be loaded");
      if (p.material < -1 ||
          (p.material >= 0 && std::size_t(p.material) >= model_.materials.size()))
        fail(where + ": material " + std::to_string(p.material) + " does not exist (the file has " +
             std::to_string(model_.materials.size()) + " materials)");
      if (!p.targets.empty() && !morph_warned) {
        warn(mesh_label(m) + ": morph targets ignored (the base positions are used)");
        morph_warned = true;
      }
      const auto pos = p.attributes.find("POSITION");
      if (pos == p.attributes.end()) {
        // glTF 2.0 §3.7.2.1: a primitive without positions is not rendered.
        warn(where + " has no POSITION and is skipped");
        continue;
      }
      const std::vector<glm::vec3> positions = reader_.positions(pos->second, where);
      const std::size_t nv = positions.size();
      if (d.positions.size() + nv > std::size_t(UINT32_MAX))
        fail(where + ": the mesh has more than 2³² vertices");
      std::vector<std::uint32_t> idx;
      if (p.indices != -1) {
        idx = reader_.indices(p.indices, where);
        for (std::size_t k = 0; k < idx.size(); ++k)
          if (idx[k] >= nv)
            fail(where + ": index " + std::to_string(k) + " (accessor " +
                 std::to_string(p.indices) + ") is " + std::to_string(idx[k]) +
                 ", past the vertex count " + std::to_string(nv) + " of its POSITION accessor " +
                 std::to_string(pos->second));
        if (idx.size() % 3 != 0)
          fail(where + ": " + std::to_string(idx.size()) +
               " indices is not a whole number of triangles");
      } else {
        if (nv % 3 != 0)
          fail(where + ": " + std::to_string(nv) +
               " vertices without indices is not a whole number of triangles");
        idx.resize(nv);
        for (std::size_t k = 0; k < nv; ++k) idx[k] = std::uint32_t(k);
      }
      const auto uv = p.attributes.find("TEXCOORD_1");
      if (uv != p.attributes.end()) {
        std::vector<glm::vec2> t = reader_.texcoords(uv->second, "TEXCOORD_1", where);
        if (t.size() != nv)
          fail(where + ": TEXCOORD_1 (accessor " + std::to_string(uv->second) + ") has " +
               std::to_string(t.size()) + " elements but POSITION has " + std::to_string(nv));
        d.uv1.insert(d.uv1.end(), t.begin(), t.end());
        ++with_uv1;
      } else {
        ++without_uv1;
      }
      const std::uint32_t base = std::uint32_t(d.positions.size());
      d.positions.insert(d.positions.end(), positions.begin(), positions.end());
      for (std::uint32_t i : idx) d.indices.push_back(base + i);
      d.face_material.insert(d.face_material.end(), idx.size() / 3, p.material);
    }
    // Lightmap coordinates are only useful over the whole surface: a mesh where some primitives
    // lack them loads without them (the rest of the file is still a valid scene to solve).
    d.has_uv1 = with_uv1 > 0 && without_uv1 == 0;
    if (with_uv1 > 0 && without_uv1 > 0)
      warn(mesh_label(m) + ": TEXCOORD_1 on " + std::to_string(with_uv1) + " of " +
           std::to_string(with_uv1 + without_uv1) +
           " primitives; lightmap coordinates dropped for the whole mesh");
    if (!d.has_uv1) d.uv1.clear();
    return meshes_.emplace(m, std::move(d)).first->second;
  }

  void add_instance(int node, const glm::dmat4& world) {
    const tinygltf::Node& n = model_.nodes[std::size_t(node)];
    if (n.mesh < 0 || std::size_t(n.mesh) >= model_.meshes.size())
      fail(node_label(node) + ": mesh " + std::to_string(n.mesh) +
           " does not exist (the file has " + std::to_string(model_.meshes.size()) + " meshes)");
    if (n.skin != -1)
      warn(node_label(node) + ": skin ignored (the mesh is placed by the node's transform)");
    const MeshData& d = mesh_data(n.mesh);
    if (d.indices.empty()) return;

    // World positions in double: the builder rounds them to float only from the scene's origin,
    // so a level far from the file's origin keeps its detail (core/floating_origin.hpp).
    std::vector<glm::dvec3> positions(d.positions.size());
    for (std::size_t i = 0; i < positions.size(); ++i)
      positions[i] = glm::dvec3(world * glm::dvec4(glm::dvec3(d.positions[i]), 1.0));
    // A mirroring transform reverses the winding; swapping two corners restores it, so each face
    // still faces the physical side it faced in the mesh's frame.
    std::vector<std::uint32_t> indices = d.indices;
    if (glm::determinant(glm::dmat3(world)) < 0.0)
      for (std::size_t f = 0; f + 2 < indices.size(); f += 3)
        std::swap(indices[f + 1], indices[f + 2]);
    std::vector<std::uint32_t> materials(d.face_material.size());
    for (std::size_t f = 0; f < materials.size(); ++f)
      materials[f] = materials_.scene_material(d.face_material[f]);

    const tinygltf::Mesh& mesh = model_.meshes[std::size_t(n.mesh)];
    MeshInputDouble in;
    in.name = (n.name.empty() ? "node" + std::to_string(node) : n.name) + ":" +
              (mesh.name.empty() ? "mesh" + std::to_string(n.mesh) : mesh.name);
    in.positions = positions;
    in.indices = indices;
    in.materials = materials;
    if (d.has_uv1) in.uv1 = d.uv1;
    builder_.add_mesh(in);
  }

  // --- cameras ----------------------------------------------------------------------------------

  void add_camera(int node, const glm::dmat4& world) {
    const tinygltf::Node& n = model_.nodes[std::size_t(node)];
    if (n.camera < 0 || std::size_t(n.camera) >= model_.cameras.size())
      fail(node_label(node) + ": camera " + std::to_string(n.camera) +
           " does not exist (the file has " + std::to_string(model_.cameras.size()) + " cameras)");
    const tinygltf::Camera& c = model_.cameras[std::size_t(n.camera)];
    if (c.type != "perspective") {
      warn(node_label(node) + ": " + c.type + " camera " + std::to_string(n.camera) +
           " skipped (hrad's cameras are perspective)");
      return;
    }
    Camera out;
    out.name = !c.name.empty() ? c.name
               : !n.name.empty() ? n.name
                                 : "camera " + std::to_string(n.camera);
    // A glTF camera looks down its local -Z with +Y up.
    const glm::dmat3 r(world);
    out.direction = glm::vec3(r * glm::dvec3(0.0, 0.0, -1.0));
    out.up = glm::vec3(r * glm::dvec3(0.0, 1.0, 0.0));
    out.yfov = float(c.perspective.yfov);
    // aspectRatio is optional (0 when absent); without it the image's own aspect applies, and
    // 1 is our stand-in.
    out.aspect = c.perspective.aspectRatio == 0.0 ? 1.0f : float(c.perspective.aspectRatio);
    builder_.add_camera(out, glm::dvec3(world[3]));  // the node's origin, in double
  }

  const GuardedFile& file_;
  const tinygltf::Model& model_;
  std::string source_;
  SceneBuilder builder_;
  AccessorReader reader_;
  MaterialMapper materials_;
  std::vector<int> parent_;
  std::map<int, MeshData> meshes_;
};

}  // namespace gltf

/// Loads a glTF 2.0 file (`.gltf` with external or data-URI buffers, or `.glb`) as a Scene named
/// after the file's stem.
///
/// What becomes of what:
/// - **Nodes** of the default scene (else scene 0; in a file without scenes, every root node),
///   their matrix or TRS composed down the tree in double precision. Positions are taken to world
///   space in double, and rounded to float only from the scene's origin (Scene::origin(), near
///   the middle of a scene far from the file's origin; SceneBuilder); under a mirroring transform
///   (negative determinant) the winding is reversed back, so a face keeps the physical side it
///   faces.
/// - **Each node × mesh** is one Surface named "NODE:MESH" (unnamed ones "node3", "mesh2") with
///   all the mesh's TRIANGLES primitives, indexed (unsigned byte/short/int) or not, each face with
///   its primitive's material.
/// - **TEXCOORD_1** on every primitive of a mesh: Surface::uv1, per vertex. On only some of them:
///   dropped for that mesh, with a warning (lightmap coordinates must cover the whole surface).
/// - **Materials**: ρ = baseColorFactor.rgb × mean(baseColorTexture) × (1 − metallic), with
///   metallic = metallicFactor × mean(metallicRoughnessTexture.b) (glTF's c_diff; the texture is
///   linear, and metallicFactor defaults to 1 as in glTF); L_e = emissiveFactor ×
///   mean(emissiveTexture) × KHR_materials_emissive_strength.emissiveStrength (default 1); colour
///   textures are sRGB-decoded per texel before the mean; doubleSided is carried.
/// - **No material**: one "glTF default material" shared by all such primitives: ρ = 1, no
///   emission, one-sided.
/// - **Perspective cameras** on nodes: at the node's origin (from the scene's origin, as the
///   faces), looking down its -Z with +Y up; yfov; aspectRatio, 1 when absent.
///
/// Ignored, with a warning: orthographic cameras, skins, morph targets, alphaMode, extensions the
/// file uses but does not require. Texture means are plain means over the texels (not weighted by
/// how the UVs cover the image); metallic and colour means are taken separately.
///
/// Throws InputError (source: the path) for a missing, unreadable or empty file, an extension other
/// than .gltf/.glb, a malformed GLB header (magic, version, truncation), a uri that names anything
/// but a regular file (a directory, device or FIFO is never opened), whatever tinygltf refuses,
/// an extension in extensionsRequired other than KHR_materials_emissive_strength (these checks are
/// gltf_guard.hpp's), a node hierarchy that is not a forest, primitives of another mode than
/// TRIANGLES, accessors of the wrong type or that read outside their bufferView or buffer
/// (gltf_accessor.hpp), an index past its vertex count, non-finite positions, a texture image
/// that did not decode, metallic outside [0, 1], and everything SceneBuilder refuses (ρ outside
/// [0, 1], negative emission, bad cameras, an empty scene). Each message names the element: mesh
/// and primitive, accessor, material, node, image.
///
/// Warnings (what was ignored, and the builder's: degenerate faces dropped and such) are in the
/// Scene's report().warnings, one line each, starting with the path.
/// Thread-safe for different calls (no shared state).
inline Scene load_gltf(const std::filesystem::path& path) {
  return gltf::with_printable_errors([&] {
    const gltf::GuardedFile file(path);
    return *gltf::Loader(file).run({});
  });
}

/// As load_gltf(path), telling `progress` how far it is (SolveProgress::phase and done): "read"
/// (done 0 before the file is parsed, 1 after: tinygltf reads it in one call), then SceneBuilder's
/// "faces" and "overlaps" (SceneBuilder::build). Returns nothing when progress returned false.
/// A heightfield of 10⁶ triangles takes 1.4 s: 0.1 s reading, 0.7 s the faces, 0.6 s the overlaps.
inline std::optional<Scene> load_gltf(const std::filesystem::path& path,
                                      const ProgressCallback& progress) {
  auto report = [&](double done) {
    if (!progress) return true;
    SolveProgress p;
    p.phase = "read";
    p.done = done;
    return progress(p);
  };
  return gltf::with_printable_errors([&]() -> std::optional<Scene> {
    if (!report(0.0)) return std::nullopt;
    const gltf::GuardedFile file(path);
    if (!report(1.0)) return std::nullopt;
    return gltf::Loader(file).run(progress);
  });
}

}  // namespace hrad
