// 04_custom_oracle: a refinement oracle of one's own. This one spends its elements on shadows: a
// link that is partly occluded is refined down to a 20 times finer energy threshold than one in
// full view, so penumbrae come out sharp while evenly lit walls stay coarse.
//
// The contract (hierarchical/oracle.hpp): a callable Refine(const LinkState&, const OracleContext&)
// const, a `min_area` member (relative to the scene's area) and a static `uses_radiosity` (true
// when the decision depends on B, so the solver refines again as B sharpens).
#include <cstdio>

#include <hrad/core.hpp>
#include <hrad/embree.hpp>
#include <hrad/openmesh.hpp>

struct SharpShadowOracle {
  double eps = 1e-4;          // links in full view: share of the emitted power they may carry
  double shadow_eps = 5e-6;   // partly occluded links
  double min_area = 1e-5;
  static constexpr bool uses_radiosity = true;

  hrad::Refine operator()(const hrad::LinkState& l, const hrad::OracleContext& c) const {
    const double power = l.receiver_reflectance * l.source_radiosity * l.transfer();
    const double threshold = l.partially_visible() ? shadow_eps : eps;
    return power > threshold * c.emitted_power ? hrad::split_larger(l) : hrad::Refine::keep;
  }
};

int main() {
  const hrad::Scene scene = hrad::cornell_box();
  const hrad::EmbreeVisibility vis(scene.faces());
  auto solve = [&](auto oracle, const char* name) {
    hrad::HierarchicalSolver<hrad::DefaultTraits, decltype(oracle), hrad::PointPolygonEstimator,
                             hrad::EmbreeVisibility, hrad::TbbExecutor>
        s(scene.faces(), scene.materials(), vis, oracle);
    const hrad::SolveResult r = s.solve();
    std::size_t partial = 0;
    for (const hrad::Link& l : s.links()) partial += l.visibility < 1.0f;
    std::printf("%-18s %s: %5zu leaves, %6zu links, %5.1f%% of them partly occluded\n", name,
                hrad::to_string(r.status), s.counts().leaves, s.counts().links,
                100.0 * double(partial) / double(s.counts().links));
    return r.status == hrad::SolveStatus::converged;
  };
  const bool ok = solve(hrad::BFOracle{}, "BFOracle") && solve(SharpShadowOracle{}, "SharpShadowOracle");
  return ok ? 0 : 1;
}
