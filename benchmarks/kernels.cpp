// bench_kernels: the per-call cost of the kernels the solvers are made of (Google Benchmark):
// a point-to-polygon form factor, a link's form-factor estimate, a visibility fraction by 16
// shadow rays, one hemicube row (rasterising every element), one gather + push-pull iteration of
// the hierarchical solver on the Cornell box, and one random walk of the Monte Carlo reference.
//
//   bench_kernels [--benchmark_out=FILE --benchmark_out_format=json] [Google Benchmark options]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <vector>

#include <hrad/classic.hpp>
#include <hrad/core.hpp>
#include <hrad/embree.hpp>
#include <hrad/openmesh.hpp>

namespace {

const hrad::Scene& cornell() {
  static const hrad::Scene scene = hrad::cornell_box();
  return scene;
}
const hrad::EmbreeVisibility& cornell_vis() {
  static const hrad::EmbreeVisibility vis(cornell().faces());
  return vis;
}

// Face 0 is the floor; the light is the face that emits.
std::uint32_t light_face() {
  for (std::uint32_t f = 0; f < cornell().faces().size(); ++f)
    if (cornell().material_of(cornell().faces()[f]).emits()) return f;
  return 0;
}

void BM_PointPolygonFormFactor(benchmark::State& state) {
  const hrad::InputFace& light = cornell().faces()[light_face()];
  const glm::dvec3 x(0.3, 0.0, 0.25), n(0, 1, 0);
  for (auto _ : state)
    benchmark::DoNotOptimize(hrad::point_polygon_form_factor<double>(x, n, light.vertices()));
}
BENCHMARK(BM_PointPolygonFormFactor);

void BM_LinkEstimate(benchmark::State& state) {
  const hrad::PatchForest<> forest(cornell().faces(), cornell().materials());
  const hrad::RootIndex r = forest.root_of_face(hrad::FaceIndex(0), false),
                        s = forest.root_of_face(hrad::FaceIndex(light_face()), false);
  const hrad::PointPolygonEstimator est;
  for (auto _ : state)
    benchmark::DoNotOptimize(est(forest.node(forest.root_node(r)), forest.root(r).normal,
                                 forest.node(forest.root_node(s)), forest.root(s).normal));
}
BENCHMARK(BM_LinkEstimate);

void BM_VisibilityFraction(benchmark::State& state) {
  const auto& f = cornell().faces();
  const int samples = int(state.range(0));
  std::uint64_t seed = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(cornell_vis().fraction(f[0], f[light_face()], samples, ++seed));
  state.counters["rays/s"] = benchmark::Counter(double(state.iterations()) * samples,
                                                benchmark::Counter::kIsRate);
}
BENCHMARK(BM_VisibilityFraction)->Arg(16)->Arg(64);

void BM_HemicubeRow(benchmark::State& state) {
  const hrad::ElementMesh<> mesh(cornell().faces(), cornell().materials(), std::size_t(state.range(0)));
  const hrad::Hemicube cube({int(state.range(1)), 1.0});
  std::vector<double> row(mesh.size());
  std::size_t k = 0;
  for (auto _ : state) {
    mesh.form_factors(cube, k, row);
    k = (k + 1) % mesh.size();
    benchmark::DoNotOptimize(row.data());
  }
  state.counters["elements"] = double(mesh.size());
}
BENCHMARK(BM_HemicubeRow)->Args({500, 128})->Args({2000, 128})->Args({2000, 64})
    ->Unit(benchmark::kMillisecond);

// One Jacobi iteration (gather over every link, then push-pull) on the default Cornell hierarchy
// (its link count is the counter; one thread): the solver's own solve-phase time divided by its iterations, as
// manual time (the linking and refinement around it are not counted).
void BM_GatherPushPull(benchmark::State& state) {
  using Solver = hrad::HierarchicalSolver<hrad::DefaultTraits, hrad::BFOracle,
                                          hrad::PointPolygonEstimator, hrad::EmbreeVisibility,
                                          hrad::SerialExecutor>;
  std::size_t links = 0;
  for (auto _ : state) {
    Solver solver(cornell().faces(), cornell().materials(), cornell_vis());
    const hrad::SolveResult r = solver.solve();
    links = solver.counts().links;
    state.SetIterationTime(solver.counts().time_solve / double(std::max(1, r.iterations)));
  }
  state.counters["links"] = double(links);
}
BENCHMARK(BM_GatherPushPull)->UseManualTime()->Iterations(3)->Unit(benchmark::kMicrosecond);

void BM_ReferenceWalk(benchmark::State& state) {
  hrad::PathReferenceOptions o;
  o.paths = 1;
  const hrad::PathReference ref(cornell_vis(), cornell().faces(), cornell().materials(), o);
  std::uint64_t stream = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(ref.radiosity(0, {0.3f, 0.0f, 0.25f}, false, ++stream));
}
BENCHMARK(BM_ReferenceWalk);

}  // namespace

BENCHMARK_MAIN();
