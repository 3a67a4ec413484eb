// Numerical extremes (issue 7, the reflectance and dynamic-range part): ρ = 0 gives B = E exactly;
// ρ = 0.999 in a closed furnace converges to E / (1 − ρ) given the iterations, and says
// iteration_limit (never hangs) without them; ρ = 1 in a closed box has no finite solution, and
// the solver stops at its limit with that status and finite values; ρ = 1 in an open scene
// converges; emission scaled from 1e-6 to 1e9 scales B linearly, with the same hierarchy.
#include <cmath>
#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>

#include "hierarchical_test.hpp"

using namespace hrad_test;

namespace {

constexpr float kE = 1.0f;

template <class Solver>
bool all_finite(const Solver& s) {
  for (const std::uint32_t i : leaves_of(s)) {
    const glm::vec3 b = s.forest().radiosity()[i];
    if (!std::isfinite(b.x) || !std::isfinite(b.y) || !std::isfinite(b.z) || b.x < 0.0f)
      return false;
  }
  return true;
}

}  // namespace

TEST_CASE("Extremes: rho = 0 everywhere gives B = E exactly", "[hierarchical][extremes]") {
  const hrad::Scene scene = box_scene({grey_material("emitter", 0.0f, 3.0f),
                                       grey_material("black", 0.0f)},
                                      {0, 1, 1, 1, 1, 1});
  const hrad::Unoccluded vis;
  FreeSolver<hrad::BFOracle> s(scene.faces(), scene.materials(), vis);
  const hrad::SolveResult r = s.solve();
  CHECK(r.status == hrad::SolveStatus::converged);
  double worst = 0.0;
  for (const std::uint32_t i : leaves_of(s)) {
    const double want = s.forest().root_of(i).emission.x;
    worst = std::max(worst, std::abs(double(s.forest().radiosity()[i].x) - want));
  }
  INFO(s.counts().leaves << " leaves, " << r.iterations << " iterations; worst |B - E| " << worst);
  CHECK(worst == 0.0);
}

TEST_CASE("Extremes: the rho = 0.999 furnace converges with the iterations it needs, and says "
          "iteration_limit without them", "[hierarchical][extremes]") {
  const hrad::Scene scene = box_scene({grey_material("white", 0.999f, kE)}, {0, 0, 0, 0, 0, 0});
  const hrad::Unoccluded vis;
  const double exact = double(scene.materials()[0].emission().x) / (1.0 - 0.999);
  {
    hrad::HierarchicalOptions o;  // the default 2000 iterations are too few for ρ^k to fall
    FreeSolver<hrad::BFOracle> s(scene.faces(), scene.materials(), vis, {}, o);
    const hrad::SolveResult r = s.solve();
    INFO("default limit: " << hrad::to_string(r.status) << " after " << r.iterations
                           << " iterations, residual " << r.residual);
    CHECK(r.status == hrad::SolveStatus::iteration_limit);
    CHECK(r.iterations == o.max_iterations);
    CHECK(all_finite(s));
  }
  hrad::HierarchicalOptions o;
  o.max_iterations = 40000;
  o.tolerance = 1e-6;
  FreeSolver<hrad::BFOracle> s(scene.faces(), scene.materials(), vis, {}, o);
  const hrad::SolveResult r = s.solve();
  double worst = 0.0;
  for (const std::uint32_t i : leaves_of(s))
    worst = std::max(worst, std::abs(double(s.forest().radiosity()[i].x) / exact - 1.0));
  INFO(hrad::to_string(r.status) << " after " << r.iterations << " iterations; " << s.counts().leaves
                                 << " leaves; worst relative error " << worst);
  CHECK(r.status == hrad::SolveStatus::converged);
  // Two limits: the stop at a change below 1e-6 of E leaves about 1e-6 ρ / (1 − ρ) ≈ 1e-3 of E
  // to go, 1e-6 of B = 1000 E; and B = E / (1 − ρ ΣF) amplifies an error δ in the factor sums by
  // ρ / (1 − ρ) ≈ 1000, so float factors (δ ≈ 6e-8) give up to 6e-5. Measured 1.8e-5.
  CHECK(worst < 1e-4);
}

TEST_CASE("Extremes: rho = 1 in a closed box has no finite solution: the iteration limit, finite "
          "values, no hang", "[hierarchical][extremes]") {
  const hrad::Scene scene = box_scene({grey_material("mirror-white", 1.0f, kE)}, {0, 0, 0, 0, 0, 0});
  const hrad::Unoccluded vis;
  hrad::HierarchicalOptions o;
  o.max_iterations = 500;
  FreeSolver<hrad::BFOracle> s(scene.faces(), scene.materials(), vis, {}, o);
  const hrad::SolveResult r = s.solve();
  const double b = s.forest().radiosity()[leaves_of(s).front()].x;
  INFO(hrad::to_string(r.status) << " after " << r.iterations << " iterations; B grew to " << b
                                 << " E (it grows by E each iteration)");
  CHECK(r.status == hrad::SolveStatus::iteration_limit);
  CHECK(all_finite(s));
  // Each iteration adds the emission once more: B = (k + 1) E after k iterations, within the
  // estimator's factor-sum error.
  CHECK(b == Approx((r.iterations + 1) * double(scene.materials()[0].emission().x)).epsilon(0.01));
}

TEST_CASE("Extremes: rho = 1 in an open scene converges", "[hierarchical][extremes]") {
  // Two opposed squares, both white (ρ = 1), one emitting: light escapes through the open sides.
  const hrad::Scene scene =
      opposed_squares(grey_material("lamp", 1.0f, kE), grey_material("white", 1.0f));
  const hrad::Unoccluded vis;
  FreeSolver<hrad::BFOracle> s(scene.faces(), scene.materials(), vis);
  const hrad::SolveResult r = s.solve();
  const auto e = s.energy();
  const double balance = std::abs(e.emitted.x - e.absorbed.x - (e.leaving.x - e.arriving.x)) / e.emitted.x;
  INFO(hrad::to_string(r.status) << " after " << r.iterations << " iterations; absorbed "
                                 << e.absorbed.x << " W of " << e.emitted.x << " emitted; balance "
                                 << balance);
  CHECK(r.status == hrad::SolveStatus::converged);
  CHECK(all_finite(s));
  CHECK(e.absorbed.x == Approx(0.0).margin(1e-12));  // ρ = 1 absorbs nothing: everything escapes
  CHECK(balance < 1e-6);
}

TEST_CASE("Extremes: emission from 1e-6 to 1e9 scales B linearly, with the same hierarchy",
          "[hierarchical][extremes]") {
  auto solve = [](float e) {
    const hrad::Scene scene = hrad::cornell_box();
    std::vector<hrad::Material> m(scene.materials().begin(), scene.materials().end());
    for (hrad::Material& x : m) x.emitted_radiance *= e;
    const hrad::Visibility vis(scene.faces());
    EmbreeSolver<> s(scene.faces(), m, vis);
    const hrad::SolveResult r = s.solve();
    std::vector<glm::vec3> b;
    for (const std::uint32_t i : leaves_of(s)) b.push_back(s.forest().radiosity()[i] / e);
    struct Out {
      hrad::SolveResult r;
      std::size_t leaves, links;
      std::vector<glm::vec3> b;
      bool finite;
    };
    return Out{r, s.counts().leaves, s.counts().links, b, all_finite(s)};
  };
  const auto base = solve(1.0f);
  for (const float k : {1e-6f, 1e9f}) {
    const auto scaled = solve(k);
    double worst = 0.0;
    for (std::size_t i = 0; i < std::min(base.b.size(), scaled.b.size()); ++i)
      worst = std::max(worst, double(glm::length(scaled.b[i] - base.b[i]) /
                                     std::max(glm::length(base.b[i]), 1e-30f)));
    INFO("emission × " << k << ": " << scaled.leaves << " leaves, " << scaled.links
                       << " links (base " << base.leaves << ", " << base.links
                       << "); worst relative difference of B / k " << worst);
    CHECK(scaled.r.status == hrad::SolveStatus::converged);
    CHECK(scaled.finite);
    CHECK(scaled.leaves == base.leaves);
    CHECK(scaled.links == base.links);
    CHECK(worst < 1e-5);  // float rounding of the scaled values
  }
}
