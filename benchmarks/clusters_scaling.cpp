// bench_clusters: how the hierarchical solver's cost grows with the input faces, with clusters
// (HierarchicalOptions::clusters) and without them (every pair of root patches linked). Three
// generated series:
//  - hall: a closed 12 m × 10 m × 4 m hall lit by six ceiling panels, with N sets of a table, a
//    chair and a 320-triangle sphere on the table (386 faces a set);
//  - cornell: the Cornell box with each quad cut into k × k cells of two triangles (glTF gives
//    triangles); its error is against the box as 17 faces (B at 32 × 32 points per face,
//    relative RMS), with coplanar merging (the default) and without it;
//  - sphere: a closed icosphere of inward triangles with an emitting cap, whose exact solution is
//    known: every point of a sphere's inside sees every area alike (F = A/(4πR²)), so
//    B_i = E_i + ρ·Ē/(1 − ρ), Ē the area mean of E (flat triangles are a little off a sphere).
// Per run: time per phase, the process's peak memory, the solver's memory, links, links per face,
// the energy balance (escape counted by rays) and the error where there is a reference; then the
// log-log slopes of time and memory against faces. Prints and saves CSV; never asserts.
//
//   bench_clusters [--quick] [--out FILE]
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <hrad/core.hpp>
#include <hrad/embree.hpp>
#include <hrad/openmesh.hpp>
#include <hrad/pipeline/peak_memory.hpp>

#include "bench_options.hpp"

namespace {

using glm::vec3;

struct Geometry {
  std::vector<hrad::InputFace> faces;
  std::vector<hrad::Material> materials;
  std::vector<std::uint32_t> first_piece;  ///< tessellated: the first face cut from base face f
};

// An axis-aligned box [lo, hi] as six outward quads.
void add_box(Geometry& g, vec3 lo, vec3 hi, std::uint32_t m) {
  const vec3 c[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z},
                     {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
  const int q[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};
  for (const auto& f : q) g.faces.push_back(hrad::make_input_face({c[f[0]], c[f[1]], c[f[2]], c[f[3]]}, m));
}

// A unit icosphere subdivided `levels` times (20·4^levels triangles), about `centre` with radius r;
// outward, or inward when `inward`.
std::vector<std::array<vec3, 3>> icosphere(int levels) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<vec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (vec3& p : v) p = glm::normalize(p);
  const int f[20][3] = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                        {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                        {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  std::vector<std::array<vec3, 3>> tris;
  for (const auto& k : f) tris.push_back({v[k[0]], v[k[1]], v[k[2]]});
  for (int l = 0; l < levels; ++l) {
    std::vector<std::array<vec3, 3>> next;
    for (const auto& tr : tris) {
      const vec3 a = glm::normalize(tr[0] + tr[1]), b = glm::normalize(tr[1] + tr[2]),
                 c = glm::normalize(tr[2] + tr[0]);
      next.push_back({tr[0], a, c});
      next.push_back({tr[1], b, a});
      next.push_back({tr[2], c, b});
      next.push_back({a, b, c});
    }
    tris = std::move(next);
  }
  return tris;  // counter-clockwise seen from outside
}

void add_sphere(Geometry& g, vec3 centre, float r, int levels, bool inward, std::uint32_t m) {
  for (const auto& tr : icosphere(levels)) {
    const vec3 a = centre + r * tr[0], b = centre + r * tr[1], c = centre + r * tr[2];
    g.faces.push_back(inward ? hrad::make_input_face({a, c, b}, m) : hrad::make_input_face({a, b, c}, m));
  }
}

Geometry hall(int sets) {
  Geometry g;
  g.materials = {{"wall", vec3(0.6f), vec3(0.0f), false},
                 {"panel", vec3(0.0f), vec3(8.0f / 3.14159265f), false},
                 {"wood", vec3(0.5f, 0.35f, 0.2f), vec3(0.0f), false},
                 {"ball", vec3(0.2f, 0.4f, 0.7f), vec3(0.0f), false}};
  const float w = 12.0f, d = 10.0f, h = 4.0f;
  // The room's six walls, inward.
  const vec3 c[8] = {{0, 0, 0}, {w, 0, 0}, {w, h, 0}, {0, h, 0}, {0, 0, d}, {w, 0, d}, {w, h, d}, {0, h, d}};
  const int q[6][4] = {{0, 1, 2, 3}, {4, 7, 6, 5}, {0, 4, 5, 1}, {3, 2, 6, 7}, {1, 5, 6, 2}, {0, 3, 7, 4}};
  for (const auto& f : q) g.faces.push_back(hrad::make_input_face({c[f[0]], c[f[1]], c[f[2]], c[f[3]]}, 0));
  // Six panels 2 cm below the ceiling, facing down.
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j) {
      const float x = 2.0f + 4.0f * float(i), z = 2.5f + 5.0f * float(j), y = h - 0.02f;
      g.faces.push_back(hrad::make_input_face({{x - 0.6f, y, z - 0.6f}, {x + 0.6f, y, z - 0.6f},
                                               {x + 0.6f, y, z + 0.6f}, {x - 0.6f, y, z + 0.6f}},
                                              1));
    }
  // N sets on a grid filling the floor.
  const int side = int(std::ceil(std::sqrt(double(sets))));
  for (int k = 0; k < sets; ++k) {
    const float cx = (float(k % side) + 0.5f) * w / float(side), cz = (float(k / side) + 0.5f) * d / float(side);
    const float s = std::min(1.0f, 0.8f * w / float(side) / 1.6f);  // sets shrink as they crowd
    const vec3 o(cx - 0.5f * s, 0.0f, cz - 0.5f * s);
    add_box(g, o + s * vec3(0.0f, 0.70f, 0.0f), o + s * vec3(0.8f, 0.75f, 0.8f), 2);  // table top
    for (int l = 0; l < 4; ++l) {
      const vec3 p = o + s * vec3(l % 2 ? 0.72f : 0.03f, 0.0f, l / 2 ? 0.72f : 0.03f);
      add_box(g, p, p + s * vec3(0.05f, 0.70f, 0.05f), 2);
    }
    const vec3 ch = o + s * vec3(0.9f, 0.0f, 0.2f);  // the chair beside it
    add_box(g, ch + s * vec3(0.0f, 0.42f, 0.0f), ch + s * vec3(0.4f, 0.46f, 0.4f), 2);
    add_box(g, ch + s * vec3(0.36f, 0.46f, 0.0f), ch + s * vec3(0.4f, 0.9f, 0.4f), 2);
    for (int l = 0; l < 4; ++l) {
      const vec3 p = ch + s * vec3(l % 2 ? 0.36f : 0.0f, 0.0f, l / 2 ? 0.36f : 0.0f);
      add_box(g, p, p + s * vec3(0.04f, 0.42f, 0.04f), 2);
    }
    add_sphere(g, o + s * vec3(0.4f, 0.87f, 0.4f), 0.12f * s, 2, false, 3);  // 320 triangles
  }
  return g;
}

// Each face of `base` cut into k × k cells (quads bilinearly; the Cornell box's faces are quads),
// each cell two triangles along its (u0, v0)–(u1, v1) diagonal.
Geometry tessellated(const hrad::Scene& base, int k) {
  Geometry g;
  g.materials.assign(base.materials().begin(), base.materials().end());
  for (const hrad::InputFace& f : base.faces()) {
    g.first_piece.push_back(std::uint32_t(g.faces.size()));
    if (f.vertex_count != 4) {
      g.faces.push_back(f);
      continue;
    }
    auto at = [&](float u, float v) {
      return (1 - u) * (1 - v) * f.vertex[0] + u * (1 - v) * f.vertex[1] + u * v * f.vertex[2] +
             (1 - u) * v * f.vertex[3];
    };
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k; ++j) {
        const float u0 = float(i) / k, u1 = float(i + 1) / k, v0 = float(j) / k, v1 = float(j + 1) / k;
        for (const auto& t : {std::array{at(u0, v0), at(u1, v0), at(u1, v1)},
                              std::array{at(u0, v0), at(u1, v1), at(u0, v1)}}) {
          hrad::InputFace q = hrad::make_input_face({t[0], t[1], t[2]}, f.material);
          q.surface = f.surface;
          q.face = f.face;
          g.faces.push_back(q);
        }
      }
  }
  return g;
}

struct Run {
  std::string series;
  std::size_t faces = 0;
  bool clusters = true;
  bool merge = true;
  hrad::Statistics st;
  double seconds = 0.0;
  std::size_t peak = 0;
  double error = std::nan("");
};

template <class Solver>
Run finish(const std::string& series, const Geometry& g, bool clusters, bool merge, Solver& solver,
           const hrad::SolveResult& r, double seconds, const hrad::EmbreeVisibility& vis) {
  Run run{series, g.faces.size(), clusters, merge, hrad::statistics_of(solver, r), seconds,
          hrad::peak_memory_bytes()};
  hrad::EscapeOptions eo;
  eo.rays = 1 << 17;
  const hrad::EscapeEstimate e = hrad::measure_escape(vis, g.faces, g.materials, solver.forest(), eo,
                                                      hrad::TbbExecutor());
  hrad::set_escape(run.st, e.escaped(), e.standard_error, e.rays);
  return run;
}

void print(const Run& r) {
  std::printf("%-8s %8zu %-3s %-3s %7zu %8.2f %6.2f %6.2f %6.2f %9zu %7.1f %7zu %8.0f %8.0f %7.2f %8s\n",
              r.series.c_str(), r.faces, r.clusters ? "on" : "off", r.merge ? "on" : "off",
              r.st.roots, r.seconds, r.st.time_s.link,
              r.st.time_s.refine, r.st.time_s.solve, r.st.links, double(r.st.links) / double(r.faces),
              r.st.leaves, double(r.st.solver_bytes) / 1048576.0, double(r.peak) / 1048576.0,
              100.0 * r.st.energy.balance_error,
              std::isnan(r.error) ? "-" : (std::to_string(100.0 * r.error).substr(0, 6) + "%").c_str());
  std::fflush(stdout);
}

// The least-squares slope of log y against log x.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = double(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double a = std::log(x[i]), b = std::log(y[i]);
    sx += a;
    sy += b;
    sxx += a * a;
    sxy += a * b;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace

int main(int argc, char** argv) {
  const bench::Options options =
      bench::parse_options(argc, argv, HRAD_BENCH_RESULTS_DIR "/clusters_scaling.csv");
  if (!options.ok) return 2;
  const int cores = int(std::thread::hardware_concurrency());
  std::printf("machine: %d hardware threads; BF-oracle at its defaults, Embree, all cores\n", cores);
  std::printf("%-8s %8s %-3s %-3s %7s %8s %6s %6s %6s %9s %7s %7s %8s %8s %7s %8s\n", "series",
              "faces", "cl", "mrg", "roots", "total_s", "link", "refine", "solve", "links", "l/face", "leaves", "solverMB",
              "peakMB", "bal%", "error");
  using clock = std::chrono::steady_clock;
  std::vector<Run> runs;
  auto solve = [&](const std::string& series, const Geometry& g, bool clusters,
                   auto&& error_of, bool merge = true) {
    const hrad::EmbreeVisibility vis(g.faces);
    hrad::HierarchicalOptions ho;
    ho.clusters = clusters;
    ho.merge_coplanar = merge;
    const auto t0 = clock::now();
    hrad::EmbreeHierarchicalSolver<> solver(g.faces, g.materials, vis, {}, ho, {}, hrad::TbbExecutor());
    const hrad::SolveResult r = solver.solve();
    const double seconds = std::chrono::duration<double>(clock::now() - t0).count();
    Run run = finish(series, g, clusters, merge, solver, r, seconds, vis);
    run.error = error_of(solver);
    print(run);
    runs.push_back(run);
  };
  auto no_error = [](const auto&) { return std::nan(""); };

  // The hall.
  const std::vector<int> sets = options.quick ? std::vector<int>{1, 4, 16, 64}
                                              : std::vector<int>{1, 4, 16, 64, 256};
  for (int n : sets) {
    const Geometry g = hall(n);
    solve("hall", g, true, no_error);
    if (g.faces.size() <= 6200) solve("hall", g, false, no_error);
  }

  // The closed sphere with an emitting cap, against its exact solution.
  for (int levels : options.quick ? std::vector<int>{3, 4} : std::vector<int>{3, 4, 5}) {
    Geometry g;
    g.materials = {{"white", vec3(0.5f), vec3(0.0f), false}, {"cap", vec3(0.5f), vec3(1.0f / 3.14159265f), false}};
    add_sphere(g, vec3(0.0f), 1.0f, levels, true, 0);
    double emitted = 0.0, area = 0.0;
    for (hrad::InputFace& f : g.faces) {
      const vec3 c = (f.vertex[0] + f.vertex[1] + f.vertex[2]) / 3.0f;
      if (c.y > 0.8f) f.material = 1;
      area += f.area;
      emitted += f.material == 1 ? f.area : 0.0;
    }
    const double h = 0.5 * (emitted / area) / (1.0 - 0.5);  // ρ·Ē/(1 − ρ)... per unit E
    auto error_of = [&](const auto& solver) {
      double se = 0.0, sb = 0.0;
      solver.forest().for_each_leaf([&](std::uint32_t i) {
        const auto& root = solver.forest().root_of(i);
        const double want = double(root.emission.r) + h;
        const double a = solver.forest().node(i).area, b = solver.forest().radiosity()[i].r;
        se += a * (b - want) * (b - want);
        sb += a * want * want;
      });
      return std::sqrt(se / sb);
    };
    solve("sphere", g, true, error_of);
    if (g.faces.size() <= 6200) solve("sphere", g, false, error_of);
  }

  // The Cornell box cut into k × k cells of two triangles per face, against the box as 17 faces
  // solved with the same options (its time printed: the tessellated box should take at most
  // twice it).
  const hrad::Scene box = hrad::cornell_box();
  const hrad::EmbreeVisibility box_vis(box.faces());
  const auto r0 = clock::now();
  hrad::EmbreeHierarchicalSolver<> reference(box.faces(), box.materials(), box_vis, {}, {}, {},
                                             hrad::TbbExecutor());
  reference.solve();
  std::printf("cornell as %zu faces (the reference): %.2f s, %zu links\n", box.faces().size(),
              std::chrono::duration<double>(clock::now() - r0).count(), reference.counts().links);
  for (int k : options.quick ? std::vector<int>{1, 4, 16} : std::vector<int>{1, 2, 4, 8, 16, 32}) {
    const Geometry g = tessellated(box, k);
    auto error_of = [&](const auto& solver) {
      double se = 0.0, sb = 0.0;
      for (std::uint32_t f = 0; f < box.faces().size(); ++f) {
        const hrad::InputFace& face = box.faces()[f];
        if (box.materials()[face.material].emission() != vec3(0.0f)) continue;  // emitters masked
        if (face.vertex_count != 4) continue;
        for (int i = 0; i < 32; ++i)
          for (int j = 0; j < 32; ++j) {
            const float u = (float(i) + 0.5f) / 32.0f, v = (float(j) + 0.5f) / 32.0f;
            const vec3 p = (1 - u) * (1 - v) * face.vertex[0] + u * (1 - v) * face.vertex[1] +
                           u * v * face.vertex[2] + (1 - u) * v * face.vertex[3];
            const glm::vec3 want = reference.forest().radiosity_at(
                reference.forest().root_of_face(hrad::FaceIndex(f), false), p);
            const int ci = std::min(k - 1, int(u * float(k))), cj = std::min(k - 1, int(v * float(k)));
            // The cell's first triangle holds the points below its diagonal (u over v).
            const bool lower = u * float(k) - float(ci) >= v * float(k) - float(cj);
            const std::uint32_t tf = g.first_piece[f] + std::uint32_t(2 * (ci * k + cj) + (lower ? 0 : 1));
            const glm::vec3 got = solver.forest().radiosity_at(
                solver.forest().root_of_face(hrad::FaceIndex(tf), false), p);
            se += glm::dot(got - want, got - want);
            sb += glm::dot(want, want);
          }
      }
      return std::sqrt(se / sb);
    };
    solve("cornell", g, true, error_of);
    solve("cornell", g, true, error_of, false);
    if (k <= 8) solve("cornell", g, false, error_of, false);
  }

  // Slopes of the hall's time and memory against faces, with clusters.
  std::vector<double> x, t, m;
  for (const Run& r : runs)
    if (r.series == "hall" && r.clusters) {
      x.push_back(double(r.faces));
      t.push_back(r.seconds);
      m.push_back(double(r.st.solver_bytes));
    }
  if (x.size() >= 2)
    std::printf("hall, clusters on: log-log slope of time %.2f, of solver memory %.2f (faces %.0f to %.0f)\n",
                slope(x, t), slope(x, m), x.front(), x.back());

  std::filesystem::create_directories(std::filesystem::path(options.out).parent_path());
  std::ofstream csv(options.out);
  csv << "series,faces,clusters,merge,roots,total_s,link_s,refine_s,solve_s,links,links_per_face,leaves,"
         "cluster_links,solver_bytes,peak_bytes,balance_error,error\n";
  for (const Run& r : runs)
    csv << r.series << ',' << r.faces << ',' << (r.clusters ? 1 : 0) << ',' << (r.merge ? 1 : 0)
        << ',' << r.st.roots << ',' << r.seconds << ','
        << r.st.time_s.link << ',' << r.st.time_s.refine << ',' << r.st.time_s.solve << ','
        << r.st.links << ',' << double(r.st.links) / double(r.faces) << ',' << r.st.leaves << ','
        << r.st.cluster_links << ',' << r.st.solver_bytes << ',' << r.peak << ','
        << r.st.energy.balance_error << ',' << (std::isnan(r.error) ? std::string() : std::to_string(r.error))
        << '\n';
  std::printf("saved %s\n", options.out.c_str());
  return 0;
}
