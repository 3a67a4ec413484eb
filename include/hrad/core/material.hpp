// A diffuse material: what the radiosity equation needs of a surface (docs/design.md, "Radiometry").
#pragma once

#include <cmath>
#include <numbers>
#include <string>

#include <glm/vec3.hpp>

#include "hrad/core/error.hpp"

namespace hrad {

/// A Lambertian material in linear RGB.
/// - `reflectance` ρ: diffuse reflectance per channel, each in [0, 1].
/// - `emitted_radiance` L_e (W·sr⁻¹·m⁻²), constant over the surface; the emitted radiosity is
///   E = π·L_e (see emission()).
/// - `double_sided`: a one-sided face emits, reflects and receives on the side its
///   counter-clockwise normal points to; a double-sided one gets a patch on each side.
struct Material {
  std::string name;
  glm::vec3 reflectance{0.0f};
  glm::vec3 emitted_radiance{0.0f};
  bool double_sided = false;

  /// Emitted radiosity E = π·L_e in W/m².
  glm::vec3 emission() const { return std::numbers::pi_v<float> * emitted_radiance; }
  bool emits() const {
    return emitted_radiance.x > 0.0f || emitted_radiance.y > 0.0f || emitted_radiance.z > 0.0f;
  }
};

/// Throws InputError (naming `source` and the material) unless ρ is finite and in [0, 1] and
/// L_e is finite and non-negative.
inline void validate(const Material& m, const std::string& source) {
  auto name = [&] { return "material '" + m.name + "'"; };
  for (int c = 0; c < 3; ++c) {
    const float r = m.reflectance[c];
    if (!std::isfinite(r) || r < 0.0f || r > 1.0f)
      HRAD_THROW(InputError(source, name() + ": reflectance channel " + std::to_string(c) + " is " +
                                   std::to_string(r) + ", outside [0, 1]"));
    const float l = m.emitted_radiance[c];
    if (!std::isfinite(l) || l < 0.0f)
      HRAD_THROW(InputError(source, name() + ": emitted radiance channel " + std::to_string(c) +
                                   " is " + std::to_string(l) +
                                   " (must be finite and non-negative)"));
  }
}

}  // namespace hrad
