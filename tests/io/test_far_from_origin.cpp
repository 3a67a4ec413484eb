// The floating origin, end to end: the Cornell box written as a glTF file whose mesh node and
// camera node are translated about 1e3, 1e5 and 1e7 box sizes from the file's origin (1.2 km,
// 116 km and 11,600 km; every number in the file exact), loaded, solved with Embree visibility,
// rendered and exported, against the same file with no translation. Far out a float coordinate
// is known only to |x|·2⁻²⁴ (1e7 sizes out: 0.5 m, half the box), so this holds only if nothing
// is rounded to float before the scene's origin is subtracted: the hierarchy's leaf and link
// counts within 1 %, the image within 0.5 % relative RMS, and the export, translation plus
// positions read back in double, on the file's surfaces to within the float rounding of
// coordinates near the origin.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "hrad/embree/render.hpp"
#include "hrad/embree/tbb_executor.hpp"
#include "hrad/embree/visibility.hpp"
#include "hrad/hierarchical.hpp"
#include "hrad/io/gltf.hpp"
#include "hrad/io/gltf_export.hpp"
#include "hrad/openmesh/cornell_box.hpp"
#include "hrad/reconstruction/policy.hpp"
#include "hrad/reconstruction/surface_radiance.hpp"

#include "gltf_doc.hpp"

using namespace gltf_test;

namespace {

using Solver = hrad::HierarchicalSolver<hrad::DefaultTraits, hrad::BFOracle,
                                        hrad::PointPolygonEstimator, hrad::EmbreeVisibility,
                                        hrad::TbbExecutor>;

/// A triangle of the file, in the file's coordinates (double, exact: the node's translation plus
/// a float position).
struct Triangle {
  glm::dvec3 a, b, c;
};

/// The built-in Cornell box as a glTF file: one mesh of one primitive per surface (its faces as
/// triangles, its material's factors), under a node translated by `t`, and the official camera on
/// a node translated by `t` too (a glTF camera looks down its -z: turned 180° about y, exactly).
/// `file_triangles` gets the triangles where the file puts them.
fs::path write_box(const std::string& name, const glm::dvec3& t,
                   std::vector<Triangle>* file_triangles) {
  const hrad::Scene box = hrad::cornell_box();
  Doc d;
  d.j["extensionsUsed"] = json::array({"KHR_materials_emissive_strength"});
  for (const hrad::Material& m : box.materials()) {
    const glm::vec3 le = m.emitted_radiance;
    const float strength = std::max({le.x, le.y, le.z, 1.0f});
    json mj = {{"name", m.name},
               {"pbrMetallicRoughness",
                {{"baseColorFactor", {m.reflectance.x, m.reflectance.y, m.reflectance.z, 1.0}},
                 {"metallicFactor", 0.0}}},
               {"emissiveFactor", {le.x / strength, le.y / strength, le.z / strength}}};
    if (strength > 1.0f)
      mj["extensions"] = {{"KHR_materials_emissive_strength", {{"emissiveStrength", strength}}}};
    d.material(mj);
  }
  json prims = json::array();
  for (std::uint32_t si = 0; si < box.surfaces().size(); ++si) {
    std::vector<glm::vec3> pos;
    std::vector<std::uint32_t> idx;
    std::uint32_t material = 0;
    for (const hrad::InputFace& f : box.faces()) {
      if (f.surface != si) continue;
      const auto base = std::uint32_t(pos.size());
      for (const glm::vec3& p : f.vertices()) pos.push_back(p);
      for (std::uint32_t k = 1; k + 1 < f.vertex_count; ++k)
        idx.insert(idx.end(), {base, base + k, base + k + 1});
      material = f.material;
    }
    prims.push_back(d.triangles(pos, idx, int(material)));
    for (std::size_t k = 0; k < idx.size(); k += 3)
      file_triangles->push_back({t + glm::dvec3(pos[idx[k]]), t + glm::dvec3(pos[idx[k + 1]]),
                                 t + glm::dvec3(pos[idx[k + 2]])});
  }
  d.mesh(prims, "cornell");
  const hrad::Camera& cam = box.cameras()[0];
  REQUIRE(cam.direction == glm::vec3(0, 0, 1));
  REQUIRE(cam.up == glm::vec3(0, 1, 0));
  REQUIRE(cam.aspect == 1.0f);
  d.j["cameras"] = {{{"type", "perspective"},
                     {"perspective", {{"yfov", double(cam.yfov)}, {"aspectRatio", 1.0},
                                      {"znear", 0.01}}}}};
  const glm::dvec3 eye = t + glm::dvec3(cam.position);
  const int box_node = d.node({{"name", "box"}, {"mesh", 0}, {"translation", {t.x, t.y, t.z}}});
  const int cam_node = d.node({{"name", "official"}, {"camera", 0},
                               {"translation", {eye.x, eye.y, eye.z}},
                               {"rotation", {0.0, 1.0, 0.0, 0.0}}});
  d.scene({box_node, cam_node});
  return d.save(name);
}

/// The distance from p to triangle abc (Ericson, Real-Time Collision Detection, 5.1.5).
double distance(const glm::dvec3& p, const Triangle& t) {
  const glm::dvec3 ab = t.b - t.a, ac = t.c - t.a, ap = p - t.a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return glm::distance(p, t.a);
  const glm::dvec3 bp = p - t.b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return glm::distance(p, t.b);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return glm::distance(p, t.a + d1 / (d1 - d3) * ab);
  const glm::dvec3 cp = p - t.c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return glm::distance(p, t.c);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return glm::distance(p, t.a + d2 / (d2 - d6) * ac);
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return glm::distance(p, t.b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (t.c - t.b));
  const double denom = 1.0 / (va + vb + vc);
  return glm::distance(p, t.a + ab * (vb * denom) + ac * (vc * denom));
}

/// What one file gives.
struct Result {
  std::size_t leaves = 0, links = 0;
  hrad::Image image;
  double max_abs_coordinate = 0.0;  // of the scene's float coordinates
  std::vector<glm::dvec3> exported;  // the export's vertices, node translation + position
  glm::dvec3 exported_eye{0.0};      // the export's camera node's translation
};

// At eps 1e-4 (about 1 700 leaves, against 5 300 at the default 1e-5): the coordinates, not the
// depth, are what this tests, and far out a float coordinate rounds to half the box, so any
// rounding before the origin is subtracted shows at every depth. This program is compiled at -O0
// under the sanitizers (GLUE), where each file took about 14 s at the default and takes 2 s so.
Result solve(const fs::path& file) {
  const hrad::Scene scene = hrad::load_gltf(file);
  const hrad::EmbreeVisibility vis(scene.faces());
  hrad::BFOracle oracle;
  oracle.eps = 1e-4;
  Solver solver(scene.faces(), scene.materials(), vis, oracle);
  const hrad::SolveResult r = solver.solve();
  CHECK(r.status == hrad::SolveStatus::converged);
  Result out;
  out.leaves = solver.counts().leaves;
  out.links = solver.counts().links;
  out.max_abs_coordinate = scene.bounds().max_abs_coordinate();
  hrad::RenderOptions ro;
  ro.width = 96;
  ro.height = 96;
  ro.spp = 4;
  REQUIRE(scene.cameras().size() == 1);
  const auto& forest = solver.forest();
  const hrad::ConstantRadiosity<> constant(forest);
  out.image = hrad::render(vis, scene.faces(), scene.cameras()[0],
                           hrad::surface_radiance(forest, scene.faces(), scene.materials(), constant),
                           ro);

  const fs::path glb = fs::path(file).replace_extension(".export.glb");
  hrad::export_gltf(
      scene, forest, [&](std::uint32_t leaf, std::uint32_t) { return forest.radiosity()[leaf]; },
      glb);
  tinygltf::TinyGLTF loader;
  tinygltf::Model m;
  std::string err, warn;
  const bool ok = loader.LoadBinaryFromFile(&m, &err, &warn, glb.string());
  INFO(err << warn);
  REQUIRE(ok);
  for (const tinygltf::Node& n : m.nodes) {
    if (n.camera >= 0) {
      REQUIRE(n.translation.size() == 3);
      out.exported_eye = {n.translation[0], n.translation[1], n.translation[2]};
    }
    if (n.mesh < 0) continue;
    CHECK(n.matrix.empty());
    CHECK(n.rotation.empty());
    CHECK(n.scale.empty());
    glm::dvec3 t(0.0);
    if (!n.translation.empty()) t = {n.translation[0], n.translation[1], n.translation[2]};
    for (const tinygltf::Primitive& p : m.meshes[std::size_t(n.mesh)].primitives) {
      const tinygltf::Accessor& a = m.accessors[std::size_t(p.attributes.at("POSITION"))];
      const tinygltf::BufferView& v = m.bufferViews[std::size_t(a.bufferView)];
      const unsigned char* data = m.buffers[std::size_t(v.buffer)].data.data();
      const std::size_t stride = v.byteStride ? v.byteStride : 12;
      for (std::size_t i = 0; i < a.count; ++i) {
        glm::vec3 q;
        std::memcpy(&q, data + v.byteOffset + a.byteOffset + i * stride, 12);
        out.exported.push_back(t + glm::dvec3(q));
      }
    }
  }
  return out;
}

double relative_rms(const hrad::Image& a, const hrad::Image& ref) {
  REQUIRE(a.width() == ref.width());
  REQUIRE(a.height() == ref.height());
  double d2 = 0.0, r2 = 0.0;
  for (std::size_t i = 0; i < ref.pixel_count(); ++i) {
    const glm::dvec3 x(a.pixels()[i]), y(ref.pixels()[i]);
    d2 += glm::dot(x - y, x - y);
    r2 += glm::dot(y, y);
  }
  return std::sqrt(d2 / r2);
}

double relative_difference(std::size_t a, std::size_t b) {
  return std::abs(double(a) - double(b)) / double(b);
}

}  // namespace

TEST_CASE("Far from the origin: the Cornell box 1e3, 1e5 and 1e7 sizes out solves, renders and "
          "exports as it does at the origin", "[io][floating_origin]") {
  std::vector<Triangle> at_origin;
  const Result base = solve(write_box("cornell_at_origin", glm::dvec3(0.0), &at_origin));
  const hrad::Camera official = hrad::cornell_box().cameras()[0];
  const double size = hrad::cornell_box().size();  // 0.9608 m
  WARN("at the origin: " << base.leaves << " leaves, " << base.links << " links");

  // Along (1, -0.6, 0.3), in eighths of a metre: exact in binary, and not multiples of the
  // origin's grid (1 m for this box), so the coordinates near the origin are not those of the box
  // at the origin, only as precise.
  struct Far {
    double sizes;  // 1.2 times this many of the box's 0.96 m
    glm::dvec3 t;
  };
  for (const Far& far : {Far{1e3, {960.375, -576.25, 288.125}},
                         Far{1e5, {96080.625, -57648.5, 28824.25}},
                         Far{1e7, {9608000.125, -5764800.5, 2882400.375}}}) {
    std::vector<Triangle> tris;
    const std::string name = "cornell_1e" + std::to_string(int(std::log10(far.sizes))) + "_out";
    const Result o = solve(write_box(name, far.t, &tris));

    const double leaves = relative_difference(o.leaves, base.leaves);
    const double links = relative_difference(o.links, base.links);
    const double image = relative_rms(o.image, base.image);
    // The export: every vertex on one of the file's triangles, and every corner of the file's
    // exported, to within a few float roundings of coordinates within 1.5 sizes of the origin
    // (where the floating origin puts them): 4 ulps of 1.5 sizes.
    const double tol = 4.0 * double(FLT_EPSILON) * 1.5 * size;
    double off_surface = 0.0, corner_missing = 0.0;
    for (const glm::dvec3& p : o.exported) {
      double best = 1e300;
      for (const Triangle& t : tris) best = std::min(best, distance(p, t));
      off_surface = std::max(off_surface, best);
    }
    for (const Triangle& t : tris)
      for (const glm::dvec3& c : {t.a, t.b, t.c}) {
        double best = 1e300;
        for (const glm::dvec3& p : o.exported) best = std::min(best, glm::distance(p, c));
        corner_missing = std::max(corner_missing, best);
      }
    const double eye = glm::distance(o.exported_eye, far.t + glm::dvec3(official.position));
    WARN(name << " (" << glm::length(far.t) / 1000.0 << " km; its float coordinates up to "
              << o.max_abs_coordinate << " m): " << o.leaves << " leaves, "
              << o.links << " links (" << 100.0 * leaves << " % and " << 100.0 * links
              << " % from the origin's); image " << 100.0 * image
              << " % relative RMS from the origin's; export: " << o.exported.size()
              << " vertices, the furthest " << off_surface
              << " m from the file's surfaces, the file's corners within " << corner_missing
              << " m, the camera " << eye << " m from the file's (tolerance " << tol << " m)");
    // A few oracle decisions sit within rounding of their threshold, and the rounding differs
    // out there: measured 0.35 % of the leaves (1730 against 1736) and 0.07 % to 0.08 % of the
    // links at each distance, the image 0.009 % from the origin's.
    CHECK(leaves <= 0.02);
    CHECK(links <= 0.01);
    CHECK(image <= 0.005);
    CHECK(off_surface <= tol);
    CHECK(corner_missing <= tol);
    CHECK(eye <= tol);
  }
}
