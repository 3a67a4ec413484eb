// Material validation and the radiometric convention E = π·L_e (docs/design.md).
#include <catch2/catch.hpp>

#include <limits>
#include <numbers>

#include "hrad/core/material.hpp"

TEST_CASE("emission is pi times the emitted radiance", "[material]") {
  hrad::Material m{"light", {0.78f, 0.78f, 0.78f}, {18.387f, 10.9873f, 2.75357f}, false};
  CHECK(m.emits());
  CHECK(m.emission().x == Approx(std::numbers::pi * 18.387).epsilon(1e-6));
  CHECK(m.emission().z == Approx(std::numbers::pi * 2.75357).epsilon(1e-6));
  CHECK_FALSE(hrad::Material{"wall", {0.5f, 0.5f, 0.5f}, {}, false}.emits());
  CHECK_NOTHROW(hrad::validate(m, "test"));
}

TEST_CASE("invalid materials are input errors that name the material", "[material]") {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  auto bad = [](glm::vec3 rho, glm::vec3 le) { return hrad::Material{"paint", rho, le, false}; };
  using Catch::Contains;
  CHECK_THROWS_WITH(hrad::validate(bad({1.5f, 0, 0}, {}), "a.gltf"),
                    Contains("a.gltf") && Contains("'paint'") && Contains("outside [0, 1]"));
  CHECK_THROWS_WITH(hrad::validate(bad({0, -0.01f, 0}, {}), "s"), Contains("reflectance channel 1"));
  CHECK_THROWS_WITH(hrad::validate(bad({nan, 0, 0}, {}), "s"), Contains("reflectance"));
  CHECK_THROWS_WITH(hrad::validate(bad({}, {0, 0, -1}), "s"), Contains("emitted radiance channel 2"));
  CHECK_THROWS_WITH(hrad::validate(bad({}, {inf, 0, 0}), "s"), Contains("finite"));
  CHECK_NOTHROW(hrad::validate(bad({1, 1, 1}, {0, 0, 0}), "s"));  // the bounds are allowed
  CHECK_NOTHROW(hrad::validate(bad({0, 0, 0}, {1e9f, 0, 0}), "s"));
}
