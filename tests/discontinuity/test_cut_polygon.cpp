// Tests of hrad/discontinuity/cut_polygon.hpp: a unit square cut along segments, whose pieces
// are known by hand; every piece convex and wound as the face, their areas summing to the
// face's, and every segment lying along the pieces' edges.
#include <algorithm>
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/discontinuity/cut_polygon.hpp"

namespace {

using V = glm::dvec3;
const V up(0.0, 0.0, 1.0);
const std::vector<V> square = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};

double signed_area(const std::vector<V>& p) {
  V s(0.0);
  for (std::size_t i = 0; i < p.size(); ++i) s += glm::cross(p[i], p[(i + 1) % p.size()]);
  return 0.5 * glm::dot(s, up);
}

// Every turn of the piece is to the left (strictly, or straight within rounding).
bool convex(const std::vector<V>& p) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    const V &a = p[i], &b = p[(i + 1) % p.size()], &c = p[(i + 2) % p.size()];
    if (glm::dot(glm::cross(b - a, c - b), up) < -1e-12) return false;
  }
  return true;
}

// The distance from x to the nearest edge of any piece.
double to_edges(const std::vector<std::vector<V>>& pieces, const V& x) {
  double best = HUGE_VAL;
  for (const auto& p : pieces)
    for (std::size_t i = 0; i < p.size(); ++i) {
      const V a = p[i], d = p[(i + 1) % p.size()] - a;
      const double t = std::clamp(glm::dot(x - a, d) / glm::dot(d, d), 0.0, 1.0);
      best = std::min(best, glm::distance(x, a + t * d));
    }
  return best;
}

std::vector<double> areas(const hrad::CutPolygonResult& r) {
  std::vector<double> a;
  for (const auto& p : r.pieces) a.push_back(signed_area(p));
  std::sort(a.begin(), a.end());
  return a;
}

}  // namespace

TEST_CASE("cut_polygon: a square cut across, then by a segment ending inside one half",
          "[discontinuity]") {
  // x = 0.5 across the square, then y = 0.5 from x = 0 to x = 0.25: the second cuts the left
  // half only, through (the BSP's edge beyond the segment's end), not the right one.
  const std::vector<hrad::WedgeTrace> s = {{{0.5, -0.2, 0}, {0.5, 1.3, 0}},
                                           {{0.0, 0.5, 0}, {0.25, 0.5, 0}}};
  const hrad::CutPolygonResult r = hrad::cut_polygon(square, up, s);
  REQUIRE(r.pieces.size() == 3);
  CHECK(r.segments_used == 2);
  CHECK(r.segments_skipped == 0);
  const std::vector<double> a = areas(r);
  CHECK(a[0] == Approx(0.25).epsilon(1e-12));
  CHECK(a[1] == Approx(0.25).epsilon(1e-12));
  CHECK(a[2] == Approx(0.5).epsilon(1e-12));
  for (const auto& p : r.pieces) CHECK(convex(p));
}

TEST_CASE("cut_polygon: crossing segments run along the pieces' edges, areas summing to the face's",
          "[discontinuity]") {
  // Four oblique segments through a tilted quad's plane, two of them crossing inside it.
  const std::vector<V> quad = {{0, 0, 0}, {2, 0.2, 0}, {1.8, 1.5, 0}, {0.1, 1.2, 0}};
  const std::vector<hrad::WedgeTrace> s = {{{0.1, 0.1, 0}, {1.7, 1.3, 0}},
                                           {{0.2, 1.1, 0}, {1.9, 0.3, 0}},
                                           {{0.9, -1.0, 0}, {1.1, 3.0, 0}},
                                           {{0.3, 0.5, 0}, {0.6, 0.55, 0}}};
  const hrad::CutPolygonResult r = hrad::cut_polygon(quad, up, s);
  CHECK(r.segments_used == 4);
  // 2, then 4 (the second crosses the first inside), then the third crosses the four pieces it
  // meets... at least one split per segment.
  CHECK(r.pieces.size() >= 5);
  double total = 0.0;
  for (const auto& p : r.pieces) {
    CHECK(convex(p));
    CHECK(signed_area(p) > 0.0);  // wound as the face
    total += signed_area(p);
  }
  CHECK(total == Approx(signed_area(quad)).epsilon(1e-12));
  // Every point of every segment inside the quad is on a piece's edge.
  for (const hrad::WedgeTrace& t : s)
    for (int k = 0; k <= 50; ++k) {
      const V x = t.a + (double(k) / 50.0) * (t.b - t.a);
      bool inside = true;
      for (std::size_t i = 0; i < quad.size(); ++i)
        inside = inside && glm::dot(glm::cross(quad[(i + 1) % 4] - quad[i], x - quad[i]), up) > 0;
      if (inside) CHECK(to_edges(r.pieces, x) < 1e-12);
    }
}

TEST_CASE("cut_polygon: what does not cut", "[discontinuity]") {
  // Along the boundary, outside, shorter than the tolerance, or a piece too small.
  const std::vector<hrad::WedgeTrace> s = {{{0, 0, 0}, {0, 1, 0}},
                                           {{1.5, 0, 0}, {1.5, 1, 0}},
                                           {{0.5, 0.5, 0}, {0.5, 0.5 + 1e-12, 0}}};
  const hrad::CutPolygonResult none = hrad::cut_polygon(square, up, s);
  CHECK(none.pieces.size() == 1);
  CHECK(none.segments_used == 0);
  CHECK(none.segments_skipped == 0);
  hrad::CutOptions o;
  o.min_area = 0.01;
  const std::vector<hrad::WedgeTrace> thin = {{{0.005, 0, 0}, {0.005, 1, 0}}};
  const hrad::CutPolygonResult small = hrad::cut_polygon(square, up, thin, o);
  CHECK(small.pieces.size() == 1);
  CHECK(small.segments_skipped == 1);
  o.min_area = 0.0;
  o.max_pieces = 2;
  const std::vector<hrad::WedgeTrace> two = {{{0.5, 0, 0}, {0.5, 1, 0}},
                                             {{0, 0.5, 0}, {1, 0.5, 0}}};
  const hrad::CutPolygonResult limited = hrad::cut_polygon(square, up, two, o);
  CHECK(limited.pieces.size() == 2);
  CHECK(limited.segments_used == 1);
  CHECK(limited.segments_skipped == 1);
}

TEST_CASE("cut_polygon: two pieces either side of an edge get the same crossing point",
          "[discontinuity]") {
  // Two triangles sharing the diagonal (0,0)-(1,1), cut by one line across both: the point on
  // the diagonal is the same double in each (the crossing is made from the edge's ends in one
  // order).
  const std::vector<V> lower = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
  const std::vector<V> upper = {{0, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const std::vector<hrad::WedgeTrace> s = {{{0.0, 0.1, 0}, {1.0, 0.7, 0}}};
  const auto a = hrad::cut_polygon(lower, up, s), b = hrad::cut_polygon(upper, up, s);
  REQUIRE(a.pieces.size() == 2);
  REQUIRE(b.pieces.size() == 2);
  auto on_diagonal = [](const hrad::CutPolygonResult& r) {
    std::vector<V> out;
    for (const auto& p : r.pieces)
      for (const V& x : p)
        if (std::abs(x.x - x.y) < 1e-9 && x.x > 1e-9 && x.x < 1 - 1e-9) out.push_back(x);
    return out;
  };
  const std::vector<V> pa = on_diagonal(a), pb = on_diagonal(b);
  REQUIRE(!pa.empty());
  REQUIRE(!pb.empty());
  for (const V& x : pa) CHECK(x == pb[0]);  // bit for bit
  CHECK(pa[0].x == Approx(0.25).epsilon(1e-12));
}
