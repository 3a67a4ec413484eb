// load_gltf (gltf.hpp): what becomes of a glTF file's node hierarchy (TRS and matrix transforms,
// winding under mirrors, two levels composed, files without scenes), meshes, cameras and
// TEXCOORD_1, .gltf and .glb alike, and an error that names the element for each kind of broken
// hierarchy or mesh. (The file's own checks are test_gltf_guard.cpp's, accessors
// test_gltf_accessor.cpp's, materials test_gltf_material.cpp's.)
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <nlohmann/json.hpp>

#include "hrad/io/gltf.hpp"

#include "gltf_doc.hpp"

using namespace gltf_test;

TEST_CASE("a stored file, written by hand: a floor and a lamp", "[gltf]") {
  // tests/data/gltf/floor_and_lamp.gltf does not come from the writer below, so the two cannot
  // share a misreading of the format. Two meshes share one index accessor; the lamp's positions
  // start at byteOffset 48 of the positions' bufferView.
  const fs::path p = fs::path(HRAD_TEST_DATA_DIR) / "gltf" / "floor_and_lamp.gltf";
  const hrad::Scene s = hrad::load_gltf(p);
  const std::vector<std::string>& warnings = s.report().warnings;
  CHECK(warnings.empty());
  CHECK(s.name() == "floor_and_lamp");
  REQUIRE(s.surfaces().size() == 2);
  CHECK(s.surfaces()[0].name == "Floor:floor");
  CHECK(s.surfaces()[1].name == "Lamp:lamp");
  REQUIRE(s.faces().size() == 4);
  CHECK(s.area() == Approx(4.25));
  for (const hrad::InputFace& f : s.faces()) {
    const bool lamp = f.surface == 1;
    CHECK(f.normal == glm::vec3(0, lamp ? -1 : 1, 0));
    for (const glm::vec3& v : f.vertices()) CHECK(v.y == (lamp ? 1.9f : 0.0f));
    CHECK(s.material_of(f).name == (lamp ? "lamp" : "white"));
  }
  CHECK(material_named(s, "white").reflectance == glm::vec3(0.8f));
  CHECK(material_named(s, "lamp").emitted_radiance == glm::vec3(5.0f, 4.5f, 4.0f));
  CHECK(s.emitted_power().x == Approx(std::numbers::pi * 5.0 * 0.25));
  REQUIRE(s.cameras().size() == 1);
  CHECK(s.cameras()[0].name == "eye");
  CHECK(s.cameras()[0].position == glm::vec3(0, 1, 4));
  CHECK(s.cameras()[0].direction == glm::vec3(0, 0, -1));
  CHECK(s.cameras()[0].aspect == 1.5f);
}

TEST_CASE("load_gltf with progress: read, faces, overlaps, and a cancel returns nothing",
          "[gltf][progress]") {
  const fs::path p = fs::path(HRAD_TEST_DATA_DIR) / "gltf" / "floor_and_lamp.gltf";
  std::vector<std::pair<std::string, double>> reports;
  const std::optional<hrad::Scene> s = hrad::load_gltf(p, [&](const hrad::SolveProgress& r) {
    reports.emplace_back(r.phase, r.done);
    return true;
  });
  REQUIRE(s.has_value());
  const std::vector<std::pair<std::string, double>> want = {
      {"read", 0.0}, {"read", 1.0}, {"faces", 1.0}, {"overlaps", 0.0}, {"overlaps", 1.0}};
  CHECK(reports == want);
  const hrad::Scene plain = hrad::load_gltf(p);
  REQUIRE(s->faces().size() == plain.faces().size());
  for (std::size_t f = 0; f < plain.faces().size(); ++f)
    CHECK(s->faces()[f].vertex[0] == plain.faces()[f].vertex[0]);
  CHECK(s->cameras().size() == plain.cameras().size());
  for (std::size_t stop = 0; stop < want.size(); ++stop) {
    std::size_t calls = 0;
    const auto none =
        hrad::load_gltf(p, [&](const hrad::SolveProgress&) { return calls++ < stop; });
    CAPTURE(stop);
    CHECK_FALSE(none.has_value());
    CHECK(calls == stop + 1);
  }
  // Errors are as without progress.
  CHECK_THROWS_AS(hrad::load_gltf(fs::path(HRAD_TEST_DATA_DIR) / "gltf" / "no_such.gltf",
                                  [](const hrad::SolveProgress&) { return true; }),
                  hrad::InputError);
}

TEST_CASE("a quad under a TRS node: positions, area and normal are transformed", "[gltf]") {
  const glm::dvec3 t(1, 2, 3), sc(2, 2, 2);
  const glm::dvec4 q(kS, 0, 0, kS);  // 90° about +x: +z goes to -y
  std::vector<glm::dvec3> want;
  for (const glm::vec3& p : kQuad) want.push_back(trs(t, q, sc, glm::dvec3(p)));
  const json node = {
      {"translation", {1, 2, 3}}, {"rotation", {kS, 0, 0, kS}}, {"scale", {2, 2, 2}}};

  for (bool indexed : {true, false}) {
    DYNAMIC_SECTION((indexed ? "indexed" : "non-indexed")) {
      const fs::path p = quad_doc(node, indexed).save(indexed ? "trs_indexed" : "trs_flat");
      const hrad::Scene s = hrad::load_gltf(p);
      CHECK(s.name() == (indexed ? "trs_indexed" : "trs_flat"));
      REQUIRE(s.surfaces().size() == 1);
      CHECK(s.surfaces()[0].name == "holder:quad");
      REQUIRE(s.faces().size() == 2);
      check_same_points(all_vertices(s), want);
      CHECK(s.area() == Approx(4.0).epsilon(1e-6));  // scale² × 1
      check_normal(s, {0, -1, 0});
      REQUIRE(s.materials().size() == 1);  // the default material, once
      CHECK(s.materials()[0].reflectance == glm::vec3(1.0f));
      CHECK_FALSE(s.has_emitter());
    }
  }

  SECTION("the same transform as a matrix gives the same vertices") {
    // Column-major T·R·S: columns 2·x, 2·z, -2·y, then the translation.
    const json m = {{"matrix", {2, 0, 0, 0, 0, 0, 2, 0, 0, -2, 0, 0, 1, 2, 3, 1}}};
    const hrad::Scene s = hrad::load_gltf(quad_doc(m).save("matrix"));
    const hrad::Scene r = hrad::load_gltf(quad_doc(node).save("matrix_ref"));
    REQUIRE(s.faces().size() == r.faces().size());
    for (std::size_t f = 0; f < s.faces().size(); ++f)
      for (std::size_t k = 0; k < 3; ++k)
        CHECK(glm::distance(s.faces()[f].vertex[k], r.faces()[f].vertex[k]) < 1e-5f);
    check_same_points(all_vertices(s), want);
    check_normal(s, {0, -1, 0});
  }
}

TEST_CASE("a mirroring node keeps each face facing the same physical side", "[gltf]") {
  // The front of the quad is +z. Under a diagonal scale S the front side's direction is
  // S⁻ᵀ·n (normalised): a mirror in x leaves it at +z, a mirror in z turns it to -z. Without the
  // winding flip the loaded normal would be the opposite in both cases.
  struct Case {
    const char* name;
    glm::dvec3 scale;
  };
  for (const Case& c : {Case{"mirror_x", {-1, 1, 1}}, Case{"mirror_z", {1, 1, -1}},
                        Case{"mirror_xyz", {-2, -1, -3}}}) {
    DYNAMIC_SECTION(c.name) {
      const json node = {{"scale", {c.scale.x, c.scale.y, c.scale.z}}};
      const hrad::Scene s = hrad::load_gltf(quad_doc(node).save(c.name));
      std::vector<glm::dvec3> want;
      for (const glm::vec3& p : kQuad) want.push_back(c.scale * glm::dvec3(p));
      check_same_points(all_vertices(s), want);
      const glm::dvec3 n = glm::normalize(glm::dvec3(0, 0, 1) / c.scale);
      check_normal(s, n);
      CHECK(s.area() == Approx(std::abs(c.scale.x * c.scale.y)));
    }
  }
}

TEST_CASE("a two-level hierarchy composes parent × child", "[gltf]") {
  Doc d;
  d.mesh(json::array({d.triangles(kQuad, kQuadIdx)}), "quad");
  const int child = d.node({{"mesh", 0}, {"translation", {1, 0, 0}}, {"scale", {2, 2, 2}}});
  const int parent =
      d.node({{"children", {child}}, {"translation", {10, 0, 0}}, {"rotation", {0, 0, kS, kS}}});
  d.scene({parent});
  const hrad::Scene s = hrad::load_gltf(d.save("hierarchy"));
  std::vector<glm::dvec3> want;
  for (const glm::vec3& p : kQuad) {
    const glm::dvec3 c = trs({1, 0, 0}, {0, 0, 0, 1}, {2, 2, 2}, glm::dvec3(p));
    want.push_back(trs({10, 0, 0}, {0, 0, kS, kS}, {1, 1, 1}, c));
  }
  // By hand: (1, 0, 0) → child (3, 0, 0) → parent (10, 3, 0); child × parent would give (21, 2, 0).
  CHECK(glm::distance(want[1], glm::dvec3(10, 3, 0)) < 1e-12);
  check_same_points(all_vertices(s), want);
  check_normal(s, {0, 0, 1});
  CHECK(s.surfaces()[0].name == "node0:quad");  // the child is node 0 and has no name
}

TEST_CASE("a node far from the origin: composed in double, the scene measured from its origin",
          "[gltf]") {
  // 1e7 m out a float is known to 1 m, the quad's size: rounded there, the quad would be lost.
  // The parent's translation and the child's are composed in double, and the positions rounded
  // to float only from the scene's origin, as is the camera's.
  Doc d;
  d.mesh(json::array({d.triangles(kQuad, kQuadIdx)}), "quad");
  const int child = d.node({{"mesh", 0}, {"translation", {0.125, 0.25, 0.0}}});
  const int eye = d.node({{"camera", 0}, {"translation", {0.5, 0.5, 3.0}}});
  d.j["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", 0.5}, {"znear", 0.01}}}}};
  const int parent = d.node({{"children", {child, eye}}, {"translation", {1e7, -3e6, 5e5}}});
  d.scene({parent});
  const hrad::Scene s = hrad::load_gltf(d.save("far"));
  // The quad's centre (1e7 + 0.625, -3e6 + 0.75, 5e5) on the grid of 2 m (its size is 1.41 m).
  CHECK(s.origin() == glm::dvec3(1e7, -3e6, 5e5));
  std::vector<glm::dvec3> want;
  for (const glm::vec3& p : kQuad) want.push_back(glm::dvec3(p) + glm::dvec3(0.125, 0.25, 0.0));
  check_same_points(all_vertices(s), want, 1e-7);
  CHECK(s.area() == Approx(1.0).epsilon(1e-6));
  REQUIRE(s.cameras().size() == 1);
  CHECK(s.cameras()[0].position == glm::vec3(0.5f, 0.5f, 3.0f));
}

TEST_CASE("a node with no scene list: every root node is loaded", "[gltf]") {
  Doc d;
  d.mesh(json::array({d.triangles(kQuad, kQuadIdx)}), "quad");
  d.node({{"mesh", 0}, {"translation", {0, 0, 0}}});
  d.node({{"mesh", 0}, {"translation", {5, 0, 0}}});
  const hrad::Scene s = hrad::load_gltf(d.save("no_scene"));
  CHECK(s.surfaces().size() == 2);
  CHECK(s.area() == Approx(2.0));
}

TEST_CASE("a .glb loads identically to the .gltf it was made from", "[gltf]") {
  Doc d;
  const std::vector<unsigned char> px = {200, 100, 50, 255, 255, 255, 0, 0, 0, 30, 60, 90};
  const int tex = d.png_view_texture(png(2, 2, 3, px), "checker");
  const int mat = d.material(
      {{"name", "m"},
       {"emissiveFactor", {0.5, 0.25, 1}},
       {"pbrMetallicRoughness",
        {{"baseColorFactor", {0.9, 0.7, 0.5, 1}}, {"baseColorTexture", {{"index", tex}}},
         {"metallicFactor", 0.25}}}});
  json prim = d.triangles(kQuad, kQuadIdx, mat);
  prim["attributes"]["TEXCOORD_1"] = d.vec2s({{0, 0}, {0.5f, 0}, {0.5f, 0.5f}, {0, 0.5f}});
  d.mesh(json::array({prim}), "quad");
  d.j["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", 0.6}, {"znear", 0.1}}}}};
  const int cam = d.node({{"camera", 0}, {"translation", {0, 0, 4}}});
  const int obj =
      d.node({{"mesh", 0}, {"rotation", {0, kS, 0, kS}}, {"translation", {1, 2, 3}},
              {"name", "o"}});
  d.scene({obj, cam});

  const hrad::Scene a = hrad::load_gltf(d.save("same_uri"));
  const hrad::Scene b = hrad::load_gltf(d.save("same_side", Buffers::side_file));
  const hrad::Scene c = hrad::load_gltf(d.save_glb("same_glb"));
  CHECK(a.name() == "same_uri");
  CHECK(c.name() == "same_glb");
  for (const hrad::Scene* o : {&b, &c}) {
    REQUIRE(o->faces().size() == a.faces().size());
    for (std::size_t f = 0; f < a.faces().size(); ++f) {
      const hrad::InputFace &x = a.faces()[f], &y = o->faces()[f];
      CHECK(x.vertex == y.vertex);
      CHECK(x.normal == y.normal);
      CHECK(x.material == y.material);
    }
    REQUIRE(o->materials().size() == a.materials().size());
    for (std::size_t m = 0; m < a.materials().size(); ++m) {
      CHECK(o->materials()[m].name == a.materials()[m].name);
      CHECK(o->materials()[m].reflectance == a.materials()[m].reflectance);
      CHECK(o->materials()[m].emitted_radiance == a.materials()[m].emitted_radiance);
    }
    REQUIRE(o->cameras().size() == 1);
    CHECK(o->cameras()[0].position == a.cameras()[0].position);
    CHECK(o->cameras()[0].direction == a.cameras()[0].direction);
    REQUIRE(o->surfaces().size() == 1);
    const hrad::Surface &sa = a.surfaces()[0], &so = o->surfaces()[0];
    REQUIRE(sa.has_uv1);
    REQUIRE(so.has_uv1);
    REQUIRE(so.mesh.n_vertices() == sa.mesh.n_vertices());
    for (hrad::Mesh::VertexHandle v : sa.mesh.vertices())
      CHECK(so.mesh.property(so.uv1, v) == sa.mesh.property(sa.uv1, v));
  }
  // And the texture was really used: ρ is not the bare factor.
  CHECK(a.materials()[0].reflectance.x < 0.9f * 0.75f - 0.05f);
  CHECK(a.cameras()[0].position == glm::vec3(0, 0, 4));
}

TEST_CASE("cameras: pose from the node's world transform, yfov, aspect", "[gltf]") {
  Doc d;
  d.mesh(json::array({d.triangles(kQuad, kQuadIdx)}), "quad");
  d.j["cameras"] = {
      {{"name", "main"}, {"type", "perspective"},
       {"perspective", {{"yfov", 0.7}, {"aspectRatio", 1.5}, {"znear", 0.01}}}},
      {{"type", "perspective"}, {"perspective", {{"yfov", 0.5}, {"znear", 0.01}, {"zfar", 100}}}},
      {{"type", "orthographic"},
       {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"znear", 0.01}, {"zfar", 10}}}}};
  const int q = d.node({{"mesh", 0}});
  // 90° about +y: the camera's -z turns to -x.
  const int c0 = d.node({{"camera", 0}, {"rotation", {0, kS, 0, kS}}, {"translation", {1, 2, 3}}});
  // Under a parent at z = 5, -90° about +x: looking down -y, with up along -z.
  const int c1 = d.node({{"camera", 1}, {"rotation", {-kS, 0, 0, kS}}, {"name", "looking down"}});
  const int p1 = d.node({{"children", {c1}}, {"translation", {0, 0, 5}}});
  const int c2 = d.node({{"camera", 2}});
  d.scene({q, c0, p1, c2});
  const hrad::Scene s = hrad::load_gltf(d.save("cameras"));
  const std::vector<std::string>& warnings = s.report().warnings;

  REQUIRE(s.cameras().size() == 2);  // the orthographic one is skipped
  const hrad::Camera& a = s.cameras()[0];
  CHECK(a.name == "main");
  CHECK(glm::distance(a.position, glm::vec3(1, 2, 3)) < 1e-6f);
  CHECK(glm::distance(a.direction, glm::vec3(-1, 0, 0)) < 1e-6f);
  CHECK(glm::distance(a.up, glm::vec3(0, 1, 0)) < 1e-6f);
  CHECK(a.yfov == Approx(0.7f));
  CHECK(a.aspect == Approx(1.5f));
  const hrad::Camera& b = s.cameras()[1];
  CHECK(b.name == "looking down");  // no camera name: the node's
  CHECK(glm::distance(b.position, glm::vec3(0, 0, 5)) < 1e-6f);
  CHECK(glm::distance(b.direction, glm::vec3(0, -1, 0)) < 1e-6f);
  CHECK(glm::distance(b.up, glm::vec3(0, 0, -1)) < 1e-6f);
  CHECK(b.yfov == Approx(0.5f));
  CHECK(b.aspect == 1.0f);  // no aspectRatio
  bool warned = false;
  for (const std::string& w : warnings)
    warned = warned || w.find("orthographic") != std::string::npos;
  CHECK(warned);
}

TEST_CASE("TEXCOORD_1 arrives per vertex in Surface::uv1", "[gltf]") {
  auto uv_of = [](const glm::vec3& p) { return glm::vec2(0.25f + 0.5f * p.x, 0.75f - 0.5f * p.y); };
  SECTION("float") {
    Doc d;
    json prim = d.triangles(kQuad, kQuadIdx);
    std::vector<glm::vec2> uv;
    for (const glm::vec3& p : kQuad) uv.push_back(uv_of(p));
    prim["attributes"]["TEXCOORD_1"] = d.vec2s(uv);
    d.mesh(json::array({prim}));
    d.node({{"mesh", 0}, {"translation", {0, 0, 0}}});
    const hrad::Scene s = hrad::load_gltf(d.save("uv1_float"));
    const hrad::Surface& sf = s.surfaces()[0];
    REQUIRE(sf.has_uv1);
    REQUIRE(sf.mesh.n_vertices() == 4);
    for (hrad::Mesh::VertexHandle v : sf.mesh.vertices()) {
      const auto& p = sf.mesh.point(v);
      const auto& t = sf.mesh.property(sf.uv1, v);
      const glm::vec2 want = uv_of({p[0], p[1], p[2]});
      INFO("vertex (" << p[0] << ", " << p[1] << ")");
      CHECK(t[0] == want.x);
      CHECK(t[1] == want.y);
    }
  }
  SECTION("normalized unsigned short") {
    Doc d;
    json prim = d.triangles(kQuad, kQuadIdx);
    std::vector<std::uint16_t> uv;
    for (const glm::vec3& p : kQuad) {
      uv.push_back(std::uint16_t(p.x * 65535));
      uv.push_back(std::uint16_t(p.y * 32768));
    }
    prim["attributes"]["TEXCOORD_1"] = d.u16s(uv, "VEC2", true);
    d.mesh(json::array({prim}));
    d.node({{"mesh", 0}});
    const hrad::Scene s = hrad::load_gltf(d.save("uv1_ushort"));
    const hrad::Surface& sf = s.surfaces()[0];
    REQUIRE(sf.has_uv1);
    for (hrad::Mesh::VertexHandle v : sf.mesh.vertices()) {
      const auto& p = sf.mesh.point(v);
      const auto& t = sf.mesh.property(sf.uv1, v);
      CHECK(t[0] == Approx(p[0]).margin(1e-6));
      CHECK(t[1] == Approx(p[1] * 32768.0 / 65535.0).margin(1e-6));
    }
  }
  SECTION("on only some primitives: dropped for that mesh, with a warning") {
    Doc d;
    json with = d.triangles(kQuad, kQuadIdx);
    with["attributes"]["TEXCOORD_1"] = d.vec2s({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
    std::vector<glm::vec3> q2 = kQuad;
    for (glm::vec3& p : q2) p.x += 2;
    d.mesh(json::array({with, d.triangles(q2, kQuadIdx)}), "partial");
    d.node({{"mesh", 0}});
    const hrad::Scene s = hrad::load_gltf(d.save("uv1_partial"));
    const std::vector<std::string>& warnings = s.report().warnings;
    CHECK_FALSE(s.surfaces()[0].has_uv1);
    CHECK(s.faces().size() == 4);
    REQUIRE(warnings.size() == 2);  // and: the scene has no emitter
    CHECK_THAT(warnings[0], Contains("TEXCOORD_1") && Contains("mesh 0 ('partial')"));
    CHECK_THAT(warnings[1], Contains("no emitter"));
  }
  SECTION("a normalized byte TEXCOORD_1 that is not marked normalized is refused") {
    Doc d;
    json prim = d.triangles(kQuad, kQuadIdx);
    const std::vector<std::uint8_t> uv = {0, 0, 255, 0, 255, 255, 0, 255};
    prim["attributes"]["TEXCOORD_1"] = d.accessor(d.view(uv.data(), 8), kUByte, 4, "VEC2");
    d.mesh(json::array({prim}));
    d.node({{"mesh", 0}});
    check_error(d.save("uv1_ubyte_raw"), {"TEXCOORD_1", "VEC2 of unsigned byte", "normalized"});
  }
}

TEST_CASE("broken files: nodes, meshes and cameras", "[gltf][errors]") {
  SECTION("a node cycle") {
    Doc d;
    d.mesh(json::array({d.triangles(kQuad, kQuadIdx)}));
    d.node({{"mesh", 0}, {"children", {1}}, {"name", "a"}});
    d.node({{"children", {2}}});
    d.node({{"children", {0}}});
    d.scene({0});
    check_error(d.save("cycle"), {"cycle", "node 0 ('a') is its own ancestor"});
  }
  SECTION("a node cycle with no scene, so no root") {
    Doc d;
    d.mesh(json::array({d.triangles(kQuad, kQuadIdx)}));
    d.node({{"mesh", 0}, {"children", {1}}});
    d.node({{"children", {0}}});
    check_error(d.save("cycle_no_scene"), {"cycle"});
  }
  SECTION("a node that is its own child") {
    Doc d = quad_doc();
    d.j["nodes"][0]["children"] = {0};
    check_error(d.save("self_child"), {"node 0 ('holder') is its own child"});
  }
  SECTION("a node reached twice") {
    Doc d;
    d.mesh(json::array({d.triangles(kQuad, kQuadIdx)}));
    d.node({{"mesh", 0}, {"name", "shared"}});
    d.node({{"children", {0}}});
    d.node({{"children", {0}}});
    d.scene({1, 2});
    check_error(d.save("shared_child"), {"node 0 ('shared') is a child of both node 1 and node 2"});
  }
  SECTION("a scene that lists a node twice") {
    Doc d = quad_doc();
    d.scene({0, 0});
    check_error(d.save("scene_twice"), {"scene 0 lists node 0 ('holder') twice"});
  }
  SECTION("a child that does not exist") {
    Doc d = quad_doc();
    d.j["nodes"][0]["children"] = {3};
    check_error(d.save("bad_child"), {"node 0 ('holder'): child 3 does not exist"});
  }
  SECTION("a bad TRS") {
    Doc d = quad_doc({{"rotation", {0, 0, 0, 0}}});
    check_error(d.save("zero_quat"), {"node 0 ('holder')", "zero quaternion"});
    Doc e = quad_doc({{"translation", {1, 2}}});
    check_error(e.save("short_translation"), {"node 0 ('holder')", "translation has 2 numbers"});
  }
  SECTION("mode LINES") {
    Doc d = quad_doc();
    d.j["meshes"][0]["primitives"][0]["mode"] = 1;
    check_error(d.save("lines"), {"mesh 0 ('quad') primitive 0", "mode 1 (LINES)", "TRIANGLES"});
  }
  SECTION("mode TRIANGLE_STRIP") {
    Doc d = quad_doc();
    d.j["meshes"][0]["primitives"][0]["mode"] = 5;
    check_error(d.save("strip"), {"mesh 0 ('quad') primitive 0", "TRIANGLE_STRIP"});
  }
  SECTION("a node's mesh that does not exist") {
    Doc d = quad_doc();
    d.j["nodes"][0]["mesh"] = 4;
    check_error(d.save("no_mesh"), {"node 0 ('holder'): mesh 4 does not exist"});
  }
  SECTION("a primitive's material that does not exist") {
    Doc d = quad_doc();
    d.j["meshes"][0]["primitives"][0]["material"] = 2;
    check_error(d.save("no_material"), {"primitive 0: material 2 does not exist"});
  }
  SECTION("a camera that does not exist") {
    Doc d = quad_doc();
    d.j["nodes"][0]["camera"] = 0;
    check_error(d.save("no_camera"), {"node 0 ('holder'): camera 0 does not exist"});
  }
  SECTION("an index past the vertex count") {
    Doc d;
    d.mesh(json::array({d.triangles(kQuad, {0, 1, 2, 0, 2, 7})}), "quad");
    d.node({{"mesh", 0}});
    check_error(d.save("index_range"),
                {"mesh 0 ('quad') primitive 0", "index 5", "is 7", "past the vertex count 4"});
  }
  SECTION("an index past the vertex count of its own primitive, though not of the mesh") {
    Doc d;
    std::vector<glm::vec3> q2 = kQuad;
    for (glm::vec3& p : q2) p.x += 2;
    d.mesh(json::array({d.triangles(kQuad, {0, 1, 2, 0, 2, 5}), d.triangles(q2, kQuadIdx)}));
    d.node({{"mesh", 0}});
    check_error(d.save("index_range_own"), {"mesh 0 primitive 0", "past the vertex count 4"});
  }
  SECTION("a number of indices that is not a multiple of 3") {
    Doc d;
    d.mesh(json::array({d.triangles(kQuad, {0, 1, 2, 0})}));
    d.node({{"mesh", 0}});
    check_error(d.save("index_count"), {"4 indices is not a whole number of triangles"});
  }
  SECTION("positions out of range after the transform (the builder's check)") {
    // Vertex 0 lands at x = 3e38 (finite, but beyond what areas in float can hold). Scaled by
    // 1e39, vertex 1 would overflow float; the loader transforms in double, where it does not.
    Doc d = quad_doc({{"scale", {1e38, 1e38, 1e38}}, {"translation", {3e38, 0, 0}}});
    check_error(d.save("overflow"), {"holder:quad", "vertex 0", "beyond ±1e18"});
    Doc e = quad_doc({{"scale", {1e39, 1e39, 1e39}}});
    check_error(e.save("overflow_inf"), {"holder:quad", "vertex 1 has a coordinate beyond ±1e18"});
  }
}
