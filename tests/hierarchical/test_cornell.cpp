// Tests of the hierarchical solver on the built-in Cornell box (Embree visibility): energy balance
// against an independent Monte Carlo count of the light that leaves the box, convergence under
// refinement against a fine solution, determinism across executors and thread counts,
// cancellation and progress, where the hierarchy deepens, the colour type, and a lighting change.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <tbb/parallel_for.h>

#include "hierarchical_test.hpp"
#include "hrad/core/random.hpp"
#include "hrad/core/region_sampler.hpp"
#include "hrad/form_factor/area_quadrature.hpp"

namespace {

using namespace hrad_test;

const hrad::Scene& cornell() {
  static const hrad::Scene scene = hrad::cornell_box();
  return scene;
}
const hrad::EmbreeVisibility& cornell_visibility() {
  static const hrad::EmbreeVisibility vis(cornell().faces());
  return vis;
}
std::uint32_t surface_index(const hrad::Scene& scene, const std::string& name) {
  for (std::uint32_t k = 0; k < scene.surfaces().size(); ++k)
    if (scene.surfaces()[k].name == name) return k;
  FAIL("no surface " << name);
  return 0;
}
// The Cornell box's light: one quad.
const hrad::InputFace& cornell_light() {
  const std::uint32_t light = surface_index(cornell(), "light");
  for (const hrad::InputFace& f : cornell().faces())
    if (f.surface == light) return f;
  FAIL("no light face");
  return cornell().faces()[0];
}

struct BalanceMeasurement {
  glm::dvec3 emitted{0.0}, absorbed{0.0};
  hrad::EscapeEstimate escape;
  double light_fraction = 0.0;  // the share of the light's own power that leaves the box
  glm::dvec3 error{0.0};  // |emitted - absorbed - escaped| / emitted
  double light_unoccluded = 0.0;
  std::size_t leaves = 0;
};

BalanceMeasurement measure_balance(const hrad::BFOracle& oracle) {
  BalanceMeasurement b;
  hrad::EmbreeHierarchicalSolver<> s(cornell().faces(), cornell().materials(), cornell_visibility(), oracle, {}, {},
                   hrad::TbbExecutor(2));
  REQUIRE(s.solve().status == hrad::SolveStatus::converged);
  const auto energy = s.energy();
  b.emitted = energy.emitted;
  b.absorbed = energy.absorbed;
  b.leaves = s.counts().leaves;
  hrad::EscapeOptions eo;
  eo.rays = 8'000'000;
  b.escape = hrad::measure_escape(cornell_visibility(), cornell().faces(), cornell().materials(),
                                  s.forest(), eo, hrad::TbbExecutor(2));
  b.error = glm::abs(b.emitted - b.absorbed - b.escape.escaped()) / b.emitted;
  // The light alone: every other leaf dark, what leaves the box of the light's own power.
  hrad::PatchForest<> light = s.forest();
  const std::uint32_t light_surface = surface_index(cornell(), "light");
  double light_power = 0.0;
  light.for_each_leaf([&](std::uint32_t i) {
    if (cornell().faces()[light.root_of(i).face].surface == light_surface)
      light_power += double(light.node(i).area) * double(light.radiosity()[i].x);
    else
      light.radiosity()[i] = glm::vec3(0.0f);
  });
  eo.rays = 1'000'000;
  b.light_fraction = hrad::measure_escape(cornell_visibility(), cornell().faces(),
                                          cornell().materials(), light, eo, hrad::TbbExecutor(2))
                         .out.x /
                     light_power;
  // The light's unoccluded factor to the opening z = 0, between the floor's, the walls' and
  // the ceiling's front edges (wound to face into the box).
  const std::vector<glm::vec3> opening = {
      {0, 0, 0}, {0.5528f, 0, 0}, {0.556f, 0.5488f, 0}, {0, 0.5488f, 0}};
  b.light_unoccluded = hrad::area_form_factor<double>(cornell_light().vertices(), opening, 16);
  return b;
}

// At the default settings (measured once, shared by the tests that look at it).
const BalanceMeasurement& cornell_balance() {
  static const BalanceMeasurement m = measure_balance(hrad::BFOracle{});
  return m;
}

void report_balance(const BalanceMeasurement& m) {
  for (int c = 0; c < 3; ++c)
    WARN("Cornell box channel " << c << ": emitted " << m.emitted[c] << " W, absorbed "
                                << m.absorbed[c] << ", solver's escaped (emitted - absorbed) "
                                << m.emitted[c] - m.absorbed[c] << "; Monte Carlo: out "
                                << m.escape.out[c] << " + into backs " << m.escape.backs[c]
                                << " +- " << m.escape.standard_error[c]
                                << " (standard error); |balance| / emitted " << m.error[c]);
  WARN("Monte Carlo: " << m.escape.rays << " rays over " << m.leaves
                       << " leaves; the light's own escaping share "
                       << m.light_fraction << " against its unoccluded factor to the "
                       << "opening " << m.light_unoccluded);
}

// ---- refinement ----

// The reflected radiosity B - E (largest channel) at 16 fixed points of every root patch.
struct Probe {
  hrad::RootIndex root;
  glm::vec3 p;
};
std::vector<Probe> probes(const hrad::PatchForest<>& forest) {
  std::vector<Probe> out;
  for (std::uint32_t r = 0; r < forest.roots().size(); ++r) {
    const hrad::PatchNode& n = forest.node(r);
    const hrad::RegionSampler region(n.polygon());
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        out.push_back({hrad::RootIndex(r), region.map({(float(i) + 0.5f) / 4.0f, (float(j) + 0.5f) / 4.0f})});
  }
  return out;
}

}  // namespace

TEST_CASE("Energy balance on the Cornell box: emitted = absorbed + escaped (Monte Carlo)",
          "[hierarchical][cornell][energy]") {
  // Issue 3: to 1e-3 of the emitted power. The balance measures the links' transport against
  // the Monte Carlo count of where the solver's own radiosities go, so it is the error of the
  // factors, visibilities and source means the links carry; it fell as eps did (measured, red
  // channel: 0.45 % at the default 1e-5, 0.18 % at 2e-6, 0.12 % at 1e-6) and was within 1e-3
  // from eps 5e-7 (15 000 leaves, 1.1 M links, about 4.5 s on 2 cores). Since link visibility is
  // sampled between the parts of the patches that face each other, and the factor taken from the
  // source's side where the receiver's centre is grossly wrong, it is 0.058 % here (red) and
  // 0.046 % at the default.
  hrad::BFOracle fine;
  fine.eps = 5e-7;
  const BalanceMeasurement m = measure_balance(fine);
  report_balance(m);
  for (int c = 0; c < 3; ++c) {
    CAPTURE(c, m.leaves, m.error[c], m.escape.standard_error[c] / m.emitted[c]);
    CHECK(m.error[c] < 1e-3);
  }
}

TEST_CASE("Energy balance on the Cornell box: the Monte Carlo count and the defaults' accuracy",
          "[hierarchical][cornell][energy]") {
  const BalanceMeasurement& m = cornell_balance();
  report_balance(m);
  // The count itself: statistically well below the 1e-3 asked of the balance, and the light's
  // escaping share just below its unoccluded factor to the opening (the short block hides a
  // little of the opening's bottom edge from the light).
  for (int c = 0; c < 3; ++c) CHECK(m.escape.standard_error[c] < 2e-4 * m.emitted[c]);
  CHECK(m.light_fraction < m.light_unoccluded);
  CHECK(m.light_fraction > 0.98 * m.light_unoccluded);
  // The default settings' balance, measured at 0.046 % (red), 0.020 % and 0.0002 %: 0.45 %,
  // 0.23 % and 0.20 % while a straddling link's visibility was sampled over both whole patches
  // (docs/decisions.md, "Visibility between the front parts"). Before the BF-oracle counted how B
  // varies over a link's source it was 1.1 %; links lost outright fail here too (receivers that
  // straddled their source's plane once lost 7.3 %).
  for (int c = 0; c < 3; ++c) {
    CAPTURE(c, m.error[c]);
    CHECK(m.error[c] < 2e-3);
  }
}

TEST_CASE("Refinement: a smaller eps gives more leaves and links and a smaller error",
          "[hierarchical][cornell][refinement]") {
  using Solver = hrad::EmbreeHierarchicalSolver<hrad::FOracle>;
  auto solve = [](double eps) {
    hrad::FOracle o;
    o.eps = eps;
    auto s = std::make_unique<Solver>(cornell().faces(), cornell().materials(),
                                      cornell_visibility(), o, hrad::HierarchicalOptions{},
                                      hrad::PointPolygonEstimator{}, hrad::TbbExecutor(2));
    REQUIRE(s->solve().status == hrad::SolveStatus::converged);
    return s;
  };
  const auto reference = solve(1e-5);
  const auto& rf = reference->forest();
  const std::vector<Probe> points = probes(rf);
  double power = 0.0, reflected = 0.0;
  for (std::uint32_t r = 0; r < rf.roots().size(); ++r)
    power += rf.node(r).area * hrad::ColorTraits<hrad::Rgb>::max_channel(rf.radiosity()[r]);
  for (const Probe& p : points) {
    const glm::vec3 b = rf.radiosity_at(p.root, p.p) - rf.root(p.root).emission;
    reflected += double(glm::dot(b, b));
  }
  auto ratio = [](const hrad::HierarchicalCounts& c) {
    return double(c.links) / (double(c.leaves) * double(c.leaves));
  };
  const auto& rc = reference->counts();
  WARN("reference (F-oracle eps 1e-5): " << rc.leaves << " leaves, " << rc.links << " links, "
                                         << double(rc.links) / double(rc.leaves)
                                         << " per leaf, links / leaves^2 " << ratio(rc));
  CHECK(ratio(rc) < 0.02);

  std::size_t last_leaves = 0, last_links = 0;
  double last_root_error = 1e30, last_point_error = 1e30;
  for (const double eps : {1.6e-3, 4e-4, 1e-4}) {
    const auto s = solve(eps);
    const auto& f = s->forest();
    // The power-weighted error of each root's mean B, and the RMS error of B - E at the probes.
    double root_error = 0.0, point_error = 0.0;
    for (std::uint32_t r = 0; r < f.roots().size(); ++r)
      root_error += f.node(r).area * hrad::ColorTraits<hrad::Rgb>::max_channel(
                                         glm::abs(f.radiosity()[r] - rf.radiosity()[r]));
    root_error /= power;
    for (const Probe& p : points) {
      const glm::vec3 d = s->forest().radiosity_at(p.root, p.p) - rf.radiosity_at(p.root, p.p);
      point_error += double(glm::dot(d, d));
    }
    point_error = std::sqrt(point_error / reflected);
    const auto& c = s->counts();
    WARN("F-oracle eps " << eps << ": " << c.leaves << " leaves, " << c.links << " links ("
                         << double(c.links) / double(c.leaves) << " per leaf, links / leaves^2 "
                         << ratio(c) << "); error against the reference: per root "
                         << root_error << ", at the probes " << point_error);
    CAPTURE(eps, c.leaves, c.links, root_error, point_error);
    CHECK(c.leaves > last_leaves);
    CHECK(c.links > last_links);
    CHECK(root_error < last_root_error);
    CHECK(point_error < last_point_error);
    CHECK(ratio(c) < 0.1);
    CHECK(c.leaves < rc.leaves);
    last_leaves = c.leaves;
    last_links = c.links;
    last_root_error = root_error;
    last_point_error = point_error;
  }
  CHECK(last_root_error < 0.02);
}

TEST_CASE("Determinism: SerialExecutor, TbbExecutor(1) and TbbExecutor(2) agree bit for bit",
          "[hierarchical][cornell][determinism]") {
  auto run = [](auto exec) {
    using Exec = decltype(exec);
    using Solver = hrad::HierarchicalSolver<hrad::DefaultTraits, hrad::BFOracle,
                                            hrad::PointPolygonEstimator, hrad::EmbreeVisibility,
                                            Exec>;
    auto s = std::make_unique<Solver>(
        cornell().faces(), cornell().materials(), cornell_visibility(), hrad::BFOracle{},
        hrad::HierarchicalOptions{}, hrad::PointPolygonEstimator{}, exec);
    const hrad::SolveResult r = s->solve();
    return std::pair(std::move(s), r);
  };
  REQUIRE(hrad::TbbExecutor(2).threads() == 2);
  const auto serial_run = run(hrad::SerialExecutor{});
  const auto one_run = run(hrad::TbbExecutor(1));
  const auto two_run = run(hrad::TbbExecutor(2));
  const auto& serial = serial_run.first;
  const auto& two = two_run.first;
  const hrad::SolveResult rs = serial_run.second;
  WARN("Cornell box, default BF-oracle: " << serial->counts().leaves << " leaves, "
                                          << serial->counts().links << " links, "
                                          << serial->counts().shadow_rays << " shadow rays, "
                                          << rs.iterations << " iterations in " << rs.rounds
                                          << " rounds; TbbExecutor(2) used "
                                          << two->counts().time_refine + two->counts().time_solve
                                          << " s, serial "
                                          << serial->counts().time_refine +
                                                 serial->counts().time_solve);
  auto same = [&](const auto& a, const hrad::SolveResult& ra, const char* name) {
    INFO("SerialExecutor against " << name);
    CHECK(ra.iterations == rs.iterations);
    CHECK(ra.rounds == rs.rounds);
    CHECK(std::memcmp(&ra.residual, &rs.residual, sizeof(double)) == 0);
    CHECK(a->counts().elements == serial->counts().elements);
    CHECK(a->counts().shadow_rays == serial->counts().shadow_rays);
    REQUIRE(a->links().size() == serial->links().size());
    std::size_t differing_links = 0;
    for (std::size_t k = 0; k < a->links().size(); ++k)
      differing_links +=
          std::memcmp(&a->links()[k], &serial->links()[k], sizeof(hrad::Link)) != 0;
    CHECK(differing_links == 0);
    const auto ba = a->forest().radiosity(), bs = serial->forest().radiosity();
    REQUIRE(ba.size() == bs.size());
    CHECK(std::memcmp(ba.data(), bs.data(), ba.size_bytes()) == 0);
    std::size_t differing_keys = 0;
    for (std::size_t k = 0; k < ba.size(); ++k)
      differing_keys += a->forest().nodes()[k].key != serial->forest().nodes()[k].key;
    CHECK(differing_keys == 0);
  };
  same(one_run.first, one_run.second, "TbbExecutor(1)");
  same(two_run.first, two_run.second, "TbbExecutor(2)");
}

TEST_CASE("Progress and cancellation: phases link, refine and solve, and a sound hierarchy",
          "[hierarchical][cornell][cancel]") {
  hrad::BFOracle oracle;
  oracle.eps = 2e-4;  // a quick solve
  using Solver = hrad::EmbreeHierarchicalSolver<hrad::BFOracle>;
  auto make = [&] {
    return std::make_unique<Solver>(cornell().faces(), cornell().materials(),
                                    cornell_visibility(), oracle, hrad::HierarchicalOptions{},
                                    hrad::PointPolygonEstimator{}, hrad::TbbExecutor(2));
  };
  // An uncancelled solve: what the callback is told.
  std::vector<std::string> phases;
  std::vector<int> iterations;
  std::size_t refine_without_links = 0;
  auto full = make();
  const hrad::SolveResult done = full->solve([&](const hrad::SolveProgress& p) {
    phases.emplace_back(p.phase);
    iterations.push_back(p.iteration);
    refine_without_links += phases.back() == "refine" && p.links == 0;
    return true;
  });
  REQUIRE(done.status == hrad::SolveStatus::converged);
  const auto count = [&](const char* name) {
    return std::size_t(std::count(phases.begin(), phases.end(), std::string(name)));
  };
  WARN("progress: " << phases.size() << " calls (" << count("link") << " link, "
                    << count("refine") << " refine, " << count("solve") << " solve) for "
                    << done.iterations << " iterations in " << done.rounds << " rounds");
  REQUIRE(!phases.empty());
  CHECK(phases.front() == "link");
  CHECK(count("link") == 1);
  // After each pass over the links: several a round, each with the links it has made so far.
  CHECK(count("refine") > std::size_t(done.rounds));
  CHECK(refine_without_links == 0);
  CHECK(count("solve") == std::size_t(done.iterations));
  CHECK(count("link") + count("refine") + count("solve") == phases.size());
  CHECK(std::is_sorted(iterations.begin(), iterations.end()));

  for (const std::size_t k : {std::size_t(1), std::size_t(2), std::size_t(3), std::size_t(12),
                              phases.size() - 1}) {
    auto s = make();
    std::size_t calls = 0;
    const hrad::SolveResult r = s->solve([&](const hrad::SolveProgress&) { return ++calls < k; });
    INFO("cancelled at call " << k << " (phase " << phases[k - 1] << ")");
    CHECK(r.status == hrad::SolveStatus::cancelled);
    CHECK(calls == k);
    CHECK(r.iterations == iterations[k - 1]);
    CHECK(s->counts().leaves == s->forest().leaf_count());
    check_consistent(*s);
    // Solving again continues from there.
    const hrad::SolveResult again = s->solve();
    CHECK(again.status == hrad::SolveStatus::converged);
    check_consistent(*s);
  }
}

TEST_CASE("Progress within a large refinement pass, and a cancel there keeps a sound hierarchy",
          "[hierarchical][cornell][cancel]") {
  // At the default ε a round's first pass judges every link (about 115 000), more than a slice
  // of the decisions (65 536), and some passes make more children's links than a slice of
  // those (16 384): the pass's share is reported within it, the decisions its first half.
  using Solver = hrad::EmbreeHierarchicalSolver<hrad::BFOracle>;
  auto make = [&] {
    return std::make_unique<Solver>(cornell().faces(), cornell().materials(),
                                    cornell_visibility(), hrad::BFOracle{},
                                    hrad::HierarchicalOptions{}, hrad::PointPolygonEstimator{},
                                    hrad::TbbExecutor(2));
  };
  std::vector<double> shares;
  auto full = make();
  REQUIRE(full->solve([&](const hrad::SolveProgress& p) {
                if (std::string(p.phase) == "refine" && p.done >= 0.0) shares.push_back(p.done);
                return true;
              }).status == hrad::SolveStatus::converged);
  REQUIRE_FALSE(shares.empty());
  for (const double d : shares) {
    CHECK(d > 0.0);
    CHECK(d < 1.0);
  }
  const auto decisions =
      std::count_if(shares.begin(), shares.end(), [](double d) { return d < 0.5; });
  WARN(decisions << " reports within the decisions, " << shares.size() - decisions
                 << " within the children's links");
  CHECK(decisions > 0);
  CHECK(std::size_t(decisions) < shares.size());
  // Cancelled at the first report of either half: the links not yet judged stay as they are, or
  // the pass ends first.
  for (const bool in_decisions : {true, false}) {
    auto s = make();
    const hrad::SolveResult r = s->solve([&](const hrad::SolveProgress& p) {
      return !(std::string(p.phase) == "refine" && p.done >= 0.0 &&
               (p.done < 0.5) == in_decisions);
    });
    CAPTURE(in_decisions);
    CHECK(r.status == hrad::SolveStatus::cancelled);
    CHECK(s->counts().leaves == s->forest().leaf_count());
    check_consistent(*s);
    const hrad::SolveResult again = s->solve();
    CHECK(again.status == hrad::SolveStatus::converged);
    check_consistent(*s);
  }
}

TEST_CASE("Memory: a limit stops refinement short of it and says so, and a linking that cannot "
          "fit is refused",
          "[hierarchical][cornell][memory]") {
  hrad::BFOracle oracle;
  oracle.eps = 3e-6;  // three times finer than the default: most of the memory goes to refining
  using Solver = hrad::EmbreeHierarchicalSolver<hrad::BFOracle>;
  auto make = [&](std::size_t limit) {
    hrad::HierarchicalOptions o;
    o.max_memory_bytes = limit;
    return std::make_unique<Solver>(cornell().faces(), cornell().materials(),
                                    cornell_visibility(), oracle, o, hrad::PointPolygonEstimator{},
                                    hrad::TbbExecutor(2));
  };
  auto free = make(0);
  REQUIRE(free->solve().status == hrad::SolveStatus::converged);
  const std::size_t used = free->counts().memory_bytes;

  // Room to spare: the same solve. (A pass's estimate counts its per-node sums, so the limit
  // must leave room for them above what the solve keeps.)
  auto roomy = make(2 * used);
  CHECK(roomy->solve().status == hrad::SolveStatus::converged);
  CHECK(roomy->counts().leaves == free->counts().leaves);
  CHECK(roomy->counts().links == free->counts().links);

  // A quarter: refinement stops short of the limit, the solve converges on what it has.
  const std::size_t limit = used / 4;
  auto tight = make(limit);
  const hrad::SolveResult r = tight->solve();
  WARN("eps 3e-6: " << used << " bytes, " << free->counts().leaves << " leaves, "
                    << free->counts().links << " links; limited to " << limit << ": "
                    << tight->counts().memory_bytes << " bytes, " << tight->counts().leaves
                    << " leaves, " << tight->counts().links << " links, " << r.rounds
                    << " rounds, " << hrad::to_string(r.status));
  CHECK(r.status == hrad::SolveStatus::memory_limit);
  CHECK(tight->counts().memory_bytes <= limit);
  CHECK(tight->counts().memory_bytes > limit / 2);  // it used what it was given
  CHECK(tight->counts().leaves < free->counts().leaves);
  check_consistent(*tight);
  // Coarser, yet the answer: every face's mean B within 15 % of the unlimited solve's (measured:
  // 12.4 % at ε 3e-6, one block face, the others within 6.2 %, 2.3 % on average; 11.0 % when
  // limit_pass ranked refinements by power rather than error, though the pictures were worse;
  // 4.4 % when the oracle took a source's variation from its children's means, which asked less
  // of the memory for sources; the first round held to half the limit, as limit_pass says, or
  // the blocks' sides were 50 % too dark).
  double worst = 0.0;
  for (std::uint32_t k = 0; k < tight->forest().roots().size(); ++k) {
    const double want = free->forest().mean_radiosity(hrad::RootIndex(k)).y;
    const double got = tight->forest().mean_radiosity(hrad::RootIndex(k)).y;
    if (want > 0.0) worst = std::max(worst, std::abs(got / want - 1.0));
  }
  WARN("worst face mean B off the unlimited solve: " << 100 * worst << " %");
  CHECK(worst < 0.15);
  // Solving again stays within the limit.
  CHECK(tight->solve().status == hrad::SolveStatus::memory_limit);
  CHECK(tight->counts().memory_bytes <= limit);

  // Too little for the first links: refused before they are made, with what it needed.
  auto none = make(1000);
  try {
    none->solve();
    FAIL("no OutOfMemoryError");
  } catch (const hrad::OutOfMemoryError& e) {
    const std::string what = e.what();
    CHECK_THAT(what, Catch::Contains("linking") && Catch::Contains("MB, more than the limit of "));
    CHECK(e.bytes() > 1000);
  }
}

TEST_CASE("Model only what the scene requires: the furnace stays shallower than the lit box",
          "[hierarchical][cornell][adaptivity]") {
  // Issue 3: under uniform illumination (the furnace) the hierarchy stays shallow, while under a
  // small light it deepens. At the same (default) eps of the BF-oracle, a furnace face should have
  // far fewer leaves than the Cornell box's floor (it has one: the deviations of a furnace
  // receiver's links cancel, see the furnace tests).
  const hrad::Scene box = box_scene({grey_material("white", 0.5f, 1.0f)}, {0, 0, 0, 0, 0, 0});
  const hrad::Unoccluded unoccluded;
  FreeSolver<hrad::BFOracle> furnace(box.faces(), box.materials(), unoccluded);
  furnace.solve();
  const std::vector<std::size_t> per_face = leaves_per_surface(furnace, box);
  hrad::EmbreeHierarchicalSolver<> lit(cornell().faces(), cornell().materials(), cornell_visibility(), {}, {}, {},
                     hrad::TbbExecutor(2));
  lit.solve();
  const std::vector<std::size_t> per_surface = leaves_per_surface(lit, cornell());
  WARN("leaves per face of the furnace (rho 0.5): " << describe(box, per_face));
  WARN("leaves per surface of the Cornell box: " << describe(cornell(), per_surface));
  const std::size_t floor = per_surface[surface_index(cornell(), "floor")];
  const std::size_t most = *std::max_element(per_face.begin(), per_face.end());
  CAPTURE(floor, most);
  CHECK(4 * most < floor);
}

TEST_CASE("Model only what the scene requires: the lit box deepens where the light falls",
          "[hierarchical][cornell][adaptivity]") {
  // Leaves per m², with each leaf classed independently of the solver: its direct factor to the
  // light D = F(centre -> light) · V, V from 256 shadow rays between the leaf and the light. Where
  // the light falls strongly (D > 0.01) against where it does not fall at all (D = 0), and on the
  // floor the light's penumbra (0 < V < 1) against its umbra (V = 0).
  hrad::EmbreeHierarchicalSolver<> s(cornell().faces(), cornell().materials(), cornell_visibility(), {}, {}, {},
                   hrad::TbbExecutor(2));
  s.solve();
  WARN("leaves per surface of the Cornell box: "
       << describe(cornell(), leaves_per_surface(s, cornell())));
  const auto& f = s.forest();
  const std::uint32_t floor = surface_index(cornell(), "floor"),
                      light = surface_index(cornell(), "light");
  const hrad::InputFace& light_face = cornell_light();
  struct Density {
    std::size_t leaves = 0;
    double area = 0.0;
    void add(const hrad::PatchNode& n) { ++leaves, area += n.area; }
    double per_m2() const { return area > 0.0 ? double(leaves) / area : 0.0; }
  };
  // Classes on the floor, by the light's visibility V from 256 rays: its penumbra (0 < V < 1),
  // where it is in full view (V = 1), and its umbra (V = 0) apart from the floor under the blocks,
  // which nothing sees (a ray straight up from it meets the block's top).
  Density strong, unlit, penumbra, full, umbra, under;
  for (std::uint32_t i : leaves_of(s)) {
    const hrad::PatchNode& n = f.node(i);
    const std::uint32_t surface = cornell().faces()[f.root_of(i).face].surface;
    if (surface == light) continue;
    const double v = cornell_visibility()
                         .fraction(n.polygon(), light_face.vertices(), 256, n.key)
                         .fraction;
    const double d = v * hrad::point_polygon_form_factor<double>(n.centre, f.root_of(i).normal,
                                                                 light_face.vertices());
    if (d > 0.01) strong.add(n);
    if (d == 0.0) unlit.add(n);
    if (surface != floor) continue;
    if (v > 0.0 && v < 1.0) penumbra.add(n);
    if (v == 1.0) full.add(n);
    if (v == 0.0) {
      const bool below_block =
          !cornell_visibility().visible(n.centre, n.centre + glm::vec3(0.0f, 0.5f, 0.0f));
      (below_block ? under : umbra).add(n);
    }
  }
  WARN("leaves per m^2: strongly lit (D > 0.01) "
       << strong.per_m2() << " (" << strong.leaves << " leaves), unlit (D = 0) " << unlit.per_m2()
       << " (" << unlit.leaves << "); on the floor: penumbra " << penumbra.per_m2() << " ("
       << penumbra.leaves << "), light in full view " << full.per_m2() << " (" << full.leaves
       << "), umbra " << umbra.per_m2() << " (" << umbra.leaves << "), under the blocks "
       << under.per_m2() << " (" << under.leaves << ")");
  // Shadow boundaries are where the light asks for elements: at least 1.5 times as dense as the
  // floor in full view of the light (measured 1.7), and denser than the umbra. The oracle weighs
  // how the light varies, not how much there is, so strongly lit and unlit surfaces are not
  // ordered (2040 against 2720 per m²: "unlit" holds the umbrae and the floor under the blocks,
  // both next to the blocks' contact lines, where every link is partly hidden).
  CHECK(penumbra.per_m2() > 1.5 * full.per_m2());
  CHECK(penumbra.per_m2() > umbra.per_m2());
  CHECK(penumbra.leaves > 200);
}

TEST_CASE("Colour type: a grey scene solved with one channel equals the RGB solve",
          "[hierarchical][cornell][color]") {
  struct GreyTraits : hrad::DefaultTraits {
    using Color = hrad::Grey;
  };
  // The Cornell box's geometry with grey materials whose luminance (Grey's from_rgb) is exact.
  std::vector<hrad::Material> materials(cornell().materials().begin(), cornell().materials().end());
  const float rho[] = {0.75f, 0.5f, 0.25f, 0.75f};
  REQUIRE(materials.size() == 4);
  for (std::size_t k = 0; k < 4; ++k) {
    materials[k].reflectance = glm::vec3(rho[k]);
    if (materials[k].emits()) materials[k].emitted_radiance = glm::vec3(12.5f);
    for (const glm::vec3 c : {materials[k].reflectance, materials[k].emission()})
      REQUIRE(hrad::ColorTraits<hrad::Grey>::from_rgb(c).x == c.x);
  }
  hrad::EmbreeHierarchicalSolver<> rgb(cornell().faces(), materials, cornell_visibility(), {}, {}, {},
                     hrad::TbbExecutor(2));
  hrad::EmbreeHierarchicalSolver<hrad::BFOracle, GreyTraits> grey(
      cornell().faces(), materials, cornell_visibility(), {}, {}, {}, hrad::TbbExecutor(2));
  const hrad::SolveResult rr = rgb.solve(), rg = grey.solve();
  CHECK(rr.status == hrad::SolveStatus::converged);
  CHECK(rg.status == hrad::SolveStatus::converged);
  REQUIRE(rgb.counts().elements == grey.counts().elements);
  REQUIRE(rgb.counts().links == grey.counts().links);
  double worst = 0.0;
  std::size_t unequal_channels = 0;
  const auto br = rgb.forest().radiosity();
  const auto bg = grey.forest().radiosity();
  for (std::size_t i = 0; i < br.size(); ++i) {
    unequal_channels += br[i].x != br[i].y || br[i].x != br[i].z;
    worst = std::max(worst, std::abs(double(bg[i].x) - double(br[i].x)) /
                                std::max(1e-30, double(br[i].x)));
  }
  const std::size_t mr = rgb.counts().memory_bytes, mg = grey.counts().memory_bytes;
  WARN("grey Cornell box: " << grey.counts().leaves << " leaves; worst relative difference of "
                            << "Grey and RGB B " << worst << "; memory RGB " << mr << " B, Grey "
                            << mg << " B (" << double(mg) / double(mr)
                            << "); forest alone RGB " << rgb.forest().memory_bytes()
                            << " B, Grey " << grey.forest().memory_bytes() << " B, links "
                            << rgb.counts().links * sizeof(hrad::Link) << " B");
  CHECK(unequal_channels == 0);
  CHECK(worst < 1e-6);
  CHECK(mg < mr);
}

TEST_CASE("Lighting change: doubled emission doubles B and makes no new links (F-oracle)",
          "[hierarchical][cornell][relight]") {
  hrad::HierarchicalOptions options;
  options.tolerance = 1e-7;
  hrad::EmbreeHierarchicalSolver<hrad::FOracle> s(cornell().faces(), cornell().materials(), cornell_visibility(),
                                {}, options, {}, hrad::TbbExecutor(2));
  const hrad::SolveResult first = s.solve();
  REQUIRE(first.status == hrad::SolveStatus::converged);
  const std::vector<hrad::Link> links(s.links().begin(), s.links().end());
  const std::vector<glm::vec3> before(s.forest().radiosity().begin(), s.forest().radiosity().end());
  const hrad::HierarchicalCounts counts = s.counts();

  std::vector<hrad::Material> doubled(cornell().materials().begin(), cornell().materials().end());
  for (hrad::Material& m : doubled) m.emitted_radiance *= 2.0f;
  s.set_emission(doubled);
  const hrad::SolveResult second = s.solve();
  CHECK(second.status == hrad::SolveStatus::converged);
  CHECK(s.counts().elements == counts.elements);
  CHECK(s.counts().shadow_rays == counts.shadow_rays);  // no link was evaluated again
  REQUIRE(s.links().size() == links.size());
  CHECK(std::memcmp(s.links().data(), links.data(), links.size() * sizeof(hrad::Link)) == 0);
  const auto after = s.forest().radiosity();
  double brightest = 0.0, worst = 0.0;
  for (const glm::vec3& b : before) brightest = std::max(brightest, double(b.x));
  for (std::size_t i = 0; i < before.size(); ++i)
    for (int c = 0; c < 3; ++c)
      worst = std::max(worst, std::abs(double(after[i][c]) - 2.0 * double(before[i][c])) /
                                  (2.0 * double(before[i][c]) + 1e-6 * brightest));
  WARN("relit Cornell box (F-oracle, " << counts.leaves << " leaves, " << links.size()
                                       << " links): " << first.iterations << " then "
                                       << second.iterations << " iterations; worst relative "
                                       << "|B_new - 2 B_old| " << worst);
  CHECK(worst < 1e-5);
}

TEST_CASE("statistics_of reports the solve: counts from the hierarchy, power from the scene",
          "[hierarchical][cornell][statistics]") {
  hrad::HierarchicalOptions options;
  hrad::EmbreeHierarchicalSolver<hrad::BFOracle> s(cornell().faces(), cornell().materials(),
                                                    cornell_visibility(), hrad::BFOracle{1e-4},
                                                    options, {}, hrad::TbbExecutor(2));
  const hrad::SolveResult r = s.solve();
  const hrad::Statistics st = hrad::statistics_of(s, r);
  // The scene's own emitted power (Σ A·π·L_e over its faces, computed by the Scene), channel mean.
  const glm::dvec3 p = cornell().emitted_power();
  const double emitted = (p.x + p.y + p.z) / 3.0;
  CAPTURE(st.energy.emitted_w, emitted, st.leaves, st.links, st.status, st.iterations);
  CHECK(st.energy.emitted_w == Approx(emitted).epsilon(1e-6));
  CHECK(st.leaves == leaves_of(s).size());
  CHECK(st.status == "converged");
  CHECK(st.iterations == r.iterations);
  CHECK(st.energy.absorbed_w > 0.0);
  CHECK(st.energy.absorbed_w < st.energy.emitted_w);
  // The solver cannot know what escapes (its own bookkeeping would balance by algebra): not
  // measured until the rays count it, and then the box's open front loses light, and the
  // balance closes to the oracle's error.
  CHECK(std::isnan(st.energy.escaped_w));
  CHECK(std::isnan(st.energy.balance_error));
  hrad::Statistics counted = st;
  const hrad::EscapeEstimate e = hrad::measure_escape(cornell_visibility(), cornell().faces(),
                                                      cornell().materials(), s.forest(), {},
                                                      hrad::TbbExecutor(2));
  hrad::set_escape(counted, e.escaped(), e.standard_error, e.rays);
  CAPTURE(counted.energy.escaped_w, counted.energy.balance_error,
          counted.energy.balance_standard_error);
  CHECK(counted.energy.escaped_w > 0.2 * counted.energy.emitted_w);
  CHECK(counted.energy.balance_error < 2e-2);  // eps 1e-4: a coarse solve
  CHECK(counted.energy.escape_rays == e.rays);
}
