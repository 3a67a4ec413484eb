// Tests of hrad/form_factor/point_disk.hpp: exact for the coaxial disk (docs/reference/view_factors.md), the
// point-to-point kernel far away, and its error against the exact point-to-polygon factor.
#include "form_factor_test.hpp"  // first: it defines HRAD_CHECK_FAIL

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/polygon.hpp"
#include "hrad/form_factor/point_disk.hpp"
#include "hrad/form_factor/point_polygon.hpp"

namespace {

using hrad_test::draw3;
using hrad_test::kPi;


// Element to a coaxial disk of radius a at distance h (docs/reference/view_factors.md).
double coaxial_disk(double a, double h) { return a * a / (a * a + h * h); }

}  // namespace

TEMPLATE_TEST_CASE("point_disk_form_factor: exact for a coaxial disk", "[form_factor][point_disk]",
                   float, double) {
  using Real = TestType;
  using V = glm::vec<3, Real>;
  // relative; measured 4.7e-7 and 9.4e-16
  const double tol = std::is_same_v<Real, float> ? 1e-6 : 5e-14;
  // the worked value: 0.5 at a = h
  {
    const double f = double(hrad::point_disk_form_factor<Real>(
        V(0), V(0, 0, 1), V(0, 0, 1), V(0, 0, -1), Real(kPi)));
    CAPTURE(f);
    CHECK(std::abs(f - 0.5) < tol);
  }
  // Random radii and distances, in random directions (the axis along both normals) and, in double,
  // random positions. The reference is evaluated for the geometry as rounded to Real: the distance
  // between the rounded points, the rounded area. In float the receiver stays at the origin: a
  // position of size 1 would move y - x by 1e-7 / h relative, an error of the test, not the
  // formula (and GCC 12.2 at -O2 may elide the rounding of a float variable, see the report).
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> lu(std::log(0.01), std::log(100.0));
  double worst = 0;
  for (int k = 0; k < 500; ++k) {
    const double a = std::exp(lu(rng)), h = std::exp(lu(rng));
    const glm::dvec3 axis = glm::normalize(draw3(g, rng));
    const glm::dvec3 position = draw3(g, rng);
    const V x(std::is_same_v<Real, float> ? glm::dvec3(0) : position);
    const V y(glm::dvec3(x) + h * axis);
    const glm::dvec3 d = glm::dvec3(y) - glm::dvec3(x);
    const V n(glm::normalize(d));
    const Real area = Real(kPi * a * a);
    const double f = double(hrad::point_disk_form_factor<Real>(x, n, y, -n, area));
    const double ref = coaxial_disk(std::sqrt(double(area) / kPi), glm::length(d));
    const double rel = std::abs(f - ref) / ref;
    CAPTURE(k, a, h, f, ref, rel);
    CHECK(rel < tol);
    worst = std::max(worst, rel);
  }
  WARN("coaxial disk (" << (std::is_same_v<Real, float> ? "float" : "double")
                        << "): worst relative error over 500 cases " << worst);
}

TEMPLATE_TEST_CASE("point_disk_form_factor: one-sided at both ends", "[form_factor][point_disk]",
                   float, double) {
  using Real = TestType;
  using V = glm::vec<3, Real>;
  const V x(0), up(0, 0, 1), y(0.3, 0.1, 2);
  const Real area = Real(0.5);
  const Real facing = hrad::point_disk_form_factor<Real>(x, up, y, -up, area);
  CAPTURE(facing);
  CHECK(facing > 0);
  // the source turned away, the receiver turned away, both
  CHECK(hrad::point_disk_form_factor<Real>(x, up, y, up, area) == 0);
  CHECK(hrad::point_disk_form_factor<Real>(x, -up, y, -up, area) == 0);
  CHECK(hrad::point_disk_form_factor<Real>(x, -up, y, up, area) == 0);
  // grazing: the source in the receiver's tangent plane
  CHECK(hrad::point_disk_form_factor<Real>(x, up, V(1, 0, 0), V(-1, 0, 0), area) == 0);
  // coincident points
  CHECK(hrad::point_disk_form_factor<Real>(x, up, x, -up, area) == 0);
  // a zero area
  CHECK(hrad::point_disk_form_factor<Real>(x, up, y, -up, Real(0)) == 0);
}

TEMPLATE_TEST_CASE("point_disk_form_factor: symmetric in its two ends for equal areas",
                   "[form_factor][point_disk]", float, double) {
  using Real = TestType;
  using V = glm::vec<3, Real>;
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < 100; ++k) {
    const V x(V(draw3(g, rng))), y(V(draw3(g, rng)));
    const V nx = glm::normalize(V(draw3(g, rng)));
    const V ny = glm::normalize(V(draw3(g, rng)));
    const Real f = hrad::point_disk_form_factor<Real>(x, nx, y, ny, Real(0.3));
    const Real b = hrad::point_disk_form_factor<Real>(y, ny, x, nx, Real(0.3));
    CAPTURE(k, f, b);
    CHECK(f == b);
  }
}

TEST_CASE("point_disk_form_factor: tends to the point-to-point kernel far away",
          "[form_factor][point_disk]") {
  // The kernel A cosθ_x cosθ_y / (π r²), written here from the angles; the disk formula falls
  // below it by the factor π r² / (π r² + A), so the relative gap shrinks as A / (π r²).
  const glm::dvec3 nx = glm::normalize(glm::dvec3(0.2, -0.1, 1));
  const glm::dvec3 dir = glm::normalize(glm::dvec3(0.4, 0.3, 1));
  const glm::dvec3 ny = glm::normalize(glm::dvec3(-0.1, -0.5, -1));
  const double area = 0.04;
  const double cos_x = std::cos(std::acos(glm::dot(nx, dir)));
  const double cos_y = std::cos(std::acos(-glm::dot(ny, dir)));
  std::printf("point-to-disk vs point-to-point kernel, A = %.2f\n"
              "      r  relative gap  A/(pi r^2)\n",
              area);
  double previous = 1;
  for (double r : {0.1, 0.3, 1.0, 3.0, 10.0, 30.0}) {
    const double f = hrad::point_disk_form_factor<double>(glm::dvec3(0), nx, r * dir, ny, area);
    const double kernel = area * cos_x * cos_y / (kPi * r * r);
    const double gap = (kernel - f) / kernel;
    std::printf("  %5.1f  %.4e    %.4e\n", r, gap, area / (kPi * r * r));
    CAPTURE(r, f, kernel, gap);
    CHECK(gap > 0);
    CHECK(gap < previous);
    CHECK(std::abs(gap - area / (kPi * r * r + area)) < 1e-12);
    previous = gap;
  }
  CHECK(previous < 2e-5);
}

TEMPLATE_TEST_CASE("point_disk_form_factor: against the exact factor of a small square",
                   "[form_factor][point_disk]", float, double) {
  // A square of side s, tilted, seen obliquely by a tilted receiver at growing distances: the
  // relative error of the disk approximation (against point_polygon_form_factor in double) falls
  // as (s/r)².
  using Real = TestType;
  using V = glm::vec<3, Real>;
  const double s = 0.1;
  const glm::dvec3 nx = glm::normalize(glm::dvec3(0.3, 0, 1));
  const glm::dvec3 dir = glm::normalize(glm::dvec3(0.5, 0.2, 1));
  // the square's frame: its normal ny faces back towards the receiver, at 30° from -dir
  // the square's frame: its normal faces back towards the receiver, at 30° from -dir; the
  // square is wound clockwise about it, so that -newell_normal points towards the receiver
  const glm::dvec3 facing =
      glm::normalize(-dir + 0.577 * glm::normalize(glm::cross(dir, {0, 1, 0})));
  const glm::dvec3 e0 = glm::normalize(glm::cross(facing, {0, 1, 0})), e1 = glm::cross(e0, facing);
  std::printf("point-to-disk vs exact point-to-polygon, square of side %.2f (%s)\n"
              "      r  F exact        F disk         relative error\n",
              s, std::is_same_v<Real, float> ? "float" : "double");
  double previous = 1;
  for (double r : {0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0}) {
    std::vector<glm::vec3> square;
    for (auto [a, b] : {std::pair{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}})
      square.push_back(glm::vec3(r * dir + s * (a * e0 + b * e1)));
    // the disk stands for the square as rounded to float: its centroid, area and normal
    glm::dvec3 y(0.0);
    for (const auto& v : square) y += 0.25 * glm::dvec3(v);
    const double area = hrad::polygon_area(std::span<const glm::vec3>(square));
    const glm::dvec3 ny = -glm::normalize(hrad::newell_normal(std::span<const glm::vec3>(square)));
    const double exact = hrad::point_polygon_form_factor<double>(glm::dvec3(0), nx, square);
    const double disk = double(hrad::point_disk_form_factor<Real>(V(0), V(nx), V(y), V(ny),
                                                                  Real(area)));
    const double rel = std::abs(disk - exact) / exact;
    std::printf("  %5.1f  %.6e  %.6e  %.3e\n", r, exact, disk, rel);
    CAPTURE(r, exact, disk, rel, previous);
    CHECK(rel < previous);
    // the (s/r)² law: measured rel / (s/r)² = 0.125 from r = 1 on
    if (r >= 0.5) CHECK(rel < 0.2 * (s / r) * (s / r));
    previous = rel;
  }
}
