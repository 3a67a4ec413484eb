// The built-in Cornell box against the official data of docs/reference/cornell_box.md.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "hrad/openmesh/cornell_box.hpp"

namespace {

const hrad::Surface& surface(const hrad::Scene& s, const std::string& name) {
  for (const hrad::Surface& x : s.surfaces())
    if (x.name == name) return x;
  FAIL("no surface " << name);
  throw;
}

double surface_area(const hrad::Scene& s, const std::string& name) {
  double a = 0.0;
  for (const hrad::InputFace& f : s.faces())
    if (s.surfaces()[f.surface].name == name) a += f.area;
  return a;
}

glm::dvec3 centroid(const hrad::InputFace& f) {
  glm::dvec3 c(0.0);
  for (const glm::vec3& p : f.vertices()) c += glm::dvec3(p);
  return c / double(f.vertex_count);
}

}  // namespace

TEST_CASE("Cornell box: faces, quads and the split red wall", "[cornell]") {
  const hrad::Scene s = hrad::cornell_box();
  CHECK(s.name() == "cornell");
  CHECK(s.surfaces().size() == 8);
  CHECK(s.faces().size() == 17);
  CHECK(s.report().quads == 15);
  CHECK(s.report().triangles == 2);
  CHECK(s.report().triangulated == 1);
  CHECK(surface(s, "red_wall").mesh.n_faces() == 2);
  CHECK(s.report().warnings.empty());
  // The red wall quad is non-planar by about 0.8 mm (the reference data says so).
  const std::vector<glm::vec3> red = {
      {0.5528f, 0, 0}, {0.5496f, 0, 0.5592f}, {0.556f, 0.5488f, 0.5592f}, {0.556f, 0.5488f, 0}};
  const double dev = hrad::planarity_deviation(std::span<const glm::vec3>(red));
  CAPTURE(dev);
  CHECK(dev > 0.0006);
  CHECK(dev < 0.0010);
}

TEST_CASE("Cornell box: areas are the official ones", "[cornell]") {
  const hrad::Scene s = hrad::cornell_box();
  // The reference's areas in mm², to its printed precision.
  CHECK(surface_area(s, "floor") * 1e6 == Approx(308231.0).epsilon(2e-6));
  CHECK(surface_area(s, "ceiling") * 1e6 == Approx(310915.2).epsilon(2e-6));
  CHECK(surface_area(s, "back_wall") * 1e6 == Approx(303376.6).epsilon(2e-6));
  CHECK(surface_area(s, "green_wall") * 1e6 == Approx(306889.0).epsilon(2e-6));
  CHECK(surface_area(s, "light") * 1e6 == Approx(13650.0).epsilon(2e-6));
}

TEST_CASE("Cornell box: the light and the materials", "[cornell]") {
  const hrad::Scene s = hrad::cornell_box();
  CHECK(s.report().emitting_faces == 1);
  const hrad::InputFace* light = nullptr;
  for (const hrad::InputFace& f : s.faces())
    if (s.material_of(f).emits()) light = &f;
  REQUIRE(light != nullptr);
  CHECK(light->normal.y == Approx(-1.0f));
  const glm::dvec3 c = centroid(*light);
  CHECK(c.x == Approx(0.278).epsilon(1e-6));
  CHECK(c.z == Approx(0.2795).epsilon(1e-6));
  CHECK(0.5488 - c.y == Approx(0.0005).epsilon(1e-3));  // 0.5 mm below the ceiling
  const hrad::Material& m = s.material_of(*light);
  CHECK(m.emitted_radiance.x == Approx(18.387f));
  CHECK(m.emitted_radiance.y == Approx(10.9873f));
  CHECK(m.emitted_radiance.z == Approx(2.75357f));
  CHECK(m.reflectance.x == Approx(0.78f));
  // Emitted power Φ = A·π·L_e.
  const glm::dvec3 p = s.emitted_power();
  CHECK(p.x == Approx(0.01365 * std::numbers::pi * 18.387).epsilon(1e-5));
  CHECK(p.z == Approx(0.01365 * std::numbers::pi * 2.75357).epsilon(1e-5));

  auto rho = [&](const std::string& name) {
    const hrad::Surface& x = surface(s, name);
    return s.materials()[x.face_material(*x.mesh.faces_begin())].reflectance;
  };
  CHECK(rho("floor").x == Approx(0.885809f));
  CHECK(rho("tall_block").z == Approx(0.666422f));
  CHECK(rho("red_wall").y == Approx(0.0430135f));
  CHECK(rho("green_wall").y == Approx(0.37798f));
  for (const hrad::Material& mat : s.materials()) CHECK_FALSE(mat.double_sided);
}

TEST_CASE("Cornell box: room normals point in, block normals point out", "[cornell]") {
  const hrad::Scene s = hrad::cornell_box();
  const glm::dvec3 room_centre(0.278, 0.2744, 0.2796);
  const glm::dvec3 short_centre(0.186, 0.0825, 0.1685), tall_centre(0.3685, 0.165, 0.351);
  for (const hrad::InputFace& f : s.faces()) {
    const std::string& name = s.surfaces()[f.surface].name;
    const glm::dvec3 c = centroid(f), n(f.normal);
    CAPTURE(name, n.x, n.y, n.z);
    CHECK(glm::length(n) == Approx(1.0).epsilon(1e-6));
    if (name == "short_block")
      CHECK(glm::dot(n, c - short_centre) > 0.0);
    else if (name == "tall_block")
      CHECK(glm::dot(n, c - tall_centre) > 0.0);
    else
      CHECK(glm::dot(n, room_centre - c) > 0.0);
  }
}

TEST_CASE("Cornell box: the official camera", "[cornell]") {
  const hrad::Scene s = hrad::cornell_box();
  REQUIRE(s.cameras().size() == 1);
  const hrad::Camera& c = s.cameras()[0];
  CHECK(c.position.x == Approx(0.278f));
  CHECK(c.position.y == Approx(0.273f));
  CHECK(c.position.z == Approx(-0.8f));
  CHECK(c.direction.z == Approx(1.0f));
  CHECK(c.up.y == Approx(1.0f));
  CHECK(c.yfov * 180.0 / std::numbers::pi == Approx(39.3077).epsilon(1e-5));
  CHECK(c.aspect == 1.0f);
  // +x is the camera's left: the right vector direction × up points along -x.
  CHECK(glm::cross(c.direction, c.up).x == Approx(-1.0f));
}
