// bench_classic: classic against hierarchical radiosity on the built-in Cornell box, as issue 4
// asks: time and memory of full-matrix gathering against N (hemicube form factors and solve
// apart; hemicube and hemisphere-ray factors), progressive refinement to its tolerance, and the hierarchical solver at comparable
// leaf counts; the time a lighting change costs each (the form factors, or the links, are kept);
// and the fitted log-log slopes of time against element count. Prints and writes CSV; never
// asserts.
//
//   bench_classic [--quick] [--out FILE]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <hrad/core.hpp>
#include <hrad/embree.hpp>
#include <hrad/openmesh.hpp>

#include "bench_options.hpp"

namespace {

using clock_type = std::chrono::steady_clock;
double since(clock_type::time_point t) {
  return std::chrono::duration<double>(clock_type::now() - t).count();
}

struct Row {
  std::string method;
  double parameter = 0.0;  // target N, or eps
  std::size_t elements = 0, links = 0;
  double setup_s = 0.0;    // form factors (classic), link + refine (hierarchical)
  double solve_s = 0.0;
  double relight_s = 0.0;  // solving again after a lighting change
  std::size_t bytes = 0;
  int iterations = 0;
  double absorbed = 0.0;   // W, red channel
};

std::vector<hrad::Material> doubled(const hrad::Scene& scene) {
  std::vector<hrad::Material> m(scene.materials().begin(), scene.materials().end());
  for (hrad::Material& x : m) x.emitted_radiance *= 2.0f;
  return m;
}

// Least-squares slope of log y against log x.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = double(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double a = std::log(x[k]), b = std::log(y[k]);
    sx += a, sy += b, sxx += a * a, sxy += a * b;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace

int main(int argc, char** argv) {
  const bench::Options options = bench::parse_options(argc, argv, HRAD_BENCH_RESULTS_DIR "/classic_cornell.csv");
  if (!options.ok) return 2;
  const bool quick = options.quick;
  const std::string& out = options.out;
  const hrad::Scene scene = hrad::cornell_box();
  const hrad::EmbreeVisibility vis(scene.faces());
  const std::vector<hrad::Material> relit = doubled(scene);
  std::vector<Row> rows;

  std::vector<std::size_t> ns = {250, 500, 1000, 2000, 4000};
  if (!quick) ns.push_back(8000);
  const hrad::HemisphereFactors rays(vis, scene.faces(), 1024);
  for (const bool hemisphere : {false, true})
  for (const std::size_t n : ns) {
    hrad::GatheringOptions o;
    o.elements = n;
    o.hemicube.resolution = 128;
    hrad::GatheringSolver<hrad::DefaultTraits, hrad::TbbExecutor> s(scene.faces(),
                                                                    scene.materials(), o);
    if (hemisphere) s.set_form_factor_rows(rays);
    const hrad::SolveResult r = s.solve();
    Row row{hemisphere ? "classic-rays" : "classic", double(n), s.size(), s.matrix().size(), s.counts().time_form_factors,
            s.counts().time_solve, 0.0, s.counts().memory_bytes, r.iterations,
            s.energy().absorbed.x};
    const double before = s.counts().time_solve;
    s.set_emission(relit);
    s.solve();
    row.relight_s = s.counts().time_solve - before;
    rows.push_back(row);
    std::fprintf(stderr, "classic N %zu done\n", s.size());
  }
  for (const std::size_t n : {250u, 500u, 1000u}) {
    if (quick && n > 500) break;
    hrad::ProgressiveOptions o;
    o.elements = n;
    o.hemicube.resolution = 128;
    o.tolerance = 1e-3;
    hrad::ProgressiveSolver<> s(scene.faces(), scene.materials(), o);
    const hrad::SolveResult r = s.solve();
    rows.push_back({"progressive", double(n), s.size(), 0, s.counts().time_form_factors,
                    s.counts().time_solve, 0.0, s.counts().memory_bytes, r.iterations,
                    s.energy().absorbed.x});
  }
  std::vector<double> eps = {1e-4, 3e-5, 1e-5, 3e-6, 1e-6};
  if (!quick) eps.push_back(3e-7);
  for (const double e : eps) {
    hrad::BFOracle oracle;
    oracle.eps = e;
    hrad::HierarchicalSolver<hrad::DefaultTraits, hrad::BFOracle, hrad::PointPolygonEstimator,
                             hrad::EmbreeVisibility, hrad::TbbExecutor>
        s(scene.faces(), scene.materials(), vis, oracle);
    const hrad::SolveResult r = s.solve();
    const auto& c = s.counts();
    Row row{"hierarchical", e, c.leaves, c.links, c.time_link + c.time_refine, c.time_solve, 0.0,
            c.memory_bytes, r.iterations, s.energy().absorbed.x};
    const auto t = clock_type::now();
    s.set_emission(relit);
    s.solve();  // refines again where the new light asks for it (none: only scaled)
    row.relight_s = since(t);
    rows.push_back(row);
  }

  std::printf("Cornell box, 2 threads (progressive: 1); classic and progressive with a 128 "
              "hemicube, classic-rays with 1024 hemisphere rays per element\n\n%-13s %9s %9s %11s %10s %9s %10s %10s %6s %10s\n",
              "method", "N|eps", "elements", "links|F", "setup_s", "solve_s", "relight_s", "MB",
              "iter", "absorbed_W");
  for (const Row& r : rows)
    std::printf("%-13s %9.3g %9zu %11zu %10.4f %9.4f %10.4f %10.2f %6d %10.5f\n",
                r.method.c_str(), r.parameter, r.elements, r.links, r.setup_s, r.solve_s,
                r.relight_s, double(r.bytes) / 1e6, r.iterations, r.absorbed);
  auto fit = [&](const std::string& method, auto value) {
    std::vector<double> x, y;
    for (const Row& r : rows)
      if (r.method == method) {
        x.push_back(double(r.elements));
        y.push_back(value(r));
      }
    return slope(x, y);
  };
  std::printf("\nlog-log slopes against elements: classic form factors %.2f, classic memory %.2f, "
              "classic stored factors %.2f; classic-rays form factors %.2f; hierarchical setup "
              "%.2f, links %.2f\n",
              fit("classic", [](const Row& r) { return r.setup_s; }),
              fit("classic", [](const Row& r) { return double(r.bytes); }),
              fit("classic", [](const Row& r) { return double(r.links); }),
              fit("classic-rays", [](const Row& r) { return r.setup_s; }),
              fit("hierarchical", [](const Row& r) { return r.setup_s; }),
              fit("hierarchical", [](const Row& r) { return double(r.links); }));

  std::filesystem::create_directories(std::filesystem::path(out).parent_path());
  std::ofstream csv(out);
  csv << "method,parameter,elements,links,setup_s,solve_s,relight_s,bytes,iterations,absorbed_w\n";
  for (const Row& r : rows)
    csv << r.method << ',' << r.parameter << ',' << r.elements << ',' << r.links << ','
        << r.setup_s << ',' << r.solve_s << ',' << r.relight_s << ',' << r.bytes << ','
        << r.iterations << ',' << r.absorbed << '\n';
  std::printf("wrote %s\n", out.c_str());
  return 0;
}
