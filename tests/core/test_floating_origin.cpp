// floating_origin (core/floating_origin.hpp): 0 for a scene near the origin, else its centre on a
// power-of-two grid no finer than its size; the coordinates from it are small and, for float
// input, exact; a scene moved by a multiple of the grid gets the same ones.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include <glm/vec3.hpp>

#include "hrad/core/floating_origin.hpp"

using glm::dvec3;

TEST_CASE("floating_origin: 0 near the origin", "[floating_origin]") {
  CHECK(hrad::floating_origin(dvec3(0.0), dvec3(1.0)) == dvec3(0.0));
  CHECK(hrad::floating_origin(dvec3(-5.0), dvec3(5.0)) == dvec3(0.0));
  // A unit cube (size sqrt 3) with its centre 3.9 sizes out: still 0; 4.1 sizes out: not.
  const double size = std::sqrt(3.0);
  const dvec3 near(3.9 * size, 0.0, 0.0), far(4.1 * size, 0.0, 0.0);
  CHECK(hrad::floating_origin(near - 0.5, near + 0.5) == dvec3(0.0));
  CHECK(hrad::floating_origin(far - 0.5, far + 0.5) == dvec3(8.0, 0.0, 0.0));  // 7.1 on a grid of 2
  // An empty box (lo > hi), as a Bounds with nothing in it.
  const double inf = std::numeric_limits<double>::infinity();
  CHECK(hrad::floating_origin(dvec3(inf), dvec3(-inf)) == dvec3(0.0));
}

TEST_CASE("floating_origin: far out, the centre on the grid of the size's power of two",
          "[floating_origin]") {
  // Size sqrt(1 + 0.25 + 0.0625) = 1.146: the grid is 2. The centre (1000.75, -500.25, 0.125)
  // rounds to (1000, -500, 0) on it.
  const dvec3 lo(1000.25, -500.5, 0.0), hi = lo + dvec3(1.0, 0.5, 0.25);
  const dvec3 o = hrad::floating_origin(lo, hi);
  CHECK(o == dvec3(1000.0, -500.0, 0.0));
  // Within 1.5 sizes of it in every axis.
  const double size = glm::distance(lo, hi);
  for (const dvec3& p : {lo, hi})
    for (int k = 0; k < 3; ++k) CHECK(std::abs(p[k] - o[k]) <= 1.5 * size);

  // A size of exactly a power of two: the grid is that or twice it.
  const dvec3 o2 = hrad::floating_origin(dvec3(1e6), dvec3(1e6) + dvec3(0.5, 0.0, 0.0));
  CHECK(o2 == dvec3(1e6, 1e6, 1e6));
  // A point far out (size 0): the grid is 1.
  CHECK(hrad::floating_origin(dvec3(1e9 + 0.25), dvec3(1e9 + 0.25)) == dvec3(1e9));
}

TEST_CASE("floating_origin: moved by a multiple of the grid, the same coordinates, and float "
          "input measured from it exactly", "[floating_origin]") {
  const dvec3 lo(0.1, 0.2, 0.3), hi(0.9, 0.7, 0.8);  // size 1.06: grid 2
  const dvec3 shift(2.0 * 123457.0, -2.0 * 98765.0, 2.0 * 5000001.0);
  const dvec3 o = hrad::floating_origin(lo + shift, hi + shift);
  CHECK(o == shift);
  // Float input 1e7 out: its difference from the origin is exact in float.
  const glm::vec3 p(float(1e7 + 0.75), float(-3e6 - 0.5), float(2.5e5 + 0.125));
  const dvec3 q = dvec3(p);
  const dvec3 of = hrad::floating_origin(q - 0.25, q + 0.25);
  REQUIRE(of != dvec3(0.0));
  const glm::vec3 local(q - of);
  CHECK(dvec3(local) + of == q);
}
