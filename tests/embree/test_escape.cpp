// Tests of hrad/embree/escape.hpp: what escapes a solution, counted by rays apart from its links,
// against closed forms (Howell's C-11 factor between opposed squares, docs/reference/
// view_factors.md; the closed box, where nothing can escape), and the energy balance it makes
// possible: it must catch a solver whose factors are wrong.
#include <cmath>
#include <numbers>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/input_face.hpp"
#include "hrad/core/material.hpp"
#include "hrad/core/patch_forest.hpp"
#include "hrad/core/statistics.hpp"
#include "hrad/embree/escape.hpp"
#include "hrad/embree/solvers.hpp"
#include "hrad/embree/tbb_executor.hpp"
#include "hrad/embree/visibility.hpp"
#include "hrad/hierarchical/estimator.hpp"
#include "hrad/hierarchical/solver.hpp"
#include "hrad/hierarchical/statistics.hpp"
#include "hrad/openmesh/cornell_box.hpp"

namespace {

constexpr double kF11 = 0.19982490;  // C-11: unit squares 1 apart (docs/reference/view_factors.md)

// Two directly opposed unit squares at distance 1, facing each other (grey, one-sided).
std::vector<hrad::InputFace> opposed_squares() {
  return {hrad::make_input_face({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, 0),
          hrad::make_input_face({{0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}}, 0)};
}

// The six inward faces of the unit cube.
std::vector<hrad::InputFace> closed_box() {
  using V = glm::vec3;
  const V c[8] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                  {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  return {hrad::make_input_face({c[0], c[1], c[2], c[3]}), hrad::make_input_face({c[4], c[7], c[6], c[5]}),
          hrad::make_input_face({c[0], c[4], c[5], c[1]}), hrad::make_input_face({c[3], c[2], c[6], c[7]}),
          hrad::make_input_face({c[0], c[3], c[7], c[4]}), hrad::make_input_face({c[1], c[5], c[6], c[2]})};
}

const std::vector<hrad::Material> grey = {{"grey", glm::vec3(0.5f), glm::vec3(0.0f), false}};

// A form-factor estimator that is wrong by a given factor: the sums of its rows are off, as a
// broken estimator's or a lost link's would be.
struct ScaledEstimator {
  double scale = 1.0;
  hrad::FormFactorEstimate operator()(const hrad::PatchNode& r, const glm::vec3& nr,
                                      const hrad::PatchNode& s, const glm::vec3& ns) const {
    hrad::FormFactorEstimate f = hrad::PointPolygonEstimator{}(r, nr, s, ns);
    f.value *= scale;
    return f;
  }
};

}  // namespace

TEST_CASE("measure_escape: opposed squares lose A·B·(1 − F) each (Howell C-11)",
          "[embree][escape]") {
  const std::vector<hrad::InputFace> faces = opposed_squares();
  const hrad::EmbreeVisibility vis(faces);
  hrad::PatchForest<> forest(faces, grey);
  // B of the analytic two-patch solution (docs/reference/analytic_radiosity.md, case 4), set by
  // hand: the count must not care where B came from.
  forest.radiosity()[0] = glm::vec3(1.010083f, 2.0f, 0.0f);
  forest.radiosity()[1] = glm::vec3(0.100920f, 0.5f, 0.0f);
  const hrad::EscapeEstimate e = hrad::measure_escape(vis, faces, grey, forest, {},
                                                      hrad::TbbExecutor(2));
  const glm::dvec3 exact = (1.0 - kF11) * (glm::dvec3(1.010083, 2.0, 0.0) +
                                           glm::dvec3(0.100920, 0.5, 0.0));
  for (int c = 0; c < 2; ++c) {
    CAPTURE(c, e.out[c], exact[c], e.standard_error[c], e.rays);
    CHECK(std::abs(e.out[c] - exact[c]) < 4.0 * e.standard_error[c] + 1e-9);
    CHECK(e.standard_error[c] < 2e-3 * exact[c]);  // the count is sharp enough to use
  }
  CHECK(e.backs == glm::dvec3(0.0));  // no ray reaches the back of a square
  CHECK(e.out.z == 0.0);              // a dark channel sends nothing
  CHECK(e.rays > 400'000);
  // The same options give the same count, whatever the threads.
  const hrad::EscapeEstimate serial = hrad::measure_escape(vis, faces, grey, forest);
  CHECK(serial.out == e.out);
  CHECK(serial.rays == e.rays);
}

TEST_CASE("measure_escape: nothing escapes a closed box, and light into a back is lost",
          "[embree][escape]") {
  std::vector<hrad::InputFace> faces = closed_box();
  const hrad::EmbreeVisibility vis(faces);
  hrad::PatchForest<> forest(faces, grey);
  for (std::uint32_t r = 0; r < forest.roots().size(); ++r) forest.radiosity()[r] = glm::vec3(1.0f);
  const hrad::EscapeEstimate e = hrad::measure_escape(vis, faces, grey, forest);
  CAPTURE(e.out.x, e.backs.x, e.rays);
  CHECK(e.escaped() == glm::dvec3(0.0));
  CHECK(e.standard_error == glm::dvec3(0.0));

  // Turn the top face around: it now faces out, so what the others send it reaches its back
  // and is lost, A·B·F_side→top summed over the five (F_opposite + 4 F_adjacent with Howell's
  // C-11 and C-14 factors: 0.19982490 + 4 × 0.20004378), and what it sends leaves the box.
  faces[1] = hrad::make_input_face({{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}});
  const hrad::EmbreeVisibility open_vis(faces);
  const hrad::PatchForest<> lid(faces, grey);
  hrad::PatchForest<> lit = lid;
  for (std::uint32_t r = 0; r < lit.roots().size(); ++r) lit.radiosity()[r] = glm::vec3(1.0f);
  const hrad::EscapeEstimate o = hrad::measure_escape(open_vis, faces, grey, lit);
  const double into_back = kF11 + 4.0 * 0.20004378;
  CAPTURE(o.out.x, o.backs.x, o.standard_error.x, into_back);
  CHECK(std::abs(o.backs.x - into_back) < 4.0 * o.standard_error.x + 1e-9);
  CHECK(o.out.x == Approx(1.0).epsilon(1e-12));  // the turned face sees nothing: all of it leaves
}

TEST_CASE("The energy balance catches a broken factor sum", "[embree][escape][energy]") {
  // The Cornell box solved right, and with every form factor 5 % too large. The solution's own
  // bookkeeping balances either way (leaving − arriving = emitted − absorbed by algebra), so the
  // counted escape is what tells them apart.
  const hrad::Scene scene = hrad::cornell_box();
  const hrad::EmbreeVisibility vis(scene.faces());
  auto balance = [&](double scale) {
    hrad::HierarchicalSolver<hrad::DefaultTraits, hrad::BFOracle, ScaledEstimator,
                             hrad::EmbreeVisibility, hrad::TbbExecutor>
        s(scene.faces(), scene.materials(), vis, {}, {}, ScaledEstimator{scale},
          hrad::TbbExecutor(2));
    const hrad::SolveResult r = s.solve();
    REQUIRE(r.status == hrad::SolveStatus::converged);
    hrad::Statistics st = hrad::statistics_of(s, r);
    REQUIRE(std::isnan(st.energy.balance_error));  // not measured yet
    const auto e = s.energy();
    const double identity =
        std::abs(e.emitted.x - e.absorbed.x - (e.leaving.x - e.arriving.x)) / e.emitted.x;
    const hrad::EscapeEstimate esc = hrad::measure_escape(vis, scene.faces(), scene.materials(),
                                                          s.forest(), {}, hrad::TbbExecutor(2));
    hrad::set_escape(st, esc.escaped(), esc.standard_error, esc.rays);
    WARN("factors x " << scale << ": " << st.leaves << " leaves; emitted " << st.energy.emitted_w
                      << " W, absorbed " << st.energy.absorbed_w << ", escaped "
                      << st.energy.escaped_w << " +- " << st.energy.escaped_standard_error_w
                      << "; balance error " << st.energy.balance_error << " +- "
                      << st.energy.balance_standard_error << "; the identity's " << identity);
    CHECK(identity < 1e-6);  // what the old statistic measured, whatever the factors
    return st.energy;
  };
  const hrad::Statistics::Energy right = balance(1.0), broken = balance(1.05);
  CHECK(right.balance_error < 1e-2);
  CHECK(right.balance_error < 5.0 * right.balance_standard_error + 6e-3);
  CHECK(broken.balance_error > 3e-2);
  CHECK(broken.balance_error > 10.0 * broken.balance_standard_error);
}
