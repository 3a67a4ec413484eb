// A link none of whose rays got through is sampled again before it is dropped
// (HierarchicalOptions::hidden_link_samples): refining the links whose rays see something and
// dropping those whose rays see nothing is a biased stopping rule, which loses the light the
// dropped links' rays missed. The reference is exact: the light through a square hole from a
// square lamp, by the closed-form point-to-polygon factor of the part of the lamp the hole shows.
#include <algorithm>
#include <vector>

#include "hierarchical_test.hpp"
#include "hrad/form_factor/point_polygon.hpp"

namespace {

using glm::vec3;
using hrad_test::grey_material;

// A lamp [0, 1]² at z = 1 facing down, a floor [0, 1]² at z = 0 of n × n faces facing up, and
// between them at z = 1/2 a black plate over [−1, 2]² with a square hole [kHoleLo, kHoleHi]²
// (0.06 wide: 6 % of the lamp's side).
constexpr float kHoleLo = 0.47f, kHoleHi = 0.53f;

std::vector<hrad::InputFace> hole_scene(int n) {
  std::vector<hrad::InputFace> faces;
  faces.push_back(hrad::make_input_face({{0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}}, 1));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const float x0 = float(i) / n, x1 = float(i + 1) / n, y0 = float(j) / n, y1 = float(j + 1) / n;
      faces.push_back(
          hrad::make_input_face({{x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0}}, 2));
    }
  const float lo = kHoleLo, hi = kHoleHi, z = 0.5f;
  auto plate = [&](float x0, float x1, float y0, float y1) {  // facing down
    faces.push_back(hrad::make_input_face({{x0, y0, z}, {x0, y1, z}, {x1, y1, z}, {x1, y0, z}}));
  };
  plate(-1, 2, -1, lo);
  plate(-1, 2, hi, 2);
  plate(-1, lo, lo, hi);
  plate(hi, 2, lo, hi);
  return faces;
}

// ∫ over the floor of the factor to the part of the lamp seen through the hole: from floor point
// (x, y, 0) the hole [a, b]² projects onto the lamp's plane as [2a − x, 2b − x] × [2a − y, 2b − y],
// cut to the lamp. Midpoint rule on m × m cells (the integrand is continuous, with kinks).
double exact_through_hole(int m) {
  double sum = 0.0;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      const double x = (i + 0.5) / m, y = (j + 0.5) / m;
      const double x0 = std::max(0.0, 2.0 * kHoleLo - x), x1 = std::min(1.0, 2.0 * kHoleHi - x);
      const double y0 = std::max(0.0, 2.0 * kHoleLo - y), y1 = std::min(1.0, 2.0 * kHoleHi - y);
      if (!(x1 > x0 && y1 > y0)) continue;
      const std::vector<vec3> seen = {{float(x0), float(y0), 1.0f}, {float(x0), float(y1), 1.0f},
                                      {float(x1), float(y1), 1.0f}, {float(x1), float(y0), 1.0f}};
      sum += hrad::point_polygon_form_factor<double>(glm::dvec3(x, y, 0), glm::dvec3(0, 0, 1),
                                                     seen);
    }
  return sum / (double(m) * m);
}

}  // namespace

TEST_CASE("A hidden link is sampled again before it is dropped: the light through a hole",
          "[hierarchical][visibility]") {
  const int n = 16;
  const std::vector<hrad::InputFace> faces = hole_scene(n);
  // The floor reflects, so that the BF-oracle refines its links to the lamp (and drops the hidden
  // ones): nothing it reflects comes back (the plate is black, the lamp reflects nothing).
  const std::vector<hrad::Material> materials = {grey_material("black", 0.0f),
                                                 grey_material("lamp", 0.0f, 1.0f),
                                                 grey_material("floor", 0.5f)};
  const hrad::EmbreeVisibility vis(faces);
  const double exact = exact_through_hole(1024);
  // The same integral at half the cells: the reference's own error.
  const double coarse = exact_through_hole(512);
  REQUIRE(exact > 0.0);
  CHECK(std::abs(coarse - exact) < 1e-4 * exact);
  auto floor_light = [&](int retry, std::size_t& links) {
    hrad::HierarchicalOptions o;
    o.merge_coplanar = false;  // n × n roots on the floor, each linked to the lamp on its own
    // Links with a cluster end estimate their visibility from pairs across the clusters, and
    // are dropped hidden as before: this is about links between patches.
    o.clusters = false;
    o.hidden_link_samples = retry;
    hrad::EmbreeHierarchicalSolver<> s(faces, materials, vis, {}, o);
    REQUIRE(s.solve().status == hrad::SolveStatus::converged);
    links = s.counts().links;
    double light = 0.0;  // Σ A·H over the floor's leaves (the lamp's B is 1)
    s.forest().for_each_leaf([&](std::uint32_t i) {
      const std::uint32_t face = s.forest().root_of(i).face;
      if (face >= 1 && face <= std::uint32_t(n * n))
        light += double(s.forest().node(i).area) * double(s.forest().irradiance()[i].x);
    });
    return light;
  };
  std::size_t links_dropping = 0, links_retrying = 0;
  const double dropping = floor_light(0, links_dropping);
  const double retrying = floor_light(64, links_retrying);
  WARN("light through the hole: exact " << exact << "; dropping hidden links " << dropping
                                        << " (" << links_dropping << " links), sampling them again "
                                        << retrying << " (" << links_retrying << " links)");
  // Measured when written: dropping 46 % short, sampling again with 64 pairs 3.7 % (with 16,
  // 256 and 1 024 pairs: 18 %, 1.7 %, 1.6 %; what remains is not this rule's).
  CHECK(retrying == Approx(exact).epsilon(0.05));
  CHECK(dropping < 0.7 * exact);
  CHECK(links_retrying > links_dropping);
}
