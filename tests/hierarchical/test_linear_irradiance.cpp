// Linear irradiance (HierarchicalOptions::linear_irradiance): each node's gathered irradiance is
// a linear field over it, pushed to its children through the two-scale relation of a linear
// basis. Measured against closed forms at the same hierarchy with the option on and off: the
// irradiance at every point of a closed box of uniform emission (1 exactly), two perpendicular
// squares sharing an edge and a small square over a large one (the point-to-square factors of
// tests/support/closed_forms.hpp), and the Cornell box's leaves along its concave edges against
// the Monte Carlo reference. Then the visibility's part of the gradient
// (HierarchicalOptions::visibility_gradient) across a shadow boundary, against the closed-form
// factor of the part of the lamp each point sees, and the oracles' split rule that goes with it.
// Then quadratic irradiance (HierarchicalOptions::quadratic_irradiance): the closed forms at three
// degrees on links of four and eight samples (hrad::QuadraticTraits), and known quadratic factors
// pushed to the leaves exactly.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <tuple>
#include <vector>

#include <catch2/catch.hpp>

#include "hierarchical_test.hpp"
#include "hrad/core/clip_polygon_to_halfspace.hpp"
#include "hrad/embree/path_reference.hpp"
#include "hrad/form_factor/point_polygon.hpp"
#include "hrad/reconstruction/vertex_radiosity.hpp"
#include "../support/closed_forms.hpp"

using namespace hrad_test;

namespace {

// Linear irradiance on or off at the same hierarchy: the oracle judges the links by their whole
// deviations either way (HierarchicalOptions::basis_error off; "The oracle judges what the
// linear field leaves" below measures it on).
hrad::HierarchicalOptions linear_option(bool on) {
  hrad::HierarchicalOptions o;
  o.linear_irradiance = on;
  o.basis_error = false;
  return o;
}

// The receiver's basis of degree 0, 1 or 2 (constant, linear, quadratic irradiance).
hrad::HierarchicalOptions degree_option(int degree) {
  hrad::HierarchicalOptions o = linear_option(degree >= 1);
  o.quadratic_irradiance = degree == 2;
  return o;
}

// Two quads in black surroundings: `source` emitting E = 1 and black, `receiver` of reflectance
// 0.5, so that B at a receiver point is 0.5 · F(point → source) exactly.
hrad::Scene two_quads(const std::vector<glm::vec3>& receiver, const std::vector<glm::vec3>& source) {
  hrad::SceneBuilder sb("two quads");
  const std::uint32_t mr = sb.add_material(grey_material("receiver", 0.5f));
  const std::uint32_t ms = sb.add_material(grey_material("source", 0.0f, kE));
  const std::uint32_t idx[] = {0, 1, 2, 3}, sizes[] = {4};
  sb.add_mesh({"receiver", receiver, idx, sizes, std::span<const std::uint32_t>(&mr, 1), {}});
  sb.add_mesh({"source", source, idx, sizes, std::span<const std::uint32_t>(&ms, 1), {}});
  return std::move(sb).build("two quads");
}

struct PointErrors {
  // Relative RMS over the points: constant elements, the leaves' own linear fields, the smooth
  // display with Gouraud's interpolation and with the cubic patches.
  double constant = 0, linear = 0, smooth = 0, cubic = 0;
  std::size_t leaves = 0, links = 0;
};

// The receiver's (root 0's) B at an n × n grid of points of the unit square [0, 1]² at z = 0
// against 0.5 · exact(x, y): constant elements, each leaf's own linear field, and the smooth
// reconstruction with either interpolation.
template <class Solver>
PointErrors point_errors(const Solver& s, const hrad::Scene& scene,
                         const std::function<double(double, double)>& exact, int n = 48) {
  hrad::ReconstructionOptions gouraud, cubic;
  gouraud.interpolation = hrad::ReconstructionOptions::Interpolation::linear;
  cubic.interpolation = hrad::ReconstructionOptions::Interpolation::cubic;
  const hrad::VertexRadiosity smooth(s.forest(), scene.faces(), gouraud);
  const hrad::VertexRadiosity patches(s.forest(), scene.faces(), cubic);
  const hrad::RootIndex root(0);
  double dc = 0, dl = 0, ds = 0, dp = 0, r2 = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double x = (i + 0.5) / n, y = (j + 0.5) / n;
      const glm::vec3 p(float(x), float(y), 0.0f);
      const std::uint32_t leaf = s.forest().locate(root, p);
      const double b = 0.5 * exact(x, y);
      dc += std::pow(double(s.forest().radiosity()[leaf].x) - b, 2);
      dl += std::pow(double(s.forest().linear_radiosity(leaf, p).x) - b, 2);
      ds += std::pow(double(smooth.at(root, p).x) - b, 2);
      dp += std::pow(double(patches.at(root, p).x) - b, 2);
      r2 += b * b;
    }
  return {std::sqrt(dc / r2), std::sqrt(dl / r2), std::sqrt(ds / r2), std::sqrt(dp / r2),
          s.counts().leaves, s.counts().links};
}

// point_errors of the F-oracle's solution at `eps` (independent of B, so the same hierarchy
// whatever the basis), with constant ([0]), linear ([1]) and quadratic ([2]) irradiance; links
// of Traits::link_samples samples.
template <class Traits = hrad::DefaultTraits>
std::array<PointErrors, 3> by_degree(const hrad::Scene& scene, double eps,
                                     const std::function<double(double, double)>& exact) {
  const hrad::Unoccluded vis;
  hrad::FOracle oracle;
  oracle.eps = eps;
  std::array<PointErrors, 3> e;
  for (const int degree : {0, 1, 2}) {
    FreeSolver<hrad::FOracle, hrad::PointPolygonEstimator, Traits> s(
        scene.faces(), scene.materials(), vis, oracle, degree_option(degree));
    REQUIRE(s.solve().status == hrad::SolveStatus::converged);
    e[std::size_t(degree)] = point_errors(s, scene, exact);
  }
  return e;
}

// Hanrahan, Salzman and Aupperle's (1991) first criterion: refine the larger side while the
// transfer F·A_r, relative to the scene's area, exceeds `eps`. Independent of B and of the
// factors' variation, so in a closed box (where the solver's own oracles see the deviations
// cancel) it still makes a hierarchy with links at every level.
struct TransferOracle {
  double eps = 1e-3;
  double min_area = 1e-6;
  static constexpr bool uses_radiosity = false;
  hrad::Refine operator()(const hrad::LinkState& l, const hrad::OracleContext& c) const {
    return l.transfer() / c.total_area > eps ? hrad::split_larger(l) : hrad::Refine::keep;
  }
};
static_assert(hrad::RefinementOracle<TransferOracle>);

}  // namespace

TEST_CASE("Linear irradiance: every leaf of a closed box of uniform emission gathers 1",
          "[hierarchical][linear]") {
  // With ρ = 0 and E = 1 on every face, B = 1 everywhere and a point's irradiance is the factor
  // sum from it, 1 exactly. A leaf gathers with its own links and its ancestors'; constant
  // irradiance hands it the factors from each ancestor's centre, which near an edge see the wall
  // beside them far better than the leaf does; the linear field hands it the factors at its own
  // centre to first order. The oracle refines without looking at B, so the hierarchy is the
  // same either way.
  const hrad::Scene box = box_scene({grey_material("emitter", 0.0f, kE)}, {0, 0, 0, 0, 0, 0});
  const hrad::Unoccluded vis;
  const TransferOracle oracle;
  double worst[2] = {0, 0}, rms[2] = {0, 0};
  std::size_t leaves[2] = {0, 0};
  for (const bool on : {false, true}) {
    FreeSolver<TransferOracle> s(box.faces(), box.materials(), vis, oracle, linear_option(on));
    REQUIRE(s.solve().status == hrad::SolveStatus::converged);
    double sum2 = 0.0;
    for (const std::uint32_t i : leaves_of(s)) {
      const double e = double(s.forest().irradiance()[i].x) - 1.0;
      worst[on] = std::max(worst[on], std::abs(e));
      sum2 += e * e;
    }
    leaves[on] = s.counts().leaves;
    rms[on] = std::sqrt(sum2 / double(leaves[on]));
  }
  WARN("closed box, E = 1, rho = 0, transfer oracle 1e-3: " << leaves[1] << " leaves; |H - 1| worst "
                                                      << worst[0] << " constant, " << worst[1]
                                                      << " linear; RMS " << rms[0] << ", "
                                                      << rms[1]);
  CHECK(leaves[0] == leaves[1]);
  CHECK(worst[0] > 0.15);    // measured 0.25: the bias this option removes
  CHECK(worst[1] < 0.06);    // measured 0.036
  CHECK(rms[1] < 0.4 * rms[0]);  // 0.019 against 0.111
}

TEST_CASE("Linear irradiance: two perpendicular squares sharing an edge, against the closed form",
          "[hierarchical][linear]") {
  // Receiver [0, 1]² at z = 0 (normal +z), source in the plane y = 0 over x, z in [0, 1] (normal
  // +y): from (x, y) the source is two rectangles of widths x and 1 − x at distance y, each with
  // the element's foot on a corner (closed_form::perpendicular_element).
  const hrad::Scene scene = two_quads({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}},
                                      {{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}});
  auto exact = [](double x, double y) {
    return closed_form::perpendicular_element(x, 1.0, y) +
           closed_form::perpendicular_element(1.0 - x, 1.0, y);
  };
  const std::array<PointErrors, 3> e = by_degree(scene, 3e-4, exact);
  WARN("perpendicular squares, " << e[1].leaves << " leaves: relative RMS constant "
                                 << e[0].constant << " / " << e[1].constant << ", own field "
                                 << e[1].linear << " / " << e[2].linear << ", smooth "
                                 << e[0].smooth << " / " << e[1].smooth << " / " << e[2].smooth
                                 << " (constant / linear / quadratic), cubic " << e[0].cubic
                                 << " / " << e[1].cubic << " / " << e[2].cubic);
  CHECK(e[0].leaves == e[1].leaves);
  CHECK(e[0].links == e[1].links);
  CHECK(e[2].links == e[1].links);
  // The degree rises, the error falls: the leaves' own fields, then the smooth display of them.
  CHECK(e[1].linear < 0.7 * e[1].constant);  // measured 0.050 against 0.086
  CHECK(e[1].smooth < 0.6 * e[0].smooth);    // 0.043 against 0.084
  CHECK(e[1].cubic < 0.6 * e[0].cubic);      // 0.050 against 0.090
  CHECK(e[1].linear < 0.06);
  // The factor falls across the shared edge and not along it: a curvature the four samples on
  // the diagonals cannot tell from an even one, so their quadratic gains nothing; eight samples
  // (towards the edges too) see it.
  const std::array<PointErrors, 3> e8 = by_degree<hrad::QuadraticTraits>(scene, 3e-4, exact);
  WARN("perpendicular squares, eight samples a link, " << e8[1].leaves << " leaves: own field "
                                                       << e8[1].linear << " / " << e8[2].linear
                                                       << ", smooth " << e8[1].smooth << " / "
                                                       << e8[2].smooth << ", cubic "
                                                       << e8[1].cubic << " / " << e8[2].cubic
                                                       << " (linear / quadratic)");
  CHECK(e8[2].links == e8[1].links);
  CHECK(e[2].linear > 0.95 * e[1].linear);
  CHECK(e8[2].linear < 0.8 * e8[1].linear);
}

TEST_CASE("Linear irradiance: a small square over a large parallel one, against the closed form",
          "[hierarchical][linear]") {
  // The unit receiver at z = 0; a 0.25-wide source facing it at height 0.3 over (0.25, 0.6):
  // a peak of irradiance off the receiver's centre (closed_form::parallel_rectangle).
  const float lo_x = 0.125f, hi_x = 0.375f, lo_y = 0.475f, hi_y = 0.725f, h = 0.3f;
  const hrad::Scene scene = two_quads({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}},
                                      {{lo_x, lo_y, h}, {lo_x, hi_y, h}, {hi_x, hi_y, h},
                                       {hi_x, lo_y, h}});
  auto exact = [&](double x, double y) {
    return closed_form::parallel_rectangle(x, y, lo_x, hi_x, lo_y, hi_y, h);
  };
  const std::array<PointErrors, 3> e = by_degree(scene, 1e-4, exact);
  WARN("small square over a large one, " << e[1].leaves << " leaves: relative RMS constant "
                                         << e[0].constant << " / " << e[1].constant
                                         << ", own field " << e[1].linear << " / " << e[2].linear
                                         << ", smooth " << e[0].smooth << " / " << e[1].smooth
                                         << " / " << e[2].smooth
                                         << " (constant / linear / quadratic), cubic "
                                         << e[0].cubic << " / " << e[1].cubic << " / "
                                         << e[2].cubic);
  CHECK(e[0].leaves == e[1].leaves);
  CHECK(e[2].links == e[1].links);
  CHECK(e[1].linear < 0.2 * e[1].constant);  // measured 0.0099 against 0.083
  // The smooth display without the gradients is far better than it was (9.2 %) since the
  // corners keep the leaves' means (ReconstructionOptions::mean_sweeps), so the gradients gain
  // less there than they did (0.0079 against 0.092).
  CHECK(e[1].smooth < 0.7 * e[0].smooth);    // 0.0088 against 0.0154
  CHECK(e[1].cubic < 0.7 * e[0].cubic);      // 0.0090 against 0.0172
  CHECK(e[1].cubic < e[1].linear);           // the display beats the leaves it shows: 0.0099
  // The peak's curvature, which the plane misses, the quadratic holds.
  CHECK(e[2].linear < 0.85 * e[1].linear);   // 0.0079 against 0.0099
  CHECK(e[2].cubic < 0.9 * e[1].cubic);      // 0.0078 against 0.0090
  const std::array<PointErrors, 3> e8 = by_degree<hrad::QuadraticTraits>(scene, 1e-4, exact);
  WARN("small square over a large one, eight samples a link, "
       << e8[1].leaves << " leaves: own field " << e8[1].linear << " / " << e8[2].linear
       << ", smooth " << e8[1].smooth << " / " << e8[2].smooth << ", cubic " << e8[1].cubic
       << " / " << e8[2].cubic << " (linear / quadratic)");
  CHECK(e8[2].linear < 0.85 * e8[1].linear);
}

TEST_CASE("Linear irradiance: the Cornell box's leaves along its concave edges, against the "
          "reference", "[hierarchical][linear][cornell]") {
  // The floor's leaves along the back wall, and the back wall's along the floor: constant
  // irradiance made them 15 % and 20 % too bright at the default ε (each took its ancestors'
  // factors to the other surface from the ancestors' centres); the reference is flat there.
  const hrad::Scene scene = hrad::cornell_box();
  const hrad::EmbreeVisibility vis(scene.faces());
  hrad::PathReferenceOptions po;
  po.paths = 4096;
  const hrad::PathReference ref(vis, scene.faces(), scene.materials(), po);
  double worst[2] = {0, 0};
  for (const bool on : {false, true}) {
    hrad::EmbreeHierarchicalSolver<> s(scene.faces(), scene.materials(), vis, {},
                                        linear_option(on));
    REQUIRE(s.solve().status == hrad::SolveStatus::converged);
    // Face 0 is the floor (y = 0), face 2 the back wall (z = 0.5592).
    for (const auto& [face, y, z] : {std::tuple{0u, 0.0f, 0.5572f}, std::tuple{2u, 0.002f, 0.5592f}})
      for (float x = 0.05f; x < 0.5f; x += 0.1f) {
        const glm::vec3 p(x, y, z);
        const std::uint32_t leaf =
            s.forest().locate(s.forest().root_of_face(hrad::FaceIndex(face), false), p);
        const glm::vec3 c = s.forest().node(leaf).centre;
        const hrad::ReferenceEstimate r =
            ref.radiosity(face, c, false, hrad::PathReference::stream_of(face, c));
        const double b = hrad::luminance(glm::dvec3(s.forest().radiosity()[leaf]));
        worst[on] = std::max(worst[on], std::abs(b / hrad::luminance(r.mean) - 1.0));
      }
  }
  WARN("Cornell box, leaves along the floor's back edge: worst relative error " << worst[0]
                                                                                 << " constant, "
                                                                                 << worst[1]
                                                                                 << " linear");
  CHECK(worst[0] > 0.15);  // measured 0.24
  CHECK(worst[1] < 0.08);  // 0.064
}

namespace {

// A small lamp [0.45, 0.55]² at z = 1 facing down over a floor [0, 1]² at z = 0 (ρ 0.5), and at
// z = 1/2 a black plate whose edge x + 0.3·y = 0.65 runs obliquely across the floor's leaves.
// From floor point p, lamp point l is seen when the segment's midpoint, at z = 1/2, is past the
// edge: l.x + 0.3·l.y ≥ 1.3 − p.x − 0.3·p.y. So B(p) = 0.5·F(p → that part of the lamp), by the
// closed-form point-to-polygon factor of the lamp clipped to that half-plane; a penumbra 0.13 wide.
constexpr double kEdge = 0.65, kTilt = 0.3;

std::vector<hrad::InputFace> shadow_scene() {
  return {hrad::make_input_face({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, 0),  // floor, up
          hrad::make_input_face(
              {{0.45f, 0.45f, 1}, {0.45f, 0.55f, 1}, {0.55f, 0.55f, 1}, {0.55f, 0.45f, 1}}, 1),
          hrad::make_input_face({{0.1f, 0.1f, 0.5f},
                                 {0.1f, 0.9f, 0.5f},
                                 {float(kEdge - kTilt * 0.9), 0.9f, 0.5f},
                                 {float(kEdge - kTilt * 0.1), 0.1f, 0.5f}},
                                2)};  // the plate, facing down
}

double shadow_exact(double x, double y) {
  const std::vector<glm::vec3> lamp = {
      {0.45f, 0.45f, 1}, {0.45f, 0.55f, 1}, {0.55f, 0.55f, 1}, {0.55f, 0.45f, 1}};
  const double t = 2.0 * kEdge - x - kTilt * y;  // seen where l.x + kTilt·l.y ≥ t
  const auto seen = hrad::clip_polygon_to_halfspace<double>(lamp, glm::dvec3(t, 0.0, 1.0),
                                                             glm::dvec3(1.0, kTilt, 0.0));
  if (seen.size() < 3) return 0.0;
  std::vector<glm::vec3> poly;
  for (const glm::dvec3& v : seen) poly.push_back(glm::vec3(v));
  return 0.5 * hrad::point_polygon_form_factor<double>(glm::dvec3(x, y, 0), glm::dvec3(0, 0, 1),
                                                       poly);
}

}  // namespace

TEST_CASE("Linear irradiance: a shadow boundary across the leaves, with the visibility's gradient",
          "[hierarchical][linear][visibility]") {
  const std::vector<hrad::InputFace> faces = shadow_scene();
  const std::vector<hrad::Material> materials = {grey_material("floor", 0.5f),
                                                 grey_material("lamp", 0.0f, 1.0f),
                                                 grey_material("black", 0.0f)};
  const hrad::EmbreeVisibility vis(faces);
  // The reference's clip keeps the lamp's side the plate does not hide.
  REQUIRE(shadow_exact(0.95, 0.5) > 0.0);
  CHECK(shadow_exact(0.0, 0.5) == 0.0);
  CHECK(shadow_exact(0.95, 0.5) ==
        Approx(0.5 * hrad::point_polygon_form_factor<double>(
                         glm::dvec3(0.95, 0.5, 0), glm::dvec3(0, 0, 1),
                         std::vector<glm::vec3>{{0.45f, 0.45f, 1}, {0.45f, 0.55f, 1},
                                                {0.55f, 0.55f, 1}, {0.55f, 0.45f, 1}})));
  // The floor split to 8 × 8 leaves, whatever the links' deviations, each linked to the lamp
  // on its own: the same hierarchy with the visibility's gradient and without.
  UniformOracle oracle;
  oracle.max_area = 0.02;
  struct Measured {
    double linear = 0, smooth = 0, power = 0;
    std::size_t leaves = 0;
  };
  auto measure = [&](bool gradient) {
    hrad::HierarchicalOptions o;
    o.clusters = false;
    o.visibility_gradient = gradient;
    hrad::HierarchicalSolver<hrad::DefaultTraits, UniformOracle, hrad::PointPolygonEstimator,
                             hrad::EmbreeVisibility>
        s(faces, materials, vis, oracle, o);
    REQUIRE(s.solve().status == hrad::SolveStatus::converged);
    const hrad::VertexRadiosity<> smooth(s.forest(), faces);
    const hrad::RootIndex root = s.forest().root_of_face(hrad::FaceIndex(0), false);
    Measured m;
    m.leaves = s.counts().leaves;
    s.forest().for_each_leaf([&](std::uint32_t i) {
      if (s.forest().node(i).root == root.value())
        m.power += double(s.forest().node(i).area) * double(s.forest().radiosity()[i].x);
    });
    // Relative RMS over the points of a 64 × 64 grid in the band |x + 0.3·y − 0.65| < 0.2.
    double dl = 0, ds = 0, r2 = 0;
    const int n = 64;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double x = (i + 0.5) / n, y = (j + 0.5) / n;
        if (std::abs(x + kTilt * y - kEdge) > 0.2) continue;
        const glm::vec3 p(float(x), float(y), 0.0f);
        const double b = shadow_exact(x, y);
        dl += std::pow(double(s.forest().linear_radiosity(s.forest().locate(root, p), p).x) - b, 2);
        ds += std::pow(double(smooth.at(root, p).x) - b, 2);
        r2 += b * b;
      }
    m.linear = std::sqrt(dl / r2);
    m.smooth = std::sqrt(ds / r2);
    return m;
  };
  const Measured off = measure(false), on = measure(true);
  WARN("shadow boundary across 8 x 8 leaves, relative RMS in the band: leaves' own fields "
       << off.linear << " (kernel's gradient) against " << on.linear
       << " (with the visibility's); smooth " << off.smooth << " against " << on.smooth);
  CHECK(on.leaves == off.leaves);
  // The links carry the same F·V either way: the gradient moves light within a node, never
  // between the floor and the rest.
  CHECK(on.power == Approx(off.power).epsilon(1e-5));
  // Measured: the leaves' own fields 0.248 → 0.176 (16 ray pairs a link: the fit's noise is
  // what keeps them from falling further), the smooth display 0.180 → 0.149. The display keeps
  // the leaves' means (ReconstructionOptions::mean_sweeps), which took it from 0.241 and 0.174
  // without the gradient and with it, and it is closer than the leaves it shows.
  CHECK(on.linear < 0.75 * off.linear);
  CHECK(on.smooth < 0.9 * off.smooth);
  CHECK(on.smooth < on.linear);
}

TEST_CASE("Linear irradiance: the oracle judges what the linear field leaves of a link",
          "[hierarchical][linear]") {
  // With the receiver's field linear, the part of a link's deviations that is their plane is
  // carried exactly, and only the rest is the link's error (HierarchicalOptions::basis_error).
  // The F-oracle over a sweep of eps, the oracle seeing the rest or every deviation, on the two
  // closed forms above; the leaves' own linear fields against the exact B. Where the kernel is
  // smooth and its gradient large (the perpendicular squares) the rest reaches a lower error
  // with far fewer links; over the small square, whose peak the plane does not hold, the two
  // curves are alike.
  struct Case {
    const char* name;
    hrad::Scene scene;
    std::function<double(double, double)> exact;
  };
  const float lo_x = 0.125f, hi_x = 0.375f, lo_y = 0.475f, hi_y = 0.725f, h = 0.3f;
  std::vector<Case> cases;
  cases.push_back({"perpendicular squares",
                   two_quads({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}},
                             {{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}}),
                   [](double x, double y) {
                     return closed_form::perpendicular_element(x, 1.0, y) +
                            closed_form::perpendicular_element(1.0 - x, 1.0, y);
                   }});
  cases.push_back({"small square over a large one",
                   two_quads({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}},
                             {{lo_x, lo_y, h}, {lo_x, hi_y, h}, {hi_x, hi_y, h}, {hi_x, lo_y, h}}),
                   [&](double x, double y) {
                     return closed_form::parallel_rectangle(x, y, lo_x, hi_x, lo_y, hi_y, h);
                   }});
  const hrad::Unoccluded vis;
  for (const Case& c : cases) {
    std::array<std::vector<PointErrors>, 2> curve;
    for (const bool basis : {false, true})
      for (const double eps : {1e-3, 3e-4, 1e-4, 3e-5, 1e-5}) {
        hrad::FOracle oracle;
        oracle.eps = eps;
        hrad::HierarchicalOptions o;
        o.basis_error = basis;
        FreeSolver<hrad::FOracle> s(c.scene.faces(), c.scene.materials(), vis, oracle, o);
        REQUIRE(s.solve().status == hrad::SolveStatus::converged);
        curve[basis].push_back(point_errors(s, c.scene, c.exact));
        const PointErrors& e = curve[basis].back();
        WARN(c.name << " eps " << eps << (basis ? " rest" : " whole") << ": " << e.links
                    << " links, " << e.leaves << " leaves, linear " << e.linear << ", cubic "
                    << e.cubic);
      }
    const std::vector<PointErrors>& whole = curve[0];
    const std::vector<PointErrors>& rest = curve[1];
    for (std::size_t k = 0; k < whole.size(); ++k) {
      INFO(c.name << ", eps index " << k);
      // The same eps refines less: the plane's part of a deviation is never error.
      CHECK(rest[k].links <= whole[k].links);
    }
    // The error at equal links: whole's, interpolated in log-log at rest's link counts within
    // its range.
    auto whole_at = [&](double links) {
      for (std::size_t k = 0; k + 1 < whole.size(); ++k) {
        const double l0 = double(whole[k].links), l1 = double(whole[k + 1].links);
        if (links < l0 || links > l1) continue;
        const double t = std::log(links / l0) / std::log(l1 / l0);
        return std::exp((1 - t) * std::log(whole[k].linear) + t * std::log(whole[k + 1].linear));
      }
      return -1.0;
    };
    // The perpendicular squares, measured at eps 3e-5 and 1e-5: 1.79 % with 872 links against
    // 5.0 % with 752 and 5.3 % with 2 060; 1.03 % with 2 636 against 5.3 % with 2 060 and 3.1 %
    // with 5 252 (at 1e-4, 6.0 % with 260 links, fewer than whole's coarsest 296, with 8.9 %):
    // at most half. The small square, from 3e-4: 0.91 % with 719 links against 0.87 %
    // (interpolated), 1.74 % with 353 against 2.3 %: at most a quarter more.
    const bool perpendicular = std::string(c.name) == "perpendicular squares";
    const std::size_t first = perpendicular ? 3 : 1;
    const double factor = perpendicular ? 0.5 : 1.25;
    for (std::size_t k = first; k < rest.size(); ++k) {
      const double w = whole_at(double(rest[k].links));
      INFO(c.name << ", rest at eps index " << k << ": " << rest[k].links << " links, "
                  << rest[k].linear << " against " << w);
      CHECK(w > 0.0);
      CHECK(rest[k].linear < factor * w);
    }
  }
}

TEST_CASE("The oracles split the larger side of a link a shadow crosses, whatever its variation",
          "[hierarchical][oracle]") {
  // Its variation holds the visibility's across the receiver (HierarchicalOptions::
  // visibility_gradient), often more than F where V is small; the rule that splits the receiver
  // first when the variation passes F is for an unshadowed receiver by a concave edge.
  hrad::LinkState l;
  l.form_factor = 0.1;
  l.variation = 0.3;
  l.receiver_area = 1.0;
  l.source_area = 4.0;
  l.receiver_splittable = l.source_splittable = true;
  l.visibility = 1.0;
  CHECK(hrad::split_for_error(l) == hrad::Refine::receiver);
  l.visibility = 0.4;
  CHECK(hrad::split_for_error(l) == hrad::Refine::source);
  l.source_area = 0.5;
  CHECK(hrad::split_for_error(l) == hrad::Refine::receiver);
  l.source_splittable = false;
  l.source_area = 4.0;
  CHECK(hrad::split_for_error(l) == hrad::Refine::receiver);
}

namespace {

// A receiver (root 0) at z = 0 whose factor to source A (root 1) is the given field of the
// point, whatever the geometry; every other pair has its point-to-polygon factor. What the
// gather and push-pull make of a known field.
struct FieldEstimator {
  std::function<double(const glm::dvec3&)> field;
  bool edge_samples = false;
  hrad::FormFactorEstimate operator()(const hrad::PatchNode& r, const glm::vec3& nr,
                                      const hrad::PatchNode& s, const glm::vec3& ns) const {
    if (r.root == 0 && s.root == 1)
      return hrad::detail::point_estimate(r, s, ns, field, edge_samples);
    return hrad::PointPolygonEstimator{edge_samples}(r, nr, s, ns);
  }
};

// Keeps every link from a bright source at its root and splits the receiver of a link from a
// black one down to `area` of the scene: the receiver's leaves then take source A's light only
// through the field pushed down from its root.
struct SplitUnderBlack {
  double area = 0.1;  // the receiver's 16 children of children, in both scenes
  double min_area = 1e-9;
  static constexpr bool uses_radiosity = true;
  hrad::Refine operator()(const hrad::LinkState& l, const hrad::OracleContext& c) const {
    if (l.source_radiosity == 0.0 && l.receiver_splittable && l.receiver_area > area * c.total_area)
      return hrad::Refine::receiver;
    return hrad::Refine::keep;
  }
};
static_assert(hrad::RefinementOracle<SplitUnderBlack>);

// The receiver (ρ 0.5), source A above it (E 1) and a black source B beside A, all facing.
hrad::Scene field_scene(const std::vector<glm::vec3>& receiver) {
  hrad::SceneBuilder sb("field");
  const std::uint32_t m[] = {sb.add_material(grey_material("receiver", 0.5f)),
                             sb.add_material(grey_material("A", 0.0f, kE)),
                             sb.add_material(grey_material("B", 0.0f))};
  const std::uint32_t quad[] = {0, 1, 2, 3}, tri[] = {0, 1, 2};
  const std::uint32_t rsize[] = {std::uint32_t(receiver.size())}, qsize[] = {4};
  sb.add_mesh({"receiver", receiver, receiver.size() == 4 ? std::span<const std::uint32_t>(quad)
                                                          : std::span<const std::uint32_t>(tri),
               rsize, std::span<const std::uint32_t>(&m[0], 1), {}});
  const std::vector<glm::vec3> a = {{0.3f, 0.3f, 1}, {0.3f, 0.7f, 1}, {0.7f, 0.7f, 1},
                                    {0.7f, 0.3f, 1}},
                               b = {{0.3f, 1.2f, 1}, {0.3f, 1.6f, 1}, {0.7f, 1.6f, 1},
                                    {0.7f, 1.2f, 1}};
  sb.add_mesh({"A", a, quad, qsize, std::span<const std::uint32_t>(&m[1], 1), {}});
  sb.add_mesh({"B", b, quad, qsize, std::span<const std::uint32_t>(&m[2], 1), {}});
  return std::move(sb).build("field");
}

// The largest |leaf field − expected| over the receiver's leaves, at each leaf's corners and
// centre, relative to the field's size there; with the leaves' count.
template <class Solver>
std::pair<double, std::size_t> worst_field_error(
    const Solver& s, const std::function<double(const glm::dvec3&)>& expected) {
  double worst = 0.0;
  std::size_t leaves = 0;
  s.forest().for_each_leaf([&](std::uint32_t i) {
    const hrad::PatchNode& n = s.forest().node(i);
    if (n.root != 0) return;
    ++leaves;
    std::vector<glm::vec3> points(n.polygon().begin(), n.polygon().end());
    points.push_back(n.centre);
    for (const glm::vec3& p : points) {
      const double want = expected(glm::dvec3(p));
      worst = std::max(worst, std::abs(double(s.forest().linear_radiosity(i, p).x) - want) / want);
    }
  });
  return {worst, leaves};
}

}  // namespace

TEST_CASE("Quadratic irradiance: a quadratic factor over the receiver reaches its leaves exactly",
          "[hierarchical][linear][quadratic]") {
  // The factor to A over the unit receiver: 0.2 + 0.05u − 0.03v + 0.04(u² + v²) + 0.03uv about
  // its centre, the curvatures its sample points along the two diagonals see. Gathered at the
  // root and pushed through two levels of children, each leaf's field must be ρ times it, less
  // the constant that keeps the root's mean the centre's factor (0.04 · ⟨u² + v²⟩ = 0.04/6).
  auto field = [](const glm::dvec3& x) {
    const double u = x.x - 0.5, v = x.y - 0.5;
    return 0.2 + 0.05 * u - 0.03 * v + 0.04 * (u * u + v * v) + 0.03 * u * v;
  };
  const hrad::Scene scene = field_scene({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}});
  const hrad::Unoccluded vis;
  double worst[3] = {0, 0, 0};
  for (const int degree : {1, 2}) {
    hrad::HierarchicalOptions o = degree_option(degree);
    o.clusters = false;
    hrad::HierarchicalSolver<hrad::DefaultTraits, SplitUnderBlack, FieldEstimator, hrad::Unoccluded>
        s(scene.faces(), scene.materials(), vis, {}, o, FieldEstimator{field});
    REQUIRE(s.solve().status == hrad::SolveStatus::converged);
    const auto [w, leaves] = worst_field_error(
        s, [&](const glm::dvec3& x) { return 0.5 * kE * (field(x) - 0.04 / 6.0); });
    REQUIRE(leaves == 16);  // the root split twice, under B's links
    worst[degree] = w;
  }
  WARN("a quadratic factor, 16 leaves: worst relative error of the leaves' fields "
       << worst[1] << " linear, " << worst[2] << " quadratic");
  CHECK(worst[1] > 0.05);   // measured 0.099: the plane misses the curvature
  CHECK(worst[2] < 2e-5);   // 1.6e-6, the deviations' 16-bit rounding
}

TEST_CASE("Quadratic irradiance: a linear factor over a triangle stays linear",
          "[hierarchical][linear][quadratic]") {
  // Three samples a link on a triangle: the Hessian explains only what the plane through them
  // leaves, which for a linear factor is nothing.
  auto field = [](const glm::dvec3& x) { return 0.2 + 0.06 * x.x - 0.04 * x.y; };
  const hrad::Scene scene = field_scene({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  const hrad::Unoccluded vis;
  hrad::HierarchicalOptions o = degree_option(2);
  o.clusters = false;
  hrad::HierarchicalSolver<hrad::DefaultTraits, SplitUnderBlack, FieldEstimator, hrad::Unoccluded>
      s(scene.faces(), scene.materials(), vis, {}, o, FieldEstimator{field});
  REQUIRE(s.solve().status == hrad::SolveStatus::converged);
  const auto [worst, leaves] =
      worst_field_error(s, [&](const glm::dvec3& x) { return 0.5 * kE * field(x); });
  REQUIRE(leaves == 16);
  double curvature = 0.0;
  s.forest().for_each_leaf([&](std::uint32_t i) {
    if (s.forest().node(i).root == 0)
      for (const auto& h : s.forest().curvature()[i])
        curvature = std::max(curvature, double(std::abs(h.x)));
  });
  CHECK(worst < 2e-4);
  CHECK(curvature < 1e-4);  // against the field's gradient of 0.03
}

TEST_CASE("Quadratic irradiance: eight samples a link see the whole Hessian",
          "[hierarchical][linear][quadratic]") {
  // A factor curving along u only, 0.2 + 0.05u + 0.08u² (a wall's beside a concave edge, say):
  // along the diagonals it looks like an even curvature, so four samples a link spread it over
  // both axes; eight see it as it is, on the square and on a triangle.
  auto field = [](const glm::dvec3& x) {
    const double u = x.x - 0.5;
    return 0.2 + 0.05 * u + 0.08 * u * u;
  };
  const hrad::Unoccluded vis;
  for (const bool triangle : {false, true}) {
    const hrad::Scene scene =
        triangle ? field_scene({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}})
                 : field_scene({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}});
    // The mean kept is the centre's factor: the expected field is less the curvature's mean.
    const double centre_x = triangle ? 1.0 / 3.0 : 0.5;
    const double mean_u2 = triangle ? 1.0 / 18.0 + (centre_x - 0.5) * (centre_x - 0.5)
                                    : 1.0 / 12.0;
    auto expected = [&](const glm::dvec3& x) {
      return 0.5 * kE * (field(x) - 0.08 * (mean_u2 - std::pow(centre_x - 0.5, 2)));
    };
    hrad::HierarchicalOptions o = degree_option(2);
    o.clusters = false;
    hrad::HierarchicalSolver<hrad::DefaultTraits, SplitUnderBlack, FieldEstimator,
                             hrad::Unoccluded>
        four(scene.faces(), scene.materials(), vis, {}, o, FieldEstimator{field});
    hrad::HierarchicalSolver<hrad::QuadraticTraits, SplitUnderBlack, FieldEstimator,
                             hrad::Unoccluded>
        eight(scene.faces(), scene.materials(), vis, {}, o, FieldEstimator{field});
    REQUIRE(four.solve().status == hrad::SolveStatus::converged);
    REQUIRE(eight.solve().status == hrad::SolveStatus::converged);
    const auto [w4, leaves4] = worst_field_error(four, expected);
    const auto [w8, leaves8] = worst_field_error(eight, expected);
    REQUIRE(leaves4 == 16);
    REQUIRE(leaves8 == 16);
    WARN((triangle ? "triangle" : "square") << ", a curvature along u: worst relative error of "
                                               "the leaves' fields "
                                            << w4 << " with four samples, " << w8
                                            << " with eight");
    if (!triangle) CHECK(w4 > 0.02);  // the diagonals see half of it on each axis
    CHECK(w8 < 2e-5);
  }
}

TEST_CASE("Quadratic irradiance: one link's gradient and Hessian against the closed form's",
          "[hierarchical][linear][quadratic]") {
  // A receiver 0.1 wide at the origin under a unit source at height 1, offset so that the factor
  // slopes and curves both ways: one link (no refinement), whose coefficients over the receiver,
  // times ρ = 0.5, are the leaf's slope and curvature. Against the closed-form point-to-rectangle
  // factor's derivatives at the receiver's centre by central differences: the least squares over
  // eight samples at 3/4 of the half-width differ from the Taylor coefficients by the factor's
  // fourth derivatives times the samples' spread squared, (0.0375 / 1)² relative.
  const float s = 0.05f;
  const double x0 = 0.2, x1 = 1.2, y0 = -0.3, y1 = 0.7, h = 1.0;
  const hrad::Scene scene = two_quads({{-s, -s, 0}, {s, -s, 0}, {s, s, 0}, {-s, s, 0}},
                                      {{float(x0), float(y0), float(h)},
                                       {float(x0), float(y1), float(h)},
                                       {float(x1), float(y1), float(h)},
                                       {float(x1), float(y0), float(h)}});
  auto exact = [&](double x, double y) {
    return closed_form::parallel_rectangle(x, y, x0, x1, y0, y1, h);
  };
  const hrad::Unoccluded vis;
  hrad::HierarchicalOptions o = degree_option(2);
  o.clusters = false;
  hrad::HierarchicalSolver<hrad::QuadraticTraits, hrad::NoRefinementOracle,
                           hrad::PointPolygonEstimator, hrad::Unoccluded>
      solver(scene.faces(), scene.materials(), vis, {}, o);
  REQUIRE(solver.solve().status == hrad::SolveStatus::converged);
  REQUIRE(solver.forest().node(0).is_leaf());
  const auto t = hrad::tangent_frame(glm::dvec3(0, 0, 1));
  const double d = 1e-3;
  auto f = [&](double a, double b) {
    const glm::dvec3 p = a * t[0] + b * t[1];
    return 0.5 * exact(p.x, p.y);
  };
  const double gu = (f(d, 0) - f(-d, 0)) / (2 * d), gv = (f(0, d) - f(0, -d)) / (2 * d);
  const double huu = (f(d, 0) - 2 * f(0, 0) + f(-d, 0)) / (d * d);
  const double hvv = (f(0, d) - 2 * f(0, 0) + f(0, -d)) / (d * d);
  const double huv = (f(d, d) - f(d, -d) - f(-d, d) + f(-d, -d)) / (4 * d * d);
  const auto& slope = solver.forest().slope()[0];
  const auto& curvature = solver.forest().curvature()[0];
  WARN("one link's coefficients: gradient " << slope[0].x << ", " << slope[1].x << " (closed form "
                                            << gu << ", " << gv << "); Hessian " << curvature[0].x
                                            << ", " << curvature[1].x << ", " << curvature[2].x
                                            << " (" << huu << ", " << huv << ", " << hvv << ")");
  const double gnorm = std::hypot(gu, gv), hnorm = std::hypot(huu, huv, hvv);
  REQUIRE(gnorm > 0.01);
  REQUIRE(hnorm > 0.01);
  CHECK(std::hypot(slope[0].x - gu, slope[1].x - gv) < 0.01 * gnorm);
  CHECK(std::hypot(curvature[0].x - huu, curvature[1].x - huv, curvature[2].x - hvv) <
        0.02 * hnorm);
}
