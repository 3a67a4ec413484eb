// The classic and the hierarchical solvers on the built-in Cornell box: at a fine mesh and a small
// ε they solve the same continuous problem and should agree, surface by surface, up to their
// discretisation errors (which differ: constant elements of equal size against refined ones,
// hemicube factors with z-buffer visibility against contour integrals with shadow rays).
#include <algorithm>
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "classic_test.hpp"
#include "hrad/classic.hpp"
#include "hrad/embree/hemisphere_factors.hpp"
#include "hrad/embree/tbb_executor.hpp"
#include "hrad/embree/visibility.hpp"
#include "hrad/hierarchical.hpp"
#include "hrad/embree/render.hpp"
#include "hrad/openmesh/cornell_box.hpp"
#include "hrad/reconstruction/vertex_radiosity.hpp"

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
  const hrad::EmbreeVisibility vis(scene.faces());
  hrad::BFOracle oracle;
  oracle.eps = 1e-6;
  hrad::HierarchicalSolver<hrad::DefaultTraits, hrad::BFOracle, hrad::PointPolygonEstimator,
                           hrad::EmbreeVisibility, hrad::TbbExecutor>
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
  CHECK(worst < 0.015);  // measured 0.96 % with 2960 elements
  // The two bookkeepings of the power agree too.
  const auto eh = h.energy(), ec = c.energy();
  CHECK(std::abs(ec.absorbed.x - eh.absorbed.x) / eh.emitted.x < 0.01);

  // Issue 5: their pictures from the scene's camera, smooth (reconstruction/vertex_radiosity.hpp)
  // and constant, agree within a stated tolerance: the relative RMS difference of the pixels'
  // mean of the channels, over the pixels that do not see the light (whose B is its E in both,
  // and would make any difference look small).
  for (const bool smooth : {true, false}) {
    const hrad::VertexRadiosity<> sh(h.forest(), scene.faces()), sc(c.forest(), scene.faces());
    auto image = [&](const auto& solver, const hrad::VertexRadiosity<>& r) {
      auto radiance = [&](std::uint32_t face, glm::vec3 p, bool front) -> glm::vec3 {
        if (!front) return glm::vec3(0.0f);
        const hrad::RootIndex root = solver.forest().root_of_face(hrad::FaceIndex(face), false);
        return smooth ? r.at(root, p) : solver.forest().radiosity_at(root, p);
      };
      hrad::RenderOptions ro;
      ro.width = 96;
      ro.spp = 4;
      return hrad::render(vis, scene.faces(), scene.cameras()[0], radiance, ro);
    };
    const hrad::Image ih = image(h, sh), ic = image(c, sc);
    double num = 0.0, den = 0.0;
    for (int y = 0; y < ih.height(); ++y)
      for (int x = 0; x < ih.width(); ++x) {
        const glm::vec3 a = ih.at(x, y), b = ic.at(x, y);
        const double la = (a.x + a.y + a.z) / 3.0, lb = (b.x + b.y + b.z) / 3.0;
        if (la > 5.0) continue;  // the light: B ≈ 40 W/m² against at most 1 on the walls
        num += (la - lb) * (la - lb);
        den += la * la;
      }
    const double rmse = std::sqrt(num / den);
    WARN("Cornell box images, " << (smooth ? "smooth" : "constant")
                                << " reconstruction: relative RMS difference, hierarchical (eps "
                                   "1e-6) against classic ("
                                << c.size() << " elements) " << rmse);
    // Measured 5.8 % smooth, 4.7 % constant: the classic mesh's 2960 even elements are coarse at
    // the contact shadows, and its dark leaks at the blocks' bases (floor elements whose centre
    // lies under a block) smear into their neighbours when smoothed.
    CHECK(rmse < 0.08);
  }
}

TEST_CASE("Hemisphere form factors by rays: rows of a closed box sum to 1, the furnace holds, and "
          "they agree with the hemicube's",
          "[classic][hemisphere]") {
  const std::vector<hrad::InputFace> faces = classic_test::box({0, 0, 0, 0, 0, 0});
  const float rho = 0.9f;
  const std::vector<hrad::Material> m = {classic_test::grey(rho, 1.0f)};
  const hrad::EmbreeVisibility vis(faces);
  const hrad::HemisphereFactors rays(vis, faces, 4096);
  hrad::GatheringOptions o;
  o.elements = 96;
  o.tolerance = 1e-7;
  hrad::GatheringSolver<> by_rays(faces, m, o), by_cube(faces, m, o);
  by_rays.set_form_factor_rows(rays);
  REQUIRE(by_rays.solve().status == hrad::SolveStatus::converged);
  REQUIRE(by_cube.solve().status == hrad::SolveStatus::converged);
  const std::size_t n = by_rays.size();
  double worst_sum = 0.0, worst_b = 0.0, sq = 0.0, worst_z = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    double sum = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const double f = by_rays.matrix()[i * n + j], g = by_cube.matrix()[i * n + j];
      sum += f;
      sq += (f - g) * (f - g);
      // Against its own standard error √(F(1-F)/n), with the hemicube as the truth.
      const double sigma = std::sqrt(std::max(g * (1.0 - g), 1e-4) / rays.rays());
      worst_z = std::max(worst_z, std::abs(f - g) / sigma);
    }
    worst_sum = std::max(worst_sum, std::abs(sum - 1.0));
    worst_b = std::max(worst_b, std::abs(double(by_rays.forest().radiosity()[by_rays.mesh().leaves()[i]].x) *
                                             (1.0 - rho) - 1.0));
  }
  const double rms = std::sqrt(sq / double(n * n));
  WARN("hemisphere rays (" << rays.rays() << " per element, 96 elements): worst |row sum - 1| "
                           << worst_sum << ", furnace worst |B (1 - rho) / E - 1| " << worst_b
                           << "; against the hemicube: RMS " << rms << ", worst " << worst_z
                           << " standard errors");
  CHECK(worst_sum < 1e-9);     // every ray meets the box, and not its own element
  CHECK(worst_b < 1e-5);       // so the furnace is exact
  CHECK(worst_z < 4.0);  // 9216 factors (measured 2.2: stratified rays beat independent ones)
  CHECK(rms < 2e-3);
}
