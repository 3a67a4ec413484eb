// A pinhole camera, as glTF's perspective camera and the Cornell box's official one describe it.
#pragma once

#include <string>

#include <glm/vec3.hpp>

namespace hrad {

/// A perspective camera in scene units. `direction` and `up` are unit vectors (up orthogonal to
/// direction); `yfov` is the full vertical field of view in radians; `aspect` is width/height.
struct Camera {
  std::string name;
  glm::vec3 position{0.0f};
  glm::vec3 direction{0.0f, 0.0f, -1.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  float yfov = 0.8f;
  float aspect = 1.0f;
};

}  // namespace hrad
