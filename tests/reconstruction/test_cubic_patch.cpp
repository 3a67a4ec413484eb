// Tests of the C¹ cubic patches (reconstruction/cubic_patch.hpp), given exact corner data: each
// reproduces the polynomials of its degree exactly (the edge curve any cubic, the Clough–Tocher
// triangle any quadratic, the zero-twist bicubic any cubic in x plus a cubic in y on a
// rectangle); two triangles sharing an edge meet C¹ (the Bézier triangle before them, C⁰), and
// the triangle's mean is its integral; a quad and a triangle sharing an edge agree along it.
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
    const auto shape = hrad::clough_tocher_shape(p[0], p[1], p[2]);
    for (int s = 0; s < 50; ++s) {
      double w1 = rng.uniform_float(), w2 = rng.uniform_float();
      if (w1 + w2 > 1.0) w1 = 1.0 - w1, w2 = 1.0 - w2;
      const double w0 = 1.0 - w1 - w2;
      const glm::dvec2 x = w0 * p[0] + w1 * p[1] + w2 * p[2];
      worst = std::max(worst, std::abs(hrad::cubic_triangle(c, shape, w0, w1, w2) - quadratic(x)));
    }
  }
  CHECK(worst < 1e-12);
}

namespace {
// Barycentric coordinates of x in triangle p.
std::array<double, 3> barycentric(const std::array<glm::dvec2, 3>& p, glm::dvec2 x) {
  auto cross = [](glm::dvec2 a, glm::dvec2 b) { return a.x * b.y - a.y * b.x; };
  const double area = cross(p[1] - p[0], p[2] - p[0]);
  const double w1 = cross(x - p[0], p[2] - p[0]) / area, w2 = cross(p[1] - p[0], x - p[0]) / area;
  return {1.0 - w1 - w2, w1, w2};
}
}  // namespace

TEST_CASE("Cubic triangle: C1 across an edge two triangles share, and across its own cuts",
          "[reconstruction][cubic]") {
  // Two triangles of different shapes sharing the edge (0,0)–(1,0.2), their corners' data from a
  // field no cubic holds; the derivative across the edge, one-sided from either triangle.
  const Field any{[](glm::dvec2 q) { return std::sin(3.0 * q.x) * std::cos(2.0 * q.y) + q.y; },
                  [](glm::dvec2 q) {
                    return glm::dvec2(3.0 * std::cos(3.0 * q.x) * std::cos(2.0 * q.y),
                                      -2.0 * std::sin(3.0 * q.x) * std::sin(2.0 * q.y) + 1.0);
                  }};
  const std::array<glm::dvec2, 3> pa = {glm::dvec2(0, 0), glm::dvec2(1, 0.2),
                                        glm::dvec2(0.3, 0.9)};
  const std::array<glm::dvec2, 3> pb = {glm::dvec2(1, 0.2), glm::dvec2(0, 0),
                                        glm::dvec2(0.8, -0.7)};
  const auto ca = corners(any, pa), cb = corners(any, pb);
  const auto sa = hrad::clough_tocher_shape(pa[0], pa[1], pa[2]);
  const auto sb = hrad::clough_tocher_shape(pb[0], pb[1], pb[2]);
  auto fa = [&](glm::dvec2 x) {
    const auto w = barycentric(pa, x);
    return hrad::cubic_triangle(ca, sa, w[0], w[1], w[2]);
  };
  auto fb = [&](glm::dvec2 x) {
    const auto w = barycentric(pb, x);
    return hrad::cubic_triangle(cb, sb, w[0], w[1], w[2]);
  };
  const glm::dvec2 e = pa[1] - pa[0];
  const glm::dvec2 n = glm::normalize(glm::dvec2(-e.y, e.x));  // towards a's third corner
  const double h = 1e-6;
  double jump = 0.0, value_gap = 0.0, steepest = 0.0;
  for (const double t : {0.1, 0.25, 0.5, 0.7, 0.9}) {
    const glm::dvec2 x = pa[0] + t * e;
    const double in_a = (fa(x + h * n) - fa(x)) / h, in_b = (fb(x) - fb(x - h * n)) / h;
    jump = std::max(jump, std::abs(in_a - in_b));
    value_gap = std::max(value_gap, std::abs(fa(x) - fb(x)));
    steepest = std::max({steepest, std::abs(in_a), std::abs(in_b)});
  }
  WARN("across the shared edge: largest jump of the derivative " << jump << " (steepest "
                                                                 << steepest << ")");
  CHECK(value_gap < 1e-13);
  CHECK(jump < 1e-4 * steepest);
  CHECK(steepest > 0.5);
  // Within a: across each cut from a corner to the centroid, at its middle.
  const glm::dvec2 centroid = (pa[0] + pa[1] + pa[2]) / 3.0;
  double cut_jump = 0.0;
  for (int k = 0; k < 3; ++k) {
    const glm::dvec2 x = 0.5 * (pa[std::size_t(k)] + centroid);
    const glm::dvec2 d = centroid - pa[std::size_t(k)];
    const glm::dvec2 m = glm::normalize(glm::dvec2(-d.y, d.x));
    const double left = (fa(x) - fa(x - h * m)) / h, right = (fa(x + h * m) - fa(x)) / h;
    cut_jump = std::max(cut_jump, std::abs(left - right));
  }
  CHECK(cut_jump < 1e-4 * steepest);
  // The Bézier triangle it replaced (one cubic, edge points f + D/3, the centre point that
  // reproduces quadratics) is C⁰ across the same edge: its cross derivative is the cubic's.
  auto bezier = [&](const std::array<hrad::CubicCorner<double>, 3>& c,
                    const std::array<double, 3>& w) {
    double s = 0.0, edges = 0.0, vertices = 0.0;
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3, k = (i + 2) % 3;
      const double to_next = c[std::size_t(i)].value + c[std::size_t(i)].next / 3.0;
      const double to_previous = c[std::size_t(i)].value + c[std::size_t(i)].previous / 3.0;
      s += c[std::size_t(i)].value * w[std::size_t(i)] * w[std::size_t(i)] * w[std::size_t(i)] +
           3.0 * to_next * w[std::size_t(i)] * w[std::size_t(i)] * w[std::size_t(j)] +
           3.0 * to_previous * w[std::size_t(i)] * w[std::size_t(i)] * w[std::size_t(k)];
      edges += to_next + to_previous;
      vertices += c[std::size_t(i)].value;
    }
    const double ev = edges / 6.0, vv = vertices / 3.0;
    return s + (ev + (ev - vv) * 0.5) * 6.0 * w[0] * w[1] * w[2];
  };
  double bezier_jump = 0.0;
  for (const double t : {0.25, 0.5, 0.7}) {
    const glm::dvec2 x = pa[0] + t * e;
    const double in_a =
        (bezier(ca, barycentric(pa, x + h * n)) - bezier(ca, barycentric(pa, x))) / h;
    const double in_b =
        (bezier(cb, barycentric(pb, x)) - bezier(cb, barycentric(pb, x - h * n))) / h;
    bezier_jump = std::max(bezier_jump, std::abs(in_a - in_b));
  }
  WARN("the Bézier triangle's jump there: " << bezier_jump);
  CHECK(bezier_jump > 100.0 * jump);
}

TEST_CASE("Cubic triangle: its mean is what cubic_triangle_mean says", "[reconstruction][cubic]") {
  // Against brute force: the midpoint rule over a fine uniform grid of the triangle's
  // barycentric domain (the sub-triangles' centroids), for random corner data.
  hrad::Pcg32 rng(17);
  for (int trial = 0; trial < 5; ++trial) {
    std::array<glm::dvec2, 3> p;
    for (auto& q : p) q = {4.0 * rng.uniform_float() - 2.0, 4.0 * rng.uniform_float() - 2.0};
    std::array<hrad::CubicCorner<double>, 3> c;
    for (auto& k : c)
      k = {rng.uniform_float(), 2.0 * rng.uniform_float() - 1.0, 2.0 * rng.uniform_float() - 1.0};
    const auto shape = hrad::clough_tocher_shape(p[0], p[1], p[2]);
    const int n = 300;  // n² sub-triangles; the midpoint rule's error is O(1/n²)
    double sum = 0.0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j) {
        // The upward sub-triangle (i, j) and, but on the diagonal, the downward one.
        sum += hrad::cubic_triangle(c, shape, (i + 1.0 / 3.0) / n, (j + 1.0 / 3.0) / n,
                                    1.0 - (i + j + 2.0 / 3.0) / n);
        if (i + j + 1 < n)
          sum += hrad::cubic_triangle(c, shape, (i + 2.0 / 3.0) / n, (j + 2.0 / 3.0) / n,
                                      1.0 - (i + j + 4.0 / 3.0) / n);
      }
    CHECK(hrad::cubic_triangle_mean(c, shape) == Approx(sum / double(n * n)).margin(1e-5));
  }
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
  const auto shape = hrad::clough_tocher_shape(pt[0], pt[1], pt[2]);
  double worst = 0.0;
  for (const double t : {0.1, 0.3, 0.5, 0.7, 0.9})
    worst = std::max(worst, std::abs(hrad::cubic_quad(cq, 1.0, t) -
                                     hrad::cubic_triangle(ct, shape, 1.0 - t, 0.0, t)));
  CHECK(worst < 1e-13);
}
