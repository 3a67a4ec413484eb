// Tests of hrad/form_factor/gauss_legendre.hpp and area_quadrature.hpp: the rules against their
// closed forms and error term, the area-to-area factor against Howell's C-11 and C-14
// (docs/reference/view_factors.md), the cube's closure, reciprocity, and triangle and quad receivers.

#include "form_factor_test.hpp"  // first: it defines HRAD_CHECK_FAIL

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/input_face.hpp"
#include "hrad/form_factor.hpp"
#include "../support/closed_forms.hpp"

namespace {

using hrad_test::draw3;
using hrad_test::kPi;

// The closed forms (Howell C-11, C-14): tests/support/closed_forms.hpp.
using hrad_test::closed_form::c11_parallel;
using hrad_test::closed_form::c14_perpendicular;

// ---- geometry -----------------------------------------------------------------------------------

// The parallelogram origin, origin + u, origin + u + v, origin + v: wound counter-clockwise about
// u × v, the side it emits and receives on.
std::vector<glm::vec3> quad(glm::dvec3 origin, glm::dvec3 u, glm::dvec3 v) {
  return {glm::vec3(origin), glm::vec3(origin + u), glm::vec3(origin + u + v),
          glm::vec3(origin + v)};
}

// C-11: the receiver a x b at z = 0 facing +z, the source at z = c facing -z.
std::vector<glm::vec3> c11_receiver(double a, double b) {
  return quad({0, 0, 0}, {a, 0, 0}, {0, b, 0});
}
std::vector<glm::vec3> c11_source(double a, double b, double c) {
  return quad({0, 0, c}, {0, b, 0}, {a, 0, 0});
}
// C-14: the common edge along x in [0, l]; the receiver (width w) in z = 0 facing +z, the source
// (height h) in y = 0 facing +y.
std::vector<glm::vec3> c14_receiver(double w, double l) {
  return quad({0, 0, 0}, {l, 0, 0}, {0, w, 0});
}
std::vector<glm::vec3> c14_source(double h, double l) {
  return quad({0, 0, 0}, {0, 0, h}, {l, 0, 0});
}

double area_of(const std::vector<glm::vec3>& p) {
  return hrad::polygon_area(std::span<const glm::vec3>(p));
}

template <class Real>
const char* real_name() {
  return std::is_same_v<Real, float> ? "float" : "double";
}

// The order sequence of the convergence tables.
constexpr std::array<int, 5> kOrders{1, 2, 4, 8, 16};

// Prints and returns |F(order) - reference| for the orders above.
template <class Real>
std::array<double, 5> convergence(const char* name, const std::vector<glm::vec3>& receiver,
                                  const std::vector<glm::vec3>& source, double reference) {
  std::array<double, 5> error{};
  std::printf("%s (%s), reference %.10f\n  order  F              error\n", name, real_name<Real>(),
              reference);
  for (std::size_t i = 0; i < kOrders.size(); ++i) {
    const double f = double(hrad::area_form_factor<Real>(receiver, source, kOrders[i]));
    error[i] = std::abs(f - reference);
    std::printf("  %5d  %.10f  %.3e\n", kOrders[i], f, error[i]);
  }
  return error;
}

}  // namespace

// ---- Gauss-Legendre -----------------------------------------------------------------------------

TEMPLATE_TEST_CASE("gauss_legendre_rule: nodes, weights and exactness", "[form_factor][gauss]",
                   float, double) {
  using Real = TestType;
  const double eps = std::is_same_v<Real, float> ? 1e-6 : 1e-14;
  for (int n = 1; n <= hrad::kMaxGaussLegendreOrder; ++n) {
    const auto& rule = hrad::gauss_legendre_rule<Real>(n);
    CAPTURE(n);
    REQUIRE(rule.order == n);
    REQUIRE(rule.nodes().size() == std::size_t(n));
    double weight_sum = 0;
    for (int i = 0; i < n; ++i) {
      const double t = double(rule.node[i]), w = double(rule.weight[i]);
      CAPTURE(i, t, w);
      CHECK(t > -1);
      CHECK(t < 1);
      CHECK(w > 0);
      if (i > 0) CHECK(t > double(rule.node[i - 1]));                        // ascending
      CHECK(std::abs(t + double(rule.node[n - 1 - i])) <= eps);              // symmetric
      CHECK(double(rule.weight[n - 1 - i]) == Approx(w).epsilon(eps));
      weight_sum += w;
    }
    CHECK(std::abs(weight_sum - 2) < 4 * eps);
    // exact for t^k, k <= 2n - 1: ∫_{-1}^{1} t^k dt = 2/(k+1) for even k, 0 for odd k
    for (int k = 0; k <= 2 * n - 1; ++k) {
      double q = 0;
      for (int i = 0; i < n; ++i) q += double(rule.weight[i]) * std::pow(double(rule.node[i]), k);
      const double exact = k % 2 == 0 ? 2.0 / (k + 1) : 0.0;
      CAPTURE(k, q, exact);
      CHECK(std::abs(q - exact) < 8 * eps);
    }
    // and not for t^{2n}: the error is the rule's error term 2^{2n+1} (n!)^4 / ((2n+1) ((2n)!)^2)
    if (std::is_same_v<Real, double>) {
      double q = 0;
      for (int i = 0; i < n; ++i)
        q += double(rule.weight[i]) * std::pow(double(rule.node[i]), 2 * n);
      const double error_term = std::exp((2 * n + 1) * std::log(2.0) + 4 * std::lgamma(n + 1.0) -
                                         std::log(2.0 * n + 1) - 2 * std::lgamma(2.0 * n + 1));
      const double error = 2.0 / (2 * n + 1) - q;
      CAPTURE(error, error_term);
      CHECK(std::abs(error - error_term) < 1e-9 * error_term + 1e-15);
    }
  }
  // the closed forms of orders 2, 3 and 5
  const double e = std::is_same_v<Real, float> ? 1e-7 : 1e-15;
  const auto& r2 = hrad::gauss_legendre_rule<Real>(2);
  CHECK(std::abs(double(r2.node[1]) - 1 / std::sqrt(3.0)) < e);
  CHECK(std::abs(double(r2.weight[0]) - 1) < e);
  const auto& r3 = hrad::gauss_legendre_rule<Real>(3);
  CHECK(r3.node[1] == 0);
  CHECK(std::abs(double(r3.node[2]) - std::sqrt(0.6)) < e);
  CHECK(std::abs(double(r3.weight[1]) - 8.0 / 9) < e);
  CHECK(std::abs(double(r3.weight[2]) - 5.0 / 9) < e);
  const auto& r5 = hrad::gauss_legendre_rule<Real>(5);
  const double s = 2 * std::sqrt(10.0 / 7);
  CHECK(std::abs(double(r5.node[3]) - std::sqrt(5 - s) / 3) < e);
  CHECK(std::abs(double(r5.node[4]) - std::sqrt(5 + s) / 3) < e);
  CHECK(std::abs(double(r5.weight[2]) - 128.0 / 225) < e);
  CHECK(std::abs(double(r5.weight[3]) - (322 + 13 * std::sqrt(70.0)) / 900) < e);
  CHECK(std::abs(double(r5.weight[4]) - (322 - 13 * std::sqrt(70.0)) / 900) < e);
}

TEST_CASE("gauss_legendre_rule: orders outside 1..16 are programmer errors",
          "[form_factor][gauss]") {
  CHECK_THROWS_AS(hrad::gauss_legendre_rule<double>(0), std::logic_error);
  CHECK_THROWS_AS(hrad::gauss_legendre_rule<double>(17), std::logic_error);
  CHECK_THROWS_AS(hrad::area_form_factor<double>(c11_receiver(1, 1), c11_source(1, 1, 1), 0),
                  std::logic_error);
}

// ---- closed forms -------------------------------------------------------------------------------

TEST_CASE("area_form_factor: the closed forms C-11 and C-14 reproduce the worked values",
          "[form_factor][area]") {
  CAPTURE(c11_parallel(1, 1, 1), c11_parallel(1, 1.5, 0.5), c14_perpendicular(1, 1, 1),
          c14_perpendicular(1, 1, 0.5));
  CHECK(std::abs(c11_parallel(1, 1, 1) - 0.19982490) < 5e-9);
  CHECK(std::abs(c11_parallel(1, 1.5, 0.5) - 0.475576) < 5e-7);
  CHECK(std::abs(c14_perpendicular(1, 1, 1) - 0.20004378) < 5e-9);
  CHECK(std::abs(c14_perpendicular(1, 1, 0.5) - 0.149300) < 5e-7);
  // the cube: one face sees the opposite one and four adjacent ones
  CHECK(std::abs(c11_parallel(1, 1, 1) + 4 * c14_perpendicular(1, 1, 1) - 1) < 1e-7);
  // reciprocity of C-14 between different widths: w F(w→h) = h F(h→w)
  CHECK(std::abs(0.7 * c14_perpendicular(0.7, 1.9, 1.3) - 1.9 * c14_perpendicular(1.9, 0.7, 1.3)) <
        1e-14);
}

// ---- convergence against the closed forms -------------------------------------------------------

TEMPLATE_TEST_CASE("area_form_factor: C-11 parallel rectangles, error by order",
                   "[form_factor][area]", float, double) {
  using Real = TestType;
  constexpr bool is_float = std::is_same_v<Real, float>;
  // A smooth integrand: the error falls geometrically until rounding (measured: see the report).
  SECTION("unit squares at distance 1") {
    const auto e = convergence<Real>("C-11 unit squares at distance 1", c11_receiver(1, 1),
                                     c11_source(1, 1, 1), c11_parallel(1, 1, 1));
    CAPTURE(e[0], e[1], e[2], e[3], e[4]);
    // measured: 4.0e-2, 1.4e-3, 1.5e-6, 8.1e-12, 5.6e-17 (float: 3.7e-9 from order 8 on)
    CHECK(e[1] < e[0] / 10);
    CHECK(e[2] < e[1] / 100);
    CHECK(e[3] < (is_float ? 2e-8 : 1e-10));
    CHECK(e[4] < (is_float ? 2e-8 : 1e-14));
  }
  SECTION("a = 1, b = 1.5, c = 0.5") {
    const auto e = convergence<Real>("C-11 a = 1, b = 1.5, c = 0.5", c11_receiver(1, 1.5),
                                     c11_source(1, 1.5, 0.5), c11_parallel(1, 1.5, 0.5));
    CAPTURE(e[0], e[1], e[2], e[3], e[4]);
    // measured: 1.6e-1, 6.0e-3, 1.5e-4, 1.7e-7, 1.9e-13 (float: 6.0e-9 at order 16)
    CHECK(e[1] < e[0] / 10);
    CHECK(e[2] < e[1] / 10);
    CHECK(e[3] < e[2] / 100);
    CHECK(e[3] < 1e-6);
    CHECK(e[4] < (is_float ? 5e-8 : 1e-11));
  }
}

TEMPLATE_TEST_CASE("area_form_factor: C-14 perpendicular rectangles, error by order",
                   "[form_factor][area]", float, double) {
  // The integrand is singular at the ends of the common edge (the corners where the two faces
  // meet, where F_dA→B behaves like atan(x/d)): convergence is algebraic in general. The unit
  // squares are a lucky case that converges as fast as C-11.
  using Real = TestType;
  constexpr bool is_float = std::is_same_v<Real, float>;
  const double floor = is_float ? 2e-8 : 1e-15;  // the rounding floor: below it, no decrease
  SECTION("unit squares") {
    const auto e = convergence<Real>("C-14 unit squares", c14_receiver(1, 1), c14_source(1, 1),
                                     c14_perpendicular(1, 1, 1));
    CAPTURE(e[0], e[1], e[2], e[3], e[4]);
    // measured: 9.9e-3, 3.6e-4, 3.8e-7, 2.0e-12, 1.4e-16 (float: 6.5e-9 from order 8 on)
    for (std::size_t i = 1; i < e.size(); ++i) CHECK((e[i] < e[i - 1] / 10 || e[i] < floor));
    CHECK(e[3] < (is_float ? 2e-8 : 1e-10));
    CHECK(e[4] < (is_float ? 2e-8 : 1e-14));
  }
  SECTION("w = h = 1, l = 0.5") {
    const auto e = convergence<Real>("C-14 w = h = 1, l = 0.5", c14_receiver(1, 0.5),
                                     c14_source(1, 0.5), c14_perpendicular(1, 1, 0.5));
    CAPTURE(e[0], e[1], e[2], e[3], e[4]);
    // measured: 3.3e-2, 5.7e-3, 4.9e-4, 3.9e-5, 2.7e-6: about order^-3.7
    for (std::size_t i = 1; i < e.size(); ++i) CHECK(e[i] < e[i - 1] / 5);
    CHECK(e[3] < 1e-4);
    CHECK(e[4] < 5e-6);
  }
}

TEST_CASE("area_form_factor: C-11 and C-14 at random sizes", "[form_factor][area]") {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> lu(std::log(0.2), std::log(5.0));
  auto size = [&] { return double(float(std::exp(lu(rng)))); };  // exact in float
  double worst11 = 0, worst14 = 0;
  for (int k = 0; k < 40; ++k) {
    const double a = size(), b = size(), c = size();
    const double f11 = hrad::area_form_factor<double>(c11_receiver(a, b), c11_source(a, b, c), 16);
    const double r11 = c11_parallel(a, b, c);
    const double f14 = hrad::area_form_factor<double>(c14_receiver(a, c), c14_source(b, c), 16);
    const double r14 = c14_perpendicular(a, b, c);
    CAPTURE(k, a, b, c, f11, r11, f14, r14);
    // relative, as the factors range over orders of magnitude. Measured worst: C-11 4.3e-7 (at
    // a separation of 5 times the size, order 16 is still not converged), C-14 7.3e-4 (receivers
    // 25 times wider than the common edge is long).
    CHECK(std::abs(f11 - r11) < 5e-6 * r11);
    CHECK(std::abs(f14 - r14) < 3e-3 * r14);
    worst11 = std::max(worst11, std::abs(f11 - r11) / r11);
    worst14 = std::max(worst14, std::abs(f14 - r14) / r14);
  }
  WARN("order 16 at 40 random sizes in [0.2, 5]: worst relative error C-11 "
       << worst11 << ", C-14 " << worst14);
}

TEST_CASE("area_form_factor: the cube, F_opposite + 4 F_adjacent = 1", "[form_factor][area]") {
  // The six faces of a unit cube, each facing inwards: from the bottom one, the other five.
  const glm::dvec3 o(0), X(1, 0, 0), Y(0, 1, 0), Z(0, 0, 1);
  const auto bottom = quad(o, X, Y);
  const std::vector<std::vector<glm::vec3>> others{
      quad(Z, Y, X),          // top, facing -z
      quad(o, Z, X),          // y = 0, facing +y
      quad(Y, X, Z),          // y = 1, facing -y
      quad(o, Y, Z),          // x = 0, facing +x
      quad(X, Z, Y)};         // x = 1, facing -x
  // Closure holds point by point (the five faces fill every receiving point's hemisphere), so the
  // sum is 1 at every order, to rounding; the single factors converge to C-11 and C-14.
  std::printf("cube closure from one face\n"
              "  order  F_opposite    F_adjacent    F_opp + 4 F_adj  error\n");
  for (int order : kOrders) {
    double sum = 0;
    for (const auto& face : others) sum += hrad::area_form_factor<double>(bottom, face, order);
    const double f_opposite = hrad::area_form_factor<double>(bottom, others[0], order);
    const double f_adjacent = hrad::area_form_factor<double>(bottom, others[1], order);
    std::printf("  %5d  %.10f  %.10f  %.12f   %.1e\n", order, f_opposite, f_adjacent, sum,
                std::abs(sum - 1));
    CAPTURE(order, sum, f_opposite, f_adjacent);
    CHECK(std::abs(sum - 1) < 1e-14);
  }
  // the four adjacent faces are the same C-14 configuration, and the opposite one is C-11
  CHECK(std::abs(hrad::area_form_factor<double>(bottom, others[0], 16) - c11_parallel(1, 1, 1)) <
        1e-14);
  for (std::size_t i = 1; i < others.size(); ++i)
    CHECK(std::abs(hrad::area_form_factor<double>(bottom, others[i], 16) -
                   c14_perpendicular(1, 1, 1)) < 1e-14);
}

// ---- reciprocity, receivers, sidedness ----------------------------------------------------------

TEST_CASE("area_form_factor: reciprocity between arbitrary triangles", "[form_factor][area]") {
  // |A| F_AB = |B| F_BA: the product rule integrates over A in one and over B in the other, so
  // they agree only as both converge. Separated pairs (each wholly in front of the other) have a
  // smooth integrand; straddling pairs (each cuts the other's plane) have kinks where the
  // horizon and the facing test cut in.
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  auto triangle = [&](glm::dvec3 centre, double size) {
    std::vector<glm::vec3> t;
    for (int i = 0; i < 3; ++i) t.push_back(glm::vec3(centre + size * draw3(u, rng)));
    return t;
  };
  auto normal = [](const std::vector<glm::vec3>& t) {
    return glm::normalize(hrad::newell_normal(std::span<const glm::vec3>(t)));
  };
  auto centroid = [](const std::vector<glm::vec3>& t) {
    return (glm::dvec3(t[0]) + glm::dvec3(t[1]) + glm::dvec3(t[2])) / 3.0;
  };
  // where `a` lies relative to the plane of `b`: +1 wholly in front, -1 wholly behind, 0 across
  auto side = [&](const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b) {
    int front = 0;
    for (const auto& p : a) front += glm::dot(normal(b), glm::dvec3(p) - centroid(b)) > 0 ? 1 : 0;
    return front == 3 ? 1 : front == 0 ? -1 : 0;
  };
  // the straddling pairs again, with the receiver cut into 4^4 triangles, each at order 16: the gap
  // must shrink, or it is not a quadrature error
  auto subdivided = [](const std::vector<glm::vec3>& receiver,
                       const std::vector<glm::vec3>& source) {
    std::vector<std::array<glm::dvec3, 3>> pieces{
        {glm::dvec3(receiver[0]), glm::dvec3(receiver[1]), glm::dvec3(receiver[2])}};
    for (int level = 0; level < 4; ++level) {
      std::vector<std::array<glm::dvec3, 3>> next;
      for (const auto& q : pieces) {
        const glm::dvec3 ab = 0.5 * (q[0] + q[1]), bc = 0.5 * (q[1] + q[2]),
                         ca = 0.5 * (q[2] + q[0]);
        next.push_back({q[0], ab, ca});
        next.push_back({ab, q[1], bc});
        next.push_back({ca, bc, q[2]});
        next.push_back({ab, bc, ca});
      }
      pieces = next;
    }
    double sum = 0;
    for (const auto& q : pieces) {
      const std::vector<glm::vec3> t{glm::vec3(q[0]), glm::vec3(q[1]), glm::vec3(q[2])};
      sum += area_of(t) * hrad::area_form_factor<double>(t, source, 16);
    }
    return sum;
  };
  int separated = 0, straddling = 0;
  double worst_separated = 0, worst_straddling = 0, worst_subdivided = 0;
  for (int k = 0; k < 2000 && (separated < 20 || straddling < 20); ++k) {
    auto A = triangle(draw3(g, rng), 1.0);
    auto B = triangle(draw3(g, rng), 1.0);
    const int ab = side(A, B), ba = side(B, A);
    // orient each towards the other where it has a choice
    if (ab == -1) std::reverse(B.begin(), B.end());
    if (ba == -1) std::reverse(A.begin(), A.end());
    const bool is_separated = side(A, B) == 1 && side(B, A) == 1;
    const bool is_straddling = ab == 0 && ba == 0;
    if ((is_separated && separated >= 20) || (is_straddling && straddling >= 20)) continue;
    if (!is_separated && !is_straddling) continue;
    const double a_ab = area_of(A) * hrad::area_form_factor<double>(A, B, 16);
    const double a_ba = area_of(B) * hrad::area_form_factor<double>(B, A, 16);
    const double gap = std::abs(a_ab - a_ba) / std::max(a_ab, a_ba);
    CAPTURE(k, is_separated, a_ab, a_ba, gap);
    if (a_ab == 0 && a_ba == 0) continue;  // straddling but not seeing each other's front
    if (is_separated) {
      ++separated;
      CHECK(gap < 1e-8);
      worst_separated = std::max(worst_separated, gap);
    } else {
      ++straddling;
      CHECK(gap < 0.1);
      worst_straddling = std::max(worst_straddling, gap);
      const double s_ab = subdivided(A, B), s_ba = subdivided(B, A);
      const double gap_subdivided = std::abs(s_ab - s_ba) / std::max(s_ab, s_ba);
      CAPTURE(s_ab, s_ba, gap_subdivided);
      CHECK(gap_subdivided < 1e-3);
      CHECK(gap_subdivided < gap);
      worst_subdivided = std::max(worst_subdivided, gap_subdivided);
    }
  }
  WARN("reciprocity at order 16, worst relative gap: " << separated << " separated pairs "
                                                        << worst_separated << ", " << straddling
                                                        << " straddling pairs " << worst_straddling
                                                        << " (receivers cut in 256: "
                                                        << worst_subdivided << ")");
  CHECK(separated == 20);
  CHECK(straddling == 20);
}

TEMPLATE_TEST_CASE("area_form_factor: triangle receivers add up to their square",
                   "[form_factor][area]", float, double) {
  // A unit square split along either diagonal: (|T1| F_T1 + |T2| F_T2) / |Q| = F_Q, for the
  // opposed square of C-11 and the adjacent one of C-14.
  using Real = TestType;
  const double tol = std::is_same_v<Real, float> ? 5e-8 : 0;  // float rounding
  const glm::vec3 p0(0, 0, 0), p1(1, 0, 0), p2(1, 1, 0), p3(0, 1, 0);
  const std::vector<glm::vec3> square{p0, p1, p2, p3};
  const std::vector<std::vector<glm::vec3>> diagonal02{{p0, p1, p2}, {p0, p2, p3}};
  const std::vector<std::vector<glm::vec3>> diagonal13{{p1, p2, p3}, {p1, p3, p0}};
  struct Case {
    const char* name;
    std::vector<glm::vec3> source;
    double reference;
    double square_tolerance;     // measured 5.6e-17 and 1.4e-16
    double triangle_tolerance;   // measured 5.6e-17 and 1.4e-8: the Duffy rule meets the corner
  };
  const Case cases[] = {{"C-11", c11_source(1, 1, 1), c11_parallel(1, 1, 1), 1e-14, 1e-12},
                        {"C-14", c14_source(1, 1), c14_perpendicular(1, 1, 1), 1e-14, 1e-7}};
  for (const Case& c : cases) {
    const double f_square = double(hrad::area_form_factor<Real>(square, c.source, 16));
    for (const auto& split : {diagonal02, diagonal13}) {
      double sum = 0;
      for (const auto& t : split)
        sum += area_of(t) * double(hrad::area_form_factor<Real>(t, c.source, 16));
      sum /= area_of(square);
      std::printf("%s (%s): square %.12f, its two triangles %.12f, closed form %.12f\n", c.name,
                  real_name<Real>(), f_square, sum, c.reference);
      CAPTURE(c.name, f_square, sum, c.reference);
      CHECK(std::abs(sum - c.reference) < c.triangle_tolerance + tol);
      CHECK(std::abs(sum - f_square) < c.triangle_tolerance + tol);
    }
    CHECK(std::abs(f_square - c.reference) < c.square_tolerance + tol);
  }
}

TEST_CASE("area_form_factor: a non-parallelogram quad receiver equals its two triangles",
          "[form_factor][area]") {
  // A trapezoid exercises the bilinear map's varying Jacobian; the source is far enough for the
  // integrand to be smooth, so both rules converge to many digits.
  const std::vector<glm::vec3> trapezoid{{0, 0, 0}, {2, 0, 0}, {1.5f, 1, 0}, {0.25f, 1.2f, 0.1f}};
  // planarity: the fourth vertex is moved into the plane of the first three
  std::vector<glm::vec3> q = trapezoid;
  {
    const glm::dvec3 n =
        glm::normalize(glm::cross(glm::dvec3(q[1] - q[0]), glm::dvec3(q[2] - q[0])));
    q[3] = glm::vec3(glm::dvec3(q[3]) - glm::dot(n, glm::dvec3(q[3] - q[0])) * n);
  }
  const auto source = quad({0.2, -0.3, 1.5}, {0, 1.3, 0.2}, {1.1, 0, 0});
  const double f_quad = hrad::area_form_factor<double>(q, source, 16);
  const std::vector<glm::vec3> t1{q[0], q[1], q[2]}, t2{q[0], q[2], q[3]};
  const double f_tris = (area_of(t1) * hrad::area_form_factor<double>(t1, source, 16) +
                         area_of(t2) * hrad::area_form_factor<double>(t2, source, 16)) /
                        area_of(q);
  CAPTURE(f_quad, f_tris, f_quad - f_tris);
  CHECK(f_quad > 0.05);
  CHECK(std::abs(f_quad - f_tris) < 1e-10);
}

TEST_CASE("area_form_factor: one-sided faces", "[form_factor][area]") {
  const auto receiver = c11_receiver(1, 1), source = c11_source(1, 1, 1);
  auto reversed = [](std::vector<glm::vec3> p) {
    std::reverse(p.begin(), p.end());
    return p;
  };
  const double f = hrad::area_form_factor<double>(receiver, source, 8);
  CHECK(f > 0.19);
  // the source facing away, the receiver facing away
  CHECK(hrad::area_form_factor<double>(receiver, reversed(source), 8) == 0);
  CHECK(hrad::area_form_factor<double>(reversed(receiver), source, 8) == 0);
  // coplanar faces exchange nothing
  CHECK(hrad::area_form_factor<double>(receiver, quad({2, 0, 0}, {1, 0, 0}, {0, 1, 0}), 8) == 0);

  // A source straddled by the receiver's plane... and a receiver straddling the source's plane:
  // the two-sided factor is the sum over both windings, and equals the receiver-side quadrature
  // of the geometric point-to-polygon factor written out here.
  const auto tilted_receiver = quad({-1, -1, 0}, {2, 0, 0.3}, {0, 2, -0.2});
  const auto tilted_source = quad({-0.5, 0.2, -0.4}, {1.2, 0.3, 1.4}, {0.1, 1.0, 0.0});
  const double front = hrad::area_form_factor<double>(tilted_receiver, tilted_source, 12);
  const double back = hrad::area_form_factor<double>(tilted_receiver, reversed(tilted_source), 12);
  const auto& rule = hrad::gauss_legendre_rule<double>(12);
  const glm::dvec3 n =
      glm::normalize(hrad::newell_normal(std::span<const glm::vec3>(tilted_receiver)));
  const glm::dvec3 o(tilted_receiver[0]), u = glm::dvec3(tilted_receiver[1]) - o,
                   v = glm::dvec3(tilted_receiver[3]) - o;  // a parallelogram: constant Jacobian
  double two_sided = 0;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j)
      two_sided += 0.25 * rule.weight[i] * rule.weight[j] *
                   hrad::point_polygon_form_factor<double>(
                       o + 0.5 * (1 + rule.node[i]) * u + 0.5 * (1 + rule.node[j]) * v, n,
                       tilted_source);
  CAPTURE(front, back, front + back, two_sided);
  CHECK(front > 0.005);
  CHECK(back > 0.05);
  // the float vertices make the parallelogram's Jacobian vary by ~1e-8 (measured gap 2e-10)
  CHECK(std::abs(front + back - two_sided) < 2e-9);
}

TEST_CASE("area_form_factor: InputFace overload", "[form_factor][area]") {
  hrad::InputFace receiver, source;
  const auto r = c14_receiver(1, 1), s = c14_source(1, 1);
  receiver.vertex_count = source.vertex_count = 4;
  for (int i = 0; i < 4; ++i) {
    receiver.vertex[i] = r[i];
    source.vertex[i] = s[i];
  }
  CHECK(hrad::area_form_factor<double>(receiver, source, 8) ==
        hrad::area_form_factor<double>(r, s, 8));
  source.vertex_count = 3;  // a triangle source: the first three vertices
  const std::vector<glm::vec3> tri{s[0], s[1], s[2]};
  CHECK(hrad::area_form_factor<float>(receiver, source, 8) ==
        hrad::area_form_factor<float>(r, tri, 8));
  // a receiver of five vertices is a programmer error
  const std::vector<glm::vec3> pentagon{
      {0, 0, 0}, {1, 0, 0}, {1.5f, 1, 0}, {0.5f, 1.5f, 0}, {-0.5f, 1, 0}};
  CHECK_THROWS_AS(hrad::area_form_factor<double>(pentagon, s, 4), std::logic_error);
}
