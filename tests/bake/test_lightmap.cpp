// bake_lightmap (bake/lightmap.hpp), on charts whose answers are known: a field linear over the
// surface is reproduced exactly in every fully covered texel (the mean of a linear field over the
// texel's samples is its value at their centroid, the texel's centre); padding grows a chart by
// exactly one ring of texels per pass (8-neighbour dilation of a rectangle is a rectangle) with
// each padded texel the mean of its filled neighbours; a mirrored chart bakes the same as the
// unmirrored one; a chart of zero area bakes nothing.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "hrad/bake/lightmap.hpp"

namespace {

// A 3 m × 2 m rectangle in the plane z = 1, mapped to uv [u0, u1] × [v0, v1] (two triangles).
std::vector<hrad::LightmapTriangle> rectangle(float u0, float v0, float u1, float v1) {
  const glm::vec3 p[4] = {{0, 0, 1}, {3, 0, 1}, {3, 2, 1}, {0, 2, 1}};
  const glm::vec2 t[4] = {{u0, v0}, {u1, v0}, {u1, v1}, {u0, v1}};
  return {{{t[0], t[1], t[2]}, {p[0], p[1], p[2]}, 7},
          {{t[0], t[2], t[3]}, {p[0], p[2], p[3]}, 7}};
}

glm::vec3 field(const glm::vec3& p) { return {1.0f + p.x, 2.0f + 0.5f * p.y, 3.0f + p.x - p.y}; }

// The surface point of texel (x, y)'s centre on a chart [u0, u1] × [v0, v1] of rectangle().
glm::vec3 point_of(int x, int y, int w, int h, float u0, float v0, float u1, float v1) {
  const float u = (float(x) + 0.5f) / float(w), v = (float(y) + 0.5f) / float(h);
  return {3.0f * (u - u0) / (u1 - u0), 2.0f * (v - v0) / (v1 - v0), 1.0f};
}

}  // namespace

TEST_CASE("Lightmap: a linear field is exact in every covered texel, and padding fills rings",
          "[bake]") {
  // The chart covers texels 8..55 × 16..47 of a 64 × 64 map exactly (edges on texel edges).
  const float u0 = 8.0f / 64, v0 = 16.0f / 64, u1 = 56.0f / 64, v1 = 48.0f / 64;
  const auto tris = rectangle(u0, v0, u1, v1);
  int faces_seen_wrong = 0;
  auto sample = [&](std::uint32_t face, glm::vec3 p) {
    faces_seen_wrong += face != 7;
    return field(p);
  };
  hrad::LightmapOptions opt;
  opt.padding = 3;
  const hrad::Lightmap map = hrad::bake_lightmap(tris, 64, 64, sample, opt);
  CHECK(faces_seen_wrong == 0);
  CHECK(map.covered == 48u * 32u);
  CHECK(map.samples == map.covered * 16);  // the diagonal's samples counted once (top-left rule)
  // Exactly the texels within Chebyshev distance 3 of the chart are padded.
  CHECK(map.padded == (48u + 6u) * (32u + 6u) - 48u * 32u);
  double worst = 0.0;
  int wrong_state = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const int dx = std::max({8 - x, x - 55, 0}), dy = std::max({16 - y, y - 47, 0});
      const int ring = std::max(dx, dy);
      const hrad::TexelState want = ring == 0   ? hrad::TexelState::covered
                                    : ring <= 3 ? hrad::TexelState::padded
                                                : hrad::TexelState::empty;
      wrong_state += map.at(x, y) != want;
      if (ring == 0) {
        const glm::vec3 f = field(point_of(x, y, 64, 64, u0, v0, u1, v1));
        worst = std::max(worst, double(glm::length(map.image(x, y) - f) / glm::length(f)));
      } else if (ring > 3) {
        CHECK(map.image(x, y) == glm::vec3(0.0f));
      }
    }
  INFO("worst relative error of a covered texel: " << worst);
  CHECK(wrong_state == 0);
  CHECK(worst < 1e-6);
  // A padded texel of the first ring beside the chart's left edge, away from corners, is the mean
  // of its three covered neighbours (its other neighbours are not yet filled when it is).
  const glm::vec3 mean = (map.image(8, 29) + map.image(8, 30) + map.image(8, 31)) / 3.0f;
  CHECK(glm::length(map.image(7, 30) - mean) < 1e-5f * glm::length(mean));
  // Bilinear filtering half a texel outside the chart blends with the padding, which continues
  // the edge's values: no dark seam (the value there stays within 1% of the edge texel's).
  const glm::vec3 seam = 0.5f * (map.image(7, 30) + map.image(8, 30));
  CHECK(glm::length(seam - map.image(8, 30)) < 0.01f * glm::length(map.image(8, 30)));
}

TEST_CASE("Lightmap: a mirrored chart bakes as the unmirrored one, and a zero-area chart bakes nothing",
          "[bake]") {
  auto sample = [](std::uint32_t, glm::vec3 p) { return field(p); };
  const auto straight = rectangle(0.125f, 0.25f, 0.875f, 0.75f);
  // Mirrored in u: u' = 1 − u, the chart the same texels, the surface the other way round.
  const auto mirrored = rectangle(0.875f, 0.25f, 0.125f, 0.75f);
  const hrad::Lightmap a = hrad::bake_lightmap(straight, 32, 32, sample);
  const hrad::Lightmap b = hrad::bake_lightmap(mirrored, 32, 32, sample);
  REQUIRE(a.covered == b.covered);
  double worst = 0.0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x)
      if (a.at(x, y) == hrad::TexelState::covered) {
        REQUIRE(b.at(31 - x, y) == hrad::TexelState::covered);
        worst = std::max(worst, double(glm::length(a.image(x, y) - b.image(31 - x, y))));
      }
  INFO("largest difference: " << worst);
  CHECK(worst < 1e-5);

  // A chart whose diagonal passes exactly through sample points (a square over the whole map):
  // by the top-left rule each sample counts once.
  const auto square = rectangle(0.0f, 0.0f, 1.0f, 1.0f);
  const hrad::Lightmap d = hrad::bake_lightmap(square, 8, 8, sample);
  CHECK(d.covered == 64);
  CHECK(d.samples == 64u * 16u);

  const auto flat = rectangle(0.5f, 0.25f, 0.5f, 0.75f);  // u0 == u1: no area in the map
  const hrad::Lightmap c = hrad::bake_lightmap(flat, 16, 16, sample);
  CHECK(c.covered == 0);
  CHECK(c.padded == 0);
  CHECK(c.samples == 0);
}

TEST_CASE("Lightmap with progress: the same map, shares rising to 1, and a cancel stops it",
          "[bake][progress]") {
  // The chart of the first test on a 512 × 512 map, 384 × 256 texels.
  const float u0 = 64.0f / 512, v0 = 128.0f / 512, u1 = 448.0f / 512, v1 = 384.0f / 512;
  const auto tris = rectangle(u0, v0, u1, v1);
  auto sample = [](std::uint32_t, glm::vec3 p) { return field(p); };
  const hrad::Lightmap plain = hrad::bake_lightmap(tris, 512, 512, sample);
  std::vector<double> shares;
  hrad::LightmapOptions opt;
  opt.progress = [&](double s) {
    shares.push_back(s);
    return true;
  };
  const hrad::Lightmap map = hrad::bake_lightmap(tris, 512, 512, sample, opt);
  CHECK_FALSE(map.cancelled);
  CHECK(map.covered == plain.covered);
  CHECK(map.samples == plain.samples);
  std::size_t differ = 0;
  for (int y = 0; y < 512; ++y)
    for (int x = 0; x < 512; ++x) differ += map.image(x, y) != plain.image(x, y);
  CHECK(differ == 0);
  // Each triangle's box is 385 × 257 texels (its far edges touch the next texel): 197 890 in
  // all, a report after each 65 536 or more (three), then the end.
  CHECK(shares.size() == 4);
  CHECK(std::is_sorted(shares.begin(), shares.end()));
  CHECK(shares.back() == 1.0);
  std::size_t calls = 0;
  opt.progress = [&](double) { return calls++ == 0; };  // stop at the second report
  const hrad::Lightmap stopped = hrad::bake_lightmap(tris, 512, 512, sample, opt);
  CHECK(stopped.cancelled);
  CHECK(calls == 2);
}
