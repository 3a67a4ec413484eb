// 03_solve_cornell: hierarchical radiosity through the API, in a few dozen lines. Loads the
// built-in Cornell box, builds Embree visibility over it, solves with the default BF-oracle on all
// cores, and prints the radiosity at a few points and the energy balance, with the escaping light
// counted by rays (what the solution itself cannot tell).
#include <cstdio>

#include <hrad/core.hpp>
#include <hrad/embree.hpp>
#include <hrad/openmesh.hpp>

int main() {
  const hrad::Scene scene = hrad::cornell_box();
  const hrad::EmbreeVisibility visibility(scene.faces());

  // Policies: RGB colour, the energy-weighted oracle, the exact point-to-polygon factor, Embree
  // visibility, TBB threads. Each has a default; these are spelled out to show where they go.
  using Solver = hrad::HierarchicalSolver<hrad::DefaultTraits, hrad::BFOracle,
                                          hrad::PointPolygonEstimator, hrad::EmbreeVisibility,
                                          hrad::TbbExecutor>;
  hrad::BFOracle oracle;  // eps 1e-5 of the emitted power per link, min area 1e-5 of the scene's
  Solver solver(scene.faces(), scene.materials(), visibility, oracle);
  const hrad::SolveResult result = solver.solve();
  std::printf("%s after %d iterations, %zu leaves, %zu links\n", hrad::to_string(result.status),
              result.iterations, solver.counts().leaves, solver.counts().links);

  // B at points of faces: face 0 is the floor, 2 the back wall (SceneBuilder order).
  const struct { const char* what; hrad::FaceIndex face; glm::vec3 p; } probes[] = {
      {"floor, front middle", hrad::FaceIndex(0), {0.278f, 0.0f, 0.1f}},
      {"back wall, middle", hrad::FaceIndex(2), {0.278f, 0.274f, 0.5592f}},
      {"floor under the tall block", hrad::FaceIndex(0), {0.37f, 0.0f, 0.35f}}};
  const auto& forest = solver.forest();
  for (const auto& q : probes) {
    // A face has a root patch per side; the floor is one-sided, so its front.
    const glm::vec3 b = forest.radiosity_at(forest.root_of_face(q.face, false), q.p);
    std::printf("  B at the %-26s (%.4f, %.4f, %.4f) W/m²\n", q.what, b.x, b.y, b.z);
  }
  const auto e = solver.energy();
  const hrad::EscapeEstimate escape = hrad::measure_escape(
      visibility, scene.faces(), scene.materials(), forest, {}, hrad::TbbExecutor());
  std::printf("red channel: emitted %.4f W, absorbed %.4f W, escaped through the open front "
              "%.4f W (+- %.4f); unaccounted for %.2f %%\n",
              e.emitted.x, e.absorbed.x, escape.escaped().x, escape.standard_error.x,
              100.0 * (e.emitted.x - e.absorbed.x - escape.escaped().x) / e.emitted.x);
  return result.status == hrad::SolveStatus::converged ? 0 : 1;
}
