// gltf_accessor.hpp: accessors, bufferViews and buffers that lie about their sizes or types are
// refused before anything is read or allocated, each error naming the accessor, its role and the
// view or buffer at fault; sparse accessors are applied, over a bufferView and over zeros.
#include <catch2/catch.hpp>

#include <cstdint>
#include <limits>
#include <vector>

#include <glm/vec3.hpp>

#include "hrad/io/gltf.hpp"

#include "gltf_doc.hpp"

using namespace gltf_test;

namespace {

// The unit quad with one sparse substitution: vertex `index` moved to (2, 2, 0).
Doc sparse_quad(std::uint8_t index) {
  Doc d;
  json prim = d.triangles(kQuad, kQuadIdx);
  const glm::vec3 value(2, 2, 0);
  const int a = prim["attributes"]["POSITION"];
  d.j["accessors"][a]["sparse"] = {
      {"count", 1},
      {"indices", {{"bufferView", d.view(&index, 1)}, {"componentType", kUByte}}},
      {"values", {{"bufferView", d.view(&value, 12)}}}};
  d.mesh(json::array({prim}));
  d.node({{"mesh", 0}});
  return d;
}

}  // namespace

TEST_CASE("sparse accessors are applied", "[gltf]") {
  SECTION("over a bufferView") {
    const hrad::Scene s = hrad::load_gltf(sparse_quad(2).save("sparse"));
    check_same_points(all_vertices(s), {{0, 0, 0}, {1, 0, 0}, {2, 2, 0}, {0, 1, 0}});
    CHECK(s.area() == Approx(2.0));
  }
  SECTION("over zeros (no bufferView)") {
    Doc d;
    const std::vector<std::uint16_t> which = {0, 1, 2};
    const std::vector<glm::vec3> value = {{0, 0, 1}, {3, 0, 1}, {0, 2, 1}};
    const int a = d.accessor(-1, kFloat, 3, "VEC3");
    d.j["accessors"][a]["sparse"] = {
        {"count", 3},
        {"indices", {{"bufferView", d.view(which.data(), 6)}, {"componentType", kUShort}}},
        {"values", {{"bufferView", d.view(value.data(), 36)}}}};
    d.mesh(json::array({{{"attributes", {{"POSITION", a}}}}}));
    d.node({{"mesh", 0}});
    const hrad::Scene s = hrad::load_gltf(d.save("sparse_zeros"));
    REQUIRE(s.faces().size() == 1);
    CHECK(s.area() == Approx(3.0));
  }
  SECTION("a sparse index past the count is an error") {
    check_error(sparse_quad(9).save("sparse_bad"), {"mesh 0 primitive 0", "sparse index 0 is 9"});
  }
}

TEST_CASE("broken files: buffers, bufferViews and accessors", "[gltf][accessor][errors]") {
  SECTION("a buffer shorter than its bufferView") {
    Doc d = quad_doc();
    d.j["bufferViews"][0]["byteLength"] = d.bin.size() + 64;
    check_error(d.save("short_buffer"),
                {"mesh 0 ('quad') primitive 0", "accessor 0 (POSITION)", "bufferView 0",
                 "reaches past the end of buffer 0"});
  }
  SECTION("an accessor past the end of its bufferView") {
    Doc d = quad_doc();
    d.j["accessors"][0]["count"] = 5;  // the view holds 4 VEC3
    check_error(d.save("long_accessor"),
                {"mesh 0 ('quad') primitive 0: accessor 0 (POSITION)",
                 "reads past the end of bufferView 0", "count 5"});
  }
  SECTION("an accessor count of 10⁹ over a small buffer: refused before any allocation") {
    Doc d = quad_doc();
    d.j["accessors"][0]["count"] = 1000000000;
    check_error(d.save("huge_count"),
                {"accessor 0 (POSITION)", "reads past the end of bufferView 0",
                 "count 1000000000"});
  }
  SECTION("an accessor byteOffset past the view") {
    Doc d = quad_doc();
    d.j["accessors"][0]["byteOffset"] = 40;
    check_error(d.save("offset_accessor"), {"reads past the end of bufferView 0"});
  }
  SECTION("an index accessor past its view") {
    Doc d = quad_doc();
    d.j["accessors"][1]["count"] = 600;
    check_error(d.save("long_indices"),
                {"accessor 1 (indices)", "reads past the end of bufferView 1"});
  }
  SECTION("a byteStride smaller than the element") {
    Doc d = quad_doc();
    d.j["bufferViews"][0]["byteStride"] = 8;
    check_error(d.save("small_stride"), {"byteStride 8", "smaller than the element size 12"});
  }
  SECTION("POSITION of the wrong type") {
    Doc d = quad_doc();
    d.j["accessors"][0]["type"] = "VEC2";
    check_error(d.save("vec2_position"), {"accessor 0 (POSITION) is VEC2 of float",
                                          "POSITION must be VEC3 of float"});
  }
  SECTION("indices of a signed or float type") {
    Doc d = quad_doc();
    d.j["accessors"][1]["componentType"] = 5122;  // short
    check_error(d.save("short_indices"), {"accessor 1 (indices) is SCALAR of short"});
  }
  SECTION("a bufferView that does not exist") {
    Doc d = quad_doc();
    d.j["accessors"][0]["bufferView"] = 7;
    check_error(d.save("no_view"), {"accessor 0 (POSITION) refers to bufferView 7"});
  }
  SECTION("an accessor that does not exist") {
    Doc d = quad_doc();
    d.j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 42;
    check_error(d.save("no_accessor"), {"accessor 42 (POSITION) does not exist"});
  }
  SECTION("a NaN position") {
    std::vector<glm::vec3> q = kQuad;
    q[2].y = std::numeric_limits<float>::quiet_NaN();
    Doc d;
    d.mesh(json::array({d.triangles(q, kQuadIdx)}), "quad");
    d.node({{"mesh", 0}});
    check_error(d.save("nan"), {"accessor 0 (POSITION)", "element 2 is not finite"});
  }
}
