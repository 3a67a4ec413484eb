// Tests of hrad/form_factor/point_polygon.hpp and clip_polygon_to_halfspace.hpp against the closed
// forms of docs/reference/view_factors.md (Howell's catalogue), an independent area integral of
// the kernel, and closure inside a box.
#include "form_factor_test.hpp"  // first: it defines HRAD_CHECK_FAIL

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/clip_polygon_to_halfspace.hpp"
#include "hrad/form_factor/gauss_legendre.hpp"
#include "hrad/form_factor/point_polygon.hpp"
#include "../support/closed_forms.hpp"

namespace {

using hrad_test::draw3;
using hrad_test::kPi;

// The closed forms (Howell B-3, the perpendicular element): tests/support/closed_forms.hpp.
using hrad_test::closed_form::b3_corner;
using hrad_test::closed_form::perpendicular_element;

// ---- tolerances ---------------------------------------------------------------------------------

// Agreement of the contour integral with a closed form when the vertices are exact in float (the
// only error is the arithmetic in Real). Measured: double ~1e-16, float ~4e-8.
template <class Real>
constexpr double exact_tolerance() {
  return std::is_same_v<Real, float> ? 5e-7 : 1e-12;
}

// As above when the vertices were rotated and rounded to float (~6e-8 relative per coordinate).
// Measured: double 1.5e-7, float 3.7e-7.
template <class Real>
constexpr double rounded_tolerance() {
  return std::is_same_v<Real, float> ? 2e-6 : 1e-6;
}

std::vector<glm::vec3> rectangle(glm::vec3 origin, glm::vec3 u, glm::vec3 v) {
  return {origin, origin + u, origin + u + v, origin + v};
}

// A random rigid motion (orthonormal frame + translation), applied in double then rounded to float.
struct RigidMotion {
  glm::dvec3 e0, e1, e2, t;
  glm::dvec3 rotate(glm::dvec3 p) const { return p.x * e0 + p.y * e1 + p.z * e2; }
  glm::vec3 operator()(glm::dvec3 p) const { return glm::vec3(rotate(p) + t); }
};

RigidMotion random_motion(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  RigidMotion m;
  m.e0 = glm::normalize(draw3(g, rng));
  glm::dvec3 a = draw3(g, rng);
  m.e1 = glm::normalize(a - glm::dot(a, m.e0) * m.e0);
  m.e2 = glm::cross(m.e0, m.e1);
  m.t = draw3(u, rng);
  return m;
}

glm::dvec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return glm::normalize(draw3(g, rng));
}

// Log-uniform sizes, rounded to float so that the geometry the library sees is the one the closed
// form is evaluated for.
double random_size(std::mt19937& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(std::log(lo), std::log(hi));
  return double(float(std::exp(u(rng))));
}

// An independent reference: the area integral of the kernel cos⁺θ_x |cosθ_y| / (π r²) over a
// triangle, split by hand at the tangent plane of x into the part above (a triangle or a quad,
// fanned into triangles), each subdivided 4^levels times and integrated by a Duffy-mapped
// order-16 rule.
double kernel_area_integral(glm::dvec3 x, glm::dvec3 n, const std::vector<glm::dvec3>& tri,
                            int levels = 3) {
  const auto& rule = hrad::gauss_legendre_rule<double>(16);
  const glm::dvec3 m = glm::normalize(glm::cross(tri[1] - tri[0], tri[2] - tri[0]));
  auto integrate_triangle = [&](glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
    const double area2 = glm::length(glm::cross(b - a, c - a));
    double sum = 0.0;
    for (int i = 0; i < 16; ++i)
      for (int j = 0; j < 16; ++j) {
        const double s = 0.5 * (1 + rule.node[i]), t = 0.5 * (1 + rule.node[j]);
        const glm::dvec3 y = (1 - s) * a + s * ((1 - t) * b + t * c);
        const glm::dvec3 d = y - x;
        const double r2 = glm::dot(d, d);
        const double cx = std::max(0.0, glm::dot(n, d)), cy = std::abs(glm::dot(m, d));
        sum += 0.25 * rule.weight[i] * rule.weight[j] * s * area2 * cx * cy / (kPi * r2 * r2);
      }
    return sum;
  };
  // subdivide into 4 by midpoints, `levels` times
  std::vector<std::array<glm::dvec3, 3>> pieces;
  auto add_subdivided = [&](glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
    std::vector<std::array<glm::dvec3, 3>> cur{{a, b, c}};
    for (int l = 0; l < levels; ++l) {
      std::vector<std::array<glm::dvec3, 3>> next;
      for (const auto& q : cur) {
        const glm::dvec3 ab = 0.5 * (q[0] + q[1]), bc = 0.5 * (q[1] + q[2]),
                         ca = 0.5 * (q[2] + q[0]);
        next.push_back({q[0], ab, ca});
        next.push_back({ab, q[1], bc});
        next.push_back({ca, bc, q[2]});
        next.push_back({ab, bc, ca});
      }
      cur = next;
    }
    pieces.insert(pieces.end(), cur.begin(), cur.end());
  };
  // the part above the plane n·(p - x) >= 0, found per edge
  std::vector<glm::dvec3> above;
  for (int i = 0; i < 3; ++i) {
    const glm::dvec3 a = tri[i], b = tri[(i + 1) % 3];
    const double ha = glm::dot(n, a - x), hb = glm::dot(n, b - x);
    if (ha >= 0) above.push_back(a);
    if ((ha > 0) != (hb > 0) && ha != 0 && hb != 0) above.push_back(a + (b - a) * (ha / (ha - hb)));
  }
  for (std::size_t i = 1; i + 1 < above.size(); ++i)
    add_subdivided(above[0], above[i], above[i + 1]);
  double total = 0.0;
  for (const auto& q : pieces) total += integrate_triangle(q[0], q[1], q[2]);
  return total;
}

}  // namespace

TEMPLATE_TEST_CASE(
    "point_polygon_form_factor: the worked values of B-3 and the perpendicular element",
    "[form_factor][point_polygon]", float, double) {
  using Real = TestType;
  using V = glm::vec<3, Real>;
  const double tol = exact_tolerance<Real>();
  const V origin(0), up(0, 0, 1);

  // The closed forms reproduce the catalogue's worked values (printed to 6 digits).
  CHECK(std::abs(b3_corner(1, 1, 1) - 0.138532) < 5e-7);
  CHECK(std::abs(4 * b3_corner(0.5, 0.5, 1) - 0.239456) < 5e-7);
  CHECK(std::abs(perpendicular_element(1, 1, 1) - 0.0557342) < 5e-8);

  SECTION("B-3: normal through a corner of a unit square at distance 1") {
    const auto square = rectangle({0, 0, 1}, {1, 0, 0}, {0, 1, 0});
    const double f = double(hrad::point_polygon_form_factor<Real>(origin, up, square));
    const double ref = b3_corner(1, 1, 1);
    CAPTURE(f, ref, f - ref, f - 0.138532);
    CHECK(std::abs(f - ref) < tol);
    CHECK(std::abs(f - 0.138532) < 5e-7 + tol);
  }
  SECTION("B-3: below the centre of a unit square at distance 1") {
    const auto square = rectangle({-0.5f, -0.5f, 1}, {1, 0, 0}, {0, 1, 0});
    const double f = double(hrad::point_polygon_form_factor<Real>(origin, up, square));
    const double ref = 4 * b3_corner(0.5, 0.5, 1);
    CAPTURE(f, ref, f - ref, f - 0.239456);
    CHECK(std::abs(f - ref) < tol);
    CHECK(std::abs(f - 0.239456) < 5e-7 + tol);
  }
  SECTION("perpendicular unit square at distance 1") {
    const auto square = rectangle({0, 1, 0}, {1, 0, 0}, {0, 0, 1});
    const double f = double(hrad::point_polygon_form_factor<Real>(origin, up, square));
    const double ref = perpendicular_element(1, 1, 1);
    CAPTURE(f, ref, f - ref, f - 0.0557342);
    CHECK(std::abs(f - ref) < tol);
    CHECK(std::abs(f - 0.0557342) < 5e-8 + tol);
  }
}

TEMPLATE_TEST_CASE("point_polygon_form_factor: B-3 and the perpendicular element at random sizes",
                   "[form_factor][point_polygon]", float, double) {
  using Real = TestType;
  using V = glm::vec<3, Real>;
  const double tol = exact_tolerance<Real>();
  std::mt19937 rng(20240611);
  const V origin(0), up(0, 0, 1);
  double worst_b3 = 0, worst_perp = 0;
  for (int k = 0; k < 200; ++k) {
    const double a = random_size(rng, 0.05, 20), b = random_size(rng, 0.05, 20),
                 c = random_size(rng, 0.05, 20);
    // B-3, wound both ways (the factor is geometric: the winding must not matter)
    auto r = rectangle({0, 0, float(c)}, {float(a), 0, 0}, {0, float(b), 0});
    const double ref_b3 = b3_corner(a, b, c);
    const double f_b3 = double(hrad::point_polygon_form_factor<Real>(origin, up, r));
    std::reverse(r.begin(), r.end());
    const double f_b3_reversed = double(hrad::point_polygon_form_factor<Real>(origin, up, r));
    // perpendicular: w = a, h = b, d = c
    const auto p = rectangle({0, float(c), 0}, {float(a), 0, 0}, {0, 0, float(b)});
    const double ref_perp = perpendicular_element(a, b, c);
    const double f_perp = double(hrad::point_polygon_form_factor<Real>(origin, up, p));
    CAPTURE(k, a, b, c, f_b3, ref_b3, f_b3_reversed, f_perp, ref_perp);
    CHECK(std::abs(f_b3 - ref_b3) < tol);
    CHECK(f_b3_reversed == f_b3);
    CHECK(std::abs(f_perp - ref_perp) < tol);
    worst_b3 = std::max(worst_b3, std::abs(f_b3 - ref_b3));
    worst_perp = std::max(worst_perp, std::abs(f_perp - ref_perp));
  }
  WARN("random sizes (" << (std::is_same_v<Real, float> ? "float" : "double")
                        << "): worst |F - closed form| B-3 " << worst_b3 << ", perpendicular "
                        << worst_perp);
}

TEMPLATE_TEST_CASE("point_polygon_form_factor: closed forms in random rigid frames",
                   "[form_factor][point_polygon]", float, double) {
  using Real = TestType;
  using V = glm::vec<3, Real>;
  const double tol = rounded_tolerance<Real>();
  std::mt19937 rng(7);
  double worst = 0;
  for (int k = 0; k < 200; ++k) {
    const RigidMotion m = random_motion(rng);
    const double a = random_size(rng, 0.2, 5), b = random_size(rng, 0.2, 5),
                 c = random_size(rng, 0.2, 5);
    const V x(m(glm::dvec3(0))), n(m.rotate({0, 0, 1}));
    const std::vector<glm::vec3> b3{m({0, 0, c}), m({a, 0, c}), m({a, b, c}), m({0, b, c})};
    // the perpendicular rectangle extended below the tangent plane by a random depth: clipped
    const double below = random_size(rng, 0.01, 5);
    const std::vector<glm::vec3> perp{m({0, c, -below}), m({a, c, -below}), m({a, c, b}),
                                      m({0, c, b})};
    const double f_b3 = double(hrad::point_polygon_form_factor<Real>(x, n, b3));
    const double f_perp = double(hrad::point_polygon_form_factor<Real>(x, n, perp));
    const double ref_b3 = b3_corner(a, b, c), ref_perp = perpendicular_element(a, b, c);
    CAPTURE(k, a, b, c, below, f_b3, ref_b3, f_perp, ref_perp);
    CHECK(std::abs(f_b3 - ref_b3) < tol);
    CHECK(std::abs(f_perp - ref_perp) < tol);
    worst = std::max({worst, std::abs(f_b3 - ref_b3), std::abs(f_perp - ref_perp)});
  }
  WARN("rotated and translated frames (" << (std::is_same_v<Real, float> ? "float" : "double")
                                         << "): worst |F - closed form| " << worst);
}

TEMPLATE_TEST_CASE("point_polygon_form_factor: a rectangle straddling the tangent plane",
                   "[form_factor][point_polygon][clip]", float, double) {
  using Real = TestType;
  using V = glm::vec<3, Real>;
  const double tol = exact_tolerance<Real>();
  const V origin(0), up(0, 0, 1);
  std::mt19937 rng(99);
  for (int k = 0; k < 100; ++k) {
    const double w = random_size(rng, 0.1, 10), h = random_size(rng, 0.1, 10),
                 d = random_size(rng, 0.1, 10), below = random_size(rng, 0.1, 10);
    const float wf = float(w), hf = float(h), df = float(d), bf = float(-below);
    const std::vector<glm::vec3> whole{{0, df, bf}, {wf, df, bf}, {wf, df, hf}, {0, df, hf}};
    const std::vector<glm::vec3> part_above{{0, df, 0}, {wf, df, 0}, {wf, df, hf}, {0, df, hf}};
    const double f_whole = double(hrad::point_polygon_form_factor<Real>(origin, up, whole));
    const double f_above = double(hrad::point_polygon_form_factor<Real>(origin, up, part_above));
    const double ref = perpendicular_element(w, h, d);
    CAPTURE(k, w, h, d, below, f_whole, f_above, ref);
    CHECK(std::abs(f_whole - ref) < tol);
    CHECK(std::abs(f_whole - f_above) < tol);
  }
}

TEMPLATE_TEST_CASE("point_polygon_form_factor: equals the area integral of the kernel",
                   "[form_factor][point_polygon][clip]", float, double) {
  // Random triangles around random receivers, many straddling the tangent plane: the contour
  // integral (with clipping) against a brute-force area integral of cos⁺θ_x |cosθ_y| / (π r²).
  using Real = TestType;
  using V = glm::vec<3, Real>;
  const double tol = std::is_same_v<Real, float> ? 5e-7 : 1e-12;
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int straddling = 0;
  double worst = 0;
  for (int k = 0; k < 100; ++k) {
    const glm::dvec3 x = draw3(u, rng);
    const glm::dvec3 n = random_unit(rng);
    // a triangle of size ~1 whose centre is 1..2 away from x, in a direction squeezed towards the
    // tangent plane so that about half of the triangles straddle it
    glm::dvec3 dir = random_unit(rng);
    dir = glm::normalize(dir - 0.8 * glm::dot(dir, n) * n);
    const glm::dvec3 centre = x + (1.5 + 0.5 * u(rng)) * dir;
    std::vector<glm::vec3> tri;
    std::vector<glm::dvec3> tri_d;
    for (int i = 0; i < 3; ++i) {
      tri.push_back(glm::vec3(centre + 0.7 * draw3(u, rng)));
      tri_d.push_back(glm::dvec3(tri.back()));
    }
    int above = 0;
    for (const auto& p : tri_d) above += glm::dot(n, p - x) > 0 ? 1 : 0;
    straddling += (above == 1 || above == 2) ? 1 : 0;
    const glm::vec3 xf(x), nf(n);  // what the library sees, and the reference uses
    const double f = double(hrad::point_polygon_form_factor<Real>(V(xf), V(nf), tri));
    const double ref = kernel_area_integral(glm::dvec3(xf), glm::dvec3(nf), tri_d);
    CAPTURE(k, above, f, ref, f - ref);
    CHECK(std::abs(f - ref) < tol);
    worst = std::max(worst, std::abs(f - ref));
  }
  WARN("contour vs area integral (" << (std::is_same_v<Real, float> ? "float" : "double")
                                    << "): worst difference " << worst << " over 100 triangles, "
                                    << straddling << " straddling");
  CHECK(straddling >= 30);  // the clipping was exercised
}

TEMPLATE_TEST_CASE("point_polygon_form_factor: polygons behind or in the tangent plane give 0",
                   "[form_factor][point_polygon][clip]", float, double) {
  using Real = TestType;
  using V = glm::vec<3, Real>;
  const V origin(0), up(0, 0, 1);
  // wholly below
  CHECK(hrad::point_polygon_form_factor<Real>(origin, up,
                                              rectangle({-1, -1, -1}, {2, 0, 0}, {0, 2, 0})) == 0);
  // below, touching the plane along an edge
  CHECK(hrad::point_polygon_form_factor<Real>(origin, up,
                                              rectangle({0, 1, 0}, {1, 0, 0}, {0, 0, -1})) == 0);
  // in the tangent plane itself (seen edge-on), outside and around x
  CHECK(hrad::point_polygon_form_factor<Real>(origin, up,
                                              rectangle({1, 1, 0}, {1, 0, 0}, {0, 1, 0})) == 0);
  // random polygons wholly behind random receivers
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 100; ++k) {
    const glm::dvec3 n = random_unit(rng);
    std::vector<glm::vec3> tri;
    for (int i = 0; i < 3; ++i) {
      glm::dvec3 p = draw3(u, rng);
      p -= (glm::dot(n, p) + 0.01 + 0.5 * std::abs(u(rng))) * n;  // now 0.01..0.51 below
      tri.push_back(glm::vec3(p));
    }
    // the rounded vertices are still below
    for (const auto& p : tri) REQUIRE(glm::dot(n, glm::dvec3(p)) < 0);
    const Real f = hrad::point_polygon_form_factor<Real>(V(0), V(n), tri);
    CAPTURE(k, f);
    CHECK(f == 0);
  }
}

TEMPLATE_TEST_CASE("point_polygon_form_factor: closure inside a closed box",
                   "[form_factor][point_polygon][clip]", float, double) {
  // From any point inside a closed box and for any normal, the six faces fill the hemisphere, so
  // their factors sum to 1: every normal that is not axis-aligned clips several faces.
  using Real = TestType;
  using V = glm::vec<3, Real>;
  constexpr bool is_float = std::is_same_v<Real, float>;
  const glm::vec3 size(1.0f, 2.0f, 0.5f);
  const std::vector<std::vector<glm::vec3>> faces{
      rectangle({0, 0, 0}, {size.x, 0, 0}, {0, size.y, 0}),       // z = 0
      rectangle({0, 0, size.z}, {size.x, 0, 0}, {0, size.y, 0}),  // z = top
      rectangle({0, 0, 0}, {size.x, 0, 0}, {0, 0, size.z}),       // y = 0
      rectangle({0, size.y, 0}, {size.x, 0, 0}, {0, 0, size.z}),  // y = top
      rectangle({0, 0, 0}, {0, size.y, 0}, {0, 0, size.z}),       // x = 0
      rectangle({size.x, 0, 0}, {0, size.y, 0}, {0, 0, size.z})};  // x = top
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto closure_error = [&](glm::dvec3 p) {
    const V x = V(glm::dvec3(size) * p);
    const V n = V(random_unit(rng));
    double sum = 0;
    for (const auto& f : faces) sum += double(hrad::point_polygon_form_factor<Real>(x, n, f));
    return sum - 1;
  };
  SECTION("anywhere inside") {
    // n rounded to float is unit to ~6e-8 only, and F scales with |n|
    const double tol = is_float ? 1e-6 : 1e-12;
    double worst = 0;
    for (int k = 0; k < 2000; ++k) {
      const glm::dvec3 p = draw3(u, rng);
      const double e = closure_error(p);
      CAPTURE(k, p.x, p.y, p.z, e);
      CHECK(std::abs(e) < tol);
      worst = std::max(worst, std::abs(e));
    }
    WARN("box closure (" << (is_float ? "float" : "double") << "): worst |sum - 1| over 2000 "
                         << "points " << worst);
  }
  SECTION("close to a wall, an edge or a corner") {
    // Edges passing at a distance δ from x have a cross product R_i × R_{i+1} of relative error
    // ε/δ (box size 1): float loses accuracy below δ ~ 1e-4, double does not in this range.
    std::printf("box closure near a wall, an edge and a corner (%s)\n"
                "      delta  worst |sum - 1|\n",
                is_float ? "float" : "double");
    for (double delta : {1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6}) {
      double worst = 0;
      for (int k = 0; k < 300; ++k) {
        glm::dvec3 p = draw3(u, rng);
        p.x = delta;                                              // near the wall x = 0
        if (k % 3 == 1) p.y = 1 - delta;                          // and the edge at y = top
        if (k % 3 == 2) p = {1 - delta, delta, 1 - delta};        // a corner
        worst = std::max(worst, std::abs(closure_error(p)));
      }
      std::printf("  %9.0e  %.3e\n", delta, worst);
      CAPTURE(delta, worst);
      if (!is_float)
        CHECK(worst < 1e-12);
      else if (delta >= 1e-4)
        CHECK(worst < 2e-6);
      else
        CHECK(worst < 0.1);  // finite and bounded, but not accurate
    }
  }
}

TEMPLATE_TEST_CASE("point_polygon_form_factor: a regular N-gon tends to the coaxial disk",
                   "[form_factor][point_polygon]", float, double) {
  // The N-gon has the disk's area, so the error is the shape's alone and falls as 1/N². Its float
  // vertices change the area by ~1e-8, so the reference is also given for the disk of the rounded
  // polygon's area (the error that can keep falling).
  using Real = TestType;
  using V = glm::vec<3, Real>;
  constexpr bool is_float = std::is_same_v<Real, float>;
  const double r = 0.8, h = 0.625;  // h exact in float
  const double ref = r * r / (r * r + h * h);
  double previous = 1.0;
  std::printf("coaxial disk r = %.3f, h = %.3f, F = %.9f (%s)\n"
              "     N  F(N-gon)     error      error vs the disk of the rounded N-gon's area\n",
              r, h, ref, is_float ? "float" : "double");
  for (int N : {16, 64, 256, 1024}) {
    const double rho = r * std::sqrt(2 * kPi / (N * std::sin(2 * kPi / N)));
    std::vector<glm::vec3> ngon;
    for (int i = 0; i < N; ++i)
      ngon.push_back(glm::vec3(glm::dvec3(rho * std::cos(2 * kPi * i / N),
                                          rho * std::sin(2 * kPi * i / N), h)));
    // the rounded polygon's area, by the shoelace formula in double
    double area = 0;
    for (int i = 0; i < N; ++i) {
      const glm::dvec3 a(ngon[i]), b(ngon[(i + 1) % N]);
      area += 0.5 * (a.x * b.y - a.y * b.x);
    }
    const double ref_rounded = (area / kPi) / (area / kPi + h * h);
    const double f = double(hrad::point_polygon_form_factor<Real>(V(0), V(0, 0, 1), ngon));
    const double err = std::abs(f - ref), err_rounded = std::abs(f - ref_rounded);
    std::printf("  %4d  %.9f  %.3e  %.3e\n", N, f, err, err_rounded);
    CAPTURE(N, f, ref, ref_rounded, err, err_rounded, previous);
    if (!is_float || N <= 64) CHECK(err_rounded < previous / 8);  // ~1/N²: 16x a step
    previous = err_rounded;
  }
  CHECK(previous < (is_float ? 5e-8 : 1e-10));  // measured 5.8e-9 and 1.2e-12
}

TEST_CASE("point_polygon_form_factor: float against double for small distant sources",
          "[form_factor][point_polygon]") {
  // Σ β_i n·u_i cancels from O(θ) terms to an O(θ²) sum for a source subtending a small angle θ,
  // so float's relative error grows as θ shrinks; the double result is the reference (it agrees
  // with the closed forms to ~1e-16 above). Random orientations of a square of side s at a
  // distance of ~3 from a receiver with a random normal.
  std::mt19937 rng(77);
  std::normal_distribution<double> g(0.0, 1.0);
  std::printf("float vs double, square of side s at distance ~3 (theta ~ s/3)\n"
              "      s   worst relative error of float\n");
  for (double side : {1.0, 0.1, 0.01, 0.001}) {
    double worst = 0;
    for (int k = 0; k < 200; ++k) {
      const RigidMotion m = random_motion(rng);
      const glm::dvec3 c(0.3, -0.2, 3.0);
      const std::vector<glm::vec3> sq{m(c), m(c + glm::dvec3(side, 0, 0)),
                                      m(c + glm::dvec3(side, side, 0.3 * side)),
                                      m(c + glm::dvec3(0, side, 0.3 * side))};
      glm::dvec3 tilt = draw3(g, rng);
      tilt.z = 1.5;
      const glm::dvec3 n = m.rotate(glm::normalize(tilt));
      const glm::vec3 x = m(glm::dvec3(0)), nf(n);
      const double fd = hrad::point_polygon_form_factor<double>(glm::dvec3(x), glm::dvec3(nf), sq);
      const double ff = double(hrad::point_polygon_form_factor<float>(x, nf, sq));
      if (fd > 0) worst = std::max(worst, std::abs(ff - fd) / fd);
    }
    std::printf("  %5.0e   %.2e\n", side, worst);
    CAPTURE(side, worst);
    // measured: 1.1e-6 / 1.0e-5 / 5.8e-5 / 1.3e-3 (roughly 10 ε/θ); bounds 4x above or more
    CHECK(worst < 5e-6 / side);
  }
}

TEMPLATE_TEST_CASE("point_polygon_form_factor: degenerate configurations stay finite",
                   "[form_factor][point_polygon]", float, double) {
  using Real = TestType;
  using V = glm::vec<3, Real>;
  auto ok = [](Real f) { return std::isfinite(f) && f >= 0 && f <= 1; };
  const auto square = rectangle({0, 0, 0}, {1, 0, 0}, {0, 1, 1});  // tilted, through the origin
  // x at a vertex, with several normals
  for (const V n : {V(0, 0, 1), V(0, 1, 0), glm::normalize(V(1, 1, 1)), V(0, 0, -1)}) {
    const Real f = hrad::point_polygon_form_factor<Real>(V(0), n, square);
    CAPTURE(n.x, n.y, n.z, f);
    CHECK(ok(f));
  }
  // x on an edge (the edge passes through x)
  CHECK(ok(hrad::point_polygon_form_factor<Real>(V(0.5, 0, 0), V(0, 0, 1), square)));
  // x a hair away from a vertex, on the front side
  const Real near = hrad::point_polygon_form_factor<Real>(V(0, -1e-6f, 1e-6f), V(0, 0, 1), square);
  CAPTURE(near);
  CHECK(ok(near));
  // x in the polygon's plane but outside it, the tangent plane tilted: seen edge-on, F = 0
  const V n = glm::normalize(V(0.3, -0.2, 1));
  const Real edge_on = hrad::point_polygon_form_factor<Real>(V(2, 1, 1), n, square);
  CAPTURE(edge_on);
  CHECK(std::abs(double(edge_on)) < (std::is_same_v<Real, float> ? 1e-6 : 1e-14));
  // an empty polygon and a 2-gon
  CHECK(hrad::point_polygon_form_factor<Real>(V(0), V(0, 0, 1), std::span<const glm::vec3>()) == 0);
  const std::vector<glm::vec3> segment{{0, 0, 1}, {1, 0, 1}};
  CHECK(hrad::point_polygon_form_factor<Real>(V(0), V(0, 0, 1), segment) == 0);
}

// Compares a clipped polygon with the expected vertices exactly (the cases below are exact in
// binary), printing both.
template <class Polygon>
bool same(const Polygon& c, const std::vector<glm::dvec3>& expected) {
  auto text = [](const auto& p) {
    return "(" + std::to_string(p.x) + ", " + std::to_string(p.y) + ", " + std::to_string(p.z) +
           ") ";
  };
  std::string got, want;
  for (const auto& p : c) got += text(p);
  for (const auto& p : expected) want += text(p);
  INFO("clipped: " << got << "\nexpected: " << want);
  bool equal = c.size() == expected.size();
  for (std::size_t i = 0; equal && i < c.size(); ++i) equal = glm::dvec3(c[i]) == expected[i];
  CHECK(equal);
  return equal;
}

TEST_CASE("clip_polygon_to_halfspace: the cases of Sutherland-Hodgman", "[form_factor][clip]") {
  using V = glm::dvec3;
  const std::vector<glm::vec3> tri{{0, 0, -1}, {2, 0, 1}, {0, 2, 1}};
  const V o(0), up(0, 0, 1);
  SECTION("one vertex below: a quad, the crossings at the plane") {
    const auto c = hrad::clip_polygon_to_halfspace<double>(tri, o, up);
    REQUIRE(c.size() == 4);
    // the winding kept, starting from the closing edge 2-0: its crossing, the crossing on edge
    // 0-1, vertices 1 and 2
    CHECK(same(c, {V(0, 1, 0), V(1, 0, 0), V(2, 0, 1), V(0, 2, 1)}));
  }
  SECTION("the kept side is the normal's") {
    const auto c = hrad::clip_polygon_to_halfspace<double>(tri, o, -up);
    CHECK(same(c, {V(0, 1, 0), V(0, 0, -1), V(1, 0, 0)}));
  }
  SECTION("wholly above: unchanged; wholly below: empty") {
    const auto above = hrad::clip_polygon_to_halfspace<double>(tri, V(0, 0, -5), up);
    CHECK(same(above, {V(tri[0]), V(tri[1]), V(tri[2])}));
    CHECK(hrad::clip_polygon_to_halfspace<double>(tri, V(0, 0, 5), up).empty());
  }
  SECTION("a vertex on the plane is kept once, never duplicated") {
    const auto c = hrad::clip_polygon_to_halfspace<double>(tri, V(0, 0, -1), up);
    CHECK(c.size() == 3);
    const auto d = hrad::clip_polygon_to_halfspace<double>(tri, V(0, 0, -1), -up);
    CHECK(same(d, {V(0, 0, -1)}));
  }
  SECTION("a heptagon cut near a vertex fills the default capacity of 8") {
    std::vector<glm::vec3> hept;
    for (int i = 0; i < 7; ++i)
      hept.push_back({std::cos(2 * float(kPi) * i / 7), std::sin(2 * float(kPi) * i / 7), 0});
    const auto c = hrad::clip_polygon_to_halfspace<float>(hept, glm::vec3(0.9f, 0, 0),
                                                          glm::vec3(-1, 0, 0));
    CHECK(c.size() == 8);
    for (const auto& p : c) CHECK(p.x <= 0.9f);
  }
  SECTION("more vertices than the capacity is a programmer error") {
    // a triangle cut across two edges has 4 vertices: too many for a capacity of 3
    CHECK_THROWS_AS((hrad::clip_polygon_to_halfspace<double, 3>(tri, o, up)), std::logic_error);
    CHECK_NOTHROW((hrad::clip_polygon_to_halfspace<double, 4>(tri, o, up)));
  }
  SECTION("float precision and an offset plane point") {
    const auto c = hrad::clip_polygon_to_halfspace<float>(tri, glm::vec3(0, 0, 0.5f),
                                                          glm::vec3(0, 0, 2));
    REQUIRE(c.size() == 4);
    CAPTURE(c[0].x, c[0].y, c[0].z, c[1].x, c[1].y, c[1].z);
    CHECK(c[0] == glm::vec3(0, 1.5f, 0.5f));
    CHECK(c[1] == glm::vec3(1.5f, 0, 0.5f));
  }
}
