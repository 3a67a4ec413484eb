// Tests of the C¹ cubic patches (reconstruction/cubic_patch.hpp), given exact corner data: each
// reproduces the polynomials of its degree exactly (the edge curve any cubic, the Bézier
// triangle any quadratic, the zero-twist bicubic any cubic in x plus a cubic in y on a
// rectangle), and a quad and a triangle sharing an edge agree along it.
#include <array>
#include <cmath>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "hrad/core/random.hpp"
#include "hrad/reconstruction/cubic_patch.hpp"

namespace {

// A field, its gradient, and the corner data a patch takes from them.
struct Field {
  double (*f)(glm::dvec2);
  glm::dvec2 (*grad)(glm::dvec2);
};

template <std::size_t N>
std::array<hrad::CubicCorner<double>, N> corners(const Field& field,
                                                 const std::array<glm::dvec2, N>& p) {
  std::array<hrad::CubicCorner<double>, N> c;
  for (std::size_t k = 0; k < N; ++k) {
    const glm::dvec2 g = field.grad(p[k]);
    c[k] = {field.f(p[k]), glm::dot(g, p[(k + 1) % N] - p[k]),
            glm::dot(g, p[(k + N - 1) % N] - p[k])};
  }
  return c;
}

// A quadratic with every term.
double quadratic(glm::dvec2 p) {
  return 0.3 + 1.5 * p.x - 0.7 * p.y + 2.0 * p.x * p.x - 1.25 * p.x * p.y + 0.8 * p.y * p.y;
}
glm::dvec2 quadratic_grad(glm::dvec2 p) {
  return {1.5 + 4.0 * p.x - 1.25 * p.y, -0.7 - 1.25 * p.x + 1.6 * p.y};
}
// A cubic in x plus a cubic in y: no twist.
double separable(glm::dvec2 p) {
  return 1.0 + 2.0 * p.x - p.x * p.x + 0.5 * p.x * p.x * p.x + 3.0 * p.y + p.y * p.y -
         p.y * p.y * p.y;
}
glm::dvec2 separable_grad(glm::dvec2 p) {
  return {2.0 - 2.0 * p.x + 1.5 * p.x * p.x, 3.0 + 2.0 * p.y - 3.0 * p.y * p.y};
}

}  // namespace

TEST_CASE("Cubic edge: the Hermite curve of any cubic is the cubic and its derivative",
          "[reconstruction][cubic]") {
  auto f = [](double t) { return 0.5 - 1.5 * t + 4.0 * t * t - 2.5 * t * t * t; };
  auto df = [](double t) { return -1.5 + 8.0 * t - 7.5 * t * t; };
  for (const double t : {0.0, 0.1, 0.37, 0.5, 0.81, 1.0}) {
    const auto [v, d] = hrad::cubic_edge(f(0.0), df(0.0), f(1.0), df(1.0), t);
    CHECK(v == Approx(f(t)).margin(1e-14));
    CHECK(d == Approx(df(t)).margin(1e-13));
  }
}

TEST_CASE("Cubic triangle: any quadratic reproduced exactly, on any triangle",
          "[reconstruction][cubic]") {
  hrad::Pcg32 rng(5);
  double worst = 0.0;
  for (int tri = 0; tri < 20; ++tri) {
    std::array<glm::dvec2, 3> p;
    for (auto& q : p) q = {4.0 * rng.uniform_float() - 2.0, 4.0 * rng.uniform_float() - 2.0};
    const auto c = corners(Field{quadratic, quadratic_grad}, p);
    for (int s = 0; s < 50; ++s) {
      double w1 = rng.uniform_float(), w2 = rng.uniform_float();
      if (w1 + w2 > 1.0) w1 = 1.0 - w1, w2 = 1.0 - w2;
      const double w0 = 1.0 - w1 - w2;
      const glm::dvec2 x = w0 * p[0] + w1 * p[1] + w2 * p[2];
      worst = std::max(worst, std::abs(hrad::cubic_triangle(c, w0, w1, w2) - quadratic(x)));
    }
  }
  CHECK(worst < 1e-12);
  // Its centre point is what makes it so: the plain mean of the edge points (the other common
  // choice) misses a quadratic in the middle.
  const std::array<glm::dvec2, 3> p = {glm::dvec2(0, 0), glm::dvec2(1, 0), glm::dvec2(0, 1)};
  const auto c = corners(Field{quadratic, quadratic_grad}, p);
  const double third = 1.0 / 3.0;
  CHECK(hrad::cubic_triangle(c, third, third, third) ==
        Approx(quadratic({third, third})).margin(1e-14));
}

TEST_CASE("Cubic quad: a cubic in x plus a cubic in y reproduced exactly on a rectangle",
          "[reconstruction][cubic]") {
  const std::array<glm::dvec2, 4> p = {glm::dvec2(-1, 0.5), glm::dvec2(1, 0.5),
                                       glm::dvec2(1, 1.5), glm::dvec2(-1, 1.5)};
  const auto c = corners(Field{separable, separable_grad}, p);
  hrad::Pcg32 rng(9);
  double worst = 0.0;
  for (int s = 0; s < 200; ++s) {
    const double u = rng.uniform_float(), v = rng.uniform_float();
    const glm::dvec2 x(-1.0 + 2.0 * u, 0.5 + v);
    worst = std::max(worst, std::abs(hrad::cubic_quad(c, u, v) - separable(x)));
  }
  CHECK(worst < 1e-12);
  // The twist is taken as 0: a field x·y is not reproduced inside (it is along the edges).
  const Field twist{[](glm::dvec2 q) { return q.x * q.y; },
                    [](glm::dvec2 q) { return glm::dvec2(q.y, q.x); }};
  const auto ct = corners(twist, p);
  CHECK(hrad::cubic_quad(ct, 0.25, 0.0) == Approx(-0.5 * 0.5).margin(1e-14));
  // Inside it misses the twist terms, 2·(d0 + d1)(u)·(d0 + d1)(v) = 0.0176 at (¼, ¼).
  CHECK(hrad::cubic_quad(ct, 0.25, 0.25) - (-0.5 * 0.75) == Approx(-0.017578125).margin(1e-12));
}

TEST_CASE("Cubic patches: a quad and a triangle sharing an edge agree along it",
          "[reconstruction][cubic]") {
  // The quad (0,0) (1,0) (1,1) (0,1) and the triangle (1,0) (2,0.5) (1,1) share the edge x = 1;
  // any corner data with the same value and gradient at (1,0) and (1,1) give one curve there.
  const Field any{[](glm::dvec2 q) { return std::sin(3.0 * q.x) + q.y * q.y * q.y; },
                  [](glm::dvec2 q) { return glm::dvec2(3.0 * std::cos(3.0 * q.x), 3.0 * q.y * q.y); }};
  const std::array<glm::dvec2, 4> pq = {glm::dvec2(0, 0), glm::dvec2(1, 0), glm::dvec2(1, 1),
                                        glm::dvec2(0, 1)};
  const std::array<glm::dvec2, 3> pt = {glm::dvec2(1, 0), glm::dvec2(2, 0.5), glm::dvec2(1, 1)};
  const auto cq = corners(any, pq);
  const auto ct = corners(any, pt);
  double worst = 0.0;
  for (const double t : {0.1, 0.3, 0.5, 0.7, 0.9})
    worst = std::max(worst, std::abs(hrad::cubic_quad(cq, 1.0, t) -
                                     hrad::cubic_triangle(ct, 1.0 - t, 0.0, t)));
  CHECK(worst < 1e-13);
}
