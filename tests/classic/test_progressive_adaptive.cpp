// Tests of the progressive solver's adaptive subdivision (hrad/classic/progressive.hpp): a
// floor under a square lamp with a black plate between them, whose radiosity is its direct light
// (nothing else reflects), known by brute force over the lamp with the plate's shadow; adaptive
// subdivision must put its elements along the shadow's edges, keep the light's power, and reach
// a uniform mesh's error with a third of its elements.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/vec3.hpp>

#include "classic_test.hpp"
#include "hrad/classic/progressive.hpp"

namespace {

using glm::vec3;

// The floor [0, 1]² at z = 0 (ρ 0.5), the lamp [0.4, 0.6]² at z = 1 facing down (E = 1, black),
// the plate [0.3, 0.5]² at z = 0.5 facing down (black).
std::vector<hrad::InputFace> faces() {
  return {hrad::make_input_face({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, 0),
          hrad::make_input_face(
              {{0.4f, 0.4f, 1}, {0.4f, 0.6f, 1}, {0.6f, 0.6f, 1}, {0.6f, 0.4f, 1}}, 1),
          hrad::make_input_face(
              {{0.3f, 0.3f, 0.5f}, {0.3f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}, {0.5f, 0.3f, 0.5f}},
              2)};
}
std::vector<hrad::Material> materials() {
  return {classic_test::grey(0.5f), classic_test::grey(0.0f, 1.0f), classic_test::grey(0.0f)};
}

// B at floor point (x, y): ρ·E·F over the lamp's part the plate leaves, by a 64 × 64 midpoint
// rule over the lamp (the kernel cos θ cos θ' / (π r²) = 1 / (π r⁴) at height 1); a lamp point
// is hidden when the segment to it crosses z = 0.5 inside the plate.
double exact(double x, double y) {
  const int n = 64;
  const double h = 0.2 / n;
  double f = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double lx = 0.4 + (i + 0.5) * h, ly = 0.4 + (j + 0.5) * h;
      const double mx = 0.5 * (x + lx), my = 0.5 * (y + ly);
      if (mx > 0.3 && mx < 0.5 && my > 0.3 && my < 0.5) continue;
      const double r2 = (lx - x) * (lx - x) + (ly - y) * (ly - y) + 1.0;
      f += h * h / (std::numbers::pi * r2 * r2);
    }
  return 0.5 * 1.0 * f;
}

// The floor elements' relative RMS error (area-weighted, against the exact mean over each
// element by 4 × 4 points), and how many floor elements there are.
std::pair<double, std::size_t> floor_error(const hrad::ProgressiveSolver<>& s) {
  double num = 0.0, den = 0.0;
  std::size_t count = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const hrad::PatchNode& e = s.mesh().node(k);
    if (s.mesh().forest().roots()[e.root].face != 0) continue;
    ++count;
    // Floor elements are axis-aligned squares or strips of the floor quad.
    float x0 = 1, x1 = 0, y0 = 1, y1 = 0;
    for (const vec3& c : e.polygon()) {
      x0 = std::min(x0, c.x);
      x1 = std::max(x1, c.x);
      y0 = std::min(y0, c.y);
      y1 = std::max(y1, c.y);
    }
    double ref = 0.0;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        ref += exact(x0 + (i + 0.5) * (x1 - x0) / 4, y0 + (j + 0.5) * (y1 - y0) / 4) / 16.0;
    const double b = double(s.radiosity(k).x);
    num += e.area * (b - ref) * (b - ref);
    den += e.area * ref * ref;
  }
  return {std::sqrt(num / den), count};
}

}  // namespace

TEST_CASE("Progressive adaptive subdivision: splits along the shadow, keeps the power, and "
          "reaches a uniform mesh's error with a third of its elements",
          "[classic][progressive]") {
  const auto f = faces();
  const auto m = materials();
  hrad::ProgressiveOptions uniform;
  uniform.elements = 300;  // 288 made
  uniform.tolerance = 1e-6;
  hrad::ProgressiveSolver<> u(f, m, uniform);
  REQUIRE(u.solve().status == hrad::SolveStatus::converged);
  const auto [eu, nu] = floor_error(u);

  hrad::ProgressiveOptions adaptive = uniform;
  adaptive.elements = 60;
  adaptive.max_elements = 96;
  adaptive.subdivide_every = 4;
  adaptive.subdivide_after = 0.5;
  hrad::ProgressiveSolver<> a(f, m, adaptive);
  REQUIRE(a.solve().status == hrad::SolveStatus::converged);
  const auto [ea, na] = floor_error(a);
  hrad::ProgressiveOptions few = uniform;
  few.elements = a.size();
  hrad::ProgressiveSolver<> same(f, m, few);
  REQUIRE(same.solve().status == hrad::SolveStatus::converged);
  const auto [es, ns] = floor_error(same);
  WARN("uniform " << nu << " floor elements: " << eu << "; adaptive " << na << " (of "
                  << a.size() << ", " << a.subdivided() << " split, " << a.regathered()
                  << " shots gathered again): " << ea << "; uniform of as many: " << es);
  CHECK(a.size() <= adaptive.max_elements);
  CHECK(a.subdivided() > 0);
  // A third of the elements, less error (measured 1.64 % against 1.80 %; with 512-pixel
  // hemicubes 0.80 % against 0.94 %, and 378 elements against 1 155, 0.463 % against 0.464 %).
  // The uniform meshes' error does not fall with N here (72 elements 0.76 %, 288 1.80 %; 512
  // pixels: 0.79 %, 0.94 %): each lamp element shoots from its centre, a point source whose hard
  // shadow finer receivers resolve; the adaptive solver shoots its large shots from 4 × 4 points
  // (ProgressiveOptions::regather_points), without which its children resolve those shadows too
  // (4.7 % at 399 elements).
  CHECK(3 * a.size() <= u.size());
  CHECK(ea <= eu);
  // The light's power is kept: the floor's Σ A·B within 0.5 % of the uniform mesh's.
  auto power = [](const hrad::ProgressiveSolver<>& s) {
    double p = 0.0;
    for (std::size_t k = 0; k < s.size(); ++k)
      if (s.mesh().forest().roots()[s.mesh().node(k).root].face == 0)
        p += s.mesh().area(k) * double(s.radiosity(k).x);
    return p;
  };
  CHECK(power(a) == Approx(power(u)).epsilon(5e-3));
  // Without subdivision the mesh stays as it was.
  hrad::ProgressiveSolver<> none(f, m, [&] {
    hrad::ProgressiveOptions o = adaptive;
    o.subdivide_every = 0;
    return o;
  }());
  none.solve();
  CHECK(none.size() < 96);
  CHECK(none.subdivided() == 0);
  // Split where the shadow is, not where the light is smooth: far from the plate's shadow
  // (x and y beyond 0.7: the penumbra ends at 0.6) the adaptive mesh is the start's.
  auto deepest_far = [](const hrad::ProgressiveSolver<>& s) {
    int d = 0;
    for (std::size_t k = 0; k < s.size(); ++k) {
      const hrad::PatchNode& e = s.mesh().node(k);
      if (s.mesh().forest().roots()[e.root].face == 0 && e.centre.x > 0.7f && e.centre.y > 0.7f)
        d = std::max(d, int(e.depth));
    }
    return d;
  };
  CHECK(deepest_far(a) == deepest_far(none));
  int deepest = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    deepest = std::max(deepest, int(a.mesh().node(k).depth));
  CHECK(deepest > deepest_far(none));
}
