// Numerical extremes of geometry (issue 7): element pairs 1e-6 of their size apart (parallel and
// at a right angle), slivers of aspect 1:1e4, coplanar overlapping faces, faces that face away from
// everything, and surfaces that touch (a wall standing on a floor, a box standing on it). Each is
// solved with Embree visibility and compared with Howell's closed forms
// (docs/reference/view_factors.md): the emitters are black (ρ = 0, B = E = 1) and no receiver
// sees another, so a receiver leaf's irradiance H is its mean form factor to the emitters. The
// receivers are grey (ρ = 0.5), not black: the BF-oracle refines for the error of ρ·F·B, which
// is nothing on a black receiver.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "hierarchical_test.hpp"
#include "../support/closed_forms.hpp"
#include "../support/scenes.hpp"  // the study's furnished room and open yard

using namespace hrad_test;

namespace {

using glm::dvec3;
using glm::vec3;
// The closed forms (Howell B-3, C-11, C-14): tests/support/closed_forms.hpp.
using closed_form::c11_parallel;
using closed_form::c14_perpendicular;
using closed_form::parallel_rectangle;


// The mean over the rectangle [x0, x1] × [y0, y1] of the plane of f(x, y), by the midpoint rule
// on an n × n grid (f is smooth there: the error is far below the tolerances it is used with).
template <class F>
double rect_mean(double x0, double x1, double y0, double y1, F&& f, int n = 400) {
  double s = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      s += f(x0 + (x1 - x0) * (i + 0.5) / n, y0 + (y1 - y0) * (j + 0.5) / n);
  return s / double(n) / double(n);
}

// A scene made of quads, each its own mesh with one material.
struct QuadScene {
  std::vector<hrad::Material> materials;
  struct Quad {
    std::string name;
    std::array<vec3, 4> corners;  // counter-clockwise seen from the side it faces
    std::uint32_t material;
  };
  std::vector<Quad> quads;
  std::uint32_t material(const hrad::Material& m) {
    materials.push_back(m);
    return std::uint32_t(materials.size() - 1);
  }
  void add(std::string name, std::array<vec3, 4> c, std::uint32_t m) {
    quads.push_back({std::move(name), c, m});
  }
  /// An axis-aligned box [lo, hi] of five or six one-sided faces facing out (no bottom when
  /// `bottom` is false).
  void box(const std::string& name, vec3 lo, vec3 hi, std::uint32_t m, bool bottom) {
    const float x0 = lo.x, y0 = lo.y, z0 = lo.z, x1 = hi.x, y1 = hi.y, z1 = hi.z;
    add(name + " top", {{{x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}}}, m);
    if (bottom) add(name + " bottom", {{{x0, y0, z0}, {x0, y1, z0}, {x1, y1, z0}, {x1, y0, z0}}}, m);
    add(name + " -x", {{{x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}, {x0, y1, z0}}}, m);
    add(name + " +x", {{{x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, y0, z1}}}, m);
    add(name + " -y", {{{x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}}}, m);
    add(name + " +y", {{{x0, y1, z0}, {x0, y1, z1}, {x1, y1, z1}, {x1, y1, z0}}}, m);
  }
  hrad::Scene build() const {
    hrad::SceneBuilder b("extreme");
    for (const hrad::Material& m : materials) b.add_material(m);
    for (const Quad& q : quads) {
      const std::vector<vec3> pos(q.corners.begin(), q.corners.end());
      const std::uint32_t idx[] = {0, 1, 2, 3}, sizes[] = {4};
      b.add_mesh({q.name, pos, idx, sizes, std::span<const std::uint32_t>(&q.material, 1), {}});
    }
    return std::move(b).build("extreme");
  }
};

// The scenes that both a geometry test and the energy test solve, their reflectances given.

// A floor [0, 1]² (the lamp, facing +z) and a wall facing +y at y = -g, z in [g, 1 + g]: two squares
// g from their common edge (Howell C-14 as g → 0).
QuadScene perpendicular_squares(float g, float lamp_rho, float rho) {
  QuadScene q;
  const auto lamp = q.material(grey_material("lamp", lamp_rho, 1.0f));
  const auto grey = q.material(grey_material("grey", rho));
  q.add("floor", {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}}, lamp);
  q.add("wall", {{{0, -g, g}, {0, -g, 1 + g}, {1, -g, 1 + g}, {1, -g, g}}}, grey);
  return q;
}

// A kSliverWidth × 1 strip at z = 0 across the middle of the unit square [0, 1]² at z = kSliverGap
// (facing it); the one that emits is the lamp.
constexpr float kSliverWidth = 1e-4f, kSliverGap = 0.5f;
QuadScene sliver_and_square(bool sliver_emits, float lamp_rho, float rho) {
  const float y0 = 0.5f - kSliverWidth / 2, y1 = 0.5f + kSliverWidth / 2, c = kSliverGap;
  QuadScene q;
  const auto lamp = q.material(grey_material("lamp", lamp_rho, 1.0f));
  const auto grey = q.material(grey_material("grey", rho));
  q.add("sliver", {{{0, y0, 0}, {1, y0, 0}, {1, y1, 0}, {0, y1, 0}}}, sliver_emits ? lamp : grey);
  q.add("square", {{{0, 0, c}, {0, 1, c}, {1, 1, c}, {1, 0, c}}}, sliver_emits ? grey : lamp);
  return q;
}

// A floor [-1, 1]² lit by a lamp [-0.8, -0.2] × [-0.3, 0.3] at z = 0.6 facing down; a
// double-sided wall x = 0 standing on it and a closed box [-0.5, -0.3] × [0.5, 0.7] × [0, 0.2]
// standing on it beside the lamp (wall and box of reflectance `solid_rho`).
QuadScene wall_and_box(float lamp_rho, float floor_rho, float solid_rho) {
  QuadScene q;
  const auto lamp = q.material(grey_material("lamp", lamp_rho, 1.0f));
  const auto solid = q.material(grey_material("solid", solid_rho));
  hrad::Material two_sided = grey_material("solid two-sided", solid_rho);
  two_sided.double_sided = true;
  const auto wall = q.material(two_sided);
  const auto floor = q.material(grey_material("floor", floor_rho));
  q.add("floor", {{{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}}}, floor);
  q.add("lamp", {{{-0.8f, -0.3f, 0.6f}, {-0.8f, 0.3f, 0.6f}, {-0.2f, 0.3f, 0.6f}, {-0.2f, -0.3f, 0.6f}}},
        lamp);
  q.add("wall", {{{0, -1, 0}, {0, 1, 0}, {0, 1, 1}, {0, -1, 1}}}, wall);
  q.box("box", {-0.5f, 0.5f, 0}, {-0.3f, 0.7f, 0.2f}, solid, true);
  return q;
}

// The solve of a scene with Embree visibility and the BF-oracle, and what the tests read of it.
struct Solved {
  hrad::Scene scene;
  hrad::EmbreeVisibility vis;
  std::unique_ptr<hrad::EmbreeHierarchicalSolver<>> solver;
  hrad::SolveResult result;

  Solved(const QuadScene& q, hrad::BFOracle oracle = {})
      : scene(q.build()), vis(scene.faces()) {
    solver = std::make_unique<hrad::EmbreeHierarchicalSolver<>>(scene.faces(), scene.materials(), vis, oracle);
    result = solver->solve();
  }
  const hrad::PatchForest<>& forest() const { return solver->forest(); }
  std::uint32_t surface(const std::string& name) const {
    for (std::uint32_t k = 0; k < scene.surfaces().size(); ++k)
      if (scene.surfaces()[k].name == name) return k;
    FAIL("no surface " << name);
    return 0;
  }
  /// The leaves of one surface.
  std::vector<std::uint32_t> leaves(const std::string& name) const {
    const std::uint32_t k = surface(name);
    std::vector<std::uint32_t> out;
    forest().for_each_leaf([&](std::uint32_t i) {
      if (scene.faces()[forest().root_of(i).face].surface == k) out.push_back(i);
    });
    return out;
  }
  /// Area-weighted mean irradiance (red channel) of a surface.
  double mean_irradiance(const std::string& name) const {
    double h = 0.0, a = 0.0;
    for (const std::uint32_t i : leaves(name)) {
      h += forest().node(i).area * double(forest().irradiance()[i].x);
      a += forest().node(i).area;
    }
    return h / a;
  }
  /// The largest receiver-side factor sum of a leaf, and checks every link and B.
  double check() const {
    check_consistent(*solver);
    const std::vector<double> sums = leaf_factor_sums(*solver);
    return *std::max_element(sums.begin(), sums.end());
  }
};

}  // namespace

TEST_CASE("Geometry: parallel squares 1e-6 of their size apart give bounded factors (C-11)",
          "[hierarchical][extremes][geometry]") {
  const double d = 1e-6;
  QuadScene q;
  const auto lamp = q.material(grey_material("lamp", 0.0f, 1.0f));
  const auto grey = q.material(grey_material("grey", 0.5f));
  q.add("a", {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}}, lamp);                    // faces +z
  q.add("b", {{{0, 0, float(d)}, {0, 1, float(d)}, {1, 1, float(d)}, {1, 0, float(d)}}}, grey);
  hrad::BFOracle o;
  o.min_area = 1e-3;  // the near field refines to the minimum everywhere; keep it small
  const Solved s(q, o);
  const double worst_sum = s.check();
  const double mean = s.mean_irradiance("b"), exact = c11_parallel(1, 1, double(float(d)));
  double worst_leaf = 0.0;
  for (const std::uint32_t i : s.leaves("b"))
    worst_leaf = std::max(worst_leaf, double(s.forest().irradiance()[i].x));
  INFO(s.solver->counts().leaves << " leaves, " << s.solver->counts().links << " links; mean F "
                                 << mean << " (C-11: " << exact << "); largest leaf F " << worst_leaf
                                 << ", largest factor sum " << worst_sum);
  CHECK(s.result.status == hrad::SolveStatus::converged);
  CHECK(worst_sum <= 1.0 + 1e-3);
  CHECK(worst_leaf <= 1.0 + 1e-3);
  CHECK(mean == Approx(exact).epsilon(2e-3));
}

TEST_CASE("Geometry: perpendicular squares 1e-6 of their size from a common edge (C-14)",
          "[hierarchical][extremes][geometry]") {
  const Solved s(perpendicular_squares(1e-6f, 0.0f, 0.5f));
  const double worst_sum = s.check();
  // The wall's mean factor to the floor, which the gap changes by O(g).
  const double mean = s.mean_irradiance("wall"), exact = c14_perpendicular(1, 1, 1);
  INFO(s.solver->counts().leaves << " leaves, " << s.solver->counts().links << " links; mean F "
                                 << mean << " (C-14: " << exact << "); largest factor sum "
                                 << worst_sum);
  CHECK(s.result.status == hrad::SolveStatus::converged);
  CHECK(worst_sum <= 1.0 + 1e-3);
  CHECK(mean == Approx(exact).epsilon(5e-3));
}

TEST_CASE("Geometry: a sliver of aspect 1:1e4 under a square lamp, and as the lamp (B-3)",
          "[hierarchical][extremes][geometry]") {
  // A 1 × 1e-4 strip at z = 0 under the unit square [0, 1]² at z = 0.5, across its middle.
  const double c = kSliverGap;
  // The strip's mean factor to the square (and, by reciprocity, the square's power to the strip).
  double exact = 0.0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) exact += parallel_rectangle((i + 0.5) / n, 0.5, 0, 1, 0, 1, c);
  exact /= n;
  auto solve = [&](bool sliver_emits, hrad::BFOracle oracle) {
    const Solved s(sliver_and_square(sliver_emits, 0.0f, 0.5f), oracle);
    const double worst_sum = s.check();
    // Sliver lit: its mean irradiance is its factor. Sliver lamp: the square receives
    // A_sliver · F_sliver→square in all, so its mean irradiance is that over its unit area.
    const double sliver_area = s.scene.faces()[0].area;  // the sliver is face 0
    const double got = sliver_emits ? s.mean_irradiance("square") / sliver_area
                                    : s.mean_irradiance("sliver");
    WARN((sliver_emits ? "the sliver emits" : "the square emits")
         << " (eps " << oracle.eps << ", min area " << oracle.min_area << "): "
         << s.leaves("sliver").size() << " leaves on the sliver, " << s.leaves("square").size()
         << " on the square, " << s.solver->counts().links << " links; F(sliver → square) " << got
         << " (B-3 along the sliver: " << exact << "); largest factor sum " << worst_sum);
    CHECK(s.result.status == hrad::SolveStatus::converged);
    CHECK(worst_sum <= 1.0 + 1e-3);
    return got;
  };
  // The square receiving from the sliver lamp: all the sliver's power lands there, and the oracle
  // refines the square until it is right.
  CHECK(solve(true, {}) == Approx(exact).epsilon(1e-2));
  // The sliver receiving: the BF-oracle weighs a receiver's error by its area (Hanrahan et al.:
  // the error in power), and the sliver holds 1e-4 of it, so the defaults leave it one element,
  // its factor the one at its centre (0.554, 16 % above its mean: an error of 1e-4 · 0.5 · 0.075
  // ≈ 4e-6 of the emitted power, within eps 1e-5). Finite and bounded, and right once asked for:
  const double coarse = solve(false, {});
  CHECK(coarse == Approx(parallel_rectangle(0.5, 0.5, 0, 1, 0, 1, c)).epsilon(1e-3));
  CHECK(std::abs(coarse - exact) * 1e-4 * 0.5 < 1e-5);
  hrad::BFOracle fine;
  fine.eps = 1e-8;
  fine.min_area = 1e-9;
  CHECK(solve(false, fine) == Approx(exact).epsilon(1e-2));
}

TEST_CASE("Geometry: coplanar overlapping faces neither shade nor light each other",
          "[hierarchical][extremes][geometry]") {
  // Two unit squares in the plane z = 0, overlapping over half their area, under a lamp
  // [0, 1.5] × [0, 1] at z = 1 facing down. Each sees the lamp as if the other were not there.
  QuadScene q;
  const auto lamp = q.material(grey_material("lamp", 0.0f, 1.0f));
  const auto grey = q.material(grey_material("grey", 0.5f));
  q.add("left", {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}}, grey);
  q.add("right", {{{0.5f, 0, 0}, {1.5f, 0, 0}, {1.5f, 1, 0}, {0.5f, 1, 0}}}, grey);
  q.add("lamp", {{{0, 0, 1}, {0, 1, 1}, {1.5f, 1, 1}, {1.5f, 0, 1}}}, lamp);
  const Solved s(q);
  const double worst_sum = s.check();
  // The scene says so: the light falling on the overlap is received twice.
  CHECK(s.scene.report().coplanar_overlaps == 1);
  REQUIRE(s.scene.report().warnings.size() == 1);
  CHECK_THAT(s.scene.report().warnings[0],
             Catch::Contains("face 0 of 'left' and face 0 of 'right', sharing 0.5 square units"));
  // Each face's mean irradiance against B-3 integrated over it (the error of the leaves' point
  // factors is the oracle's, about 0.1 % here), and no ray of a link to the lamp blocked.
  const auto lamp_f = [](double x, double y) { return parallel_rectangle(x, y, 0, 1.5, 0, 1, 1); };
  for (const auto& [name, x0] : {std::pair{"left", 0.0}, std::pair{"right", 0.5}}) {
    const double want = rect_mean(x0, x0 + 1, 0, 1, lamp_f), got = s.mean_irradiance(name);
    INFO(name << ": " << s.leaves(name).size() << " leaves; mean irradiance " << got
              << " (B-3 over the face: " << want << "); largest factor sum " << worst_sum);
    CHECK(got == Approx(want).epsilon(1e-2));  // measured 0.57 % (the oracle's error)
  }
  std::size_t blocked = 0;
  for (const hrad::Link& l : s.solver->links()) blocked += l.visibility != 1.0f;
  CHECK(blocked == 0);
  // No link joins the two: coplanar faces exchange nothing.
  const std::uint32_t left = s.surface("left"), right = s.surface("right");
  std::size_t between = 0;
  for (const hrad::Link& l : s.solver->links()) {
    const std::uint32_t a = s.scene.faces()[s.forest().root_of(l.receiver).face].surface;
    const std::uint32_t b = s.scene.faces()[s.forest().root_of(l.source).face].surface;
    between += (a == left && b == right) || (a == right && b == left);
  }
  CHECK(between == 0);
  CHECK(s.result.status == hrad::SolveStatus::converged);
}

TEST_CASE("Geometry: faces that face away from everything get nothing and lose all they emit",
          "[hierarchical][extremes][geometry]") {
  // A lamp under the floor facing down and a white square beside it facing down too: nothing is
  // in front of either. The floor above them faces up, away from both.
  QuadScene q;
  const auto lamp = q.material(grey_material("lamp", 0.5f, 1.0f));
  const auto white = q.material(grey_material("white", 0.9f));
  q.add("floor", {{{-2, -2, 0}, {2, -2, 0}, {2, 2, 0}, {-2, 2, 0}}}, white);             // +z
  q.add("lamp", {{{0, 0, -1}, {0, 1, -1}, {1, 1, -1}, {1, 0, -1}}}, lamp);               // -z
  q.add("square", {{{-1.5f, 0, -1}, {-1.5f, 1, -1}, {-0.5f, 1, -1}, {-0.5f, 0, -1}}}, white);
  const Solved s(q);
  s.check();
  const auto e = s.solver->energy();
  double lit = 0.0;
  s.forest().for_each_leaf([&](std::uint32_t i) { lit = std::max(lit, double(s.forest().irradiance()[i].x)); });
  INFO(s.solver->counts().leaves << " leaves, " << s.solver->counts().links
                                 << " links; largest irradiance " << lit << "; escaped "
                                 << e.leaving.x - e.arriving.x << " W of " << e.emitted.x);
  CHECK(s.result.status == hrad::SolveStatus::converged);
  CHECK(s.solver->counts().links == 0);
  CHECK(lit == 0.0);
  CHECK(e.absorbed.x == 0.0);
  CHECK(e.leaving.x - e.arriving.x == Approx(e.emitted.x).epsilon(1e-12));
}

TEST_CASE("Geometry: touching surfaces leak neither light nor shadow (a wall and a box standing on "
          "a floor)", "[hierarchical][extremes][geometry][leaks]") {
  // A grey floor [-1, 1]² lit by a lamp [-0.8, -0.2] × [-0.3, 0.3] at z = 0.6 facing down; a
  // black wall x = 0 standing on it (double-sided: it blocks from both sides) and a closed black
  // box [-0.5, -0.3] × [0.5, 0.7] × [0, 0.2] standing on it beside the lamp. Light leaks: the
  // floor beyond the wall and under the box must get nothing. Shadow leaks: the floor beside the
  // wall must get its whole direct light: no ray of a link there blocked, and B-3's power.
  const QuadScene q = wall_and_box(0.0f, 0.5f, 0.0f);
  struct Leaks {
    std::size_t beyond = 0, under = 0, beside_wall = 0, blocked_beside = 0;
    double beyond_h = 0.0, under_h = 0.0, lit_h = 0.0, strip_h = 0.0;
  };
  const double strip_want = rect_mean(-0.1, 0.0, -1.0, 0.4, [](double x, double y) {
    return parallel_rectangle(x, y, -0.8, -0.2, -0.3, 0.3, 0.6);
  });
  auto measure = [&](hrad::BFOracle oracle) {
    const Solved s(q, oracle);
    s.check();
    CHECK(s.result.status == hrad::SolveStatus::converged);
    Leaks m;
    double lit_area = 0.0;
    for (const std::uint32_t i : s.leaves("floor")) {
      const hrad::PatchNode& n = s.forest().node(i);
      vec3 lo(1e9f), hi(-1e9f);
      for (const vec3& c : n.polygon()) lo = glm::min(lo, c), hi = glm::max(hi, c);
      const double h = s.forest().irradiance()[i].x;
      if (lo.x >= 0.0f) {
        ++m.beyond;
        m.beyond_h = std::max(m.beyond_h, h);
      } else if (lo.x >= -0.5f && hi.x <= -0.3f && lo.y >= 0.5f && hi.y <= 0.7f) {
        ++m.under;
        m.under_h = std::max(m.under_h, h);
      }
      if (hi.x <= 0.0f && hi.y <= 0.4f) {  // the lit floor, for scale
        m.lit_h += n.area * h;
        lit_area += n.area;
      }
    }
    m.lit_h /= lit_area;
    // The strip beside the wall, x in [-0.1, 0], y in [-1, 0.4] (clear of the box's shadow): every
    // link it receives through sees the lamp whole, and its power is B-3's.
    double strip_area = 0.0;
    auto in_strip = [](const hrad::PatchNode& n) {
      vec3 lo(1e9f), hi(-1e9f);
      for (const vec3& c : n.polygon()) lo = glm::min(lo, c), hi = glm::max(hi, c);
      return lo.x >= -0.1f && hi.x <= 0.0f && hi.y <= 0.4f;
    };
    for (const std::uint32_t i : s.leaves("floor"))
      if (in_strip(s.forest().node(i))) {
        ++m.beside_wall;
        m.strip_h += s.forest().node(i).area * double(s.forest().irradiance()[i].x);
        strip_area += s.forest().node(i).area;
      }
    m.strip_h /= strip_area;
    const std::uint32_t floor = s.surface("floor");
    for (const hrad::Link& l : s.solver->links()) {
      const hrad::PatchNode& r = s.forest().node(l.receiver);
      if (s.scene.faces()[s.forest().root_of(l.receiver).face].surface != floor) continue;
      vec3 hi(-1e9f);
      for (const vec3& c : r.polygon()) hi = glm::max(hi, c);
      if (hi.x <= 0.0f && hi.y <= 0.4f) m.blocked_beside += l.visibility != 1.0f;
    }
    WARN("eps " << oracle.eps << ": " << s.solver->counts().leaves << " leaves; " << m.beyond
                << " beyond the wall (largest H " << m.beyond_h << "), " << m.under
                << " under the box (largest H " << m.under_h << ", the lit floor's mean "
                << m.lit_h << "), " << m.beside_wall << " in the strip beside the wall (mean H "
                << m.strip_h << " against B-3's " << strip_want << "), " << m.blocked_beside
                << " links to the lit floor partly blocked");
    REQUIRE(m.beyond >= 4);
    REQUIRE(m.under >= 1);
    REQUIRE(m.beside_wall >= 4);
    return m;
  };
  const Leaks coarse = measure({});
  hrad::BFOracle fine;
  fine.eps = 1e-7;
  fine.min_area = 1e-6;
  const Leaks sharp = measure(fine);
  for (const Leaks& m : {coarse, sharp}) {
    CHECK(m.beyond_h == 0.0);  // the wall is closed: every ray is blocked, no link survives
    CHECK(m.blocked_beside == 0);  // the wall standing on the floor shades nothing in front of it
  }
  // The strip's power: at the defaults it is the oracle's (measured 14 % high on these 18
  // leaves, whose links sit on ancestors reaching towards the lamp), at eps 1e-7 B-3's
  // (measured 0.8 % low).
  CHECK(sharp.strip_h == Approx(strip_want).epsilon(2e-2));
  // Under the box: a leaf there gets what its ancestors' links carry (Hanrahan et al.: a link's
  // visibility is that of its whole receiver), which the oracle leaves coarse while the error is
  // below eps; it is within the oracle's tolerance and falls with eps. (What is drawn and baked
  // there is 0: the enclosure test of reconstruction/leaf_enclosure.hpp, tests/bake.)
  CHECK(coarse.under_h < 1e-2 * coarse.lit_h);
  CHECK(sharp.under_h <= coarse.under_h);
}

TEST_CASE("Energy: in every test scene emitted = absorbed + escaped, and every B is finite and "
          "non-negative", "[hierarchical][extremes][energy]") {
  // Escaped is counted independently of the links (hrad::measure_escape: cosine rays from every
  // leaf, weighted by its power, that reach no front of a face), so the balance measures the
  // transport the links carry. At the defaults it is the oracle's error, which falls with eps
  // (Cornell box: 0.046 % at the defaults, test_cornell.cpp; measured here at the defaults: the
  // closed white box lit from its ceiling 1.8 %, the furnished room 0.78 %; they were 2.1 % and
  // 1.7 %, and 0.42 % and 0.44 % at eps 1e-6, before the two changes of docs/decisions.md,
  // "Visibility between the front parts" and "The point on the source's side"); each scene must
  // be within 2.5 % and 5 standard errors.
  // Every lamp here reflects: the BF-oracle weighs a link's error by its receiver's reflectance,
  // so it never refines the links into a black face (nothing of it is reflected, and no B
  // depends on them), and the power a black face absorbs is only counted to their accuracy: a
  // black ceiling lamp over a white box absorbed the floor's light by the centre-point factor,
  // 0.239 for C-11's 0.200, and the balance read 1.6 % to 3 %, worse as eps fell.
  struct Case {
    std::string name;
    hrad::Scene scene;
  };
  std::vector<Case> cases;
  cases.push_back({"furnace box, rho 0.5",
                   box_scene({grey_material("white", 0.5f, 1.0f)}, {0, 0, 0, 0, 0, 0})});
  cases.push_back({"box lit from its ceiling",
                   box_scene({grey_material("lamp", 0.5f, 1.0f), grey_material("white", 0.8f)},
                             {1, 0, 1, 1, 1, 1})});
  cases.push_back({"opposed squares",
                   opposed_squares(grey_material("lamp", 0.3f, 1.0f), grey_material("white", 0.9f))});
  cases.push_back({"Cornell box", hrad::cornell_box()});
  cases.push_back({"furnished room", bench::furnished_room()});
  cases.push_back({"open yard", bench::open_yard()});
  cases.push_back({"perpendicular squares 1e-6 apart", perpendicular_squares(1e-6f, 0.5f, 0.9f).build()});
  cases.push_back({"sliver lamp", sliver_and_square(true, 0.5f, 0.9f).build()});
  {
    // Coplanar neighbours under a lamp, and a lamp below them facing away from everything.
    // (Coplanar faces that overlap are counted twice, and the scene says so: the coplanar test.)
    QuadScene q;
    const auto lamp = q.material(grey_material("lamp", 0.5f, 1.0f));
    const auto white = q.material(grey_material("white", 0.9f));
    q.add("left", {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}}, white);
    q.add("right", {{{1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}}}, white);
    q.add("lamp", {{{0, 0, 1}, {0, 1, 1}, {1.5f, 1, 1}, {1.5f, 0, 1}}}, lamp);
    q.add("away", {{{0, 0, -1}, {0, 1, -1}, {1, 1, -1}, {1, 0, -1}}}, lamp);
    cases.push_back({"coplanar neighbours and a face facing away", q.build()});
  }
  cases.push_back({"wall and box on a floor", wall_and_box(0.5f, 0.7f, 0.7f).build()});
  for (const Case& c : cases) {
    const hrad::EmbreeVisibility vis(c.scene.faces());
    hrad::EmbreeHierarchicalSolver<> s(c.scene.faces(), c.scene.materials(), vis);
    const hrad::SolveResult r = s.solve();
    check_consistent(s);  // finite, non-negative B everywhere; sound links
    const auto e = s.energy();
    hrad::EscapeOptions eo;
    eo.rays = 1'600'000;
    eo.replicas = 4;
    const hrad::EscapeEstimate esc = hrad::measure_escape(vis, c.scene.faces(), c.scene.materials(),
                                                          s.forest(), eo, hrad::TbbExecutor());
    const glm::dvec3 escaped = esc.escaped();
    double worst = 0.0, noise = 0.0;
    for (int k = 0; k < 3; ++k) {
      if (!(e.emitted[k] > 0.0)) continue;
      worst = std::max(worst, std::abs(e.emitted[k] - e.absorbed[k] - escaped[k]) / e.emitted[k]);
      noise = std::max(noise, esc.standard_error[k] / e.emitted[k]);
    }
    WARN(c.name << ": " << s.counts().leaves << " leaves, " << s.counts().links << " links, "
                << hrad::to_string(r.status) << "; emitted " << e.emitted.x << " W, absorbed "
                << e.absorbed.x << ", escaped (Monte Carlo) " << escaped.x << "; |emitted - "
                << "absorbed - escaped| / emitted " << worst << " (standard error " << noise << ")");
    CHECK(r.status == hrad::SolveStatus::converged);
    CHECK(c.scene.report().coplanar_overlaps == 0);
    CHECK(worst < 2.5e-2 + 5.0 * noise);
  }
}

TEST_CASE("Link visibility between the parts of two patches that face each other: a floor reaching "
          "under a leg", "[hierarchical][extremes][visibility]") {
  // A floor [-1, 1]² and a leg [-0.05, 0.05]² × [0, 1] standing on its middle (no bottom face).
  // Half the floor lies behind the plane of each side of the leg; rays from there to that side
  // pass through the leg. The factor leaves that half out already (the estimators' front part),
  // so its pairs must not count as hidden too: sampling the whole floor gave the links about half
  // their visibility, and a hall of tables and chairs lost 2.6 % of its light
  // (benchmarks/CLUSTERS.md).
  QuadScene q;
  const auto lamp = q.material(grey_material("lamp", 0.5f, 1.0f));
  const auto solid = q.material(grey_material("solid", 0.5f));
  q.add("floor", {{{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}}}, lamp);
  q.box("leg", {-0.05f, -0.05f, 0.0f}, {0.05f, 0.05f, 1.0f}, solid, false);
  const hrad::Scene scene = q.build();
  const hrad::EmbreeVisibility vis(scene.faces());
  hrad::HierarchicalOptions options;
  options.clusters = false;
  // The exchange between side f of the leg and the floor in front of it, A_side·F(side → front
  // part), by a 16 × 16 Gauss-Legendre rule over the side (area_form_factor).
  auto exact = [&](const hrad::PatchForest<>& forest, std::uint32_t side) {
    const std::uint32_t floor = forest.root_of_face(hrad::FaceIndex(0), false).value();
    const auto front = hrad::clip_polygon_to_halfspace<double>(
        forest.node(floor).polygon(), glm::dvec3(forest.node(side).centre),
        glm::dvec3(forest.roots()[side].normal));
    std::vector<glm::vec3> part;
    for (const glm::dvec3& p : front) part.push_back(glm::vec3(p));
    return double(forest.node(side).area) *
           hrad::area_form_factor<double>(forest.node(side).polygon(), part, 16);
  };
  SECTION("root to root, unrefined: nothing hides the floor in front of a side from it") {
    hrad::HierarchicalSolver<hrad::DefaultTraits, hrad::NoRefinementOracle,
                             hrad::PointPolygonEstimator, hrad::EmbreeVisibility>
        solver(scene.faces(), scene.materials(), vis, {}, options);
    REQUIRE(solver.solve().status == hrad::SolveStatus::converged);
    const auto& forest = solver.forest();
    const std::uint32_t floor = forest.root_of_face(hrad::FaceIndex(0), false).value();
    int links = 0;
    for (std::uint32_t f = 2; f < 6; ++f) {  // the leg's -x, +x, -y and +y faces (after its top)
      const std::uint32_t side = forest.root_of_face(hrad::FaceIndex(f), false).value();
      for (const auto& l : solver.links()) {
        if (!(l.receiver == floor && l.source == side) && !(l.receiver == side && l.source == floor))
          continue;
        ++links;
        CAPTURE(f, l.receiver == floor, l.visibility);
        CHECK(l.visibility == 1.0f);
      }
    }
    CHECK(links == 8);  // each side receives from the floor and sends to it
  }
  SECTION("refined: what each side sends the floor is the exchange with the floor's front part") {
    hrad::BFOracle fine;
    fine.eps = 1e-6;
    hrad::EmbreeHierarchicalSolver<> solver(scene.faces(), scene.materials(), vis, fine, options);
    REQUIRE(solver.solve().status == hrad::SolveStatus::converged);
    const auto& forest = solver.forest();
    const std::uint32_t floor = forest.root_of_face(hrad::FaceIndex(0), false).value();
    for (std::uint32_t f = 2; f < 6; ++f) {
      const std::uint32_t side = forest.root_of_face(hrad::FaceIndex(f), false).value();
      double sent = 0.0;
      for (const auto& l : solver.links())
        if (forest.node(l.receiver).root == floor && forest.node(l.source).root == side)
          sent += double(forest.node(l.receiver).area) * double(l.form_factor) * double(l.visibility);
      const double want = exact(forest, side);
      CAPTURE(f, sent, want);
      CHECK(sent == Approx(want).epsilon(0.05));
    }
  }
}
