// 05_classic_vs_hierarchical: the same scene through both back ends, side by side. Solves the
// built-in Cornell box with hierarchical radiosity (default BF-oracle) and with classic
// full-matrix gathering on about as many uniform elements as the hierarchy has leaves, then
// prints for each the elements, the stored links or form factors, time, memory and the mean
// radiosity of the floor, and the difference between the two.
//
// Usage: 05_classic_vs_hierarchical [EPS]   the BF-oracle's eps (default 1e-5); a larger one gives
// fewer leaves, so fewer classic elements, and the classic solve's O(N²) cost falls as its square.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <hrad/core.hpp>
#include <hrad/embree.hpp>
#include <hrad/openmesh.hpp>

namespace {

// Area-weighted mean B (red channel) over the floor (surface 0 of the Cornell box).
template <class Forest>
double floor_mean(const Forest& f, const hrad::Scene& scene) {
  double sum = 0.0, area = 0.0;
  f.for_each_leaf([&](std::uint32_t i) {
    if (scene.faces()[f.root_of(i).face].surface != 0) return;
    sum += double(f.node(i).area) * f.radiosity()[i].x;
    area += f.node(i).area;
  });
  return sum / area;
}

double seconds(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

int main(int argc, char** argv) {
  hrad::BFOracle oracle;
  if (argc > 2) {
    std::fprintf(stderr, "usage: %s [EPS]\n", argv[0]);
    return 2;
  }
  if (argc == 2) {
    char* end = nullptr;
    oracle.eps = std::strtod(argv[1], &end);
    if (end == argv[1] || *end != '\0' || !(oracle.eps > 0.0) || !std::isfinite(oracle.eps)) {
      std::fprintf(stderr, "%s: EPS must be a positive number, not '%s'\n", argv[0], argv[1]);
      return 2;
    }
  }
  const hrad::Scene scene = hrad::cornell_box();
  const hrad::EmbreeVisibility vis(scene.faces());

  auto t0 = std::chrono::steady_clock::now();
  hrad::HierarchicalSolver<hrad::DefaultTraits, hrad::BFOracle, hrad::PointPolygonEstimator,
                           hrad::EmbreeVisibility, hrad::TbbExecutor>
      hierarchical(scene.faces(), scene.materials(), vis, oracle);
  const hrad::SolveResult rh = hierarchical.solve();
  const double th = seconds(t0);

  hrad::GatheringOptions options;
  options.elements = hierarchical.counts().leaves;  // as many elements as the hierarchy's leaves
  t0 = std::chrono::steady_clock::now();
  hrad::GatheringSolver<hrad::DefaultTraits, hrad::TbbExecutor> classic(scene.faces(),
                                                                        scene.materials(), options);
  const hrad::SolveResult rc = classic.solve();
  const double tc = seconds(t0);

  const double bh = floor_mean(hierarchical.forest(), scene), bc = floor_mean(classic.forest(), scene);
  std::printf("%-13s %-10s %9s %12s %8s %9s %12s\n", "method", "status", "elements", "links",
              "time_s", "MB", "floor mean B");
  std::printf("%-13s %-10s %9zu %12zu %8.3f %9.2f %12.5f\n", "hierarchical", to_string(rh.status),
              hierarchical.counts().leaves, hierarchical.counts().links, th,
              double(hierarchical.counts().memory_bytes) / 1e6, bh);
  std::printf("%-13s %-10s %9zu %12zu %8.3f %9.2f %12.5f\n", "classic", to_string(rc.status),
              classic.size(), classic.matrix().size(), tc,
              double(classic.counts().memory_bytes) / 1e6, bc);
  std::printf("floor mean B differs by %.2f %%\n", 100.0 * std::abs(bc - bh) / bh);
  return rh.status == hrad::SolveStatus::converged && rc.status == hrad::SolveStatus::converged
             ? 0
             : 1;
}
