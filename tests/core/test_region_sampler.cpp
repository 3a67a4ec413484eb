// hrad/core/region_sampler.hpp: equal-area strata and area-uniform points on faces.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/random.hpp"
#include "hrad/core/region_sampler.hpp"

using glm::vec3;

TEST_CASE("RegionSampler: equal-area strata, uniform maps", "[sampler]") {
  SECTION("the strata of the unit square are n equal cells that tile it") {
    for (std::uint32_t n : {1u, 2u, 3u, 5u, 7u, 16u, 30u, 64u, 101u}) {
      std::vector<glm::vec2> lo(n), hi(n);
      double area = 0.0, worst = 0.0;
      for (std::uint32_t i = 0; i < n; ++i) {
        lo[i] = hrad::RegionSampler::stratum(i, n, {0.0f, 0.0f});
        hi[i] = hrad::RegionSampler::stratum(i, n, {0x1.fffffep-1f, 0x1.fffffep-1f});
        const double a = double(hi[i].x - lo[i].x) * double(hi[i].y - lo[i].y);
        area += a;
        worst = std::max(worst, std::abs(a * n - 1.0));
      }
      // Every point of the square falls in exactly one cell.
      std::mt19937 gen(n);
      std::uniform_real_distribution<float> u01(0.0f, 1.0f);
      int bad = 0;
      for (int k = 0; k < 2000; ++k) {
        const glm::vec2 p(u01(gen), u01(gen));
        int in = 0;
        for (std::uint32_t i = 0; i < n; ++i)
          in += p.x >= lo[i].x && p.x < hi[i].x + 1e-6f && p.y >= lo[i].y && p.y < hi[i].y + 1e-6f;
        bad += in != 1;
      }
      CAPTURE(n, area, worst, bad);
      CHECK(std::abs(area - 1.0) < 1e-5);
      CHECK(worst < 1e-4);
      CHECK(bad == 0);
    }
  }

  SECTION("points are uniform by area on a triangle, a trapezoid and a pentagon") {
    // Exact: a unit right triangle has 3/4 of its area at x < 1/2 and its centroid at (1/3, 1/3);
    // the trapezoid (0,0) (1,0) (1,1/2) (0,1), of area 3/4, has ∫₀^½ (1 − x/2) dx / (3/4) = 7/12
    // of it at x < 1/2 and its centroid at x̄ = ∫₀¹ x (1 − x/2) dx / (3/4) = 4/9; the unit square
    // with its corner (1, 1) cut off at x + y = 3/2 (a quad clipped by a plane, as the part of a
    // patch in front of another), of area 7/8, has (1/2) / (7/8) = 4/7 of it at x < 1/2 and
    // x̄ = (1/8 + ∫_½^1 x (3/2 − x) dx) / (7/8) = (19/48) / (7/8) = 19/42.
    struct Case {
      std::vector<vec3> poly;
      double frac_left, cx;
    };
    const Case cases[] = {{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, 0.75, 1.0 / 3.0},
                          {{{0, 0, 0}, {1, 0, 0}, {1, 0.5f, 0}, {0, 1, 0}}, 7.0 / 12.0, 4.0 / 9.0},
                          {{{0, 0, 0}, {1, 0, 0}, {1, 0.5f, 0}, {0.5f, 1, 0}, {0, 1, 0}},
                           4.0 / 7.0, 19.0 / 42.0}};
    for (const Case& c : cases) {
      const hrad::RegionSampler s(c.poly);
      hrad::Pcg32 rng(5);
      const int n = 64, rounds = 1000;
      std::vector<vec3> pts(n);
      double left = 0.0, sx = 0.0;
      int outside = 0;
      for (int r = 0; r < rounds; ++r) {
        s.stratified(rng, pts);
        for (const vec3& p : pts) {
          left += p.x < 0.5f;
          sx += p.x;
          // Inside: on the left of every edge (each polygon is counter-clockwise in z = 0).
          bool in = true;
          for (std::size_t k = 0; k < c.poly.size(); ++k) {
            const vec3 a = c.poly[k], b = c.poly[(k + 1) % c.poly.size()];
            in = in && (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x) >= -1e-6f;
          }
          outside += !in;
        }
      }
      const double total = double(n) * rounds;
      // Independent samples would give σ = √(p(1−p)/N) ≈ 0.0019 for the fraction; the strata only
      // reduce it. 4σ bounds.
      CAPTURE(c.poly.size(), left / total, c.frac_left, sx / total, c.cx, outside,
              s.is_parallelogram());
      CHECK(std::abs(left / total - c.frac_left) < 0.008);
      CHECK(std::abs(sx / total - c.cx) < 0.005);
      CHECK(outside == 0);
    }
  }
}

TEST_CASE("RegionSampler::stratified gives the points of map(stratum(i, n, jitter))",
          "[core][sampling]") {
  // stratified walks the rows once; stratum finds each point's row on its own. They must agree
  // point for point, for square and non-square counts, on triangles, trapezoids and pentagons.
  const std::vector<glm::vec3> trapezoid = {{0, 0, 0}, {1, 0, 0}, {1, 0.5f, 0}, {0, 1, 0}};
  const std::vector<glm::vec3> triangle = {{0, 0, 0}, {2, 0, 0}, {0, 1, 1}};
  const std::vector<glm::vec3> pentagon = {{0, 0, 0}, {1, 0, 0}, {1, 0.5f, 0}, {0.5f, 1, 0}, {0, 1, 0}};
  for (const auto* poly : {&trapezoid, &triangle, &pentagon}) {
    const hrad::RegionSampler s(*poly);
    for (const std::uint32_t n : {1u, 2u, 3u, 7u, 16u, 17u, 63u, 64u, 1000u}) {
      hrad::Pcg32 a(n), b(n);
      std::vector<glm::vec3> pts(n);
      s.stratified(a, pts);
      std::size_t differ = 0;
      for (std::uint32_t i = 0; i < n; ++i) {
        const float jx = b.uniform_float();
        const float jy = b.uniform_float();
        differ += pts[i] != s.map(hrad::RegionSampler::stratum(i, n, {jx, jy}));
      }
      CAPTURE(poly->size(), n);
      CHECK(differ == 0);
    }
  }
}
