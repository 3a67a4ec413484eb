// Exporting a solved scene as glTF 2.0 (docs/design.md, "outputs: vertex colours"): the leaves of the
// patch forest become the exported triangles, each vertex carrying the reconstructed radiosity as
// COLOR_0, under KHR_materials_unlit materials so that a viewer shows the baked light as it is.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "hrad/core/bounds.hpp"
#include "hrad/core/color.hpp"
#include "hrad/core/error.hpp"
#include "hrad/core/polygon.hpp"
#include "hrad/core/version.hpp"
#include "hrad/core/patch_forest.hpp"
#include "hrad/io/output_file.hpp"
#include "hrad/openmesh/scene.hpp"

namespace hrad {

/// What export_gltf() writes.
///
/// | field    | type                  | default | meaning                                        |
/// |----------|-----------------------|---------|------------------------------------------------|
/// | exposure | std::optional<float>  | (auto)  | COLOR_0 = exposure · B/π, clamped; absent: auto |
/// | normals  | bool                  | true    | a NORMAL per vertex (the face's normal)         |
struct GltfExportOptions {
  std::optional<float> exposure;
  bool normals = true;
  /// Told the share done (after each slice of at least 65 536 faces, up to 0.8, then 0.9 when
  /// the file's bytes are made, before they are written); returning false stops the export
  /// before it writes anything (GltfExportReport::cancelled). 10⁵ faces take 0.23 s.
  std::function<bool(double)> progress;
};

/// What export_gltf() wrote.
struct GltfExportReport {
  float exposure = 1.0f;
  std::size_t vertices = 0;
  std::size_t triangles = 0;
  std::size_t bytes = 0;  ///< the file's size
  bool cancelled = false;  ///< GltfExportOptions::progress said to stop: nothing was written
};

namespace detail {

// The part of a leaf of a merged root that lies on face f (convex, in the leaf's plane): the
// leaf clipped by the inner half-plane of each of f's edges (Sutherland & Hodgman 1974), in double.
inline std::vector<glm::vec3> clip_to_face(std::span<const glm::vec3> leaf, const InputFace& f) {
  std::vector<glm::dvec3> poly(leaf.begin(), leaf.end()), next;
  const glm::dvec3 n(f.normal);
  for (std::uint32_t e = 0; e < f.vertex_count && !poly.empty(); ++e) {
    const glm::dvec3 a(f.vertex[e]), b(f.vertex[(e + 1) % f.vertex_count]);
    const glm::dvec3 inward = glm::cross(n, b - a);  // points into f
    auto side = [&](const glm::dvec3& p) { return glm::dot(inward, p - a); };
    next.clear();
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const glm::dvec3 &p = poly[i], &q = poly[(i + 1) % poly.size()];
      const double sp = side(p), sq = side(q);
      if (sp >= 0.0) next.push_back(p);
      if ((sp > 0.0 && sq < 0.0) || (sp < 0.0 && sq > 0.0)) next.push_back(p + (q - p) * (sp / (sp - sq)));
    }
    poly.swap(next);
  }
  return {poly.begin(), poly.end()};
}

inline std::string base64_encode(std::span<const unsigned char> in) {
  static constexpr char table[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const std::uint32_t v = (std::uint32_t(in[i]) << 16) | (std::uint32_t(in[i + 1]) << 8) | in[i + 2];
    for (int s = 18; s >= 0; s -= 6) out += table[(v >> s) & 63u];
  }
  if (i < in.size()) {
    std::uint32_t v = std::uint32_t(in[i]) << 16;
    if (i + 1 < in.size()) v |= std::uint32_t(in[i + 1]) << 8;
    out += table[(v >> 18) & 63u];
    out += table[(v >> 12) & 63u];
    out += i + 1 < in.size() ? table[(v >> 6) & 63u] : '=';
    out += '=';
  }
  return out;
}

/// One primitive being built: deduplicated vertices (a corner shared by neighbouring leaves, with
/// the same value, is written once) and triangle indices.
struct ExportPrimitive {
  /// A vertex's bits: position, normal, radiance, lightmap coordinates.
  using Key = std::array<std::uint32_t, 11>;
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = 0x9e3779b97f4a7c15ull;
      for (const std::uint32_t x : k) h = (h ^ x) * 0x100000001b3ull;
      return std::size_t(h ^ (h >> 29));
    }
  };

  std::uint32_t material = 0;
  std::vector<glm::vec3> positions, normals, colors, radiance;
  std::vector<glm::vec2> uv1;
  std::vector<std::uint32_t> indices;
  std::unordered_map<Key, std::uint32_t, KeyHash> index_of;

  /// A vertex at p with normal n, radiance l (B/π) and display colour c.
  std::uint32_t vertex(const glm::vec3& p, const glm::vec3& n, const glm::vec3& l,
                       const glm::vec3& c, const std::optional<glm::vec2>& uv) {
    const float v[11] = {p.x, p.y, p.z, n.x, n.y, n.z, l.x, l.y, l.z, uv ? uv->x : 0.0f,
                         uv ? uv->y : 0.0f};
    Key key;
    for (int i = 0; i < 11; ++i) key[std::size_t(i)] = std::bit_cast<std::uint32_t>(v[i]);
    const auto [it, added] = index_of.try_emplace(key, std::uint32_t(positions.size()));
    if (added) {
      positions.push_back(p);
      normals.push_back(n);
      colors.push_back(c);
      radiance.push_back(l);
      if (uv) uv1.push_back(*uv);
    }
    return it->second;
  }
};

/// The binary buffer and its views and accessors, as glTF JSON.
class ExportBuffer {
 public:
  explicit ExportBuffer(nlohmann::json& doc) : doc_(doc) {
    doc_["bufferViews"] = nlohmann::json::array();
    doc_["accessors"] = nlohmann::json::array();
  }

  /// A float VEC2/VEC3 accessor over `data` (tightly packed), with its min and max (which glTF
  /// requires for POSITION, and the validator checks against the data).
  template <class Vec>
  int floats(const std::vector<Vec>& data, bool bounds) {
    constexpr int n = Vec::length();
    const int view = add_view(data.data(), data.size() * sizeof(Vec), 34962);  // ARRAY_BUFFER
    nlohmann::json a = {{"bufferView", view},
                        {"componentType", 5126},
                        {"count", data.size()},
                        {"type", n == 2 ? "VEC2" : "VEC3"}};
    if (bounds && !data.empty()) {
      Vec lo = data[0], hi = data[0];
      for (const Vec& v : data) {
        lo = glm::min(lo, v);
        hi = glm::max(hi, v);
      }
      a["min"] = nlohmann::json::array();
      a["max"] = nlohmann::json::array();
      for (int k = 0; k < n; ++k) {
        a["min"].push_back(lo[k]);
        a["max"].push_back(hi[k]);
      }
    }
    doc_["accessors"].push_back(a);
    return int(doc_["accessors"].size()) - 1;
  }

  int indices(const std::vector<std::uint32_t>& data) {
    const int view = add_view(data.data(), data.size() * 4, 34963);  // ELEMENT_ARRAY_BUFFER
    doc_["accessors"].push_back({{"bufferView", view},
                                 {"componentType", 5125},
                                 {"count", data.size()},
                                 {"type", "SCALAR"}});
    return int(doc_["accessors"].size()) - 1;
  }

  std::vector<unsigned char>& bytes() { return bytes_; }

 private:
  int add_view(const void* data, std::size_t size, int target) {
    const std::size_t offset = bytes_.size();  // always a multiple of 4: every element is
    bytes_.resize(offset + size);
    if (size > 0) std::memcpy(bytes_.data() + offset, data, size);
    doc_["bufferViews"].push_back(
        {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}, {"target", target}});
    return int(doc_["bufferViews"].size()) - 1;
  }

  nlohmann::json& doc_;
  std::vector<unsigned char> bytes_;
};

}  // namespace detail

/// The automatic export exposure: 1 / (the area-weighted 0.99 quantile of the luminance of B/π
/// over the leaves that do not emit), so that the brightest lit surfaces show near white in a
/// viewer that displays COLOR_0 unchanged; 1 when nothing is lit.
template <class Traits>
float auto_export_exposure(const PatchForest<Traits>& forest) {
  using CT = ColorTraits<typename Traits::Color>;
  std::vector<std::pair<double, double>> lum;  // (luminance, area)
  double total = 0.0;
  forest.for_each_leaf([&](std::uint32_t i) {
    if (CT::max_channel(forest.root_of(i).emission) > 0.0f) return;
    const double l = luminance(glm::dvec3(CT::to_rgb(forest.radiosity()[i]))) / std::numbers::pi;
    lum.emplace_back(l, forest.node(i).area);
    total += forest.node(i).area;
  });
  std::sort(lum.begin(), lum.end());
  double acc = 0.0;
  for (const auto& [l, a] : lum) {
    acc += a;
    if (acc >= 0.99 * total)
      return l > 0.0 && std::isfinite(l) ? float(std::min(1.0 / l, 1e30)) : 1.0f;
  }
  return 1.0f;
}

/// Writes the solved `scene` to `path` as glTF 2.0: `.glb` (binary, one BIN chunk) or `.gltf`
/// (JSON with the buffer as a base64 data URI, one self-contained file).
///
/// What the file holds:
/// - one node and mesh per Surface of the scene, named as the surface, the node translated by the
///   scene's origin (Scene::origin(); none when it is 0) so that the file's coordinates are the
///   input's: the positions stay float from the origin, the translation is JSON's double; one
///   primitive per material used on it;
/// - the leaves of `forest` as the triangles (a quad leaf as two, along its 0-2 diagonal); the
///   back side of a double-sided face as its own triangles, wound about the back's normal;
/// - per vertex: POSITION, NORMAL (the face's, unless options.normals is false), the radiance
///   value(leaf, k)/π in W/(m²·sr) as the application-specific float VEC3 attribute `_RADIANCE`
///   (HDR, linear, never clamped), COLOR_0 = clamp(exposure · radiance, 0, 1) as float VEC3 for
///   display (glTF 2.0 §3.7.2.1 and the Khronos validator require COLOR_0 in [0, 1], so the HDR
///   values cannot live there), and TEXCOORD_1 (interpolated at the leaf corners) where the
///   surface has lightmap coordinates, repeated as TEXCOORD_0 (glTF numbers the sets from 0; the
///   input's own TEXCOORD_0 is not kept); vertices shared by neighbouring leaves with equal values
///   are written once;
/// - one material per scene material, baseColorFactor white and KHR_materials_unlit (so a viewer
///   shows COLOR_0 as it is), named as the scene's, with its reflectance and emitted radiance in
///   extras (`hrad_reflectance`, `hrad_emitted_radiance`);
/// - the scene's cameras as perspective camera nodes, in the input's coordinates as the meshes;
/// - in asset.extras: `hrad_exposure` (the exposure used) and `hrad_color_0` (what COLOR_0 holds).
///
/// `value(leaf, k)` is the radiosity at corner k of leaf node `leaf`: VertexRadiosity::corner for
/// smooth shading, the leaf's B for constant. `forest` must have been built from scene.faces().
/// Written by write_output (atomic for a file, through for a pipe or device). Throws hrad::Error naming `path` when its extension is neither .gltf nor
/// .glb, when the file cannot be written, or when the mesh is beyond what glTF indexes (2³² vertices).
template <class Traits, class CornerValue>
GltfExportReport export_gltf(const Scene& scene, const PatchForest<Traits>& forest,
                             const CornerValue& value, const std::filesystem::path& path,
                             const GltfExportOptions& options = {}) {
  using Color = typename Traits::Color;
  using CT = ColorTraits<Color>;
  const std::string ext = path.extension().string();
  if (ext != ".glb" && ext != ".gltf")
    throw Error(path.string() + ": cannot export: the file must end in .gltf or .glb");
  const bool binary = ext == ".glb";
  const std::span<const InputFace> faces = scene.faces();
  HRAD_CHECK_MSG(forest.roots().empty() || forest.roots().back().face < faces.size(),
                 "export_gltf: the forest was not built from this scene's faces");

  GltfExportReport report;
  report.exposure = options.exposure ? *options.exposure : auto_export_exposure(forest);
  HRAD_CHECK_MSG(std::isfinite(report.exposure) && report.exposure > 0.0f,
                 "the export exposure must be positive and finite, not " << report.exposure);
  const float inv_pi = 1.0f / std::numbers::pi_v<float>;

  // Leaves by root, in depth-first order.
  std::vector<std::vector<std::uint32_t>> leaves(forest.roots().size());
  forest.for_each_leaf([&](std::uint32_t i) { leaves[forest.node(i).root].push_back(i); });
  // A root merged from coplanar faces (core/coplanar_merge.hpp) covers several: each face is
  // exported with its own part of the root's leaves, so that it keeps its mesh, its material and
  // its lightmap coordinates. A root of one face is exported leaf by leaf as it is.
  std::vector<std::uint32_t> faces_of_root(forest.roots().size(), 0);
  auto roots_of_face = [&](std::uint32_t f) {
    const std::uint32_t front = forest.root_of_face(FaceIndex(f), false).value(),
                        back = forest.root_of_face(FaceIndex(f), true).value();
    return std::pair{front, back};
  };
  for (std::uint32_t f = 0; f < faces.size(); ++f) {
    const auto [front, back] = roots_of_face(f);
    ++faces_of_root[front];
    if (back != front) ++faces_of_root[back];
  }

  const glm::dvec3 origin = scene.origin();
  nlohmann::json doc;
  doc["asset"] = {{"version", "2.0"},
                  {"generator", std::string("hrad ") + version_string},
                  {"extras",
                   {{"hrad_exposure", report.exposure},
                    {"hrad_radiance", "_RADIANCE: B / pi, the radiance in W/(m^2 sr) of the "
                                      "solved radiosity B (W/m^2), linear, not clamped"},
                    {"hrad_color_0", "COLOR_0: clamp(hrad_exposure * _RADIANCE, 0, 1), for "
                                     "display (glTF requires COLOR_0 in [0, 1])"}}}};
  doc["extensionsUsed"] = {"KHR_materials_unlit"};
  doc["materials"] = nlohmann::json::array();
  for (const Material& m : scene.materials()) {
    const glm::vec3 rho = m.reflectance, le = m.emission() / std::numbers::pi_v<float>;
    nlohmann::json mj = {{"pbrMetallicRoughness",
                          {{"baseColorFactor", {1.0, 1.0, 1.0, 1.0}},
                           {"metallicFactor", 0.0},
                           {"roughnessFactor", 1.0}}},
                         {"extensions", {{"KHR_materials_unlit", nlohmann::json::object()}}},
                         {"extras",
                          {{"hrad_reflectance", {rho.x, rho.y, rho.z}},
                           {"hrad_emitted_radiance", {le.x, le.y, le.z}}}}};
    if (!m.name.empty()) mj["name"] = m.name;
    doc["materials"].push_back(mj);
  }
  detail::ExportBuffer buffer(doc);
  doc["meshes"] = nlohmann::json::array();
  doc["nodes"] = nlohmann::json::array();
  nlohmann::json scene_nodes = nlohmann::json::array();

  std::size_t face_index = 0;  // scene.faces() is in surface order, then mesh face order
  const std::size_t slice = std::max<std::size_t>(65536, (faces.size() + 63) / 64);
  std::size_t next_report = slice;
  auto stop = [&](double share) {
    report.cancelled = options.progress && !options.progress(share);
    return report.cancelled;
  };
  for (std::uint32_t si = 0; si < scene.surfaces().size(); ++si) {
    const Surface& s = scene.surfaces()[si];
    std::vector<detail::ExportPrimitive> prims;
    auto prim_of = [&](std::uint32_t material) -> detail::ExportPrimitive& {
      for (auto& p : prims)
        if (p.material == material) return p;
      prims.emplace_back().material = material;
      return prims.back();
    };
    for (; face_index < faces.size() && faces[face_index].surface == si; ++face_index) {
      if (face_index == next_report) {
        next_report += slice;
        if (stop(0.8 * double(face_index) / double(faces.size()))) return report;
      }
      const InputFace& f = faces[face_index];
      const std::array<glm::vec2, 4> uv = scene.uv1_of(f);  // the face's lightmap coordinates
      const auto [front_root, back_root] = roots_of_face(std::uint32_t(face_index));
      const std::uint32_t sides = back_root == front_root ? 1 : 2;
      for (std::uint32_t side = 0; side < sides; ++side) {
        const std::uint32_t r = side == 0 ? front_root : back_root;
        const glm::vec3 n = forest.roots()[r].normal;
        detail::ExportPrimitive& prim = prim_of(f.material);
        // One polygon of the export: its corners, their values, lightmap coordinates from the
        // face's corners.
        auto emit = [&](std::span<const glm::vec3> corner, auto&& value_at) {
          // glTF indices are 32-bit and 2³² − 1 is reserved (glTF 2.0 §3.7.2.1).
          if (prim.positions.size() + corner.size() >= std::numeric_limits<std::uint32_t>::max())
            throw Error(path.string() + ": cannot export: surface '" + s.name +
                        "' has more vertices than glTF's 32-bit indices reach");
          std::array<std::uint32_t, 8> idx{};
          for (std::uint32_t k = 0; k < corner.size(); ++k) {
            std::optional<glm::vec2> t;
            if (s.has_uv1) {
              // Weights over the face's own corners (a merged root's are the union's).
              const std::array<double, 4> w = corner_weights(f.vertices(), corner[k]);
              glm::dvec2 sum(0.0);
              for (std::uint32_t c = 0; c < f.vertex_count; ++c) sum += w[c] * glm::dvec2(uv[c]);
              t = glm::vec2(sum);
            }
            const glm::vec3 l = value_at(k);
            const glm::vec3 c = glm::clamp(l * report.exposure, 0.0f, 1.0f);
            idx[k] = prim.vertex(corner[k], n, l, c, t);
          }
          for (std::uint32_t k = 1; k + 1 < corner.size(); ++k)
            prim.indices.insert(prim.indices.end(), {idx[0], idx[k], idx[k + 1]});
        };
        auto leaf_value = [&](std::uint32_t leaf, std::uint32_t k) {
          return CT::to_rgb(Color(value(leaf, k))) * inv_pi;
        };
        if (faces_of_root[r] == 1) {
          for (const std::uint32_t leaf : leaves[r]) {
            const PatchNode& node = forest.node(leaf);
            emit(node.polygon(), [&](std::uint32_t k) { return leaf_value(leaf, k); });
          }
          continue;
        }
        // A merged root: the leaves over this face (down the quadtree by bounding boxes), each
        // clipped to the face, its values interpolated over the leaf's corners.
        Bounds fb;
        for (const glm::vec3& p : f.vertices()) fb.extend(p);
        const float slack = 1e-6f * fb.diagonal();
        auto overlaps = [&](const PatchNode& node) {
          Bounds nb;
          for (const glm::vec3& p : node.polygon()) nb.extend(p);
          return glm::all(glm::lessThanEqual(nb.lo, fb.hi + slack)) &&
                 glm::all(glm::lessThanEqual(fb.lo - slack, nb.hi));
        };
        std::vector<std::uint32_t> stack = {PatchForest<Traits>::root_node(RootIndex(r))};
        while (!stack.empty()) {
          const std::uint32_t i = stack.back();
          stack.pop_back();
          const PatchNode& node = forest.node(i);
          if (!overlaps(node)) continue;
          if (!node.is_leaf()) {
            for (std::uint32_t k = 4; k-- > 0;) stack.push_back(node.first_child + k);
            continue;
          }
          const std::vector<glm::vec3> piece = detail::clip_to_face(node.polygon(), f);
          if (piece.size() < 3 || !(polygon_area(std::span<const glm::vec3>(piece)) >
                                    1e-9 * double(f.area)))
            continue;
          emit(piece, [&](std::uint32_t k) {
            const std::array<double, 4> w = corner_weights(node.polygon(), piece[k]);
            glm::dvec3 sum(0.0);
            for (std::uint32_t c = 0; c < node.count; ++c)
              sum += w[c] * glm::dvec3(leaf_value(i, c));
            return glm::vec3(sum);
          });
        }
      }
    }
    if (prims.empty()) continue;
    nlohmann::json mesh = {{"name", s.name}, {"primitives", nlohmann::json::array()}};
    for (const detail::ExportPrimitive& p : prims) {
      nlohmann::json attributes = {{"POSITION", buffer.floats(p.positions, true)},
                                   {"COLOR_0", buffer.floats(p.colors, false)},
                                   {"_RADIANCE", buffer.floats(p.radiance, false)}};
      if (options.normals) attributes["NORMAL"] = buffer.floats(p.normals, false);
      if (!p.uv1.empty()) {
        // glTF numbers texture coordinate sets from 0 without gaps (the validator checks it), so
        // the lightmap coordinates are set 0 as well as set 1: one accessor, two names.
        const int uv = buffer.floats(p.uv1, false);
        attributes["TEXCOORD_0"] = uv;
        attributes["TEXCOORD_1"] = uv;
      }
      mesh["primitives"].push_back({{"attributes", attributes},
                                    {"indices", buffer.indices(p.indices)},
                                    {"material", p.material},
                                    {"mode", 4}});
      report.vertices += p.positions.size();
      report.triangles += p.indices.size() / 3;
    }
    doc["meshes"].push_back(mesh);
    scene_nodes.push_back(doc["nodes"].size());
    nlohmann::json node = {{"name", s.name}, {"mesh", doc["meshes"].size() - 1}};
    // The positions are float from the scene's origin; the node puts them back where the input
    // had them, in JSON's double (added to the floats, the detail would be rounded away).
    if (origin != glm::dvec3(0.0)) node["translation"] = {origin.x, origin.y, origin.z};
    doc["nodes"].push_back(node);
  }

  // Cameras: glTF's camera looks down its local −Z with +Y up.
  // (doc["cameras"] becomes an array at its first camera: glTF allows no empty one.)
  for (const Camera& c : scene.cameras()) {
    const glm::vec3 z = -glm::normalize(c.direction);
    glm::vec3 x = glm::cross(c.up, z);
    if (!(glm::length(x) > 1e-6f))  // up along the direction: any perpendicular will do
      x = glm::cross(std::abs(z.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0), z);
    x = glm::normalize(x);
    const glm::vec3 y = glm::cross(z, x);
    const glm::quat q = glm::normalize(glm::quat_cast(glm::mat3(x, y, z)));
    if (!std::isfinite(q.x) || !std::isfinite(q.w) || !std::isfinite(c.position.x) ||
        !std::isfinite(c.position.y) || !std::isfinite(c.position.z))
      continue;  // a camera that cannot be written is left out
    nlohmann::json cam = {{"type", "perspective"},
                          {"perspective",
                           {{"yfov", c.yfov},
                            {"znear", std::max(1e-6f, 1e-4f * scene.size())},
                            {"aspectRatio", c.aspect}}}};
    if (!c.name.empty()) cam["name"] = c.name;
    doc["cameras"].push_back(cam);
    nlohmann::json node = {{"camera", doc["cameras"].size() - 1},
                           {"rotation", {q.x, q.y, q.z, q.w}}};
    if (origin == glm::dvec3(0.0)) {
      node["translation"] = {c.position.x, c.position.y, c.position.z};
    } else {
      const glm::dvec3 t = origin + glm::dvec3(c.position);
      node["translation"] = {t.x, t.y, t.z};
    }
    if (!c.name.empty()) node["name"] = c.name;
    scene_nodes.push_back(doc["nodes"].size());
    doc["nodes"].push_back(node);
  }
  doc["scenes"] = {{{"name", scene.name()}, {"nodes", scene_nodes}}};
  doc["scene"] = 0;

  std::vector<unsigned char>& bin = buffer.bytes();
  nlohmann::json buf = {{"byteLength", bin.size()}};
  if (!binary)
    buf["uri"] = "data:application/octet-stream;base64," + detail::base64_encode(bin);
  // json::array: `= {buf}` is a copy of buf, not an array, for a compiler that applies CWG 2137
  // (clang), and the file then had no buffers.
  doc["buffers"] = nlohmann::json::array({buf});

  // Names that are not UTF-8 are written with U+FFFD in place of their bad bytes.
  std::string text = doc.dump(binary ? -1 : 1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (stop(0.9)) return report;
  if (binary) {
    // glTF 2.0 §4.4: a 12-byte header, then the JSON chunk padded with spaces and the BIN chunk
    // padded with zeros, each to a multiple of 4 bytes.
    while (text.size() % 4 != 0) text += ' ';
    while (bin.size() % 4 != 0) bin.push_back(0);
    const std::uint64_t total = 12 + 8 + text.size() + 8 + bin.size();
    if (total > std::numeric_limits<std::uint32_t>::max())
      throw Error(path.string() + ": cannot export: " + std::to_string(total) +
                  " bytes is more than a .glb can hold (4 GiB); write a .gltf instead");
    auto u32 = [](std::string& out, std::uint32_t v) {
      for (int b = 0; b < 4; ++b) out += char((v >> (8 * b)) & 0xffu);
    };
    std::string head;
    u32(head, 0x46546C67u);  // "glTF"
    u32(head, 2);
    u32(head, std::uint32_t(total));
    u32(head, std::uint32_t(text.size()));
    u32(head, 0x4E4F534Au);  // "JSON"
    std::string bin_head;
    u32(bin_head, std::uint32_t(bin.size()));
    u32(bin_head, 0x004E4942u);  // "BIN\0"
    write_output(
        path,
        [&](std::ostream& out) {
          out << head << text << bin_head;
          out.write(reinterpret_cast<const char*>(bin.data()), std::streamsize(bin.size()));
        },
        std::ios::binary);
    report.bytes = std::size_t(total);
  } else {
    text += '\n';
    write_output(path, [&](std::ostream& out) { out << text; });
    report.bytes = text.size();
  }
  return report;
}

}  // namespace hrad
