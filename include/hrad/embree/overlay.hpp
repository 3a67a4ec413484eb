// Lines drawn over a rendered picture: the discontinuity segments a mesh was cut along and the
// element edges of a solution, as a camera sees them, hidden where a surface stands in front (an
// Embree ray from the camera to each point), so that one can see where the light's boundaries
// are and how the elements follow them (`hrad solve --render-discontinuities`).
#pragma once

#include <algorithm>
#include <cmath>
#include <span>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/camera.hpp"
#include "hrad/core/image.hpp"
#include "hrad/embree/render.hpp"
#include "hrad/embree/visibility.hpp"

namespace hrad {

/// One line to draw, in scene coordinates.
struct OverlayLine {
  glm::vec3 a{0.0f}, b{0.0f};
};

/// Colours the pixels of `image` (rendered from `camera` at its size, as render() does) that the
/// visible points of each line fall in with `colour`: every line sampled at half a pixel's
/// spacing in the picture, a point drawn when it lies before the camera and no surface is nearer
/// than it along the ray (within `depth_tolerance` of its distance: the line lies on a surface).
inline void draw_lines(Image& image, const EmbreeVisibility& vis, const Camera& camera,
                       std::span<const OverlayLine> lines, const glm::vec3& colour,
                       float depth_tolerance = 1e-3f) {
  if (image.empty()) return;
  const detail::PinholeFrame f = detail::pinhole_frame(camera, image.width(), image.height());
  // The pixel (as floats) a point projects to; false behind the camera.
  auto project = [&](const glm::vec3& x, glm::vec2& px) {
    const glm::vec3 d = x - f.position;
    const float z = glm::dot(d, f.forward);
    if (!(z > 0.0f)) return false;
    const float u = 0.5f * (glm::dot(d, f.right) / (z * f.tan_half_x) + 1.0f);
    const float v = 0.5f * (1.0f - glm::dot(d, f.up) / (z * f.tan_half_y));
    px = {u * float(image.width()), v * float(image.height())};
    return true;
  };
  for (const OverlayLine& l : lines) {
    glm::vec2 pa, pb;
    const bool ia = project(l.a, pa), ib = project(l.b, pb);
    // Samples by the longer of the two projections (or a fixed count when an end is behind).
    const float span = ia && ib ? glm::length(pb - pa) : 512.0f;
    const int n = std::max(1, int(std::ceil(2.0f * std::min(span, 8192.0f))));
    for (int k = 0; k <= n; ++k) {
      const glm::vec3 x = l.a + (float(k) / float(n)) * (l.b - l.a);
      glm::vec2 p;
      if (!project(x, p)) continue;
      const int px = int(std::floor(p.x)), py = int(std::floor(p.y));
      if (px < 0 || py < 0 || px >= image.width() || py >= image.height()) continue;
      const glm::vec3 d = x - f.position;
      const float dist = glm::length(d);
      const auto hit = vis.nearest_hit(f.position, d / dist);
      if (hit && hit->t < dist * (1.0f - depth_tolerance)) continue;  // something in front
      image(px, py) = colour;
    }
  }
}

}  // namespace hrad
