// Tests of hrad/discontinuity/contact.hpp: where a box standing on a floor, a wall piercing it,
// and faces that only touch it meet the floor, against the segments known from the geometry.
#include <vector>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "discontinuity_test.hpp"
#include "hrad/discontinuity/contact.hpp"

namespace {

bool same_segment(const hrad::WedgeTrace& t, const glm::dvec3& p, const glm::dvec3& q) {
  return hrad_test::same_segment(t, p, q, 1e-12);
}

const std::vector<glm::dvec3> kFloor = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
const glm::dvec3 kUp(0, 0, 1);
constexpr double kTolerance = 1e-9;

}  // namespace

TEST_CASE("Contact: a box standing on the floor meets it along its sides' bottom edges",
          "[discontinuity][contact]") {
  // The box [0.2, 0.6] × [0.3, 0.7] × [0, 0.5]: each side's bottom edge is a D⁰ line.
  const double x0 = 0.2, x1 = 0.6, y0 = 0.3, y1 = 0.7, h = 0.5;
  const std::vector<std::vector<glm::dvec3>> sides = {
      {{x0, y0, 0}, {x1, y0, 0}, {x1, y0, h}, {x0, y0, h}},
      {{x1, y0, 0}, {x1, y1, 0}, {x1, y1, h}, {x1, y0, h}},
      {{x1, y1, 0}, {x0, y1, 0}, {x0, y1, h}, {x1, y1, h}},
      {{x0, y1, 0}, {x0, y0, 0}, {x0, y0, h}, {x0, y1, h}}};
  for (const auto& side : sides) {
    const auto c = hrad::contact(side, kFloor, kUp, kTolerance);
    REQUIRE(c);
    CHECK(same_segment(*c, side[0], side[1]));
  }
  // Its top, clear of the floor, and its bottom, lying in it, meet it in no line.
  const std::vector<glm::dvec3> top = {{x0, y0, h}, {x1, y0, h}, {x1, y1, h}, {x0, y1, h}};
  const std::vector<glm::dvec3> bottom = {{x0, y0, 0}, {x0, y1, 0}, {x1, y1, 0}, {x1, y0, 0}};
  CHECK_FALSE(hrad::contact(top, kFloor, kUp, kTolerance));
  CHECK_FALSE(hrad::contact(bottom, kFloor, kUp, kTolerance));
}

TEST_CASE("Contact: a wall through the floor, a wall past its edge, and a corner touching it",
          "[discontinuity][contact]") {
  // A wall x = 0.5 from z = −0.2 to 0.3 crosses the floor along y ∈ [0.1, 0.4].
  const std::vector<glm::dvec3> through = {
      {0.5, 0.1, -0.2}, {0.5, 0.4, -0.2}, {0.5, 0.4, 0.3}, {0.5, 0.1, 0.3}};
  const auto c = hrad::contact(through, kFloor, kUp, kTolerance);
  REQUIRE(c);
  CHECK(same_segment(*c, {0.5, 0.1, 0}, {0.5, 0.4, 0}));
  // A wall standing along y = 0.2 from x = −0.5 to 0.5: clipped to the floor, x ∈ [0, 0.5].
  const std::vector<glm::dvec3> past = {
      {-0.5, 0.2, 0}, {0.5, 0.2, 0}, {0.5, 0.2, 1}, {-0.5, 0.2, 1}};
  const auto d = hrad::contact(past, kFloor, kUp, kTolerance);
  REQUIRE(d);
  CHECK(same_segment(*d, {0, 0.2, 0}, {0.5, 0.2, 0}));
  // Beside the floor altogether: nothing.
  const std::vector<glm::dvec3> beside = {{2, 0.2, 0}, {3, 0.2, 0}, {3, 0.2, 1}, {2, 0.2, 1}};
  CHECK_FALSE(hrad::contact(beside, kFloor, kUp, kTolerance));
  // A triangle touching the floor at one corner only.
  const std::vector<glm::dvec3> corner = {{0.5, 0.5, 0}, {0.7, 0.5, 0.4}, {0.5, 0.7, 0.4}};
  CHECK_FALSE(hrad::contact(corner, kFloor, kUp, kTolerance));
  // A side 1e-10 above the floor is standing on it within the tolerance; 1e-6 above, it is not.
  const std::vector<glm::dvec3> near = {
      {0.2, 0.5, 1e-10}, {0.6, 0.5, 1e-10}, {0.6, 0.5, 1}, {0.2, 0.5, 1}};
  const std::vector<glm::dvec3> above = {
      {0.2, 0.5, 1e-6}, {0.6, 0.5, 1e-6}, {0.6, 0.5, 1}, {0.2, 0.5, 1}};
  CHECK(hrad::contact(near, kFloor, kUp, kTolerance));
  CHECK_FALSE(hrad::contact(above, kFloor, kUp, kTolerance));
}
