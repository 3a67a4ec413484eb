// bench_dynamic: dynamic radiosity (HierarchicalSolver::set_transform) against full solves of the
// moved scenes. Per frame: the update's time (set_transform, then solve) against a full solve of
// the same scene (a new BVH, a new solver), the links traced again, made again and kept, and the
// picture's difference from the full solve's (luminance in 2 × 2 blocks of pixels, emitters and
// their neighbours masked, relative RMS, as bench_tradeoff measures error; both pictures the
// smooth display from the same camera rays). Then drift: the same surface moved back and forth
// for many frames, against a full solve where it ends and against frame 0 (it ends where it began).
// And the floor of such comparisons: two full solves of a scene whose surface is 10 µm apart,
// which differ by the hierarchies' paths alone.
//
// Scenes (tests/support/scenes.hpp):
//   cornell       the tall block, 1 cm a frame towards the back wall;
//   cornell_cube  the Cornell box with a 10 cm cube on the open floor, 1 cm a frame;
//   room          the furnished room with a 45 cm stool pushed 5 cm a frame;
//   door          two rooms, the lamp in one, the camera in the other: the door between them
//                 opening 5 degrees a frame, from 20.
// Usage: bench_dynamic [SCENE...] [--frames N] [--drift N] [--eps E] [--width W]
//                      [--motion-rounds R] [--judge-all] [--no-coarsening]
// (--judge-all: after each move every link is judged again, as after a lighting change, for
// max_rounds rounds: what restricting the refinement to the touched receivers saves and costs.)
// Writes results/dynamic.csv (a row per frame) and results/dynamic.md (the summary).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <hrad/embree.hpp>
#include <hrad/hierarchical.hpp>
#include <hrad/openmesh.hpp>
#include <hrad/reconstruction.hpp>

#include "../tests/support/scenes.hpp"

namespace {

namespace fs = std::filesystem;
using clock_type = std::chrono::steady_clock;
double seconds_since(clock_type::time_point t) {
  return std::chrono::duration<double>(clock_type::now() - t).count();
}
using Solver = hrad::HierarchicalSolver<hrad::DefaultTraits, hrad::BFOracle,
                                        hrad::PointPolygonEstimator, hrad::EmbreeVisibility,
                                        hrad::TbbExecutor>;

struct Case {
  std::string name;
  hrad::Scene scene;
  std::string surface;
  std::function<glm::mat4(int)> at;  // the surface's transform at frame k
  std::function<glm::mat4(int)> drift;  // back and forth: at frame k
};

glm::mat4 shift(glm::vec3 d) { return glm::translate(glm::mat4(1.0f), d); }
// A triangle wave of `steps` steps each way: 0, 1, …, steps, steps − 1, …, 0, 1, …
float wave(int k, int steps) {
  const int m = k % (2 * steps);
  return float(m <= steps ? m : 2 * steps - m);
}

std::vector<Case> cases() {
  std::vector<Case> c;
  c.push_back({"cornell", hrad::cornell_box(), "tall_block",
               [](int k) { return shift({0.0f, 0.0f, 0.01f * float(k)}); },
               [](int k) { return shift({0.0f, 0.0f, 0.01f * wave(k, 5)}); }});
  c.push_back({"cornell_cube",
               bench::cornell_with_box("cube", {0.32f, 0.0f, 0.04f}, {0.42f, 0.1f, 0.14f}), "cube",
               [](int k) { return shift({0.01f * float(k), 0.0f, 0.0f}); },
               [](int k) { return shift({0.01f * wave(k, 10), 0.0f, 0.0f}); }});
  c.push_back({"room", bench::furnished_room(true), "stool",
               [](int k) { return shift({0.05f * float(k), 0.0f, 0.0f}); },
               [](int k) { return shift({0.05f * wave(k, 10), 0.0f, 0.0f}); }});
  auto door = [](float degrees) {
    const glm::vec3 hinge(3.06f, 0.0f, 1.5f);
    return shift(hinge) *
           glm::rotate(glm::mat4(1.0f), glm::radians(degrees), glm::vec3(0.0f, 1.0f, 0.0f)) *
           shift(-hinge);
  };
  c.push_back({"door", bench::two_rooms(), "door",
               [door](int k) { return door(20.0f + 5.0f * float(k)); },
               [door](int k) { return door(20.0f + 5.0f * wave(k, 10)); }});
  return c;
}

// The smooth display of a solution, B/π per pixel from the camera's pixel centres (black where
// the mask leaves a pixel out), and which pixels count: not an emitter nor beside one.
struct Picture {
  int width = 0, height = 0;
  std::vector<glm::dvec3> pixels;
  std::vector<char> counted;
};
Picture picture(const Solver& solver, const hrad::EmbreeVisibility& vis, const hrad::Scene& scene,
                int width) {
  const hrad::Camera& cam = scene.cameras()[0];
  hrad::RenderOptions ro;
  ro.width = width;
  ro.height = int(std::lround(double(width) / double(cam.aspect)));
  ro.spp = 1;
  ro.jitter = false;
  const hrad::TbbExecutor exec;
  const hrad::Enclosure enclosure(vis, scene.faces(), scene.materials());
  const auto enclosed = enclosure.leaf_enclosure(solver.forest(), exec);
  const hrad::VertexRadiosity smooth(solver.forest(), scene.faces(), {}, enclosed);
  const float inv_pi = 1.0f / std::numbers::pi_v<float>;
  const hrad::Image img = hrad::render(
      vis, scene.faces(), cam,
      [&](std::uint32_t f, glm::vec3 p, bool front) {
        const hrad::Material& m = scene.material_of(scene.faces()[f]);
        if ((!front && !m.double_sided) || m.emits()) return glm::vec3(0.0f);
        return smooth.at(solver.forest().root_of_face(hrad::FaceIndex(f), !front), p) * inv_pi;
      },
      ro);
  const hrad::Image kind = hrad::render(
      vis, scene.faces(), cam,
      [&](std::uint32_t f, glm::vec3, bool) {
        return glm::vec3(scene.material_of(scene.faces()[f]).emits() ? 2.0f : 1.0f);
      },
      ro);
  Picture out{img.width(), img.height(), {}, std::vector<char>(img.pixels().size(), 0)};
  for (const glm::vec3& p : img.pixels()) out.pixels.emplace_back(p);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      bool keep = kind.pixels()[std::size_t(y) * out.width + x].x == 1.0f;
      for (int dy = -1; dy <= 1 && keep; ++dy)
        for (int dx = -1; dx <= 1 && keep; ++dx) {
          const int u = x + dx, v = y + dy;
          if (u >= 0 && v >= 0 && u < out.width && v < out.height &&
              kind.pixels()[std::size_t(v) * out.width + u].x == 2.0f)
            keep = false;
        }
      out.counted[std::size_t(y) * out.width + x] = keep;
    }
  return out;
}

// √(Σ (a − b)² / Σ b²) over the luminance of the 2 × 2 blocks both count whole.
double block_rmse(const Picture& a, const Picture& b) {
  double d2 = 0.0, r2 = 0.0;
  for (int y = 0; y + 1 < a.height; y += 2)
    for (int x = 0; x + 1 < a.width; x += 2) {
      double la = 0.0, lb = 0.0;
      bool whole = true;
      for (int k = 0; k < 4; ++k) {
        const std::size_t i = std::size_t(y + k / 2) * a.width + x + k % 2;
        whole = whole && a.counted[i] && b.counted[i];
        la += hrad::luminance(a.pixels[i]) / 4.0;
        lb += hrad::luminance(b.pixels[i]) / 4.0;
      }
      if (!whole) continue;
      d2 += (la - lb) * (la - lb);
      r2 += lb * lb;
    }
  return r2 > 0.0 ? std::sqrt(d2 / r2) : 0.0;
}

struct Full {
  double seconds = 0.0;
  std::size_t links = 0;
  Picture pic;
};
Full full_solve(const hrad::Scene& moved, const hrad::BFOracle& oracle,
                const hrad::HierarchicalOptions& options, int width) {
  const auto t = clock_type::now();
  const hrad::EmbreeVisibility vis(moved.faces());
  Solver s(moved.faces(), moved.materials(), vis, oracle, options);
  s.solve();
  Full f;
  f.seconds = seconds_since(t);
  f.links = s.links().size();
  // Its picture through instanced surfaces, as the frames' are traced: the enclosure test's rays
  // from points on touching faces (a wall standing on the floor) round differently through an
  // instance, which alone moved the door's picture by 1.9 % (docs/decisions.md).
  hrad::VisibilityOptions vo;
  vo.movable_surfaces = true;
  const hrad::EmbreeVisibility instanced(moved.faces(), vo);
  f.pic = picture(s, instanced, moved, width);
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> only;
  int frames = 10, drift = 100, width = 160;
  int motion_rounds = hrad::HierarchicalOptions{}.motion_rounds;
  bool judge_all = false, coarsening = true;
  double eps = hrad::BFOracle{}.eps;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_dynamic: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--frames") frames = std::stoi(value());
    else if (a == "--drift") drift = std::stoi(value());
    else if (a == "--eps") eps = std::stod(value());
    else if (a == "--width") width = std::stoi(value());
    else if (a == "--judge-all") judge_all = true;
    else if (a == "--no-coarsening") coarsening = false;
    else if (a == "--motion-rounds") motion_rounds = std::stoi(value());
    else only.push_back(a);
  }
  const fs::path dir = HRAD_BENCH_RESULTS_DIR;
  fs::create_directories(dir);
  std::ofstream csv(dir / "dynamic.csv");
  csv << "scene,frame,update_s,full_s,share,traced,made,kept,merged,links,full_links,"
         "blocks_rmse\n";
  std::ofstream md(dir / "dynamic.md");
  md << "# Dynamic radiosity: frames against full solves\n\n"
     << "`bench_dynamic` (eps " << eps << ", motion rounds " << motion_rounds
     << (judge_all ? ", every link judged after a move" : "")
     << (coarsening ? "" : ", no coarsening") << ", " << frames
     << " frames, pictures " << width
     << " px wide, 2 x 2 blocks, emitters masked; drift over " << drift << " frames)\n\n"
     << "| scene | full solve | frame (mean) | share | traced again | made again | kept | "
        "picture vs full (mean, worst) | last frame vs eps/10: frame, full | two full solves, "
        "the surface 10 um apart | drift: vs full, vs frame 0 | links at 0, at end |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  hrad::BFOracle oracle;
  oracle.eps = eps;
  hrad::HierarchicalOptions options;
  options.dynamic = true;
  options.motion_rounds = motion_rounds;
  options.motion_coarsening = coarsening;
  hrad::VisibilityOptions vo;
  vo.movable_surfaces = true;
  for (const Case& c : cases()) {
    if (!only.empty() && std::find(only.begin(), only.end(), c.name) == only.end()) continue;
    const std::uint32_t surface = c.scene.surface_named(c.surface);
    std::string noise_cell;
    auto run = [&](const std::function<glm::mat4(int)>& at, int n, bool compare_each) {
      hrad::EmbreeVisibility vis(c.scene.faces(), vo);
      const auto t0 = clock_type::now();
      Solver s(c.scene.faces(), c.scene.materials(), vis, oracle, options);
      s.set_transform(surface, at(0));  // where frame 0 has it (the door ajar), before linking
      s.solve();
      const double first = seconds_since(t0);
      const hrad::Scene start = c.scene.with_transform(surface, at(0));
      const Picture frame0 = picture(s, vis, start, width);
      const std::size_t links0 = s.links().size();
      // The floor of any comparison: two full solves of one scene but for the surface moved by
      // 10 µm, which changes the light by nothing a picture shows but the hierarchy's path
      // (which pairs refine, at float ties) wholly.
      if (compare_each) {
        const Picture a = full_solve(start, oracle, options, width).pic;
        const Picture b = full_solve(c.scene.with_transform(surface, shift({1e-5f, 0, 0}) * at(0)),
                                     oracle, options, width)
                              .pic;
        const double floor = block_rmse(a, b);
        std::printf("%s: two full solves, the surface 10 um apart: %.3f %%; frame 0 against a "
                    "full solve: %.3f %%\n",
                    c.name.c_str(), 100.0 * floor, 100.0 * block_rmse(frame0, a));
        char cell[64];
        std::snprintf(cell, sizeof cell, " %.3f %% |", 100.0 * floor);
        noise_cell = cell;
      }
      double sum_share = 0.0, sum_err = 0.0, worst = 0.0, sum_update = 0.0, sum_full = 0.0;
      double finer_inc = 0.0, finer_full = 0.0;
      std::size_t traced = 0, made = 0, kept = 0;
      for (int k = 1; k <= n; ++k) {
        const glm::mat4 m = at(k);
        const auto t = clock_type::now();
        const hrad::MotionUpdate up = s.set_transform(surface, m);
        if (judge_all) s.set_materials(c.scene.materials());  // every link judged, max_rounds
        s.solve();
        const double update = seconds_since(t);
        traced += up.links_reevaluated;
        made += up.links_removed;
        kept += up.links_kept;
        sum_update += update;
        if (!compare_each && k < n) continue;
        const hrad::Scene moved = c.scene.with_transform(surface, m);
        const Full f = full_solve(moved, oracle, options, width);
        const Picture mine = picture(s, vis, moved, width);
        const double err = block_rmse(mine, f.pic);
        if (compare_each && k == n) {
          // Both against a solve ten times finer: which of the two is nearer the light.
          hrad::BFOracle fine = oracle;
          fine.eps = 0.1 * oracle.eps;
          const Full r = full_solve(moved, fine, options, width);
          finer_inc = block_rmse(mine, r.pic);
          finer_full = block_rmse(f.pic, r.pic);
          std::printf("%s frame %d against a solve at eps %g: the frame %.3f %%, the full solve "
                      "%.3f %%\n", c.name.c_str(), k, fine.eps, 100.0 * finer_inc,
                      100.0 * finer_full);
        }
        std::printf("%s frame %d: update %.3f s, full %.3f s (%.1f %%), %zu traced, %zu made, "
                    "%zu kept, %zu merged; %zu links (full %zu); picture %.3f %%\n",
                    c.name.c_str(), k, update, f.seconds, 100.0 * update / f.seconds,
                    up.links_reevaluated, up.links_removed, up.links_kept, up.links_merged,
                    s.links().size(), f.links, 100.0 * err);
        std::fflush(stdout);
        if (compare_each) {
          csv << c.name << ',' << k << ',' << update << ',' << f.seconds << ','
              << update / f.seconds << ',' << up.links_reevaluated << ',' << up.links_removed
              << ',' << up.links_kept << ',' << up.links_merged << ',' << s.links().size() << ','
              << f.links << ',' << err << '\n';
          sum_share += update / f.seconds;
          sum_full += f.seconds;
          sum_err += err;
          worst = std::max(worst, err);
        } else {
          // Drift: against the full solve where it ends, and against frame 0 when that is
          // where it ends.
          const double back = block_rmse(picture(s, vis, moved, width), frame0);
          std::printf("%s drift after %d frames: picture %.3f %% from a full solve, %.3f %% from "
                      "frame 0; %zu links (%zu at frame 0)\n",
                      c.name.c_str(), n, 100.0 * err, 100.0 * back, s.links().size(), links0);
          char cell[128];
          std::snprintf(cell, sizeof cell, " %.3f %%, %.3f %% | %zu, %zu |\n", 100.0 * err,
                        100.0 * back, links0, s.links().size());
          md << cell;
          return;
        }
      }
      const double nf = double(n);
      char line[512];
      std::snprintf(line, sizeof line,
                    "| %s (%s) | %.3f s | %.3f s | %.1f %% | %.0f | %.0f | %.0f | %.3f %%, %.3f %% "
                    "| %.3f %%, %.3f %% |",
                    c.name.c_str(), c.surface.c_str(), first, sum_update / nf,
                    100.0 * sum_share / nf, double(traced) / nf, double(made) / nf,
                    double(kept) / nf, 100.0 * sum_err / nf, 100.0 * worst, 100.0 * finer_inc,
                    100.0 * finer_full);
      md << line << noise_cell;
      (void)sum_full;  // (the shares are per frame)
    };
    run(c.at, frames, true);
    if (drift > 0)
      run(c.drift, drift, false);
    else
      md << " - | - |\n";
  }
  std::printf("wrote %s and %s\n", (dir / "dynamic.csv").c_str(), (dir / "dynamic.md").c_str());
  return 0;
}
