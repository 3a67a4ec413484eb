// Tests of hrad/discontinuity/segment.hpp: which segments reach inside the face they lie on.
#include <vector>

#include <catch2/catch.hpp>
#include <glm/vec3.hpp>

#include "hrad/discontinuity/segment.hpp"

TEST_CASE("reaches_inside: a segment across a face does, one along its edge does not",
          "[discontinuity]") {
  const std::vector<glm::vec3> square = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  hrad::DiscontinuitySegment s;
  s.a = {0.3, 0.0, 0.0};
  s.b = {0.3, 1.0, 0.0};  // across
  CHECK(hrad::reaches_inside(s, std::span<const glm::vec3>(square), 1e-6));
  s.a = {0.2, 0.0, 0.0};
  s.b = {0.7, 0.0, 0.0};  // along the edge y = 0
  CHECK_FALSE(hrad::reaches_inside(s, std::span<const glm::vec3>(square), 1e-6));
  s.a = {1.0, 0.2, 0.0};
  s.b = {1.0, 0.9, 0.0};  // along the edge x = 1
  CHECK_FALSE(hrad::reaches_inside(s, std::span<const glm::vec3>(square), 1e-6));
  s.a = {0.5, 0.5, 0.0};  // a short one inside, 1e-3 from nothing
  s.b = {0.5, 0.6, 0.0};
  CHECK(hrad::reaches_inside(s, std::span<const glm::vec3>(square), 1e-6));
  s.a = {0.0, 1e-7, 0.0};  // its midpoint within the tolerance of the edge y = 0
  s.b = {1.0, 1e-7, 0.0};
  CHECK_FALSE(hrad::reaches_inside(s, std::span<const glm::vec3>(square), 1e-6));
  CHECK(hrad::reaches_inside(s, std::span<const glm::vec3>(square), 1e-8));
}
