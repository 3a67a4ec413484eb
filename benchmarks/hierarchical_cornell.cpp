// bench_hierarchical: the hierarchical solver on the built-in Cornell box. Prints, and saves as
// CSV, for the default settings on 1 thread and on all cores, and for a sweep of the BF-oracle's
// eps down to a fine solution: time per phase, elements, leaves, links, bytes per link and in all,
// shadow rays and rays per second during refinement, and the energy balance with the escaping light
// counted by rays. Never asserts; the numbers go in the notes.
//
//   bench_hierarchical [--quick] [--out FILE]
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <hrad/core.hpp>
#include <hrad/embree.hpp>
#include <hrad/openmesh.hpp>
#include <hrad/pipeline/peak_memory.hpp>

#include "bench_options.hpp"

namespace {

struct Row {
  std::string label;
  int threads = 0;
  double eps = 0.0;
  hrad::Statistics stats;
};

Row run(const hrad::Scene& scene, const hrad::EmbreeVisibility& vis, double eps, int threads,
        const std::string& label) {
  hrad::BFOracle oracle;
  oracle.eps = eps;
  hrad::EmbreeHierarchicalSolver<> solver(scene.faces(), scene.materials(), vis, oracle, {}, {},
                                          hrad::TbbExecutor(threads));
  const hrad::SolveResult r = solver.solve();
  Row row{label, threads, eps, hrad::statistics_of(solver, r)};
  // The energy balance, its escape counted by rays apart from the solution (not timed).
  const hrad::EscapeEstimate e = hrad::measure_escape(vis, scene.faces(), scene.materials(),
                                                      solver.forest(), {}, hrad::TbbExecutor());
  hrad::set_escape(row.stats, e.escaped(), e.standard_error, e.rays);
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  const bench::Options options = bench::parse_options(argc, argv, HRAD_BENCH_RESULTS_DIR "/hierarchical_cornell.csv");
  if (!options.ok) return 2;
  const bool quick = options.quick;
  const std::string& out = options.out;
  const int cores = int(std::thread::hardware_concurrency());
  std::printf("machine: %d hardware threads; Cornell box, BF-oracle, point-to-polygon, Embree\n", cores);

  const hrad::Scene scene = hrad::cornell_box();
  const hrad::EmbreeVisibility vis(scene.faces());
  run(scene, vis, 2e-5, cores, "warm-up");  // first touches: TBB's threads, page faults

  std::vector<Row> rows;
  const double default_eps = hrad::BFOracle{}.eps;
  rows.push_back(run(scene, vis, default_eps, 1, "default, 1 thread"));
  rows.push_back(run(scene, vis, default_eps, cores, "default, all cores"));
  std::vector<double> sweep = {1e-4, 3e-5, 1e-5, 3e-6};
  if (!quick) sweep.insert(sweep.end(), {1e-6, 5e-7});
  for (double eps : sweep) rows.push_back(run(scene, vis, eps, cores, "sweep"));

  std::printf("\n%-20s %4s %8s %8s %8s %8s %8s %9s %9s %7s %9s %10s %10s %5s %9s %8s\n", "case",
              "thr", "eps", "link_s", "refine_s", "solve_s", "total_s", "elements", "leaves",
              "links_k", "MB", "rays_M", "Mrays/s", "iter", "balance", "+-");
  for (const Row& r : rows) {
    const hrad::Statistics& s = r.stats;
    const double rays_per_s = double(s.shadow_rays) / 1e6 / (s.time_s.link + s.time_s.refine);
    std::printf(
        "%-20s %4d %8.1e %8.4f %8.4f %8.4f %8.4f %9zu %9zu %7.1f %9.2f %10.2f %10.2f %5d %9.2e "
        "%8.1e\n",
        r.label.c_str(), r.threads, r.eps, s.time_s.link, s.time_s.refine, s.time_s.solve,
        s.time_s.total, s.elements, s.leaves, double(s.links) / 1e3, double(s.solver_bytes) / 1e6,
        double(s.shadow_rays) / 1e6, rays_per_s, s.iterations, s.energy.balance_error,
        s.energy.balance_standard_error);
  }
  std::printf("bytes per link: %zu; shadow rays per second above are over linking and refinement\n",
              sizeof(hrad::Link));
  std::printf("process peak resident memory: %.1f MB\n", double(hrad::peak_memory_bytes()) / 1e6);

  std::filesystem::create_directories(std::filesystem::path(out).parent_path());
  std::ofstream csv(out);
  csv << "case,threads,eps,link_s,refine_s,solve_s,total_s,elements,leaves,links,bytes,shadow_rays,"
         "iterations,rounds,status,balance_error,balance_standard_error\n";
  for (const Row& r : rows) {
    const hrad::Statistics& s = r.stats;
    csv << r.label << ',' << r.threads << ',' << r.eps << ',' << s.time_s.link << ','
        << s.time_s.refine << ',' << s.time_s.solve << ',' << s.time_s.total << ',' << s.elements
        << ',' << s.leaves << ',' << s.links << ',' << s.solver_bytes << ',' << s.shadow_rays << ','
        << s.iterations << ',' << s.rounds << ',' << s.status << ',' << s.energy.balance_error
        << ',' << s.energy.balance_standard_error << '\n';
  }
  std::printf("wrote %s\n", out.c_str());
  return 0;
}
