// What the tests of hrad/classic share: grey materials and the unit box of
// docs/reference/analytic_radiosity.md as InputFaces (core only, no SceneBuilder).
#pragma once

#include <array>
#include <cstdint>
#include <numbers>
#include <vector>

#include <glm/vec3.hpp>

#include "hrad/core/input_face.hpp"
#include "hrad/core/material.hpp"

namespace classic_test {

/// A grey, one-sided material of reflectance `rho` emitting the radiosity `e` (L_e = e / π).
inline hrad::Material grey(float rho, float e = 0.0f) {
  return {"grey", glm::vec3(rho), glm::vec3(e / std::numbers::pi_v<float>), false};
}

/// The unit box, normals into it; face f gets material face_material[f]: floor (y = 0), ceiling,
/// x = 0, x = 1, z = 0, z = 1.
inline std::vector<hrad::InputFace> box(const std::array<std::uint32_t, 6>& face_material) {
  using glm::vec3;
  const std::array<std::array<vec3, 4>, 6> q = {{
      {{{0, 0, 1}, {1, 0, 1}, {1, 0, 0}, {0, 0, 0}}},
      {{{1, 1, 0}, {1, 1, 1}, {0, 1, 1}, {0, 1, 0}}},
      {{{0, 1, 0}, {0, 1, 1}, {0, 0, 1}, {0, 0, 0}}},
      {{{1, 0, 1}, {1, 1, 1}, {1, 1, 0}, {1, 0, 0}}},
      {{{1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 0}}},
      {{{0, 1, 1}, {1, 1, 1}, {1, 0, 1}, {0, 0, 1}}},
  }};
  std::vector<hrad::InputFace> faces;
  for (std::size_t f = 0; f < 6; ++f)
    faces.push_back(hrad::make_input_face({q[f][0], q[f][1], q[f][2], q[f][3]}, face_material[f]));
  return faces;
}

}  // namespace classic_test
