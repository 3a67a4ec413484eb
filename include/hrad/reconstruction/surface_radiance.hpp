// What a camera sees of a solved surface: the radiance B/π of a reconstruction at a point of an
// input face, on the side the ray hit. The one shading function that images, previews and
// reference comparisons share (embree/render.hpp's RadianceFunction).
#pragma once

#include <cstdint>
#include <numbers>
#include <span>

#include <glm/vec3.hpp>

#include "hrad/core/color.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/material.hpp"
#include "hrad/core/patch_forest.hpp"
#include "hrad/reconstruction/policy.hpp"

namespace hrad {

/// A function (face, point, front) → radiance B/π, in linear RGB, of reconstruction `rec` of
/// `forest` (built from `faces` and `materials`): the front root's value where the ray hit the
/// front, the back root's on the back of a double-sided face, and black on the back of a
/// one-sided face, which neither emits nor reflects. Images store radiance (docs/design.md,
/// "Radiometry"), so B is divided by π. Holds references to all four: they must outlive it.
/// Thread-safe when `rec` is (every hrad reconstruction is).
template <class Traits, class Rec>
  requires Reconstruction<Rec, typename Traits::Color>
auto surface_radiance(const PatchForest<Traits>& forest, std::span<const InputFace> faces,
                      std::span<const Material> materials, const Rec& rec) {
  using CT = ColorTraits<typename Traits::Color>;
  return [&forest, faces, materials, &rec](std::uint32_t face, glm::vec3 p,
                                           bool front) -> glm::vec3 {
    if (!front && !materials[faces[face].material].double_sided) return glm::vec3(0.0f);
    return CT::to_rgb(rec.at(forest.root_of_face(FaceIndex(face), !front), p)) *
           (1.0f / std::numbers::pi_v<float>);
  };
}

}  // namespace hrad
