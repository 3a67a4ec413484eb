// Tests of hrad/embree/discontinuities.hpp: a square lamp over a square plate above a floor, with
// a black tile under the plate's edge and a low wall standing on the floor. The traces on the
// floor and the parts of them whose critical lines the tile blocks are known in closed form
// (tests/discontinuity/test_wedge.cpp works them out); the wall's foot is a contact line.
#include <algorithm>
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "hrad/embree/discontinuities.hpp"

namespace {

using Kind = hrad::DiscontinuitySegment::Kind;

// The faces: 0 the floor [0, 1]² (up), 1 the lamp [0.4, 0.6]² at z = 1 (down), 2 the plate
// [0.3, 0.5]² at z = 0.5 (down), then with `tile` the tile x ∈ [0.2, 0.3], y ∈ [0, 0.3] at
// z = 0.25, and a wall y = 0.9, x ∈ [0.7, 0.9], z ∈ [0, 0.1] standing on the floor.
std::vector<hrad::InputFace> faces(bool tile) {
  std::vector<hrad::InputFace> f = {
      hrad::make_input_face({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, 0),
      hrad::make_input_face(
          {{0.4f, 0.4f, 1}, {0.4f, 0.6f, 1}, {0.6f, 0.6f, 1}, {0.6f, 0.4f, 1}}, 1),
      hrad::make_input_face(
          {{0.3f, 0.3f, 0.5f}, {0.3f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}, {0.5f, 0.3f, 0.5f}}, 2),
      hrad::make_input_face(
          {{0.7f, 0.9f, 0}, {0.9f, 0.9f, 0}, {0.9f, 0.9f, 0.1f}, {0.7f, 0.9f, 0.1f}}, 2)};
  if (tile)
    f.push_back(hrad::make_input_face(
        {{0.2f, 0.0f, 0.25f}, {0.2f, 0.3f, 0.25f}, {0.3f, 0.3f, 0.25f}, {0.3f, 0.0f, 0.25f}}, 2));
  return f;
}

std::vector<hrad::Material> materials() {
  hrad::Material floor, lamp, black;
  floor.reflectance = glm::vec3(0.5f);
  lamp.reflectance = glm::vec3(0.0f);
  lamp.emitted_radiance = glm::vec3(1.0f);
  black.reflectance = glm::vec3(0.0f);
  return {floor, lamp, black};
}

// The floor segments of kind `k` from the plate (face 2) with those features, y from low to high.
std::vector<std::pair<double, double>> plate_segments(const hrad::DiscontinuitySet& set, Kind k,
                                                      std::uint32_t ef, std::uint32_t of) {
  std::vector<std::pair<double, double>> out;
  for (const hrad::DiscontinuitySegment& s : set.segments)
    if (s.kind == k && s.receiver == 0 && s.occluder == 2 && s.emitter == 1 &&
        s.emitter_feature == ef && s.occluder_feature == of)
      out.emplace_back(std::min(s.a.y, s.b.y), std::max(s.a.y, s.b.y));
  return out;
}

}  // namespace

TEST_CASE("Discontinuities: a lamp over a plate, a tile blocking part of the penumbra's lines",
          "[embree][discontinuity]") {
  const std::vector<hrad::Material> mats = materials();
  for (const bool tile : {false, true}) {
    CAPTURE(tile);
    const std::vector<hrad::InputFace> f = faces(tile);
    const hrad::EmbreeVisibility vis(f);
    const hrad::DiscontinuitySet set = hrad::find_discontinuities(f, mats, vis);
    WARN((tile ? "with the tile: " : "without it: ") << set.segments.size() << " segments, " << set.wedges << " wedges, " << set.traces
                             << " traces, " << set.blocked << " blocked, " << set.seconds << " s");
    CHECK(set.emitters == 1);
    CHECK(set.skipped == 0);
    // The lamp's vertex (0.4, 0.4) past the plate's edge x = 0.3 traces x = 0.2, y ∈ [0.2, 0.6];
    // the tile blocks its critical lines below y = 0.8/3. The vertex (0.4, 0.6) past the same
    // edge traces y ∈ [0, 0.4], blocked below 0.2.
    const auto v0 = plate_segments(set, Kind::vertex_edge, 0, 0);
    const auto v1 = plate_segments(set, Kind::vertex_edge, 1, 0);
    REQUIRE(v0.size() == 1);
    REQUIRE(v1.size() == 1);
    CHECK(v0[0].first == Approx(tile ? 0.8 / 3.0 : 0.2).margin(2e-4));
    CHECK(v0[0].second == Approx(0.6).margin(1e-6));
    CHECK(v1[0].first == Approx(tile ? 0.2 : 0.0).margin(2e-4));
    CHECK(v1[0].second == Approx(0.4).margin(1e-6));
    // The plate's vertex (0.3, 0.3) seen from the lamp's edge x = 0.4 traces x = 0.2, y ∈ [0,
    // 0.2]: its critical lines all pass over the tile.
    const auto ev = plate_segments(set, Kind::edge_vertex, 0, 0);
    if (tile) {
      CHECK(ev.empty());
      CHECK(set.blocked > 0);
    } else {
      REQUIRE(ev.size() == 1);
      CHECK(ev[0].first == Approx(0.0).margin(1e-6));
      CHECK(ev[0].second == Approx(0.2).margin(1e-6));
    }
    // The wall's foot on the floor: a contact line, x ∈ [0.7, 0.9] at y = 0.9.
    const auto foot = std::count_if(set.segments.begin(), set.segments.end(), [](const auto& s) {
      return s.kind == Kind::contact && s.receiver == 0 && s.occluder == 3 &&
             std::abs(s.a.y - 0.9) < 1e-6 && std::abs(std::abs(s.b.x - s.a.x) - 0.2) < 1e-6;
    });
    CHECK(foot == 1);
  }
}
