// The classic and the hierarchical solvers on the built-in Cornell box: at a fine mesh and a small
// ε they solve the same continuous problem and should agree, surface by surface, up to their
// discretisation errors (which differ: constant elements of equal size against refined ones,
// hemicube factors with z-buffer visibility against contour integrals with shadow rays).
#include <algorithm>
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "hrad/classic.hpp"
#include "hrad/embree/tbb_executor.hpp"
#include "hrad/embree/visibility.hpp"
#include "hrad/hierarchical.hpp"
#include "hrad/openmesh/cornell_box.hpp"

namespace {

// Area-weighted mean B (per channel) over each surface, from a forest's leaves.
template <class Forest>
std::vector<glm::dvec3> surface_means(const Forest& f, const hrad::Scene& scene) {
  std::vector<glm::dvec3> sum(scene.surfaces().size(), glm::dvec3(0.0));
  std::vector<double> area(scene.surfaces().size(), 0.0);
  f.for_each_leaf([&](std::uint32_t i) {
    const auto s = scene.faces()[f.root_of(i).face].surface;
    sum[s] += double(f.node(i).area) * glm::dvec3(f.radiosity()[i]);
    area[s] += f.node(i).area;
  });
  for (std::size_t k = 0; k < sum.size(); ++k) sum[k] /= area[k];
  return sum;
}

}  // namespace

TEST_CASE("Cornell box: classic gathering at a fine mesh agrees with hierarchical at a small eps",
          "[classic][cornell]") {
  const hrad::Scene scene = hrad::cornell_box();
  const hrad::Visibility vis(scene.faces());
  hrad::BFOracle oracle;
  oracle.eps = 1e-6;
  hrad::HierarchicalSolver<hrad::DefaultTraits, hrad::BFOracle, hrad::PointPolygonEstimator,
                           hrad::Visibility, hrad::TbbExecutor>
      h(scene.faces(), scene.materials(), vis, oracle, {}, {}, hrad::TbbExecutor(2));
  REQUIRE(h.solve().status == hrad::SolveStatus::converged);
  hrad::GatheringOptions o;
  o.elements = 3000;
  o.hemicube.resolution = 128;
  hrad::GatheringSolver<hrad::DefaultTraits, hrad::TbbExecutor> c(scene.faces(), scene.materials(),
                                                                  o, hrad::TbbExecutor(2));
  REQUIRE(c.solve().status == hrad::SolveStatus::converged);
  const auto mh = surface_means(h.forest(), scene), mc = surface_means(c.forest(), scene);
  double worst = 0.0;
  for (std::size_t k = 0; k < mh.size(); ++k) {
    if (scene.surfaces()[k].name == "light") continue;  // its B is its E, to 0.1 %
    const double d = hrad::ColorTraits<hrad::Rgb>::max_channel(glm::vec3(glm::abs(mc[k] - mh[k]))) /
                     hrad::ColorTraits<hrad::Rgb>::max_channel(glm::vec3(mh[k]));
    WARN(scene.surfaces()[k].name << ": mean B hierarchical (" << mh[k].x << ", " << mh[k].y
                                  << ", " << mh[k].z << "), classic (" << mc[k].x << ", "
                                  << mc[k].y << ", " << mc[k].z << "): relative difference " << d);
    worst = std::max(worst, d);
  }
  WARN("hierarchical eps 1e-6: " << h.counts().leaves << " leaves; classic: " << c.size()
                                 << " elements, hemicube 128; worst surface difference " << worst);
  CHECK(worst < 0.015);  // measured 0.73 % (the floor)
  // The two bookkeepings of the power agree too.
  const auto eh = h.energy(), ec = c.energy();
  CHECK(std::abs(ec.absorbed.x - eh.absorbed.x) / eh.emitted.x < 0.01);
}
