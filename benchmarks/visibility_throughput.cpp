// bench_visibility: how many point-to-point visibility queries per second hrad::EmbreeVisibility answers
// on the Cornell box, single-threaded and on all cores, against a bare loop of rtcOccluded1 over
// the very same rays, and what EmbreeVisibility::fraction costs per pair of faces at 16 and 64 samples.
//
//   bench_visibility [--rays N] [--out FILE]
//     --rays N   point pairs to trace (default 2,000,000)
//     --out FILE the CSV written (default: results/visibility_throughput.csv beside the program's
//                build directory, HRAD_BENCH_RESULTS_DIR)
//
// The pairs are uniform by area over all of the box's surfaces (seeded, so every run traces the
// same rays). The bare loop builds each RTCRay by hand with the offsets EmbreeVisibility uses
// (org p, dir q − p, t in [ε/|q−p|, 1 − ε/|q−p|]) and a plain intersection context, so the ratio of
// the two is what the wrapper costs: its endpoint-plane filter, its symmetric ordering of p and q,
// the call. Each figure is the best of three runs, which keeps a concurrent build's noise out of
// it.
// Prints and saves; asserts nothing (benchmarks never do).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "hrad/core/random.hpp"
#include "hrad/embree.hpp"
#include "hrad/openmesh/cornell_box.hpp"

#ifndef HRAD_BENCH_RESULTS_DIR
#define HRAD_BENCH_RESULTS_DIR "benchmarks/results"
#endif

namespace {

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      std::string m = colon == std::string::npos ? line : line.substr(colon + 1);
      m.erase(0, m.find_first_not_of(" \t"));
      return m;
    }
  return "unknown";
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a.empty() ? "unknown" : a + " " + b + " " + c;
}

/// Seconds of the fastest of `repeats` runs of `f`.
double best_of(int repeats, const std::function<void()>& f) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    const auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double>(t1 - t0).count());
  }
  return best;
}

struct Row {
  std::string name;
  int threads;
  std::uint64_t queries, rays;
  double seconds;
  double overhead;  // seconds / seconds of the bare loop on as many threads; 0 when not compared
};

}  // namespace

int main(int argc, char** argv) {
  std::uint64_t n_rays = 2000000;
  std::string out_path = std::string(HRAD_BENCH_RESULTS_DIR) + "/visibility_throughput.csv";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--rays" && i + 1 < argc) {
      n_rays = std::strtoull(argv[++i], nullptr, 10);
    } else if (a == "--out" && i + 1 < argc) {
      out_path = argv[++i];
    } else {
      std::cerr << "usage: " << argv[0] << " [--rays N] [--out FILE]\n";
      return 2;
    }
  }
  if (n_rays == 0) {
    std::cerr << "bench_visibility: --rays must be positive\n";
    return 2;
  }

  const int threads = tbb::this_task_arena::max_concurrency();
  std::cout << "bench_visibility: " << n_rays << " point pairs on the Cornell box\n"
            << "machine: " << cpu_model() << ", nproc " << std::thread::hardware_concurrency()
            << ", TBB threads " << threads << ", load average " << load_average()
            << " (another process may share the cores)\n"
            << "Embree " << RTC_VERSION_STRING << "\n";
#ifndef __OPTIMIZE__
  std::cout << "warning: built without optimisation; the figures mean little\n";
#endif

  const hrad::Scene scene = hrad::cornell_box();
  const auto faces = scene.faces();
  const auto t_build0 = std::chrono::steady_clock::now();
  const hrad::EmbreeVisibility vis(faces);
  const double build_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_build0).count();
  std::cout << "scene: " << faces.size() << " faces, " << vis.triangle_count()
            << " triangles, BVH built in " << build_s * 1e3 << " ms, ray offset "
            << vis.ray_offset() << " m (" << vis.ray_offset() / vis.bounds().diagonal()
            << " of the size)\n";

  // Point pairs uniform by area: a face from the area CDF, a uniform point on it.
  std::vector<double> cdf;
  double total = 0.0;
  for (const hrad::InputFace& f : faces) cdf.push_back(total += f.area);
  std::vector<hrad::RegionSampler> samplers;
  for (const hrad::InputFace& f : faces) samplers.emplace_back(f.vertices());
  hrad::Pcg32 rng(20240601);
  auto random_point = [&] {
    const double u = rng.uniform_float() * total;
    const auto f = std::size_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
    return samplers[std::min(f, faces.size() - 1)].map({rng.uniform_float(), rng.uniform_float()});
  };
  std::vector<glm::vec3> ps(n_rays), qs(n_rays);
  for (std::uint64_t i = 0; i < n_rays; ++i) {
    glm::vec3 p = random_point(), q = random_point();
    // EmbreeVisibility orders each pair this way for symmetry; doing it here too gives the bare loop
    // the very same rays.
    if (std::tie(q.x, q.y, q.z) < std::tie(p.x, p.y, p.z)) std::swap(p, q);
    ps[i] = p;
    qs[i] = q;
  }

  // The queries. Each returns the number of visible pairs in [begin, end).
  auto wrapper = [&](std::uint64_t b, std::uint64_t e) {
    std::uint64_t v = 0;
    for (std::uint64_t i = b; i < e; ++i) v += vis.visible(ps[i], qs[i]);
    return v;
  };
  const RTCScene rtc_scene = vis.embree_scene();
  const float eps = vis.ray_offset();
  auto bare = [&](std::uint64_t b, std::uint64_t e) {
    std::uint64_t v = 0;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (std::uint64_t i = b; i < e; ++i) {
      const glm::vec3 p = ps[i], d = qs[i] - ps[i];
      const float len = glm::length(d);
      if (!(len > 2.0f * eps)) {
        ++v;
        continue;
      }
      RTCRay ray;
      ray.org_x = p.x;
      ray.org_y = p.y;
      ray.org_z = p.z;
      ray.tnear = eps / len;
      ray.dir_x = d.x;
      ray.dir_y = d.y;
      ray.dir_z = d.z;
      ray.time = 0.0f;
      ray.tfar = 1.0f - eps / len;
      ray.mask = 0xffffffffu;
      ray.id = 0;
      ray.flags = 0;
      rtcOccluded1(rtc_scene, &ctx, &ray);
      v += ray.tfar >= 0.0f;
    }
    return v;
  };
  auto parallel = [&](const std::function<std::uint64_t(std::uint64_t, std::uint64_t)>& f) {
    std::atomic<std::uint64_t> v{0};
    tbb::parallel_for(tbb::blocked_range<std::uint64_t>(0, n_rays, 4096),
                      [&](const tbb::blocked_range<std::uint64_t>& r) {
                        v += f(r.begin(), r.end());
                      });
    return v.load();
  };

  std::uint64_t vis_a = 0, vis_b = 0, vis_c = 0, vis_d = 0;
  const double ta = best_of(3, [&] { vis_a = wrapper(0, n_rays); });
  const double tb = best_of(3, [&] { vis_b = parallel(wrapper); });
  const double tc = best_of(3, [&] { vis_c = bare(0, n_rays); });
  const double td = best_of(3, [&] { vis_d = parallel(bare); });
  // Where the two disagree, the endpoint-plane filter rejected a hit on a plane through an end of
  // the segment (a self-hit of the bare ray).
  std::uint64_t differ = 0;
  for (std::uint64_t i = 0; i < n_rays; ++i) differ += wrapper(i, i + 1) != bare(i, i + 1);

  std::vector<Row> rows = {
      {"(a) EmbreeVisibility::visible", 1, n_rays, n_rays, ta, ta / tc},
      {"(b) EmbreeVisibility::visible, parallel_for", threads, n_rays, n_rays, tb, tb / td},
      {"(c) bare rtcOccluded1", 1, n_rays, n_rays, tc, 0.0},
      {"(d) bare rtcOccluded1, parallel_for", threads, n_rays, n_rays, td, 0.0},
  };

  // fraction() per pair of faces: every ordered pair of distinct faces, over and over with new
  // seeds, until about n_rays / 4 rays per sample count.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> face_pairs;
  for (std::uint32_t i = 0; i < faces.size(); ++i)
    for (std::uint32_t j = 0; j < faces.size(); ++j)
      if (i != j) face_pairs.push_back({i, j});
  for (int samples : {16, 64}) {
    const std::uint64_t calls = std::max<std::uint64_t>(face_pairs.size(), n_rays / 4 / samples);
    std::atomic<std::uint64_t> rays{0};
    auto run = [&](std::uint64_t b, std::uint64_t e) {
      std::uint64_t r = 0;
      for (std::uint64_t k = b; k < e; ++k) {
        const auto [i, j] = face_pairs[k % face_pairs.size()];
        r += vis.fraction(faces[i], faces[j], samples, hrad::pair_seed(i, j, k / face_pairs.size()))
                 .shadow_rays;
      }
      return r;
    };
    const double t1 = best_of(3, [&] { rays = run(0, calls); });
    const std::uint64_t r1 = rays.load();
    const double tn = best_of(3, [&] {
      rays = 0;
      tbb::parallel_for(tbb::blocked_range<std::uint64_t>(0, calls, 64),
                        [&](const tbb::blocked_range<std::uint64_t>& r) {
                          rays += run(r.begin(), r.end());
                        });
    });
    const std::string name = "(e) EmbreeVisibility::fraction, " + std::to_string(samples) + " samples";
    rows.push_back({name, 1, calls, r1, t1, 0.0});
    rows.push_back({name + ", parallel_for", threads, calls, rays.load(), tn, 0.0});
  }

  std::printf("\n%-52s %7s %10s %10s %9s %12s %12s %9s\n", "case", "threads", "queries", "rays",
              "time_s", "queries/s", "rays/s", "time/bare");
  for (const Row& r : rows) {
    std::printf("%-52s %7d %10llu %10llu %9.4f %12.4g %12.4g", r.name.c_str(), r.threads,
                (unsigned long long)r.queries, (unsigned long long)r.rays, r.seconds,
                r.queries / r.seconds, r.rays / r.seconds);
    if (r.overhead > 0.0)
      std::printf(" %9.3f\n", r.overhead);
    else
      std::printf(" %9s\n", "-");
  }
  for (const Row& r : rows)
    if (r.name.rfind("(e)", 0) == 0)
      std::printf("%s on %d thread%s: %.3f us per pair\n", r.name.c_str(), r.threads,
                  r.threads == 1 ? "" : "s", 1e6 * r.seconds / double(r.queries));
  std::printf("visible pairs: wrapper %llu / %llu (parallel %llu), bare %llu (parallel %llu); the "
              "two differ on %llu pairs (hits the endpoint-plane filter rejects)\n",
              (unsigned long long)vis_a, (unsigned long long)n_rays, (unsigned long long)vis_b,
              (unsigned long long)vis_c, (unsigned long long)vis_d, (unsigned long long)differ);
  std::printf("parallel speed-up: wrapper %.2fx, bare %.2fx on %d threads\n", ta / tb, tc / td,
              threads);

  const std::filesystem::path out(out_path);
  std::error_code ec;
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path(), ec);
  std::ofstream csv(out);
  if (!csv) {
    std::cerr << "bench_visibility: cannot write " << out_path << "\n";
    return 1;
  }
  csv << "case,threads,queries,rays,seconds,queries_per_s,rays_per_s,time_vs_bare,cpu,nproc\n";
  for (const Row& r : rows)
    csv << '"' << r.name << "\"," << r.threads << ',' << r.queries << ',' << r.rays << ','
        << r.seconds << ',' << r.queries / r.seconds << ',' << r.rays / r.seconds << ','
        << (r.overhead > 0.0 ? std::to_string(r.overhead) : std::string()) << ",\"" << cpu_model()
        << "\"," << std::thread::hardware_concurrency() << '\n';
  std::cout << "wrote " << out_path << "\n";
  return 0;
}
