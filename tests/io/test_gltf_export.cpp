// export_gltf (io/gltf_export.hpp): a round trip through tinygltf's own reader and through
// hrad::load_gltf. On a forest with quadtrees of different depths whose leaves carry a linear
// radiosity field, the smooth reconstruction is exact, so every exported vertex must carry the
// field's radiance at its position (float precision); the geometry must be the leaves (same
// triangle count and area), TEXCOORD_1 the face's map interpolated at the vertex, COLOR_0 the
// exposed radiance clamped to [0, 1], and a failed export must leave an existing file untouched.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <tiny_gltf.h>

#include "hrad/core/patch_forest.hpp"
#include "hrad/io/gltf.hpp"
#include "hrad/io/gltf_export.hpp"
#include "hrad/openmesh/scene_builder.hpp"
#include "hrad/reconstruction/vertex_radiosity.hpp"

namespace fs = std::filesystem;

namespace {

fs::path export_dir() {
  const fs::path d = fs::path(HRAD_TEST_OUTPUT_DIR) / "gltf_export";
  std::error_code ec;
  fs::create_directories(d, ec);
  return d;
}

// The field the leaves carry (W/m²): linear over the floor plane y = 0 and over the panel.
glm::dvec3 field(const glm::vec3& p) {
  return {1.0 + 2.0 * p.x + 3.0 * p.z, 2.0 + p.x + 0.5 * p.y, 5.0 + 4.0 * p.z};
}

// A 2 × 2 m floor (two quads and two triangles, one-sided, lightmap coordinates u = x/2, v = z/2)
// and a double-sided panel standing on it, with a camera.
hrad::Scene make_scene() {
  hrad::SceneBuilder b("export test");
  const std::uint32_t floor = b.add_material({"floor", glm::vec3(0.5f), glm::vec3(0.0f), false});
  const std::uint32_t panel = b.add_material({"panel", glm::vec3(0.3f), glm::vec3(0.0f), true});
  const std::vector<glm::vec3> fp = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 0, 1}, {1, 0, 1},
                                     {2, 0, 1}, {0, 0, 2}, {1, 0, 2}, {2, 0, 2}};
  std::vector<glm::vec2> uv;
  for (const glm::vec3& p : fp) uv.push_back({p.x / 2.0f, p.z / 2.0f});
  // Counter-clockwise about +y seen from above: (x, z) order 0 → 3 → 4 → 1.
  const std::vector<std::uint32_t> fi = {0, 3, 4, 1, 1, 4, 5, 2, 3, 6, 7, 3, 7, 4, 4, 7, 8, 5};
  const std::vector<std::uint32_t> sizes = {4, 4, 3, 3, 4};
  const std::vector<std::uint32_t> mat = {floor};
  b.add_mesh({"floor", fp, fi, sizes, mat, uv});
  const std::vector<glm::vec3> pp = {{0.5f, 0, 1.5f}, {1.5f, 0, 1.5f}, {1.5f, 1, 1.5f},
                                     {0.5f, 1, 1.5f}};
  const std::vector<std::uint32_t> pi = {0, 1, 2, 3}, four = {4}, pm = {panel};
  b.add_mesh({"panel", pp, pi, four, pm, {}});
  hrad::Camera cam;
  cam.name = "view";
  cam.position = {1, 1, 4};
  cam.direction = glm::normalize(glm::vec3(0, -0.3f, -1));
  cam.up = glm::normalize(glm::cross(glm::cross(cam.direction, glm::vec3(0, 1, 0)), cam.direction));
  b.add_camera(cam);
  return std::move(b).build("export test");
}

// Quadtrees of different depths: root 0 to depth 2, one child of root 1 to depth 2, the triangle
// root 2 once, the rest whole; every node's B is the field at its centroid.
void refine(hrad::PatchForest<>& f) {
  auto split_all = [&](std::uint32_t node, int depth, auto&& self) -> void {
    if (depth == 0) return;
    const std::uint32_t c = f.subdivide(node);
    for (std::uint32_t k = 0; k < 4; ++k) self(c + k, depth - 1, self);
  };
  split_all(0, 2, split_all);
  split_all(f.subdivide(1) + 2, 1, split_all);
  f.subdivide(2);
  for (std::uint32_t i = 0; i < f.nodes().size(); ++i)
    f.radiosity()[i] = glm::vec3(field(f.node(i).centre));
}

template <class T>
std::vector<T> read_accessor(const tinygltf::Model& m, int index) {
  const tinygltf::Accessor& a = m.accessors[std::size_t(index)];
  const tinygltf::BufferView& v = m.bufferViews[std::size_t(a.bufferView)];
  const auto& data = m.buffers[std::size_t(v.buffer)].data;
  std::vector<T> out(a.count);
  const std::size_t stride = v.byteStride ? v.byteStride : sizeof(T);
  for (std::size_t i = 0; i < a.count; ++i)
    std::memcpy(&out[i], data.data() + v.byteOffset + a.byteOffset + i * stride, sizeof(T));
  return out;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST_CASE("A glTF export round-trips: the leaves, their radiance, lightmap coordinates, cameras",
          "[io][export]") {
  const hrad::Scene scene = make_scene();
  hrad::PatchForest<> forest(scene.faces(), scene.materials());
  refine(forest);
  const hrad::VertexRadiosity<> smooth(forest, scene.faces());
  std::size_t leaf_triangles = 0;
  double leaf_area = 0.0;
  forest.for_each_leaf([&](std::uint32_t i) {
    leaf_triangles += forest.node(i).count - 2u;
    leaf_area += forest.node(i).area;
  });

  for (const char* name : {"roundtrip.glb", "roundtrip.gltf"}) {
    const fs::path path = export_dir() / name;
    const float exposure = 0.25f;
    hrad::GltfExportOptions eo;
    eo.exposure = exposure;
    const hrad::GltfExportReport report = hrad::export_gltf(
        scene, forest, [&](std::uint32_t l, std::uint32_t k) { return smooth.corner(l, k); },
        path, eo);
    INFO(name << ": " << report.triangles << " triangles, " << report.vertices << " vertices, "
              << report.bytes << " bytes");
    CHECK(report.triangles == leaf_triangles);
    CHECK(report.bytes == fs::file_size(path));

    tinygltf::TinyGLTF loader;
    tinygltf::Model m;
    std::string err, warn;
    const bool ok = path.extension() == ".glb"
                        ? loader.LoadBinaryFromFile(&m, &err, &warn, path.string())
                        : loader.LoadASCIIFromFile(&m, &err, &warn, path.string());
    INFO(err << warn);
    REQUIRE(ok);
    CHECK(m.asset.version == "2.0");
    CHECK(m.asset.extras.Get("hrad_exposure").GetNumberAsDouble() == Approx(exposure));
    REQUIRE(m.meshes.size() == 2);
    REQUIRE(m.cameras.size() == 1);
    CHECK(m.cameras[0].perspective.yfov == Approx(scene.cameras()[0].yfov));
    for (const tinygltf::Material& mat : m.materials)
      CHECK(mat.extensions.count("KHR_materials_unlit") == 1);

    std::size_t triangles = 0;
    double area = 0.0, worst_radiance = 0.0, worst_uv = 0.0, worst_color = 0.0;
    for (const tinygltf::Mesh& mesh : m.meshes)
      for (const tinygltf::Primitive& p : mesh.primitives) {
        const auto pos = read_accessor<glm::vec3>(m, p.attributes.at("POSITION"));
        const auto rad = read_accessor<glm::vec3>(m, p.attributes.at("_RADIANCE"));
        const auto col = read_accessor<glm::vec3>(m, p.attributes.at("COLOR_0"));
        const auto idx = read_accessor<std::uint32_t>(m, p.indices);
        REQUIRE(rad.size() == pos.size());
        REQUIRE(col.size() == pos.size());
        const bool floor = mesh.name.find("floor") != std::string::npos;
        CHECK(p.attributes.count("TEXCOORD_1") == (floor ? 1u : 0u));
        for (std::size_t i = 0; i < pos.size(); ++i) {
          // The floor's leaves span the plane around every corner, so the fit is exact there;
          // the panel is one leaf a side, whose corners take its own B (a single centroid fits
          // no slope).
          const glm::dvec3 want =
              field(floor ? pos[i] : glm::vec3(1.0f, 0.5f, 1.5f)) / std::numbers::pi;
          worst_radiance = std::max(
              worst_radiance, glm::length(glm::dvec3(rad[i]) - want) / glm::length(want));
          const glm::dvec3 shown = glm::clamp(want * double(exposure), 0.0, 1.0);
          worst_color = std::max(worst_color, glm::length(glm::dvec3(col[i]) - shown));
        }
        if (floor) {
          const auto uv = read_accessor<glm::vec2>(m, p.attributes.at("TEXCOORD_1"));
          for (std::size_t i = 0; i < pos.size(); ++i)
            worst_uv = std::max(worst_uv, double(glm::length(uv[i] - glm::vec2(pos[i].x / 2.0f,
                                                                                pos[i].z / 2.0f))));
        }
        for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
          REQUIRE(std::max({idx[t], idx[t + 1], idx[t + 2]}) < pos.size());
          const glm::dvec3 a(pos[idx[t]]), b(pos[idx[t + 1]]), c(pos[idx[t + 2]]);
          area += 0.5 * glm::length(glm::cross(b - a, c - a));
          ++triangles;
        }
      }
    INFO("area " << area << " against the leaves' " << leaf_area << "; worst radiance error "
                 << worst_radiance << ", COLOR_0 " << worst_color << ", TEXCOORD_1 " << worst_uv);
    CHECK(triangles == leaf_triangles);
    CHECK(area == Approx(leaf_area).epsilon(1e-6));
    CHECK(worst_radiance < 1e-5);  // the linear field, reconstructed exactly, in float
    CHECK(worst_color < 1e-6);
    CHECK(worst_uv < 1e-6);

    // hrad's own loader reads the export back as a scene of the same surfaces and area.
    const hrad::Scene back = hrad::load_gltf(path);
    CHECK(back.surfaces().size() == 2);
    CHECK(back.area() == Approx(leaf_area).epsilon(1e-6));
    CHECK(back.cameras().size() == 1);
  }
}

TEST_CASE("A glTF export of merged faces: each face its own part of the merged root's leaves",
          "[io][export]") {
  // The floor's five faces are one 2 × 2 m square: merged (core/coplanar_merge.hpp) they are one
  // root, whose leaves cross the faces' edges. Each face is exported with the leaves clipped to
  // it, so the floor's triangles add up to its area, every vertex lies on the face it was written
  // for (its lightmap coordinates are that face's: u = x/2, v = z/2), and the linear field is
  // still reconstructed exactly at every vertex, the clipped ones included.
  const hrad::Scene scene = make_scene();
  const hrad::FaceMerge merge = hrad::merge_coplanar_faces(scene.faces());
  REQUIRE(merge.merged_faces == 5);
  hrad::PatchForest<> forest(scene.faces(), scene.materials(), merge);
  REQUIRE(forest.roots().size() == 3);  // the floor, the panel's two sides
  auto split_all = [&](std::uint32_t node, int depth, auto&& self) -> void {
    if (depth <= 0) return;
    const std::uint32_t c = forest.subdivide(node);
    for (std::uint32_t k = 0; k < 4; ++k) self(c + k, depth - (k == 0 ? 1 : 2), self);
  };
  split_all(0, 3, split_all);  // leaves of two sizes; the two triangles' diagonal cuts some
  for (std::uint32_t i = 0; i < forest.nodes().size(); ++i)
    forest.radiosity()[i] = glm::vec3(field(forest.node(i).centre));
  const hrad::VertexRadiosity<> smooth(forest, scene.faces());
  const fs::path path = export_dir() / "merged.glb";
  hrad::GltfExportOptions eo;
  eo.exposure = 0.25f;
  const hrad::GltfExportReport report = hrad::export_gltf(
      scene, forest, [&](std::uint32_t l, std::uint32_t k) { return smooth.corner(l, k); }, path,
      eo);
  tinygltf::TinyGLTF loader;
  tinygltf::Model m;
  std::string err, warn;
  REQUIRE(loader.LoadBinaryFromFile(&m, &err, &warn, path.string()));
  double floor_area = 0.0, worst_radiance = 0.0, worst_uv = 0.0;
  std::size_t floor_triangles = 0;
  for (const tinygltf::Mesh& mesh : m.meshes) {
    if (mesh.name.find("floor") == std::string::npos) continue;
    for (const tinygltf::Primitive& p : mesh.primitives) {
      const auto pos = read_accessor<glm::vec3>(m, p.attributes.at("POSITION"));
      const auto rad = read_accessor<glm::vec3>(m, p.attributes.at("_RADIANCE"));
      const auto uv = read_accessor<glm::vec2>(m, p.attributes.at("TEXCOORD_1"));
      const auto idx = read_accessor<std::uint32_t>(m, p.indices);
      for (std::size_t i = 0; i < pos.size(); ++i) {
        const glm::dvec3 want = field(pos[i]) / std::numbers::pi;
        worst_radiance =
            std::max(worst_radiance, glm::length(glm::dvec3(rad[i]) - want) / glm::length(want));
        worst_uv = std::max(
            worst_uv, double(glm::length(uv[i] - glm::vec2(pos[i].x / 2.0f, pos[i].z / 2.0f))));
      }
      for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
        const glm::dvec3 a(pos[idx[t]]), b(pos[idx[t + 1]]), c(pos[idx[t + 2]]);
        const glm::dvec3 n = glm::cross(b - a, c - a);
        floor_area += 0.5 * glm::length(n);
        CHECK(n.y > 0.0);  // wound about the floor's normal
        ++floor_triangles;
      }
    }
  }
  std::size_t floor_leaves = 0;
  forest.for_each_leaf([&](std::uint32_t i) { floor_leaves += forest.node(i).root == 0; });
  INFO(report.triangles << " triangles, " << floor_triangles << " on the floor from "
                        << floor_leaves << " leaves; worst radiance error " << worst_radiance
                        << ", TEXCOORD_1 " << worst_uv);
  // Every quad leaf is two triangles, or pieces on both sides of the triangles' diagonal.
  CHECK(floor_triangles >= 2 * floor_leaves);
  CHECK(floor_area == Approx(4.0).epsilon(1e-6));
  CHECK(worst_radiance < 1e-5);
  CHECK(worst_uv < 1e-6);
}

TEST_CASE("A failed export leaves an existing file as it was", "[io][export]") {
  const hrad::Scene scene = make_scene();
  hrad::PatchForest<> forest(scene.faces(), scene.materials());
  auto flat = [&](std::uint32_t l, std::uint32_t) { return forest.radiosity()[l]; };
  const fs::path kept = export_dir() / "kept.obj";
  {
    std::ofstream(kept) << "mine";
  }
  CHECK_THROWS_WITH(hrad::export_gltf(scene, forest, flat, kept),
                    Catch::Contains("kept.obj") && Catch::Contains(".gltf or .glb"));
  CHECK(read_text(kept) == "mine");
  // A directory that does not exist: the error names the file, nothing is created.
  const fs::path missing = export_dir() / "no_such_dir" / "x.glb";
  CHECK_THROWS_WITH(hrad::export_gltf(scene, forest, flat, missing), Catch::Contains("x.glb"));
  CHECK_FALSE(fs::exists(missing.parent_path()));
  // A good export over an existing file replaces it whole, and leaves no temporary behind.
  const fs::path over = export_dir() / "over.glb";
  {
    std::ofstream(over) << "old";
  }
  hrad::export_gltf(scene, forest, flat, over);
  CHECK(read_text(over).substr(0, 4) == "glTF");
  for (const auto& e : fs::directory_iterator(export_dir()))
    CHECK(e.path().string().find(".tmp") == std::string::npos);
}

TEST_CASE("An export with progress: its shares, and a cancel writes nothing", "[io][export]") {
  const hrad::Scene scene = make_scene();
  hrad::PatchForest<> forest(scene.faces(), scene.materials());
  auto flat = [&](std::uint32_t l, std::uint32_t) { return forest.radiosity()[l]; };
  const fs::path file = export_dir() / "progress.glb";
  {
    std::ofstream(file) << "mine";
  }
  std::vector<double> shares;
  hrad::GltfExportOptions o;
  o.progress = [&](double s) {
    shares.push_back(s);
    return false;  // stop at the first report: the bytes are made, not written
  };
  const hrad::GltfExportReport stopped = hrad::export_gltf(scene, forest, flat, file, o);
  CHECK(stopped.cancelled);
  CHECK(shares == std::vector<double>{0.9});  // fewer faces than a slice: one report
  CHECK(read_text(file) == "mine");
  o.progress = [&](double s) {
    shares.push_back(s);
    return true;
  };
  const hrad::GltfExportReport done = hrad::export_gltf(scene, forest, flat, file, o);
  CHECK_FALSE(done.cancelled);
  CHECK(shares == std::vector<double>{0.9, 0.9});
  CHECK(read_text(file).substr(0, 4) == "glTF");
  CHECK(done.bytes == fs::file_size(file));
}
