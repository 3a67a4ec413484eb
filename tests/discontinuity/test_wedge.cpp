// Tests of hrad/discontinuity/wedge.hpp: the critical surfaces of a square emitter over a square
// occluder parallel to a floor, whose traces are known in closed form (the projections of the
// occluder's edges from the emitter's vertices, and of its vertices from the emitter's edges),
// the cases where there is no trace, the parts of a trace whose critical lines a tile blocks, and
// tilted and triangle occluders and one touching the emitter's plane.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "discontinuity_test.hpp"
#include "hrad/discontinuity/wedge.hpp"

using hrad_test::same_segment;

namespace {

// The point where the line from `from` through `x` meets the plane z = 0.
glm::dvec3 onto_floor(const glm::dvec3& from, const glm::dvec3& x) {
  return from + (x - from) * (from.z / (from.z - x.z));
}

// A square [lo, hi]² at height z, counter-clockwise seen from below (its normal −z).
std::vector<glm::dvec3> square_facing_down(double lo, double hi, double z) {
  return {{lo, lo, z}, {lo, hi, z}, {hi, hi, z}, {hi, lo, z}};
}

// A lamp [0.4, 0.6]² at z = 1 facing down, a plate [0.3, 0.5]² at z = 0.5 (off-centre, so no two
// traces coincide), the floor [−2, 3]² at z = 0 facing up (every trace lies on it), and the
// lamp's and plate's wedges.
struct LampOverPlate {
  const glm::dvec3 down{0, 0, -1}, up{0, 0, 1};
  const std::vector<glm::dvec3> lamp = square_facing_down(0.4, 0.6, 1.0);
  const std::vector<glm::dvec3> plate = square_facing_down(0.3, 0.5, 0.5);
  const std::vector<glm::dvec3> floor = {{-2, -2, 0}, {3, -2, 0}, {3, 3, 0}, {-2, 3, 0}};
  const std::vector<hrad::Wedge> wedges = hrad::wedges(lamp, down, plate);
  // The wedge of that kind and those features.
  const hrad::Wedge& find(hrad::Wedge::Kind kind, std::uint32_t emitter,
                          std::uint32_t occluder) const {
    const auto it = std::find_if(wedges.begin(), wedges.end(), [&](const hrad::Wedge& w) {
      return w.kind == kind && w.emitter_feature == emitter && w.occluder_feature == occluder;
    });
    REQUIRE(it != wedges.end());
    return *it;
  }
};

}  // namespace

TEST_CASE("Wedges of a square lamp over a square plate trace the penumbra's lines on the floor",
          "[discontinuity][wedge]") {
  const LampOverPlate scene;
  const auto& [down, up, lamp, plate, floor, ws] = scene;
  // Four vertices by four edges, and four edges by four vertices.
  REQUIRE(ws.size() == 32);
  int ve = 0, ev = 0;
  for (const hrad::Wedge& w : ws) {
    CAPTURE(int(w.kind), w.emitter_feature, w.occluder_feature);
    const std::optional<hrad::WedgeTrace> t = hrad::trace(w, floor, up);
    REQUIRE(t);
    glm::dvec3 p, q;
    if (w.kind == hrad::Wedge::Kind::vertex_edge) {
      // The occluder edge seen from the lamp's vertex, projected onto the floor.
      const glm::dvec3 from = lamp[w.emitter_feature];
      p = onto_floor(from, plate[w.occluder_feature]);
      q = onto_floor(from, plate[(w.occluder_feature + 1) % 4]);
      ++ve;
    } else {
      // The plate's vertex seen from both ends of the lamp's edge.
      const glm::dvec3 v = plate[w.occluder_feature];
      p = onto_floor(lamp[w.emitter_feature], v);
      q = onto_floor(lamp[(w.emitter_feature + 1) % 4], v);
      ++ev;
    }
    // An EV wedge's trace runs from the projection through v of one end of the lamp's edge to
    // the other's; a VE wedge's, between the projections of the occluder edge's ends.
    CHECK(same_segment(*t, p, q, 1e-9));
  }
  CHECK(ve == 16);
  CHECK(ev == 16);
}

TEST_CASE("A wedge's trace is clipped to the receiver, and missing where they do not meet",
          "[discontinuity][wedge]") {
  const LampOverPlate scene;
  const auto& [down, up, lamp, plate, floor, ws] = scene;
  // The VE wedge of the lamp's vertex (0.4, 0.4) and the plate's edge x = 0.3 (from (0.3, 0.3)
  // to (0.3, 0.5)): on the floor the line x = 0.2, from y = 0.2 to y = 0.6.
  const hrad::Wedge* it = &scene.find(hrad::Wedge::Kind::vertex_edge, 0, 0);
  SECTION("a receiver that holds part of the trace clips it") {
    const std::vector<glm::dvec3> tile = {{0, 0.5, 0}, {1, 0.5, 0}, {1, 1, 0}, {0, 1, 0}};
    const auto t = hrad::trace(*it, tile, up);
    REQUIRE(t);
    CHECK(same_segment(*t, {0.2, 0.5, 0}, {0.2, 0.6, 0}, 1e-12));
  }
  SECTION("a receiver beside the trace, or between the emitter and the occluder, has none") {
    const std::vector<glm::dvec3> beside = {{0.5, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0.5, 1, 0}};
    CHECK_FALSE(hrad::trace(*it, beside, up));
    const std::vector<glm::dvec3> above = {{-1, -1, 0.7}, {2, -1, 0.7}, {2, 2, 0.7}, {-1, 2, 0.7}};
    CHECK_FALSE(hrad::trace(*it, above, up));
  }
  SECTION("a receiver parallel to the wedge has none") {
    // The wedge's plane holds the lamp's vertex and the plate's edge x = 0.3; a wall in a plane
    // parallel to it, a little off.
    const glm::dvec3 n = it->normal;
    const glm::dvec3 o = it->base0 + 0.01 * n;
    const glm::dvec3 u = glm::normalize(it->base1 - it->base0), v = glm::cross(n, u);
    const std::vector<glm::dvec3> wall = {o - u - v, o + u - v, o + u + v, o - u + v};
    CHECK_FALSE(hrad::trace(*it, wall, n));
  }
  SECTION("an occluder behind the emitter's plane makes no wedge") {
    const std::vector<glm::dvec3> behind = square_facing_down(0.3, 0.5, 1.5);
    CHECK(hrad::wedges(lamp, down, behind).empty());
  }
}

TEST_CASE("A trace is kept where its critical lines are clear of other surfaces",
          "[discontinuity][wedge]") {
  // The lamp and plate above, and a black tile x ∈ [0.2, 0.3], y ∈ [0, 0.3] at z = 0.25 below
  // the plate's edge x = 0.3. The VE wedge of the lamp's vertex p = (0.4, 0.4, 1) and that edge
  // traces x = 0.2, y from 0.2 to 0.6 on the floor; the critical line to floor point y_f passes
  // the edge at y_e = (y_f + 0.4) / 2 and z = 0.25 at y = (3·y_f + 0.4) / 4, over the tile while
  // y_f < 0.8 / 3: the trace is a real boundary only from there on.
  const LampOverPlate scene;
  const auto& [down, up, lamp, plate, floor, ws] = scene;
  // Whether the open segment (a, b) misses the tile (brute force: where it crosses z = 0.25).
  auto misses_tile = [](const glm::dvec3& a, const glm::dvec3& b) {
    const double z = 0.25;
    if ((a.z - z) * (b.z - z) >= 0.0) return true;
    const glm::dvec3 c = a + (b - a) * ((z - a.z) / (b.z - a.z));
    return !(c.x > 0.2 && c.x < 0.3 && c.y > 0.0 && c.y < 0.3);
  };
  const hrad::Wedge* it = &scene.find(hrad::Wedge::Kind::vertex_edge, 0, 0);
  const auto t = hrad::trace(*it, floor, up);
  REQUIRE(t);
  // The critical line of a trace point passes the plate's edge and the lamp's vertex.
  const glm::dvec3 mid = 0.5 * (t->a + t->b);
  const hrad::CriticalLine line = hrad::critical_line(*it, lamp, mid);
  CHECK(glm::distance(line.emitter_point, lamp[0]) < 1e-12);
  CHECK(std::abs(line.occluder_point.x - 0.3) < 1e-12);
  CHECK(std::abs(line.occluder_point.y - (mid.y + 0.4) / 2) < 1e-12);
  const auto parts = hrad::clear_parts(*it, lamp, *t, misses_tile);
  REQUIRE(parts.size() == 1);
  // The clear part in floor coordinates: y from 0.8/3 to 0.6.
  const glm::dvec3 p0 = t->a + parts[0].first * (t->b - t->a);
  const glm::dvec3 p1 = t->a + parts[0].second * (t->b - t->a);
  const double lo = std::min(p0.y, p1.y), hi = std::max(p0.y, p1.y);
  CHECK(std::abs(lo - 0.8 / 3.0) < 1e-4);
  CHECK(std::abs(hi - 0.6) < 1e-12);
  // Nothing in the way: the whole trace; everything in the way: none. An EV wedge alike (the
  // lamp's edge from (0.4, 0.4) to (0.4, 0.6) and the plate's vertex (0.3, 0.3)).
  const auto always = [](const glm::dvec3&, const glm::dvec3&) { return true; };
  const auto never = [](const glm::dvec3&, const glm::dvec3&) { return false; };
  CHECK(hrad::clear_parts(*it, lamp, *t, always) ==
        std::vector<std::pair<double, double>>{{0.0, 1.0}});
  CHECK(hrad::clear_parts(*it, lamp, *t, never).empty());
  const hrad::Wedge* ev = &scene.find(hrad::Wedge::Kind::edge_vertex, 0, 0);
  const auto te = hrad::trace(*ev, floor, up);
  REQUIRE(te);
  const glm::dvec3 q = 0.25 * te->a + 0.75 * te->b;
  const hrad::CriticalLine el = hrad::critical_line(*ev, lamp, q);
  // On the lamp's edge x = 0.4, and on the line from q through the plate's vertex.
  CHECK(std::abs(el.emitter_point.x - 0.4) < 1e-12);
  CHECK(std::abs(el.emitter_point.z - 1.0) < 1e-12);
  CHECK(glm::distance(el.occluder_point, plate[0]) < 1e-12);
  const glm::dvec3 d1 = glm::normalize(el.occluder_point - q),
                   d2 = glm::normalize(el.emitter_point - el.occluder_point);
  CHECK(glm::length(glm::cross(d1, d2)) < 1e-9);
}

TEST_CASE("Wedges of tilted and triangle occluders, and of a wall touching the emitter's plane",
          "[discontinuity][wedge]") {
  const LampOverPlate scene;
  const auto& [down, up, lamp, plate, floor, ws] = scene;
  // A triangle and a tilted quad: every trace is still the projection of the occluder's
  // features from the lamp's, whatever their heights.
  const std::vector<std::vector<glm::dvec3>> occluders = {
      {{0.3, 0.3, 0.5}, {0.5, 0.35, 0.6}, {0.35, 0.55, 0.4}},
      {{0.3, 0.3, 0.4}, {0.3, 0.5, 0.4}, {0.5, 0.5, 0.6}, {0.5, 0.3, 0.6}}};
  for (const auto& occ : occluders) {
    CAPTURE(occ.size());
    const std::vector<hrad::Wedge> own = hrad::wedges(lamp, down, occ);
    REQUIRE(own.size() == 2 * 4 * occ.size());
    for (const hrad::Wedge& w : own) {
      const auto t = hrad::trace(w, floor, up);
      REQUIRE(t);
      const std::size_t k = occ.size();
      // VE: the edge's ends from the lamp's vertex; EV: the vertex from the lamp edge's ends.
      const glm::dvec3 p = onto_floor(lamp[w.emitter_feature], occ[w.occluder_feature]);
      const glm::dvec3 q =
          w.kind == hrad::Wedge::Kind::vertex_edge
              ? onto_floor(lamp[w.emitter_feature], occ[(w.occluder_feature + 1) % k])
              : onto_floor(lamp[(w.emitter_feature + 1) % 4], occ[w.occluder_feature]);
      CHECK(same_segment(*t, p, q, 1e-9));
    }
  }
  // A wall x = 0.7, y ∈ [0.3, 0.7], from the floor up to the lamp's plane z = 1. The lamp's
  // vertex (0.6, 0.6) past its edge at y = 0.3 casts a line from the wall's foot (0.7, 0.3)
  // away from the lamp, along (0.1, −0.3), to the floor's edge y = −2 at x = 0.7 + 2.3 / 3; the
  // top of that edge, in the lamp's plane, projects to infinity.
  const std::vector<glm::dvec3> wall = {
      {0.7, 0.7, 0}, {0.7, 0.3, 0}, {0.7, 0.3, 1}, {0.7, 0.7, 1}};
  const std::vector<hrad::Wedge> own = hrad::wedges(lamp, down, wall);
  const auto it = std::find_if(own.begin(), own.end(), [](const hrad::Wedge& w) {
    return w.kind == hrad::Wedge::Kind::vertex_edge && w.emitter_feature == 2 &&
           w.occluder_feature == 1;
  });
  REQUIRE(it != own.end());
  const auto t = hrad::trace(*it, floor, up);
  REQUIRE(t);
  CHECK(same_segment(*t, {0.7, 0.3, 0}, {0.7 + 2.3 / 3.0, -2.0, 0}, 1e-9));
  // Its top edge lies in the lamp's plane, its vertices there make no EV wedge.
  for (const hrad::Wedge& w : own) {
    if (w.kind == hrad::Wedge::Kind::vertex_edge) CHECK(w.occluder_feature != 2);
    if (w.kind == hrad::Wedge::Kind::edge_vertex) CHECK(w.occluder_feature < 2);
  }
}
