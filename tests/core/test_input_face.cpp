// Triangulating InputFaces for a ray tracer keeps every face's area and winding.
#include <catch2/catch.hpp>

#include "hrad/core/input_face.hpp"
#include "hrad/core/polygon.hpp"

TEST_CASE("triangulate() splits quads and keeps triangles", "[input_face]") {
  hrad::InputFace quad;
  quad.vertex = {glm::vec3{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}};
  quad.vertex_count = 4;
  hrad::InputFace tri;
  tri.vertex = {glm::vec3{0, 0, 1}, {0, 1, 1}, {1, 0, 1}, {}};  // wound about -z
  tri.vertex_count = 3;
  const std::vector<hrad::InputFace> faces = {quad, tri};
  const hrad::TriangleSoup soup = hrad::triangulate(faces);
  REQUIRE(soup.triangle_count() == 3);
  CHECK(soup.face_of_triangle == std::vector<std::uint32_t>{0, 0, 1});
  double area[2] = {0, 0};
  for (std::size_t t = 0; t < soup.triangle_count(); ++t) {
    const glm::vec3 v[3] = {soup.positions[soup.indices[3 * t]],
                            soup.positions[soup.indices[3 * t + 1]],
                            soup.positions[soup.indices[3 * t + 2]]};
    const glm::dvec3 n = hrad::newell_normal(std::span<const glm::vec3>(v, 3));
    const std::uint32_t f = soup.face_of_triangle[t];
    CHECK(n.z * (f == 0 ? 1.0 : -1.0) > 0.0);  // the winding of the face it came from
    area[f] += 0.5 * glm::length(n);
  }
  CHECK(area[0] == Approx(2.0));
  CHECK(area[1] == Approx(0.5));
}

TEST_CASE("make_input_face takes normal and area from the winding", "[input_face]") {
  const hrad::InputFace q = hrad::make_input_face({{0, 0, 0}, {0, 0, 2}, {3, 0, 2}, {3, 0, 0}}, 7);
  CHECK(q.vertex_count == 4);
  CHECK(q.area == Approx(6.0f));
  CHECK(q.normal.y == Approx(1.0f));  // (0,0,2)×(3,0,0) points along +y
  CHECK(q.material == 7);
  const hrad::InputFace t = hrad::make_input_face({{0, 0, 0}, {1, 0, 0}, {0, 0, 1}});
  CHECK(t.area == Approx(0.5f));
  CHECK(t.normal.y == Approx(-1.0f));
}
