// SceneBuilder: what stays a quad, what is split, what is dropped, and the errors for bad arrays.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/vec3.hpp>

#include "hrad/openmesh/cornell_box.hpp"
#include "hrad/openmesh/scene_builder.hpp"

using Catch::Contains;
using hrad::InputError;
using hrad::MeshInput;
using hrad::SceneBuilder;

namespace {

struct Arrays {
  std::vector<glm::vec3> pos;
  std::vector<std::uint32_t> idx, sizes, mats{0};
  std::vector<glm::vec2> uv1;
  MeshInput input(const char* name = "m") const { return {name, pos, idx, sizes, mats, uv1}; }
};

hrad::Material grey() { return {"grey", {0.5f, 0.5f, 0.5f}, {}, false}; }
hrad::Material lamp() { return {"lamp", {0.5f, 0.5f, 0.5f}, {1.f, 1.f, 1.f}, false}; }

hrad::Scene build_one(const Arrays& a, hrad::Material m = lamp()) {
  SceneBuilder b("test");
  b.add_material(m);
  b.add_mesh(a.input());
  return std::move(b).build("t");
}

double total_area(const hrad::Scene& s) { return s.area(); }

}  // namespace

TEST_CASE("a planar convex quad stays one quad", "[scene_builder]") {
  Arrays a;
  a.pos = {{0, 0, 0}, {2, 0, 0}, {2, 0, -1}, {0, 0, -1}};  // wound about +y
  a.idx = {0, 1, 2, 3};
  a.sizes = {4};
  const hrad::Scene s = build_one(a);
  REQUIRE(s.faces().size() == 1);
  const hrad::InputFace& f = s.faces()[0];
  CHECK(f.vertex_count == 4);
  CHECK(f.area == Approx(2.0f));
  CHECK(f.normal.y == Approx(1.0f));
  CHECK(s.report().quads == 1);
  CHECK(s.report().triangulated == 0);
  CHECK(s.surfaces()[0].mesh.n_faces() == 1);
  CHECK(s.size() == Approx(std::sqrt(5.0f)));
}

TEST_CASE("non-planar, non-convex quads and polygons are triangulated", "[scene_builder]") {
  SECTION("non-planar quad: split along the shorter diagonal") {
    Arrays a;
    // Diagonal 1-3 is shorter than 0-2; the quad is twisted by 0.01 (far beyond the tolerance).
    a.pos = {{0, 0, 0}, {1, 0, 0.01f}, {1.5f, 1, 0}, {0, 1, 0.01f}};
    a.idx = {0, 1, 2, 3};
    a.sizes = {4};
    const hrad::Scene s = build_one(a);
    REQUIRE(s.faces().size() == 2);
    CHECK(s.report().triangulated == 1);
    for (const hrad::InputFace& f : s.faces()) {
      CHECK(f.vertex_count == 3);
      // Both triangles contain the diagonal 1-3.
      int on_diagonal = 0;
      for (const glm::vec3& v : f.vertices()) on_diagonal += (v == a.pos[1] || v == a.pos[3]);
      CHECK(on_diagonal == 2);
      CHECK(f.normal.z > 0.99f);
    }
  }
  SECTION("a quad only float-rounding away from planar stays a quad") {
    Arrays a;
    a.pos = {{0, 0, 0}, {1, 0, 1e-7f}, {1, 1, 0}, {0, 1, 0}};
    a.idx = {0, 1, 2, 3};
    a.sizes = {4};
    CHECK(build_one(a).faces()[0].vertex_count == 4);
  }
  SECTION("a dart (non-convex quad) becomes two triangles of the same area") {
    Arrays a;
    a.pos = {{0, 0, 0}, {2, 1, 0}, {0, 2, 0}, {0.5f, 1, 0}};
    a.idx = {0, 1, 2, 3};
    a.sizes = {4};
    const hrad::Scene s = build_one(a);
    REQUIRE(s.faces().size() == 2);
    CHECK(total_area(s) == Approx(1.5));  // 2·2/2 - 2·0.5/2
    for (const hrad::InputFace& f : s.faces()) CHECK(f.normal.z == Approx(1.0f));
  }
  SECTION("a pentagon and a hexagon") {
    Arrays a;
    a.pos = {{0, 0, 0}, {1, 0, 0}, {1.5f, 1, 0}, {0.5f, 1.5f, 0}, {-0.5f, 1, 0},
             {3, 0, 0}, {4, 0, 0}, {4, 1, 0}, {3.5f, 1, 0}, {3.5f, 2, 0}, {3, 2, 0}};
    a.idx = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
    a.sizes = {5, 6};
    const hrad::Scene s = build_one(a);
    CHECK(s.faces().size() == 3 + 4);
    CHECK(s.report().triangulated == 2);
    CHECK(s.report().input_polygons == 2);
    // Shoelace areas: pentagon 1.75 (0.5+1.25... computed below), L-hexagon 1.5.
    const double pentagon = 0.5 * std::abs((0 * 0 - 1 * 0) + (1 * 1 - 1.5 * 0) + (1.5 * 1.5 - 0.5 * 1) +
                                           (0.5 * 1 - (-0.5) * 1.5) + ((-0.5) * 0 - 0 * 1));
    CHECK(total_area(s) == Approx(pentagon + 1.5));
  }
}

TEST_CASE("degenerate faces are dropped with a warning that counts them", "[scene_builder]") {
  Arrays a;
  a.pos = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}, {0, 0, 0}};
  // A good triangle; a collinear one; one with a repeated index; one whose corners coincide.
  a.idx = {0, 1, 2, 0, 1, 3, 0, 1, 1, 0, 4, 1};
  const hrad::Scene s = build_one(a);
  CHECK(s.faces().size() == 1);
  CHECK(s.report().degenerate_dropped == 3);
  REQUIRE(s.report().warnings.size() == 1);
  CHECK_THAT(s.report().warnings[0], Contains("dropped 3 degenerate faces") && Contains("'m'"));
  SECTION("a 1:10^4 sliver is not degenerate") {
    Arrays b;
    b.pos = {{0, 0, 0}, {1, 0, 0}, {0.5f, 1e-4f, 0}};
    b.idx = {0, 1, 2};
    CHECK(build_one(b).faces().size() == 1);
  }
}

TEST_CASE("bad arrays are input errors naming the source and the mesh", "[scene_builder]") {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Arrays a;
  a.pos = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  a.idx = {0, 1, 2};
  SceneBuilder b("my_arrays");
  b.add_material(grey());
  auto fails = [&](const Arrays& x, const char* what) {
    CHECK_THROWS_MATCHES(b.add_mesh(x.input("chair")), InputError,
                         Catch::Matchers::Predicate<InputError>([&](const InputError& e) {
                           const std::string m = e.what();
                           return e.source() == "my_arrays" &&
                                  m.find("mesh 'chair'") != std::string::npos &&
                                  m.find(what) != std::string::npos;
                         }, std::string("an InputError about ") + what));
  };
  Arrays x = a;
  x.pos[1].y = nan;
  fails(x, "vertex 1 has a non-finite coordinate");
  x = a;
  x.idx = {0, 1, 3};
  fails(x, "past the vertex count 3");
  x = a;
  x.idx = {0, 1};
  fails(x, "not a whole number of triangles");
  x = a;
  x.sizes = {4};
  fails(x, "face sizes add up to 4");
  x = a;
  x.sizes = {2, 1};
  x.idx = {0, 1, 2};
  fails(x, "at least 3");
  x = a;
  x.mats = {1};
  fails(x, "material index 1 but the scene has 1 materials");
  x = a;
  x.mats = {0, 0};
  fails(x, "2 material indices for 1 faces");
  x = a;
  x.uv1 = {{0, 0}};
  fails(x, "1 lightmap coordinates for 3 vertices");
  x = a;
  x.uv1 = {{0, 0}, {nan, 0}, {0, 0}};
  fails(x, "lightmap coordinate 1 is not finite");
}

TEST_CASE("bad materials and cameras are input errors", "[scene_builder]") {
  SceneBuilder b("src");
  CHECK_THROWS_WITH(b.add_material({"hot", {1.5f, 0, 0}, {}, false}),
                    Contains("src") && Contains("'hot'") && Contains("outside [0, 1]"));
  CHECK_THROWS_WITH(b.add_material({"neg", {0, 0, 0}, {-1, 0, 0}, false}),
                    Contains("non-negative"));
  hrad::Camera c;
  c.name = "cam";
  c.yfov = 0.0f;
  CHECK_THROWS_WITH(b.add_camera(c), Contains("camera 'cam'") && Contains("field of view"));
  c.yfov = 1.0f;
  c.up = c.direction;
  CHECK_THROWS_WITH(b.add_camera(c), Contains("parallel"));
  c.up = {0.3f, 1.0f, 0.2f};  // not orthogonal to the direction: made so
  b.add_camera(c);
}

TEST_CASE("an empty scene is an error, and a scene without emitters is reported",
          "[scene_builder]") {
  CHECK_THROWS_WITH(SceneBuilder("nothing").build("x"), Contains("nothing") && Contains("no faces"));
  Arrays deg;
  deg.pos = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  deg.idx = {0, 1, 2};
  SceneBuilder b("flat");
  b.add_material(grey());
  b.add_mesh(deg.input());
  CHECK_THROWS_WITH(std::move(b).build("x"), Contains("all 1 were degenerate"));

  Arrays a;
  a.pos = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  a.idx = {0, 1, 2};
  const hrad::Scene dark = build_one(a, grey());
  CHECK_FALSE(dark.has_emitter());
  REQUIRE(dark.report().warnings.size() == 1);
  CHECK_THAT(dark.report().warnings[0], Contains("no emitter"));
  CHECK(dark.emitted_power() == glm::dvec3(0.0));
}

TEST_CASE("non-manifold and inconsistently wound faces are all kept", "[scene_builder]") {
  Arrays a;
  // Three triangles on one edge (0-1), and a fourth wound against its neighbour.
  a.pos = {{0, 0, 0}, {1, 0, 0}, {0.5f, 1, 0}, {0.5f, 0, 1}, {0.5f, -1, 0}, {0.5f, 1, 1}};
  a.idx = {0, 1, 2, 0, 1, 3, 0, 1, 4, 1, 2, 5};
  const hrad::Scene s = build_one(a);
  CHECK(s.faces().size() == 4);
  CHECK(s.report().nonmanifold_detached >= 1);
  CAPTURE(s.report().nonmanifold_detached);
  // Each face keeps the winding it was given: the first is counter-clockwise about +z.
  CHECK(s.faces()[0].normal.z == Approx(1.0f));
  CHECK(s.faces()[2].normal.z == Approx(-1.0f));
}

TEST_CASE("lightmap coordinates and materials per face are kept", "[scene_builder]") {
  Arrays a;
  a.pos = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}};
  a.idx = {0, 1, 2, 3, 1, 4, 2};
  a.sizes = {4, 3};
  a.mats = {1, 0};
  a.uv1 = {{0, 0}, {0.5f, 0}, {0.5f, 0.5f}, {0, 0.5f}, {1, 0}};
  SceneBuilder b("uv");
  b.add_material(grey());
  b.add_material({"two", {0.1f, 0.2f, 0.3f}, {0.f, 0.f, 1.f}, true});
  b.add_mesh(a.input());
  const hrad::Scene s = std::move(b).build("uv");
  const hrad::Surface& surf = s.surfaces()[0];
  REQUIRE(surf.has_uv1);
  for (hrad::Mesh::VertexHandle v : surf.mesh.vertices()) {
    const auto p = surf.mesh.point(v);
    const auto uv = surf.mesh.property(surf.uv1, v);
    CHECK(uv[0] == Approx(0.5f * p[0]));
    CHECK(uv[1] == Approx(0.5f * p[1]));
  }
  CHECK(s.faces()[0].material == 1);
  CHECK(s.faces()[1].material == 0);
  CHECK(s.report().emitting_faces == 1);
  // A double-sided emitter emits from both sides: twice A·π·L_e.
  CHECK(s.emitted_power().z == Approx(2.0 * 1.0 * std::numbers::pi));
}

TEST_CASE("self-crossing polygons lose only their backward triangles, with a warning",
          "[scene_builder]") {
  Arrays a;
  // A pentagram: the five points of a circle visited two steps at a time.
  for (int i = 0; i < 5; ++i) {
    const double t = 2.0 * std::numbers::pi * (2 * i) / 5.0;
    a.pos.emplace_back(float(std::cos(t)), float(std::sin(t)), 0.0f);
  }
  a.idx = {0, 1, 2, 3, 4};
  a.sizes = {5};
  const hrad::Scene s = build_one(a);
  CHECK(s.report().nonsimple == 1);
  for (const hrad::InputFace& f : s.faces()) CHECK(f.normal.z > 0.0f);  // none faces backwards
  bool warned = false;
  for (const std::string& w : s.report().warnings)
    warned = warned || w.find("face 0 is not a simple polygon") != std::string::npos;
  CHECK(warned);
  SECTION("a bow-tie quad has no net area and is dropped") {
    Arrays b;
    b.pos = {{0, 0, 0}, {1, 1, 0}, {1, 0, 0}, {0, 1, 0}};
    b.idx = {0, 1, 2, 3, 0, 2, 1};
    b.sizes = {4, 3};
    const hrad::Scene t = build_one(b);
    CHECK(t.faces().size() == 1);
    CHECK(t.report().degenerate_dropped == 1);
  }
}

TEST_CASE("coordinates whose areas float cannot hold are refused or dropped", "[scene_builder]") {
  Arrays a;
  a.pos = {{0, 0, 0}, {1e20f, 0, 0}, {0, 1e20f, 0}};
  a.idx = {0, 1, 2};
  SceneBuilder b("far");
  b.add_material(grey());
  CHECK_THROWS_WITH(b.add_mesh(a.input()), Contains("vertex 1") && Contains("beyond ±1e18"));
  // 1e-30 m triangles have areas below the smallest normal float: degenerate, so dropped.
  Arrays tiny;
  tiny.pos = {{0, 0, 0}, {1e-30f, 0, 0}, {0, 1e-30f, 0}, {1, 0, 0}, {0, 1, 0}};
  tiny.idx = {0, 1, 2, 0, 3, 4};
  const hrad::Scene s = build_one(tiny);
  CHECK(s.faces().size() == 1);
  CHECK(s.report().degenerate_dropped == 1);
  CHECK(s.faces()[0].area == Approx(0.5f));
}

TEST_CASE("the floating origin: a scene near the origin keeps its coordinates", "[scene_builder]") {
  Arrays a;
  a.pos = {{1, 2, 3}, {2, 2, 3}, {2, 3, 3}, {1, 3, 3}};  // the centre 2.4 sizes out
  a.idx = {0, 1, 2, 3};
  a.sizes = {4};
  const hrad::Scene s = build_one(a);
  CHECK(s.origin() == glm::dvec3(0.0));
  for (std::size_t k = 0; k < 4; ++k) CHECK(s.faces()[0].vertex[k] == a.pos[k]);
}

TEST_CASE("the floating origin: double positions far out are rounded to float only from the "
          "scene's origin, cameras too", "[scene_builder]") {
  // A 1 m square 1e7 m out, with a 1 mm step in it: in float at 1e7 m a coordinate is known to
  // 1 m, so the step and the square itself would be lost.
  const glm::dvec3 far(1e7 + 0.3125, -2e6 + 0.25, 3e6);
  const std::vector<glm::dvec3> pos = {far, far + glm::dvec3(1, 0, 0),
                                       far + glm::dvec3(1, 1, 0.001),
                                       far + glm::dvec3(0, 1, 0.001)};
  const std::uint32_t idx[] = {0, 1, 2, 0, 2, 3}, mats[] = {0};
  SceneBuilder b("far");
  b.add_material(lamp());
  b.add_mesh(hrad::MeshInputDouble{"square", pos, idx, {}, mats, {}});
  hrad::Camera c;
  c.name = "eye";
  c.direction = {0, 0, -1};
  b.add_camera(c, far + glm::dvec3(0.5, 0.5, 2.0));
  const hrad::Scene s = std::move(b).build("far");
  // The centre (far + (0.5, 0.5, 0.0005)) on the grid of 2 m (the size is 1.41 m).
  CHECK(s.origin() == glm::dvec3(1e7, -2e6, 3e6));
  REQUIRE(s.faces().size() == 2);
  for (const hrad::InputFace& f : s.faces())
    for (const glm::vec3& v : f.vertices()) {
      double best = 1e30;
      for (const glm::dvec3& p : pos)
        best = std::min(best, glm::distance(s.origin() + glm::dvec3(v), p));
      CHECK(best < 1e-7);  // a float's rounding at 1.5 m
    }
  CHECK(s.area() == Approx(std::sqrt(1.0 + 1e-6)).epsilon(1e-6));
  REQUIRE(s.cameras().size() == 1);
  CHECK(s.cameras()[0].position == glm::vec3(0.8125f, 0.75f, 2.0f));
  CHECK(s.size() == Approx(std::sqrt(2.0 + 1e-6)));
}

TEST_CASE("the floating origin: float input far out is measured from it exactly, and set_origin "
          "chooses another", "[scene_builder]") {
  Arrays a;
  const glm::vec3 far(65536.f, -32768.f, 1024.f);  // float resolves 1/128 m there
  a.pos = {far, far + glm::vec3(1, 0, 0), far + glm::vec3(1, 1, 0), far + glm::vec3(0, 1, 0)};
  a.idx = {0, 1, 2, 3};
  a.sizes = {4};
  {
    const hrad::Scene s = build_one(a);
    CHECK(s.origin() == glm::dvec3(far));
    CHECK(s.bounds().lo == glm::vec3(0, 0, 0));
    CHECK(s.bounds().hi == glm::vec3(1, 1, 0));
  }
  SceneBuilder b("set");
  b.add_material(lamp());
  b.set_origin({65000.0, -32000.0, 1000.0});
  b.add_mesh(a.input());
  const hrad::Scene s = std::move(b).build("set");
  CHECK(s.origin() == glm::dvec3(65000.0, -32000.0, 1000.0));
  CHECK(s.bounds().lo == glm::vec3(536, -768, 24));
  CHECK(s.bounds().hi == glm::vec3(537, -767, 24));
  CHECK_THROWS_WITH(SceneBuilder("nan").set_origin({std::nan(""), 0.0, 0.0}),
                    Contains("nan") && Contains("origin is not finite"));
}

TEST_CASE("warnings stay in the order of the calls that gave them", "[scene_builder]") {
  // Faces are made in build(), once the origin is known; a mesh's warnings still come where its
  // add_mesh call was.
  Arrays bad;  // one degenerate triangle and a good one
  bad.pos = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}};
  bad.idx = {0, 1, 2, 0, 1, 3};
  Arrays above = bad;  // the same, 1 m up (not overlapping: that would be one more warning)
  for (glm::vec3& p : above.pos) p.z += 1.0f;
  SceneBuilder b("order");
  b.add_material(lamp());
  b.add_warning("first");
  b.add_mesh(bad.input("a"));
  b.add_warning("second");
  b.add_mesh(above.input("b"));
  const hrad::Scene s = std::move(b).build("order");
  const std::vector<std::string>& w = s.report().warnings;
  REQUIRE(w.size() == 4);
  CHECK_THAT(w[0], Contains("first"));
  CHECK_THAT(w[1], Contains("mesh 'a'") && Contains("dropped 1 degenerate face"));
  CHECK_THAT(w[2], Contains("second"));
  CHECK_THAT(w[3], Contains("mesh 'b'") && Contains("dropped 1 degenerate face"));
}

TEST_CASE("build with progress: the faces in slices, then the overlaps, and a cancel returns nothing",
          "[scene_builder][progress]") {
  // A 182 × 182 grid of triangle pairs (66 248 faces): the faces are reported after 65 536 and
  // at the end, then the coplanar-overlap search before and after.
  Arrays a;
  const int n = 182;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) a.pos.push_back({float(i), 0.0f, float(-j)});
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::uint32_t v = std::uint32_t(j * (n + 1) + i), w = v + std::uint32_t(n + 1);
      a.idx.insert(a.idx.end(), {v, v + 1, w + 1, v, w + 1, w});  // about +y
    }
  auto builder = [&] {
    SceneBuilder b("grid");
    b.add_material(lamp());
    b.add_mesh(a.input());
    return b;
  };
  std::vector<std::pair<std::string, double>> reports;
  const std::optional<hrad::Scene> s =
      builder().build("grid", [&](const hrad::SolveProgress& p) {
        reports.emplace_back(p.phase, p.done);
        return true;
      });
  REQUIRE(s.has_value());
  CHECK(s->faces().size() == 66248);
  const std::vector<std::pair<std::string, double>> want = {
      {"faces", 65536.0 / 66248.0}, {"faces", 1.0}, {"overlaps", 0.0}, {"overlaps", 1.0}};
  CHECK(reports == want);
  // The same scene as without progress.
  const hrad::Scene plain = builder().build("grid");
  REQUIRE(plain.faces().size() == s->faces().size());
  std::size_t differ = 0;
  for (std::size_t f = 0; f < plain.faces().size(); ++f)
    differ += plain.faces()[f].vertex[0] != s->faces()[f].vertex[0] ||
              plain.faces()[f].area != s->faces()[f].area;
  CHECK(differ == 0);
  // Cancelled while the faces are made, and at the overlap search.
  for (const std::size_t stop : {std::size_t(0), std::size_t(2)}) {
    std::size_t calls = 0;
    const auto none = builder().build("grid", [&](const hrad::SolveProgress&) {
      return calls++ < stop;
    });
    CAPTURE(stop);
    CHECK_FALSE(none.has_value());
    CHECK(calls == stop + 1);
  }
}

TEST_CASE("a surface found by name and moved: faces, mesh and bounds follow", "[scene_builder]") {
  const hrad::Scene box = hrad::cornell_box();
  const std::uint32_t tall = box.surface_named("tall_block");
  CHECK(box.surfaces()[tall].name == "tall_block");
  CHECK_THROWS_WITH(box.surface_named("lamp"),
                    Catch::Contains("cornell: no node or surface is named 'lamp'") &&
                        Catch::Contains("tall_block"));
  const glm::mat4 m = glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.1f, 0.0f)),
                                  0.5f, glm::vec3(0.0f, 1.0f, 0.0f));
  const hrad::Scene moved = box.with_transform(tall, m);
  REQUIRE(moved.faces().size() == box.faces().size());
  std::size_t faces_moved = 0;
  for (std::size_t f = 0; f < box.faces().size(); ++f) {
    const hrad::InputFace &a = box.faces()[f], &b = moved.faces()[f];
    if (a.surface != tall) {
      CHECK(std::memcmp(&a, &b, sizeof(a)) == 0);
      continue;
    }
    ++faces_moved;
    for (std::uint32_t k = 0; k < a.vertex_count; ++k) {
      const glm::vec3 want(m * glm::vec4(a.vertex[k], 1.0f));
      CHECK(glm::length(b.vertex[k] - want) < 1e-6f);
    }
    // A rigid move keeps the area; the normal turns with the face.
    CHECK(b.area == Approx(a.area).epsilon(1e-5));
    CHECK(glm::length(b.normal - glm::mat3(m) * a.normal) < 1e-5f);
    const glm::vec3 n = hrad::newell_normal(b.vertices());
    CHECK(glm::dot(glm::normalize(n), b.normal) > 0.99999f);
  }
  CHECK(faces_moved == 5);
  // The mesh too, and the bounds are those of the moved faces.
  const hrad::Surface& s = moved.surfaces()[tall];
  for (hrad::Mesh::VertexHandle v : s.mesh.vertices()) {
    const auto p0 = box.surfaces()[tall].mesh.point(v);
    const glm::vec3 want(m * glm::vec4(p0[0], p0[1], p0[2], 1.0f));
    const auto p = s.mesh.point(v);
    CHECK(glm::length(glm::vec3(p[0], p[1], p[2]) - want) < 1e-6f);
  }
  hrad::Bounds b;
  for (const hrad::InputFace& f : moved.faces())
    for (const glm::vec3& p : f.vertices()) b.extend(p);
  CHECK(moved.bounds().lo == b.lo);
  CHECK(moved.bounds().hi == b.hi);
}
