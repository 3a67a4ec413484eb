// Frames of a moving surface: a glTF node (or any surface) pushed a step a frame across a solved
// scene, each frame an incremental update of the hierarchical solution (dynamic radiosity,
// HierarchicalSolver::set_transform) and its picture. What `hrad animate` runs.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "hrad/pipeline/bake.hpp"

namespace hrad {

/// What animate() does.
///
/// | field     | default | meaning                                                             |
/// |-----------|---------|---------------------------------------------------------------------|
/// | bake      | —       | the solve's options and the pictures' (hierarchical only); its      |
/// |           |         | images are replaced by `render`; its glTF, lightmaps and escape     |
/// |           |         | count are frame 0's; its statistics get the frames                  |
/// | node      | —       | the surface that moves: a glTF node's name, or a surface's          |
/// |           |         | (Scene::surface_named)                                              |
/// | translate | 0       | the step: frame k moves the surface by k × translate from where     |
/// |           |         | it was loaded                                                       |
/// | frames    | 1       | frames 0 … frames − 1; frame 0 is the scene as loaded, a full solve |
/// | render    | none    | OUT_%04d.png or .exr: one picture a frame, %04d (or %d, %Nd) the    |
/// |           |         | frame number                                                        |
/// | on_frame  | none    | told each frame's figures as it ends; false stops (status cancelled)|
struct AnimateOptions {
  BakeOptions bake;
  std::string node;
  glm::vec3 translate{0.0f};
  int frames = 1;
  std::string render;
  std::function<bool(const Statistics::Frame&)> on_frame;
};

/// What animate() did.
struct AnimateResult {
  SolveResult solve;        ///< the last frame's
  Statistics statistics;    ///< frame 0's, with every frame's figures in `frames`
  std::vector<std::filesystem::path> written;
};

/// The path of frame `frame` from a pattern holding one %d, %Nd or %0Nd (the frame number,
/// zero-padded to N digits with the 0); throws Error naming the option otherwise.
inline std::filesystem::path frame_path(const std::string& pattern, int frame) {
  const std::size_t at = pattern.find('%');
  auto bad = [&] {
    return Error("--render " + pattern +
                 ": a frame's picture needs one %04d (or %d) for the frame number");
  };
  if (at == std::string::npos) throw bad();
  std::size_t i = at + 1;
  const bool zeros = i < pattern.size() && pattern[i] == '0';
  if (zeros) ++i;
  int width = 0;
  while (i < pattern.size() && pattern[i] >= '0' && pattern[i] <= '9' && width < 100)
    width = 10 * width + (pattern[i++] - '0');
  if (i >= pattern.size() || pattern[i] != 'd' || width > 12) throw bad();
  if (pattern.find('%', i + 1) != std::string::npos) throw bad();
  std::string number = std::to_string(frame);
  if (int(number.size()) < width)
    number.insert(0, std::size_t(width) - number.size(), zeros ? '0' : ' ');
  return pattern.substr(0, at) + number + pattern.substr(i + 1);
}

namespace detail {

inline void check_animate_options(const Scene& scene, const AnimateOptions& o) {
  if (o.bake.method != Method::hierarchical)
    throw Error("animate: only the hierarchical method updates a solution when a surface moves");
  if (o.frames < 1) throw Error("--frames must be at least 1");
  if (!std::isfinite(o.translate.x) || !std::isfinite(o.translate.y) ||
      !std::isfinite(o.translate.z))
    throw Error("--translate must be three finite numbers");
  if (!o.bake.images.empty())
    throw Error("animate: give the frames' pictures as a pattern (render), not bake.images");
  scene.surface_named(o.node);  // throws, naming what the scene has
  if (!o.render.empty()) {
    const std::filesystem::path first = frame_path(o.render, 0);
    if (first.extension() != ".png" && first.extension() != ".exr")
      throw Error("--render " + o.render + ": frames are .png or .exr");
  }
}

}  // namespace detail

/// Solves `scene` (frame 0), then for frames 1 … frames − 1 moves surface `node` to k ×
/// translate from where it was loaded, updates the solution (set_transform, then solve) and
/// writes the frame's picture. Checks every option and output path first (throws Error before any
/// work). The frames' figures go to the statistics (Statistics::frames) and to on_frame.
/// Results are the same for any thread count.
inline AnimateResult animate(const Scene& input, const AnimateOptions& o) {
  detail::check_animate_options(input, o);
  BakeOptions checked = o.bake;
  if (!o.render.empty())
    for (int k = 0; k < o.frames; ++k) checked.images.push_back(frame_path(o.render, k));
  check_bake_options(input, checked);
  tbb::task_arena arena(o.bake.threads > 0 ? o.bake.threads : tbb::task_arena::automatic);
  return arena.execute([&] {
    using namespace detail;
    const auto t0 = bake_clock::now();
    AnimateResult result;
    SolveProgress last;
    auto report = [&](const char* phase, double done) {
      if (!o.bake.progress) return true;
      SolveProgress p = last;
      p.phase = phase;
      p.done = done;
      return o.bake.progress(p);
    };
    auto forward = [&](const SolveProgress& p) {
      last = p;
      return o.bake.progress ? o.bake.progress(p) : true;
    };
    std::optional<DiscontinuityMesh> cut;
    Statistics::Discontinuities dstat;
    std::vector<OverlayLine> cut_lines;
    if (!cut_along_discontinuities(input, o.bake, t0, report, cut, dstat, cut_lines)) {
      result.solve.status = SolveStatus::cancelled;
      result.statistics.status = to_string(SolveStatus::cancelled);
      return result;
    }
    const Scene& scene = cut ? cut->scene : input;
    const std::uint32_t surface = scene.surface_named(o.node);
    VisibilityOptions vo;
    vo.movable_surfaces = true;
    EmbreeVisibility vis(scene.faces(), vo);
    HierarchicalOptions ho = o.bake.hierarchical;
    ho.dynamic = true;
    double eps = 0.0;
    auto run = [&]<class Traits>(auto oracle, std::type_identity<Traits>) {
      if (o.bake.eps) oracle.eps = *o.bake.eps;
      oracle.min_area = o.bake.min_area;
      eps = oracle.eps;
      EmbreeHierarchicalSolver<decltype(oracle), Traits> solver(
          scene.faces(), scene.materials(), vis, oracle, ho, {}, TbbExecutor(o.bake.threads));
      for (int k = 0; k < o.frames; ++k) {
        const auto tk = bake_clock::now();
        Statistics::Frame f;
        f.frame = k;
        const glm::mat4 m = glm::translate(glm::mat4(1.0f), float(k) * o.translate);
        if (k > 0) {
          const MotionUpdate up = solver.set_transform(surface, m);
          f.links_reevaluated = up.links_reevaluated;
          f.links_made = up.links_made;
          f.links_merged = up.links_merged;
        }
        try {
          result.solve = solver.solve(forward);
        } catch (const OutOfMemoryError& e) {
          throw OutOfMemoryError(scene.source() + ": " + e.what(), e.bytes());
        }
        f.time_s = seconds_since(tk);
        f.leaves = solver.counts().leaves;
        f.links = solver.counts().links;
        f.iterations = result.solve.iterations;
        f.status = to_string(result.solve.status);
        // The frame's outputs from the scene as it now is: frame 0 all of them, the others
        // their picture.
        BakeOptions fo = o.bake;
        if (!o.render.empty()) fo.images = {frame_path(o.render, k)};
        if (k > 0) {
          fo.gltf.clear();
          fo.lightmaps.clear();
          fo.escape.rays = 0;
        }
        BakeResult out;
        out.solve = result.solve;
        const Scene moved = k > 0 ? scene.with_transform(surface, m) : Scene{};
        finish_bake(k > 0 ? moved : scene, fo, vis, solver, out, seconds_since(t0), report,
                    cut_lines);
        result.written.insert(result.written.end(), out.written.begin(), out.written.end());
        if (k == 0) result.statistics = out.statistics;
        result.statistics.frames.push_back(f);
        if (out.solve.status == SolveStatus::cancelled ||
            (o.on_frame && !o.on_frame(f))) {
          result.solve.status = SolveStatus::cancelled;
          break;
        }
      }
    };
    auto with_traits = [&](auto oracle) {
      if (ho.quadratic_irradiance)
        run(oracle, std::type_identity<QuadraticTraits>{});
      else
        run(oracle, std::type_identity<DefaultTraits>{});
    };
    if (o.bake.oracle == OracleKind::f)
      with_traits(FOracle{});
    else
      with_traits(BFOracle{});
    result.statistics.input_faces = input.faces().size();
    result.statistics.discontinuities = dstat;
    record_options(o.bake, eps, result.statistics);
    result.statistics.options["animate.node"] = o.node;
    result.statistics.options["animate.frames"] = std::to_string(o.frames);
    result.statistics.options["animate.translate"] = number(o.translate.x) + "," +
                                                     number(o.translate.y) + "," +
                                                     number(o.translate.z);
    if (result.solve.status == SolveStatus::cancelled)
      result.statistics.status = to_string(SolveStatus::cancelled);
    if (!o.bake.statistics.empty() && result.solve.status != SolveStatus::cancelled) {
      write_statistics(result.statistics, o.bake.statistics);
      result.written.push_back(o.bake.statistics);
    }
    return result;
  });
}

}  // namespace hrad
