// The built-in Cornell box: the measured box of the Cornell Program of Computer Graphics, with the
// linear-RGB materials of Mitsuba 3's RGB Cornell box (docs/reference/cornell_box.md).
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include "hrad/openmesh/scene_builder.hpp"

namespace hrad {

/// The Cornell box in metres (the official millimetres × 0.001), +y up, the camera at z = -0.8
/// looking along +z (the red wall on the image's left).
/// - Room: floor, ceiling, back wall, green wall (x = 0) and red wall, normals into the box. The
///   red wall is non-planar by about 0.8 mm and so becomes two triangles; every other face is a
///   planar convex quad and stays one.
/// - The light: 130 × 105 mm, 0.5 mm below a whole ceiling (y = 0.5483), facing -y.
/// - The short and tall blocks: five faces each (no bottom), normals outward.
/// Every material is one-sided. 17 faces: 15 quads and 2 triangles.
inline Scene cornell_box() {
  SceneBuilder b("cornell");
  const auto white = b.add_material({"white", {0.885809f, 0.698859f, 0.666422f}, {}, false});
  const auto red = b.add_material({"red", {0.570068f, 0.0430135f, 0.0443706f}, {}, false});
  const auto green = b.add_material({"green", {0.105421f, 0.37798f, 0.076425f}, {}, false});
  const auto light =
      b.add_material({"light", {0.78f, 0.78f, 0.78f}, {18.387f, 10.9873f, 2.75357f}, false});

  using Quad = std::array<glm::vec3, 4>;
  auto add = [&](const char* name, std::vector<Quad> quads, std::uint32_t material) {
    std::vector<glm::vec3> pos;
    std::vector<std::uint32_t> idx, sizes;
    for (const Quad& q : quads) {
      for (const glm::vec3& p : q) {
        idx.push_back(static_cast<std::uint32_t>(pos.size()));
        pos.push_back(p * 0.001f);  // millimetres to metres
      }
      sizes.push_back(4);
    }
    const std::uint32_t mats[] = {material};
    b.add_mesh({name, pos, idx, sizes, mats, {}});
  };
  add("floor", {{{{552.8f, 0, 0}, {0, 0, 0}, {0, 0, 559.2f}, {549.6f, 0, 559.2f}}}}, white);
  add("ceiling", {{{{556, 548.8f, 0}, {556, 548.8f, 559.2f}, {0, 548.8f, 559.2f}, {0, 548.8f, 0}}}},
      white);
  add("back_wall",
      {{{{549.6f, 0, 559.2f}, {0, 0, 559.2f}, {0, 548.8f, 559.2f}, {556, 548.8f, 559.2f}}}}, white);
  add("green_wall", {{{{0, 0, 559.2f}, {0, 0, 0}, {0, 548.8f, 0}, {0, 548.8f, 559.2f}}}}, green);
  add("red_wall",
      {{{{552.8f, 0, 0}, {549.6f, 0, 559.2f}, {556, 548.8f, 559.2f}, {556, 548.8f, 0}}}}, red);
  add("light", {{{{343, 548.3f, 227}, {343, 548.3f, 332}, {213, 548.3f, 332}, {213, 548.3f, 227}}}},
      light);
  add("short_block",
      {{{{130, 165, 65}, {82, 165, 225}, {240, 165, 272}, {290, 165, 114}}},
       {{{290, 0, 114}, {290, 165, 114}, {240, 165, 272}, {240, 0, 272}}},
       {{{130, 0, 65}, {130, 165, 65}, {290, 165, 114}, {290, 0, 114}}},
       {{{82, 0, 225}, {82, 165, 225}, {130, 165, 65}, {130, 0, 65}}},
       {{{240, 0, 272}, {240, 165, 272}, {82, 165, 225}, {82, 0, 225}}}},
      white);
  add("tall_block",
      {{{{423, 330, 247}, {265, 330, 296}, {314, 330, 456}, {472, 330, 406}}},
       {{{423, 0, 247}, {423, 330, 247}, {472, 330, 406}, {472, 0, 406}}},
       {{{472, 0, 406}, {472, 330, 406}, {314, 330, 456}, {314, 0, 456}}},
       {{{314, 0, 456}, {314, 330, 456}, {265, 330, 296}, {265, 0, 296}}},
       {{{265, 0, 296}, {265, 330, 296}, {423, 330, 247}, {423, 0, 247}}}},
      white);

  // The official camera: focal length 35 mm on a 25 mm square film.
  Camera cam;
  cam.name = "official";
  cam.position = {0.278f, 0.273f, -0.8f};
  cam.direction = {0, 0, 1};
  cam.up = {0, 1, 0};
  cam.yfov = 2.0f * std::atan(0.0125f / 0.035f);
  cam.aspect = 1.0f;
  b.add_camera(cam);
  return std::move(b).build("cornell");
}

}  // namespace hrad
