// hrad/core/polygon.hpp against closed forms: areas of regular polygons, the planarity of a
// twisted quad, convexity, and triangulations whose triangles add up to the polygon.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "hrad/core/polygon.hpp"

using hrad::newell_normal;
using hrad::polygon_area;
using Poly = std::vector<glm::vec3>;

static std::span<const glm::vec3> sp(const Poly& p) { return {p.data(), p.size()}; }

static double signed_area_about(const Poly& p, const std::array<std::uint32_t, 3>& t,
                                const glm::dvec3& n) {
  const glm::dvec3 a(p[t[0]]), b(p[t[1]]), c(p[t[2]]);
  return 0.5 * glm::dot(glm::cross(b - a, c - a), n);
}

TEST_CASE("Newell's normal gives the area and winding of regular polygons", "[polygon]") {
  for (int k : {3, 4, 6, 17}) {
    const double r = 0.7;
    Poly p;
    for (int i = 0; i < k; ++i) {
      const double a = 2.0 * std::numbers::pi * i / k;
      p.emplace_back(float(r * std::cos(a)), float(r * std::sin(a)), 2.0f);
    }
    const double exact = 0.5 * k * r * r * std::sin(2.0 * std::numbers::pi / k);
    CAPTURE(k, polygon_area(sp(p)), exact);
    CHECK(polygon_area(sp(p)) == Approx(exact).epsilon(1e-6));
    const glm::dvec3 n = glm::normalize(newell_normal(sp(p)));
    CHECK(n.z == Approx(1.0).epsilon(1e-9));  // counter-clockwise seen from +z
    std::reverse(p.begin(), p.end());
    CHECK(glm::normalize(newell_normal(sp(p))).z == Approx(-1.0).epsilon(1e-9));
  }
}

TEST_CASE("planarity deviation of a twisted quad is its twist", "[polygon]") {
  // Corners of the unit square lifted alternately by +d and -d: the mean plane is z = 0 by symmetry.
  for (double d : {0.0, 1e-4, 0.01, 0.1}) {
    const float f = float(d);
    const Poly q = {{0, 0, f}, {1, 0, -f}, {1, 1, f}, {0, 1, -f}};
    CAPTURE(d, hrad::planarity_deviation(sp(q)));
    CHECK(hrad::planarity_deviation(sp(q)) == Approx(d).margin(1e-7));
  }
}

TEST_CASE("convexity", "[polygon]") {
  const glm::dvec3 z(0, 0, 1);
  const Poly square = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const Poly dart = {{0, 0, 0}, {2, 1, 0}, {0, 2, 0}, {0.5f, 1, 0}};
  const Poly straight = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {1, 1, 0}};
  CHECK(hrad::is_strictly_convex(sp(square), z));
  CHECK_FALSE(hrad::is_strictly_convex(sp(square), -z));  // wound the other way about -z
  CHECK_FALSE(hrad::is_strictly_convex(sp(dart), z));
  CHECK_FALSE(hrad::is_strictly_convex(sp(straight), z));
}

TEST_CASE("ear clipping covers simple polygons exactly", "[polygon]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.3, 1.0);
  auto check = [](const Poly& p) {
    const glm::dvec3 n = glm::normalize(newell_normal(sp(p)));
    const auto tris = hrad::triangulate_polygon(sp(p), n);
    REQUIRE(tris.size() == p.size() - 2);
    double sum = 0.0;
    for (const auto& t : tris) {
      const double a = signed_area_about(p, t, n);
      CHECK(a > 0.0);  // every triangle keeps the polygon's winding
      sum += a;
    }
    CAPTURE(p.size(), sum, polygon_area(sp(p)));
    CHECK(sum == Approx(polygon_area(sp(p))).epsilon(1e-9));
  };
  // An L-shaped hexagon (one reflex corner).
  check({{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}});
  // Random star-shaped polygons (simple, with many reflex corners), in a tilted plane.
  for (int trial = 0; trial < 50; ++trial) {
    const int k = 5 + trial % 9;
    Poly p;
    for (int i = 0; i < k; ++i) {
      const double a = 2.0 * std::numbers::pi * i / k, r = u(rng);
      const double x = r * std::cos(a), y = r * std::sin(a);
      p.emplace_back(float(x), float(0.3 * x + 0.5 * y), float(y));
    }
    check(p);
  }
}
