// Baking a solution into a lightmap (core: GLM only): the triangles of a surface, laid out in its
// lightmap coordinates (glTF TEXCOORD_1), are rasterised into a texel grid; each covered texel
// averages the solution at the surface points of a grid of samples inside it, and a few rings of
// texels around each chart are filled from their neighbours (dilation), so that bilinear filtering
// at a chart's edge blends only with values from inside the chart, not with black.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/check.hpp"
#include "hrad/core/image.hpp"

namespace hrad {

/// One triangle of a surface in its lightmap: lightmap coordinates (u right, v down: v = 0 is
/// the image's top row, as in glTF) and surface positions of its corners, and the index of the
/// input face it lies on (passed to the sample function).
struct LightmapTriangle {
  std::array<glm::vec2, 3> uv{};
  std::array<glm::vec3, 3> position{};
  std::uint32_t face = 0;
};

/// How bake_lightmap() samples and pads.
///
/// | field             | type | default | meaning                                              |
/// |-------------------|------|---------|------------------------------------------------------|
/// | samples_per_axis  | int  | 4       | a texel is sampled on an s × s grid (16 points)      |
/// | padding           | int  | 4       | rings of texels filled around each chart by dilation |
struct LightmapOptions {
  int samples_per_axis = 4;
  int padding = 4;
  /// Told the share of the triangles' texels visited (after each 65 536 texels' samples, and 1
  /// at the end); returning false stops the bake (Lightmap::cancelled). A 4096² map at 4 × 4
  /// samples is 2.7·10⁸ sample tests.
  std::function<bool(double)> progress;
};

/// What a texel of a baked lightmap holds.
enum class TexelState : std::uint8_t {
  empty = 0,    ///< no chart, not padded: 0
  covered = 1,  ///< at least one sample point lies on a triangle: the mean of its samples
  padded = 2,   ///< filled by dilation: the mean of its already filled 8-neighbours
};

struct Lightmap {
  Image image;                     ///< width × height, row 0 at v = 0
  std::vector<TexelState> state;   ///< per texel, row-major
  std::size_t covered = 0, padded = 0;
  std::size_t samples = 0;  ///< sample points taken (calls of the sample function)
  bool cancelled = false;   ///< LightmapOptions::progress said to stop: the map is incomplete

  TexelState at(int x, int y) const { return state[std::size_t(y) * std::size_t(image.width()) + std::size_t(x)]; }
};

/// `glm::vec3 sample(std::uint32_t face, glm::vec3 point)`: the value at a surface point.
template <class F>
concept LightmapSample = std::invocable<const F&, std::uint32_t, glm::vec3> &&
                         std::convertible_to<std::invoke_result_t<const F&, std::uint32_t, glm::vec3>,
                                             glm::vec3>;

/// Bakes `sample` over `triangles` into a width × height lightmap.
///
/// Texel (x, y) covers [x/width, (x+1)/width] × [y/height, (y+1)/height] in (u, v). Its samples
/// are the centres of an s × s grid of sub-texels (no jitter: the same input gives the same map);
/// a sample inside a triangle (on an edge: by the top-left rule, so a sample on an edge two
/// triangles share counts once) maps to the surface point with the same barycentric
/// coordinates, and the texel's value is the mean of sample() over its samples inside any
/// triangle. A texel that a chart touches but no sample lands in stays empty and is padded. So a
/// covered texel holds the solution averaged over the part of its footprint on the surface: for a
/// field linear over a chart, exactly the field at that part's centroid.
///
/// Padding: `padding` passes, each filling every empty texel that has a filled 8-neighbour with
/// the mean of those neighbours (as filled before the pass).
///
/// Triangles whose lightmap coordinates have zero area are skipped; coordinates outside [0, 1]
/// are clipped to the map (no wrapping). Overlapping charts average where they overlap. Serial:
/// per triangle, s² point tests per texel of its bounding box, plus one sample() per covered
/// sample.
template <LightmapSample Sample>
Lightmap bake_lightmap(std::span<const LightmapTriangle> triangles, int width, int height,
                       const Sample& sample, const LightmapOptions& options = {}) {
  HRAD_CHECK_GT(width, 0);
  HRAD_CHECK_GT(height, 0);
  HRAD_CHECK_GT(options.samples_per_axis, 0);
  HRAD_CHECK_GE(options.padding, 0);
  const int s = options.samples_per_axis;
  const std::size_t texels = std::size_t(width) * std::size_t(height);
  std::vector<glm::dvec3> sum(texels, glm::dvec3(0.0));
  std::vector<std::uint32_t> count(texels, 0);
  Lightmap map;
  // A triangle in texel units, and the texels its box covers, clamped in double before
  // converting (coordinates far outside the map would not fit an int).
  struct Box {
    glm::dvec2 a, b, c;
    double area2;
    int x0, x1, y0, y1;
    std::size_t texels() const {
      return x1 < x0 || y1 < y0 ? 0 : std::size_t(x1 - x0 + 1) * std::size_t(y1 - y0 + 1);
    }
  };
  auto box_of = [&](const LightmapTriangle& t) {
    Box bx;
    bx.a = glm::dvec2(double(t.uv[0].x) * width, double(t.uv[0].y) * height);
    bx.b = glm::dvec2(double(t.uv[1].x) * width, double(t.uv[1].y) * height);
    bx.c = glm::dvec2(double(t.uv[2].x) * width, double(t.uv[2].y) * height);
    const glm::dvec2 &a = bx.a, &b = bx.b, &c = bx.c;
    bx.area2 = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    auto texel = [](double v, int n) { return int(std::floor(std::clamp(v, -1.0, double(n)))); };
    bx.x0 = std::max(0, texel(std::min({a.x, b.x, c.x}), width));
    bx.x1 = std::min(width - 1, texel(std::max({a.x, b.x, c.x}), width));
    bx.y0 = std::max(0, texel(std::min({a.y, b.y, c.y}), height));
    bx.y1 = std::min(height - 1, texel(std::max({a.y, b.y, c.y}), height));
    return bx;
  };
  // The progress: texels of the boxes visited, of all of them.
  std::size_t visited = 0, all = 0, next_report = 65536;
  if (options.progress)
    for (const LightmapTriangle& t : triangles) {
      const Box bx = box_of(t);
      if (std::abs(bx.area2) > 0.0 && std::isfinite(bx.area2)) all += bx.texels();
    }
  for (const LightmapTriangle& t : triangles) {
    const Box bx = box_of(t);
    const glm::dvec2 &a = bx.a, &b = bx.b, &c = bx.c;
    const double area2 = bx.area2;
    const int x0 = bx.x0, x1 = bx.x1, y0 = bx.y0, y1 = bx.y1;
    if (!(std::abs(area2) > 0.0) || !std::isfinite(area2)) continue;
    // The top-left rule (as GPUs rasterise): a sample exactly on an edge belongs to the triangle
    // for which that edge is a top or a left edge, so a sample on an edge two triangles share
    // counts once. Edges oriented for a positive area: (a, b), (b, c), (c, a), or reversed.
    const bool flip = area2 < 0.0;
    auto owns = [flip](const glm::dvec2& from, const glm::dvec2& to) {
      glm::dvec2 e = to - from;
      if (flip) e = -e;
      return e.y < 0.0 || (e.y == 0.0 && e.x > 0.0);
    };
    const bool own_bc = owns(b, c), own_ca = owns(c, a), own_ab = owns(a, b);
    for (int y = y0; y <= y1; ++y) {
      if (options.progress && x1 >= x0) {
        visited += std::size_t(x1 - x0 + 1);
        if (visited >= next_report) {
          next_report = visited + 65536;
          if (!options.progress(double(visited) / double(all))) {
            map.cancelled = true;
            return map;
          }
        }
      }
      for (int x = x0; x <= x1; ++x)
        for (int j = 0; j < s; ++j)
          for (int i = 0; i < s; ++i) {
            const glm::dvec2 p(x + (i + 0.5) / s, y + (j + 0.5) / s);
            // Barycentric coordinates, signed by the triangle's orientation in the map (a chart
            // may be mirrored).
            const double wa = ((b.x - p.x) * (c.y - p.y) - (b.y - p.y) * (c.x - p.x)) / area2;
            const double wb = ((c.x - p.x) * (a.y - p.y) - (c.y - p.y) * (a.x - p.x)) / area2;
            const double wc = ((a.x - p.x) * (b.y - p.y) - (a.y - p.y) * (b.x - p.x)) / area2;
            // wa is 0 on edge (b, c), wb on (c, a), wc on (a, b).
            if (wa < 0.0 || wb < 0.0 || wc < 0.0) continue;
            if ((wa == 0.0 && !own_bc) || (wb == 0.0 && !own_ca) || (wc == 0.0 && !own_ab)) continue;
            const glm::vec3 q = glm::vec3(wa * glm::dvec3(t.position[0]) +
                                          wb * glm::dvec3(t.position[1]) +
                                          wc * glm::dvec3(t.position[2]));
            const std::size_t k = std::size_t(y) * std::size_t(width) + std::size_t(x);
            sum[k] += glm::dvec3(glm::vec3(sample(t.face, q)));
            ++count[k];
            ++map.samples;
          }
    }
  }
  if (options.progress && !options.progress(1.0)) {
    map.cancelled = true;
    return map;
  }
  map.image = Image(width, height);
  map.state.assign(texels, TexelState::empty);
  for (std::size_t k = 0; k < texels; ++k)
    if (count[k] > 0) {
      map.image.pixels()[k] = glm::vec3(sum[k] / double(count[k]));
      map.state[k] = TexelState::covered;
      ++map.covered;
    }
  for (int pass = 0; pass < options.padding; ++pass) {
    const std::vector<TexelState> before = map.state;
    bool any = false;
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        const std::size_t k = std::size_t(y) * std::size_t(width) + std::size_t(x);
        if (before[k] != TexelState::empty) continue;
        glm::dvec3 acc(0.0);
        int n = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= width || ny >= height) continue;
            const std::size_t m = std::size_t(ny) * std::size_t(width) + std::size_t(nx);
            if (before[m] == TexelState::empty) continue;
            acc += glm::dvec3(map.image.pixels()[m]);
            ++n;
          }
        if (n == 0) continue;
        map.image.pixels()[k] = glm::vec3(acc / double(n));
        map.state[k] = TexelState::padded;
        ++map.padded;
        any = true;
      }
    if (!any) break;
  }
  return map;
}

}  // namespace hrad
