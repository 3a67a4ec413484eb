// Tests of the hierarchical solver against the closed forms of
// docs/reference/analytic_radiosity.md: the furnace (case 1), two opposed squares (case 4), the
// 6-patch cube (case 5), and the Jacobi iteration's own closed form (B after k iterations), which
// also fixes the iteration counts and the iteration-limit status. Nothing occludes in these convex
// scenes, so visibility is Unoccluded.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>

#include "hierarchical_test.hpp"

namespace {

using namespace hrad_test;

// The uniform meshes of these tests: depth d of every quadtree of a six-face box.
UniformOracle uniform_depth(int depth) {
  UniformOracle o;
  o.max_area = 1.5 / (6.0 * std::pow(4.0, depth));  // between the areas of depths d and d - 1
  return o;
}

// Jacobi from B_0 = E on a closed scene with uniform ρ: B_k = E (1 + ρ + ... + ρ^k), so the change
// in iteration k is ρ^k E and the solver (residual relative to E) stops at the first k with
// ρ^k < tolerance. It measures the change between float B's, which is within about one float ulp
// u of B (relative to E) of ρ^k: so it stops between the first k with ρ^k < tolerance + u and the
// first with ρ^k < tolerance - u.
struct IterationRange {
  int exact = 0, low = 0, high = 0;
};
IterationRange jacobi_iterations(double rho, double tolerance, double e) {
  const float b = float(e / (1.0 - rho));
  const double u = double(std::nextafter(b, 2.0f * b) - b) / e;
  auto first_below = [&](double t) { return int(std::ceil(std::log(t) / std::log(rho))); };
  return {first_below(tolerance), first_below(tolerance + u),
          first_below(std::max(tolerance - u, 1e-3 * tolerance))};
}

struct FurnaceResult {
  hrad::SolveResult result;
  double worst_relative_error = 0.0;  // over the leaves, |B / (E / (1 - ρ)) - 1|
  double worst_factor_sum = 0.0;      // over the leaves, |Σ F·V - 1|
  std::size_t leaves = 0, links = 0;
};

template <class Oracle, class Estimator = hrad::PointPolygonEstimator>
FurnaceResult furnace(float rho, Oracle oracle, hrad::HierarchicalOptions options = {},
                      Estimator estimator = {}) {
  const hrad::Scene scene = box_scene({grey_material("white", rho, kE)}, {0, 0, 0, 0, 0, 0});
  const hrad::Unoccluded vis;
  FreeSolver<Oracle, Estimator> s(scene.faces(), scene.materials(), vis, oracle, options,
                                  estimator);
  FurnaceResult r;
  r.result = s.solve();
  const double e = scene.materials()[0].emission().x, exact = e / (1.0 - double(rho));
  for (std::uint32_t i : leaves_of(s))
    r.worst_relative_error = std::max(
        r.worst_relative_error, std::abs(double(s.forest().radiosity()[i].x) / exact - 1.0));
  for (double t : leaf_factor_sums(s))
    r.worst_factor_sum = std::max(r.worst_factor_sum, std::abs(t - 1.0));
  r.leaves = s.counts().leaves;
  r.links = s.counts().links;
  return r;
}

}  // namespace

TEST_CASE("The test box is closed, with every normal pointing into it", "[hierarchical]") {
  const hrad::Scene scene = box_scene({grey_material("white", 0.5f, kE)}, {0, 0, 0, 0, 0, 0});
  REQUIRE(scene.faces().size() == 6);
  for (const hrad::InputFace& f : scene.faces()) {
    glm::vec3 c(0.0f);
    for (const glm::vec3& p : f.vertices()) c += p / 4.0f;
    CAPTURE(f.surface, f.normal.x, f.normal.y, f.normal.z);
    CHECK(glm::dot(f.normal, glm::vec3(0.5f) - c) == Approx(0.5f));
    CHECK(f.area == Approx(1.0f));
  }
}

TEST_CASE("Furnace: a closed box of uniform rho and E has B = E / (1 - rho) on every leaf",
          "[hierarchical][furnace]") {
  // The closed form holds for any mesh whose factors from each element sum to 1: the six roots,
  // and a uniform mesh of 16 leaves per face (every link joining two leaves, each factor exact for
  // the leaf's centre, so they sum to 1 over the partition of the box the sources make). The
  // tolerance: Jacobi's remaining error is about residual · ρ/(1-ρ) in units of E, that is
  // residual · ρ relative to B, so 1e-5 leaves about 1e-5 of B.
  hrad::HierarchicalOptions options;
  options.tolerance = 1e-5;
  for (const float rho : {0.5f, 0.9f, 0.99f}) {
    const IterationRange predicted = jacobi_iterations(rho, options.tolerance, kE);
    const FurnaceResult roots = furnace(rho, hrad::NoRefinementOracle{}, options);
    const FurnaceResult mesh = furnace(rho, uniform_depth(2), options);
    WARN("furnace rho " << rho << ": " << roots.result.iterations << " iterations on the 6 roots, "
                        << mesh.result.iterations << " on " << mesh.leaves << " leaves ("
                        << mesh.links << " links); Jacobi's closed form predicts "
                        << predicted.exact << " (" << predicted.low << " to " << predicted.high
                        << " with float B)"
                        << "; worst |B/B_exact - 1| " << roots.worst_relative_error << " and "
                        << mesh.worst_relative_error);
    for (const FurnaceResult* r : {&roots, &mesh}) {
      CAPTURE(rho, r->leaves, r->result.iterations, predicted.low, predicted.high,
              r->result.residual, r->worst_relative_error);
      CHECK(r->result.status == hrad::SolveStatus::converged);
      CHECK(r->result.iterations >= predicted.low);
      CHECK(r->result.iterations <= predicted.high);
      CHECK(r->worst_relative_error < 1e-4);
    }
    CHECK(roots.leaves == 6);
    CHECK(mesh.leaves == 96);
    CHECK(mesh.links == 96 * 80);  // every leaf sees the 80 leaves of the other five faces
  }
}

TEST_CASE("Furnace: the form factors leaving each leaf of a closed box sum to 1",
          "[hierarchical][furnace]") {
  // Point-to-polygon factors from a leaf's centre over a partition of the rest of a closed box sum
  // to 1 exactly; the links store them in float (about 6e-8 each, 80 terms at depth 2, 320 at 3).
  for (const int depth : {2, 3}) {
    const FurnaceResult r = furnace(0.5f, uniform_depth(depth));
    WARN("uniform mesh of depth " << depth << " (" << r.leaves << " leaves, " << r.links
                                  << " links): worst |sum F - 1| over the leaves "
                                  << r.worst_factor_sum);
    CHECK(r.worst_factor_sum < 1e-5);
  }
  // Area-to-area quadrature between the six roots (4 F_adjacent + F_opposite = 1 exactly): order 8
  // leaves about 4e-5 of an adjacent factor (form_factor/area_quadrature.hpp).
  const FurnaceResult q =
      furnace(0.5f, hrad::NoRefinementOracle{}, {}, hrad::AreaQuadratureEstimator{8});
  WARN("6 roots, area quadrature of order 8: worst |sum F - 1| " << q.worst_factor_sum);
  CHECK(q.worst_factor_sum < 1e-4);
}

TEST_CASE("Furnace with the adaptive oracles: B = E / (1 - rho), and the hierarchy stays shallow",
          "[hierarchical][furnace]") {
  // Issue 3 asks this of the solver as it is used, refined by its own oracles. Under even light
  // the factors of a receiver's links rise and fall together over it (what one wall loses towards
  // a corner, another gains) and their deviations cancel (LinkState::uncancelled), so nothing is
  // refined: the six roots, whose factors from each centre sum to 1 exactly. Before the oracles
  // weighed a receiver's deviations together they refined this box to 1968 leaves whose factor
  // sums reached 1.41, and the rho = 0.99 furnace diverged.
  hrad::HierarchicalOptions options;
  options.tolerance = 1e-5;
  auto check = [&](const char* name, float rho, auto oracle) {
    const FurnaceResult f = furnace(rho, oracle, options);
    WARN(name << " furnace rho " << rho << ": " << to_string(f.result.status) << " after "
              << f.result.iterations << " iterations, " << f.leaves << " leaves; worst |sum F - 1| "
              << f.worst_factor_sum << ", worst |B/B_exact - 1| " << f.worst_relative_error);
    CAPTURE(name, rho, f.worst_factor_sum, f.worst_relative_error, f.result.iterations);
    CHECK(f.result.status == hrad::SolveStatus::converged);
    CHECK(f.worst_factor_sum < 1e-6);
    CHECK(f.worst_relative_error < 1e-4);
    CHECK(f.leaves == 6);
  };
  for (const float rho : {0.5f, 0.9f, 0.99f}) {
    check("F-oracle", rho, hrad::FOracle{});
    check("BF-oracle", rho, hrad::BFOracle{});
  }
  // Ten times finer thresholds refine nothing either: the deviations cancel to rounding.
  hrad::BFOracle fine;
  fine.eps = 1e-6;
  check("BF-oracle (eps 1e-6)", 0.99f, fine);
}

TEST_CASE("A closed box lit from its ceiling: per-leaf factor sums within the estimator's bound",
          "[hierarchical][furnace]") {
  // Under uneven light the BF-oracle refines, and a leaf gathers with its ancestors' links, whose
  // factors were taken at the ancestors' centres: each point of a closed box sees the whole box,
  // so the factors a leaf gathers with sum to 1 up to their error, which the estimator's own
  // estimate (the norm of each link's deviations over its receiver, Link::variation) should
  // bound. The oracle leaves large factor errors only where they carry little light, so the
  // closed box's energy balance (emitted = absorbed) is much tighter than the worst sum.
  const hrad::Scene scene = box_scene(
      {grey_material("white", 0.5f), grey_material("lamp", 0.5f, kE)}, {0, 1, 0, 0, 0, 0});
  const hrad::Unoccluded vis;
  FreeSolver<hrad::BFOracle> s(scene.faces(), scene.materials(), vis);
  REQUIRE(s.solve().status == hrad::SolveStatus::converged);
  const auto& forest = s.forest();
  std::vector<double> own(forest.nodes().size(), 0.0), bound(forest.nodes().size(), 0.0);
  for (const hrad::Link& l : s.links()) {
    own[l.receiver] += double(l.transport());
    bound[l.receiver] += l.variation();
  }
  double worst = 0.0, worst_share = 0.0;
  std::size_t outside = 0;
  forest.for_each_leaf([&](std::uint32_t i) {
    double t = 0.0, b = 0.0;
    for (std::uint32_t a = i; a != hrad::PatchNode::none; a = forest.node(a).parent) {
      t += own[a];
      b += bound[a];
    }
    worst = std::max(worst, std::abs(t - 1.0));
    worst_share = std::max(worst_share, std::abs(t - 1.0) / b);
    outside += std::abs(t - 1.0) > b;
  });
  const auto e = s.energy();
  const double balance = std::abs(e.emitted.x - e.absorbed.x) / e.emitted.x;
  WARN("closed box lit from the ceiling: " << s.counts().leaves << " leaves, " << s.counts().links
                                           << " links; worst |sum F - 1| " << worst
                                           << ", at most " << worst_share
                                           << " of the leaf's bound; |emitted - absorbed| / "
                                              "emitted "
                                           << balance);
  CHECK(s.counts().leaves > 1000);  // it did refine
  CHECK(outside == 0);
  CHECK(worst_share < 0.75);
  CHECK(balance < 1e-2);
}

TEST_CASE("Furnace: scaling the box changes the hierarchy and B no more than rounding",
          "[hierarchical][furnace]") {
  // docs/design.md, "Units": every threshold is relative. Children of one quad have equal areas up to
  // rounding, which must not decide which side of a link is split.
  auto solve = [](float scale, auto oracle) {
    const hrad::Scene scene =
        box_scene({grey_material("white", 0.5f, kE)}, {0, 0, 0, 0, 0, 0}, scale);
    const hrad::Unoccluded vis;
    hrad::HierarchicalOptions options;
    options.tolerance = 1e-6;
    FreeSolver<decltype(oracle)> s(scene.faces(), scene.materials(), vis, oracle, options);
    s.solve();
    std::vector<float> b;
    for (std::uint32_t i : leaves_of(s)) b.push_back(s.forest().radiosity()[i].x);
    return std::pair(s.counts(), b);
  };
  auto compare = [&](const char* name, auto oracle) {
    const auto [c1, b1] = solve(1.0f, oracle);
    for (const float scale : {1e-4f, 0.55f, 3.0f, 1e4f}) {
      const auto [c, b] = solve(scale, oracle);
      double worst = 0.0;
      for (std::size_t k = 0; k < std::min(b.size(), b1.size()); ++k)
        worst = std::max(worst, std::abs(double(b[k]) / double(b1[k]) - 1.0));
      WARN(name << " furnace scaled by " << scale << ": " << c.leaves << " leaves, " << c.links
                << " links (unit box: " << c1.leaves << ", " << c1.links
                << "); worst relative change of a leaf's B " << worst);
      CAPTURE(scale, c.leaves, c1.leaves, c.links, c1.links, worst);
      CHECK(c.leaves == c1.leaves);
      CHECK(c.links == c1.links);
      CHECK(worst < 1e-5);
    }
  };
  compare("F-oracle", hrad::FOracle{});
  compare("BF-oracle", hrad::BFOracle{});
}

TEST_CASE("Two opposed unit squares in black surroundings (closed form, case 4)",
          "[hierarchical][closed_form]") {
  // F = 0.19982490 (Howell C-11); E1 = 1, ρ1 = ρ2 = 0.5: B1 = E1 / (1 - ρ1 ρ2 F²), B2 = ρ2 F B1.
  const double F = 0.19982490, rho = 0.5;
  const hrad::Scene scene = opposed_squares(grey_material("emitter", 0.5f, kE),
                                            grey_material("reflector", 0.5f));
  const hrad::Unoccluded vis;
  hrad::HierarchicalOptions options;
  options.tolerance = 1e-7;
  FreeSolver<hrad::NoRefinementOracle, hrad::AreaQuadratureEstimator> s(
      scene.faces(), scene.materials(), vis, {}, options, hrad::AreaQuadratureEstimator{8});
  const hrad::SolveResult r = s.solve();
  const double e = scene.materials()[0].emission().x;  // π·(1/π) in float
  const double b1 = e / (1.0 - rho * rho * F * F), b2 = rho * F * b1;
  const auto& forest = s.forest();
  const double got1 = forest.mean_radiosity(forest.root_of_face(hrad::FaceIndex(0), false)).x;
  const double got2 = forest.mean_radiosity(forest.root_of_face(hrad::FaceIndex(1), false)).x;
  WARN("opposed squares: B1 " << got1 << " - closed form " << b1 << " = " << got1 - b1 << ", B2 "
                              << got2 << " - " << b2 << " = " << got2 - b2 << ", after "
                              << r.iterations << " iterations");
  CHECK(r.status == hrad::SolveStatus::converged);
  REQUIRE(s.counts().leaves == 2);
  REQUIRE(s.links().size() == 2);
  for (const hrad::Link& l : s.links()) {
    CAPTURE(l.receiver, l.form_factor);
    CHECK(l.form_factor == Approx(F).epsilon(1e-6));
    CHECK(l.visibility == 1.0f);
  }
  CHECK(std::abs(got1 - b1) < 1e-4);
  CHECK(std::abs(got2 - b2) < 1e-4);
}

TEST_CASE("The unit cube as 6 patches, one emitting (closed form, case 5)",
          "[hierarchical][closed_form]") {
  // ρ = 0.5 everywhere, E = 1 on the floor: B_emitter = 1.090909, B_opposite = 0.181746,
  // B_side = 0.181836 (F_opposite = 0.19982490, F_adjacent = 0.20004378). The faces are exactly
  // those of the 6-patch system, so the closed form is exact for the solver's 6 roots.
  const hrad::Scene scene = box_scene(
      {grey_material("white", 0.5f), grey_material("emitter", 0.5f, kE)}, {1, 0, 0, 0, 0, 0});
  const hrad::Unoccluded vis;
  hrad::HierarchicalOptions options;
  options.tolerance = 1e-7;
  for (const int order : {8, 16}) {
    FreeSolver<hrad::NoRefinementOracle, hrad::AreaQuadratureEstimator> s(
        scene.faces(), scene.materials(), vis, {}, options, hrad::AreaQuadratureEstimator{order});
    const hrad::SolveResult r = s.solve();
    REQUIRE(s.counts().leaves == 6);
    REQUIRE(s.links().size() == 30);
    const double e = scene.materials()[1].emission().x;
    const double expected[6] = {1.090909 * e, 0.181746 * e, 0.181836 * e,
                                0.181836 * e, 0.181836 * e, 0.181836 * e};
    double worst = 0.0;
    for (std::uint32_t f = 0; f < 6; ++f) {
      const auto& forest = s.forest();
      const double b = forest.mean_radiosity(forest.root_of_face(hrad::FaceIndex(f), false)).x;
      CAPTURE(order, f, b, expected[f]);
      CHECK(std::abs(b - expected[f]) < 1e-4);
      worst = std::max(worst, std::abs(b - expected[f]));
    }
    // A closed scene: everything emitted is absorbed (here to the quadrature's error).
    const auto energy = s.energy();
    const double balance = std::abs(energy.emitted.x - energy.absorbed.x) / energy.emitted.x;
    WARN("6-patch cube, quadrature order " << order << ": worst |B - closed form| " << worst
                                           << " after " << r.iterations
                                           << " iterations; |emitted - absorbed| / emitted "
                                           << balance);
    CHECK(r.status == hrad::SolveStatus::converged);
    CHECK(balance < 1e-4);
  }
}

TEST_CASE("Status: a rho = 0.999 furnace stopped at the iteration limit has the Jacobi iterate",
          "[hierarchical][status]") {
  // After k iterations from B_0 = E, B_k = E (1 - ρ^(k+1)) / (1 - ρ) and the last change is ρ^k E.
  const float rho = 0.999f;
  hrad::HierarchicalOptions options;
  options.max_iterations = 50;
  const hrad::Scene scene = box_scene({grey_material("white", rho, kE)}, {0, 0, 0, 0, 0, 0});
  const hrad::Unoccluded vis;
  FreeSolver<UniformOracle> s(scene.faces(), scene.materials(), vis, uniform_depth(1), options);
  const hrad::SolveResult r = s.solve();
  const double e = scene.materials()[0].emission().x, p = double(rho);
  const double expected = e * (1.0 - std::pow(p, 51)) / (1.0 - p);
  double worst = 0.0;
  bool finite = true;
  for (std::uint32_t i : leaves_of(s)) {
    const double b = s.forest().radiosity()[i].x;
    finite = finite && std::isfinite(b);
    worst = std::max(worst, std::abs(b / expected - 1.0));
  }
  WARN("rho 0.999 furnace, max_iterations 50: " << to_string(r.status) << ", residual "
                                                << r.residual << " (closed form "
                                                << std::pow(p, 50) << "), B/B_50 - 1 up to "
                                                << worst << "; B_exact would be "
                                                << e / (1.0 - p));
  CHECK(r.status == hrad::SolveStatus::iteration_limit);
  CHECK(r.iterations == 50);
  CHECK(finite);
  CHECK(worst < 1e-5);
  CHECK(r.residual == Approx(std::pow(p, 50)).epsilon(1e-4));
}
