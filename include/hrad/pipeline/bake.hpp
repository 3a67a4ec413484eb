// hrad::bake: the common case in one call. Solves a scene with the method asked for and writes
// the outputs asked for: images from a scene camera, the solved scene as glTF with radiosity per
// vertex, lightmaps, and the statistics JSON (docs/design.md, "The one-call API"). The hrad
// command line is a parser over it; examples/06_bake_outputs.cpp shows it from C++.
//
//   hrad::BakeOptions o;
//   o.images = {"out/view.png"};
//   o.lightmaps = "out/lightmaps";
//   const hrad::BakeResult r = hrad::bake(hrad::load_scene("level.glb"), o);
//
// Needs every part (link hrad::hrad): Embree for visibility, io for the files.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <tbb/task_arena.h>

#include "hrad/classic/gathering.hpp"
#include "hrad/classic/progressive.hpp"
#include "hrad/classic/statistics.hpp"
#include "hrad/core/error.hpp"
#include "hrad/core/image.hpp"
#include "hrad/core/solve_status.hpp"
#include "hrad/core/statistics.hpp"
#include "hrad/embree/discontinuities.hpp"
#include "hrad/embree/enclosure.hpp"
#include "hrad/embree/escape.hpp"
#include "hrad/embree/hemisphere_factors.hpp"
#include "hrad/embree/overlay.hpp"
#include "hrad/embree/render.hpp"
#include "hrad/embree/solvers.hpp"
#include "hrad/embree/tbb_executor.hpp"
#include "hrad/embree/visibility.hpp"
#include "hrad/hierarchical/oracle.hpp"
#include "hrad/hierarchical/solver.hpp"
#include "hrad/hierarchical/statistics.hpp"
#include "hrad/io/exr.hpp"
#include "hrad/io/gltf_export.hpp"
#include "hrad/io/lightmaps.hpp"
#include "hrad/io/output_path.hpp"
#include "hrad/io/png.hpp"
#include "hrad/io/statistics_json.hpp"
#include "hrad/openmesh/discontinuity_mesh.hpp"
#include "hrad/openmesh/scene.hpp"
#include "hrad/pipeline/peak_memory.hpp"
#include "hrad/reconstruction/policy.hpp"
#include "hrad/reconstruction/surface_radiance.hpp"
#include "hrad/reconstruction/vertex_radiosity.hpp"

namespace hrad {

/// Which solver bake() runs.
enum class Method {
  hierarchical,  ///< HierarchicalSolver with Embree visibility (Hanrahan et al. 1991)
  classic,       ///< GatheringSolver: the full N² matrix of uniform elements
  progressive,   ///< ProgressiveSolver: shooting (Cohen et al. 1988)
};
/// Which refinement oracle the hierarchical solver uses (hierarchical/oracle.hpp).
enum class OracleKind { bf, f };
/// Which discontinuities a hierarchical bake cuts the faces along first
/// (openmesh/discontinuity_mesh.hpp; docs/decisions.md, "Discontinuity meshing").
enum class DiscontinuityMeshing {
  off,
  contacts,  ///< the contact lines (D⁰), where a solid stands on or passes through a surface
  all,       ///< the contact lines and the main emitters' shadow boundaries (D¹, D²)
};
/// How the outputs see the solution (reconstruction/policy.hpp).
enum class ReconstructionKind {
  smooth,    ///< VertexRadiosity: corner radiosities interpolated over each leaf
  constant,  ///< ConstantRadiosity: each leaf flat
};

inline const char* to_string(Method m) {
  switch (m) {
    case Method::hierarchical: return "hierarchical";
    case Method::classic: return "classic";
    case Method::progressive: return "progressive";
  }
  return "unknown";
}
inline const char* to_string(OracleKind o) { return o == OracleKind::bf ? "bf" : "f"; }
inline const char* to_string(DiscontinuityMeshing d) {
  switch (d) {
    case DiscontinuityMeshing::off: return "off";
    case DiscontinuityMeshing::contacts: return "contacts";
    case DiscontinuityMeshing::all: return "all";
  }
  return "unknown";
}
inline const char* to_string(ReconstructionKind r) {
  return r == ReconstructionKind::smooth ? "smooth" : "constant";
}

/// Images are at most this many pixels across and down: larger ones are typos (a 2,000,000-pixel
/// wide image is 24 GB and would fail only after the solve).
inline constexpr int max_image_side = 16384;

/// What bake() does. An output whose path is empty is not written; with none, bake() solves and
/// returns the statistics.
///
/// | field              | default             | meaning                                         |
/// |--------------------|---------------------|-------------------------------------------------|
/// | method             | hierarchical        | the solver                                      |
/// | oracle             | bf                  | hierarchical: energy-weighted or form factor    |
/// | eps                | the oracle's        | hierarchical: refinement threshold (relative)   |
/// | min_area           | BFOracle's (1e-5)   | hierarchical: smallest element, share of area   |
/// | hierarchical       | HierarchicalOptions | tolerance, iterations, visibility samples       |
/// | classic            | GatheringOptions    | elements, hemicube, tolerance, matrix limit     |
/// | progressive        | ProgressiveOptions  | elements, hemicube, tolerance, shots, limit     |
/// | hemisphere_rays    | 0                   | classic/progressive: >0: ray factors, not cubes |
/// | discontinuity_meshing | contacts         | hierarchical: cut faces along contacts (or all) |
/// | discontinuities    | DiscontinuityOptions | which emitters, samples along each trace       |
/// | discontinuity_mesh | DiscontinuityMeshOptions | smallest piece, pieces per face            |
/// | images             | none                | .exr (linear B/π) or .png (tone-mapped sRGB)    |
/// | camera             | 0                   | which scene camera the images see from          |
/// | render             | RenderOptions       | width, height (0: the camera's aspect), spp     |
/// | render_discontinuities | false           | images: segments cut along and element edges    |
/// | reconstruction     | smooth              | how images, glTF and lightmaps see the solution |
/// | smoothing          | ReconstructionOptions | smooth: crease angle, interpolation (cubic)   |
/// | gltf               | none                | .gltf or .glb: the leaves with B per vertex     |
/// | gltf_options       | GltfExportOptions   | exposure of COLOR_0                             |
/// | lightmaps          | none                | directory: an EXR per mesh with TEXCOORD_1      |
/// | lightmap_options   | LightmapsOptions    | texel size, samples per texel                   |
/// | statistics         | none                | the statistics JSON (docs/design.md)            |
/// | escape             | EscapeOptions       | the ray count of escaping light (rays 0: none)  |
/// | threads            | 0                   | threads of every parallel loop (0: all cores)   |
/// | read_only          | none                | files no output may replace (the scene's file)  |
/// | load_seconds       | 0                   | the caller's load time, for the statistics      |
/// | progress           | none                | per phase and iteration; false cancels          |
struct BakeOptions {
  Method method = Method::hierarchical;
  OracleKind oracle = OracleKind::bf;
  std::optional<double> eps;
  double min_area = BFOracle{}.min_area;
  HierarchicalOptions hierarchical{};
  GatheringOptions classic{};
  ProgressiveOptions progressive{};
  int hemisphere_rays = 0;
  /// Hierarchical (the other methods mesh uniformly and ignore it): cut the faces along the
  /// contact lines, and with `all` the main emitters' shadow boundaries, before the solve
  /// (openmesh/discontinuity_mesh.hpp), segments lighter than the solve's ε (the BF oracle's
  /// scale: its ε, or its default for the F oracle) left to the hierarchy. Contacts by default:
  /// on the study scenes they make the pictures better and the solve faster; the shadow
  /// boundaries make the band around them better and the whole picture worse (docs/decisions.md,
  /// "Discontinuity meshing").
  DiscontinuityMeshing discontinuity_meshing = DiscontinuityMeshing::contacts;
  DiscontinuityOptions discontinuities{};
  DiscontinuityMeshOptions discontinuity_mesh{};

  std::vector<std::filesystem::path> images;
  std::size_t camera = 0;
  RenderOptions render{};
  /// Images: the discontinuity segments cut along drawn over them in red, and the elements'
  /// edges in grey (embree/overlay.hpp), at the white point of the automatic exposure.
  bool render_discontinuities = false;
  ReconstructionKind reconstruction = ReconstructionKind::smooth;
  ReconstructionOptions smoothing{};
  std::filesystem::path gltf;
  GltfExportOptions gltf_options{};
  std::filesystem::path lightmaps;
  LightmapsOptions lightmap_options{};
  std::filesystem::path statistics;

  EscapeOptions escape{};
  int threads = 0;
  std::vector<std::filesystem::path> read_only;
  /// Seconds the caller spent loading the scene, for the statistics (time_s.load, and total).
  double load_seconds = 0.0;
  /// Called after each phase ("discontinuities" when the faces are cut first, "link", "refine",
  /// "solve" per iteration, "shoot" every 64 shots with the unshot share as residual, "escape",
  /// "render", "export", "lightmaps"), from the calling thread. Returning false cancels: bake()
  /// returns at once with status cancelled and writes nothing further (outputs already written
  /// stay whole: each file is atomic).
  ProgressCallback progress;
};

/// What bake() did.
struct BakeResult {
  SolveResult solve;
  /// The statistics JSON's content (written to BakeOptions::statistics when given).
  Statistics statistics;
  /// The picture (radiance B/π) when images were asked for.
  Image image;
  /// The PNG previews' picture, when one was asked for: rendered again with each sample clipped
  /// at the white point of `image`'s automatic exposure (RenderOptions::sample_limit), so that
  /// an emitter's outline is antialiased in the preview as it is in the EXR.
  Image preview;
  std::optional<GltfExportReport> gltf;
  std::optional<LightmapsReport> lightmaps;
  /// Every file written, in the order written (lightmaps: the directory).
  std::vector<std::filesystem::path> written;
};

namespace detail {

inline std::string number(double v) {
  char s[32];
  std::snprintf(s, sizeof s, "%.6g", v);
  return s;
}

}  // namespace detail

/// Checks everything about `options` that the file system alone can show, before the scene is
/// loaded: the numbers' ranges, output kinds and directories, no output twice or onto a
/// read_only file. Throws hrad::Error with a message naming the file or the option.
inline void check_bake_outputs(const BakeOptions& o) {
  namespace fs = std::filesystem;
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (o.eps && !positive(*o.eps)) throw Error("eps must be a positive number");
  if (!(o.min_area > 0.0 && o.min_area < 1.0))
    throw Error("min_area must be in (0, 1): a fraction of the scene's area");
  if (!positive(o.hierarchical.tolerance) || !positive(o.classic.tolerance) ||
      !positive(o.progressive.tolerance))
    throw Error("the tolerance must be a positive number");
  if (o.hierarchical.max_iterations < 1 || o.classic.max_iterations < 1 ||
      o.progressive.max_shots < 1)
    throw Error("the iteration limit must be at least 1");
  if (o.hierarchical.visibility_samples < 1) throw Error("visibility_samples must be at least 1");
  if (o.hierarchical.hidden_link_samples < 0)
    throw Error("hidden_link_samples must be 0 (drop hidden links at once) or more");
  if (!(o.hierarchical.cluster_separation >= 1.0))
    throw Error("cluster_separation must be at least 1");
  if (o.hierarchical.quadratic_irradiance && !o.hierarchical.linear_irradiance)
    throw Error("quadratic_irradiance needs linear_irradiance (it adds a curvature to each "
                "element's linear field)");
  const bool cutting = o.discontinuity_meshing != DiscontinuityMeshing::off &&
                       o.method == Method::hierarchical;
  if (cutting &&
      !(o.discontinuity_mesh.min_area > 0.0 && o.discontinuity_mesh.min_area < 1.0))
    throw Error("the discontinuity mesh's smallest piece must be in (0, 1) of the scene's area");
  if (cutting && o.discontinuity_mesh.max_pieces < 2)
    throw Error("the discontinuity mesh needs at least 2 pieces a face");
  if (cutting && o.discontinuities.samples < 2)
    throw Error("the discontinuity search needs at least 2 samples along each trace");
  if (o.progressive.subdivide_every < 0)
    throw Error("the progressive solver's subdivision interval must be 0 (none) or more shots");
  if (o.progressive.subdivide_every > 0 && !positive(o.progressive.subdivide_threshold))
    throw Error("the progressive solver's subdivision threshold must be a positive number");
  if (o.classic.elements < 1 || o.progressive.elements < 1)
    throw Error("the element count must be at least 1");
  if (o.hemisphere_rays < 0) throw Error("hemisphere_rays must be 0 (hemicubes) or more");
  if (!(o.smoothing.crease_degrees >= 0.0 && o.smoothing.crease_degrees <= 180.0))
    throw Error("the crease angle must be between 0 and 180 degrees");
  if (o.threads < 0) throw Error("threads must be 0 (all cores) or more");
  if (o.escape.rays > 0 && o.escape.replicas < 2)
    throw Error("the escape count needs at least 2 replicas");

  std::vector<std::pair<fs::path, const char*>> outputs;  // path, what
  for (const fs::path& p : o.images) {
    const std::string ext = p.extension().string();
    if (ext != ".exr" && ext != ".png") throw Error(p.string() + ": images are .exr or .png files");
    check_output_file(p, "image");
    outputs.emplace_back(p, "image");
  }
  if (!o.gltf.empty()) {
    const std::string ext = o.gltf.extension().string();
    if (ext != ".gltf" && ext != ".glb")
      throw Error(o.gltf.string() + ": the glTF export writes .gltf or .glb files");
    check_output_file(o.gltf, "glTF export");
    outputs.emplace_back(o.gltf, "glTF export");
  }
  if (!o.statistics.empty()) {
    check_output_file(o.statistics, "statistics");
    outputs.emplace_back(o.statistics, "statistics");
  }
  if (!o.lightmaps.empty()) {
    check_output_directory(o.lightmaps, "lightmaps");
    outputs.emplace_back(o.lightmaps, "lightmaps");
  }
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& [path, what] = outputs[i];
    for (const fs::path& r : o.read_only)
      if (same_file(path, r))
        throw Error(path.string() + ": the " + what + " would overwrite " + r.string() +
                    ", which is an input");
    for (std::size_t k = 0; k < i; ++k)
      if (outputs_collide(path, outputs[k].first))
        throw Error(path.string() + ": given twice as an output (" + outputs[k].second + " and " +
                    what + "); the second would overwrite the first");
  }

  if (!o.lightmaps.empty() && o.lightmap_options.texel_size != 0.0 &&
      !positive(o.lightmap_options.texel_size))
    throw Error("the lightmaps' texel size must be a positive length in scene units");
  if (!o.lightmaps.empty() && (o.lightmap_options.bake.samples_per_axis < 1 ||
                               o.lightmap_options.bake.samples_per_axis > 64))
    throw Error("the lightmaps' samples per texel axis must be between 1 and 64");
  if (o.gltf_options.exposure && !positive(double(*o.gltf_options.exposure)))
    throw Error("the glTF export's exposure must be a positive number");
  if (!o.images.empty()) {
    if (o.render.width < 1 || o.render.height < 0 || o.render.spp < 1)
      throw Error("image width and samples per pixel must be at least 1, height at least 0");
    if (o.render.width > max_image_side || o.render.height > max_image_side)
      throw Error("image width and height must be at most " + std::to_string(max_image_side) +
                  " pixels");
  }
}

/// check_bake_outputs, and what the scene shows: the camera exists, and the image it gives is
/// not absurdly large. bake() calls it first.
inline void check_bake_options(const Scene& scene, const BakeOptions& o) {
  check_bake_outputs(o);
  if (!o.images.empty()) {
    if (o.camera >= scene.cameras().size())
      throw Error(scene.source() + ": camera " + std::to_string(o.camera) + ", but the scene has " +
                  std::to_string(scene.cameras().size()) + " cameras");
    if (o.render.height == 0) {
      // The height follows from the camera's aspect ratio; a file's aspect of 1e-6 would ask for
      // a 512 × 512,000,000 image, after the solve.
      const Camera& cam = scene.cameras()[o.camera];
      const double h = std::round(double(o.render.width) / double(cam.aspect));
      if (!(h <= double(max_image_side)))
        throw Error(scene.source() + ": camera '" + cam.name + "' has aspect ratio " +
                    std::to_string(cam.aspect) + ", so a " + std::to_string(o.render.width) +
                    "-pixel-wide image would be more than " + std::to_string(max_image_side) +
                    " pixels tall; give the height");
    }
  }
}

namespace detail {

using bake_clock = std::chrono::steady_clock;
inline double seconds_since(bake_clock::time_point t) {
  return std::chrono::duration<double>(bake_clock::now() - t).count();
}

// The outputs from one reconstruction of the solved forest; returns false when cancelled.
template <class Forest, class Rec>
bool write_bake_outputs(const Scene& scene, const BakeOptions& o, const EmbreeVisibility& vis,
                        const Forest& forest, const Enclosure& enclosure,
                        std::span<const LeafEnclosure> enclosed, const Rec& rec,
                        const std::function<bool(const char*, double)>& report, BakeResult& out,
                        std::span<const OverlayLine> cut_lines) {
  auto t = bake_clock::now();
  if (!o.images.empty()) {
    out.image = render(vis, scene.faces(), scene.cameras()[o.camera],
                       surface_radiance(forest, scene.faces(), scene.materials(), rec), o.render);
    if (out.image.empty()) return false;  // the render's own progress cancelled
    ToneMap tone;
    if (std::any_of(o.images.begin(), o.images.end(),
                    [](const std::filesystem::path& p) { return p.extension() != ".exr"; })) {
      tone.exposure = auto_exposure(out.image);
      RenderOptions ro = o.render;
      ro.sample_limit = 1.0f / *tone.exposure;
      out.preview = render(vis, scene.faces(), scene.cameras()[o.camera],
                           surface_radiance(forest, scene.faces(), scene.materials(), rec), ro);
      if (out.preview.empty()) return false;
    }
    if (o.render_discontinuities) {
      std::vector<OverlayLine> edges;
      for (const PatchNode& n : forest.nodes())
        if (n.is_leaf())
          for (std::uint32_t k = 0; k < n.count; ++k)
            edges.push_back({n.corner[k], n.corner[(k + 1) % n.count]});
      const float white = 1.0f / auto_exposure(out.image);
      for (Image* im : {&out.image, &out.preview}) {
        draw_lines(*im, vis, scene.cameras()[o.camera], edges, glm::vec3(0.3f * white));
        draw_lines(*im, vis, scene.cameras()[o.camera], cut_lines,
                   glm::vec3(white, 0.0f, 0.0f));
      }
    }
    for (const std::filesystem::path& p : o.images) {
      if (p.extension() == ".exr")
        write_exr(out.image, p);
      else
        write_png(out.preview, p, tone);
      out.written.push_back(p);
    }
    out.statistics.time_s.render = seconds_since(t);
    if (!report("render", -1.0)) return false;
  }
  if (!o.gltf.empty()) {
    t = bake_clock::now();
    // Its share done reported as "export" (10⁵ faces take 0.23 s); a cancel writes nothing.
    GltfExportOptions go = o.gltf_options;
    go.progress = [&](double share) {
      return report("export", share) &&
             (!o.gltf_options.progress || o.gltf_options.progress(share));
    };
    out.gltf = export_gltf(
        scene, forest, [&](std::uint32_t leaf, std::uint32_t k) { return rec.corner(leaf, k); },
        o.gltf, go);
    if (out.gltf->cancelled) return false;
    out.written.push_back(o.gltf);
    out.statistics.time_s.export_gltf = seconds_since(t);
    if (!report("export", -1.0)) return false;
  }
  if (!o.lightmaps.empty()) {
    t = bake_clock::now();
    const auto sample = enclosure_aware_sampler(
        enclosure, forest, enclosed,
        [&](std::uint32_t leaf, const glm::vec3& p) { return rec.value(leaf, p); });
    // Its share of the texels reported as "lightmaps"; a cancel writes no further map nor the
    // index.
    LightmapsOptions lo = o.lightmap_options;
    lo.bake.progress = [&](double share) {
      return report("lightmaps", share) &&
             (!o.lightmap_options.bake.progress || o.lightmap_options.bake.progress(share));
    };
    out.lightmaps = write_lightmaps(scene, o.lightmaps, sample, lo);
    if (out.lightmaps->cancelled) return false;
    out.written.push_back(o.lightmaps);
    out.statistics.time_s.lightmaps = seconds_since(t);
    if (!report("lightmaps", -1.0)) return false;
  }
  return true;
}

// Counts the escape, reconstructs and writes the outputs and the statistics, for any solver.
template <class Solver>
void finish_bake(const Scene& scene, const BakeOptions& o, const EmbreeVisibility& vis,
                 const Solver& solver, BakeResult& out, double solve_seconds,
                 const std::function<bool(const char*, double)>& report,
                 std::span<const OverlayLine> cut_lines = {}) {
  const auto& forest = solver.forest();
  using ForestTraits = typename std::remove_cvref_t<decltype(forest)>::TraitsType;
  const TbbExecutor exec(o.threads);
  Statistics& st = out.statistics;
  st = statistics_of(solver, out.solve);
  st.scene = scene.name();
  st.input_faces = scene.faces().size();
  st.time_s.load = o.load_seconds;
  st.time_s.total = o.load_seconds + solve_seconds;
  auto cancelled = [&] {
    out.solve.status = SolveStatus::cancelled;
    st.status = to_string(SolveStatus::cancelled);
  };
  if (out.solve.status == SolveStatus::cancelled) return;

  if (o.escape.rays > 0) {
    const auto t = bake_clock::now();
    const EscapeEstimate e =
        measure_escape(vis, scene.faces(), scene.materials(), forest, o.escape, exec);
    set_escape(st, e.escaped(), e.standard_error, e.rays);
    st.time_s.escape = seconds_since(t);
    if (!report("escape", -1.0)) return cancelled();
  }

  if (!o.images.empty() || !o.gltf.empty() || !o.lightmaps.empty()) {
    // What of each leaf lies inside a solid (the floor under a box): smoothing and baking keep
    // it apart, so that neither light nor shadow leaks across a contact.
    const auto t = bake_clock::now();
    // Reported in slices (at 10⁶ leaves it takes seconds), then the reconstruction's end.
    const Enclosure enclosure(vis, scene.faces(), scene.materials());
    bool go_on = true;
    const std::vector<LeafEnclosure> enclosed = enclosure.leaf_enclosure(
        forest, exec, [&](double done) { return go_on = report("enclosure", done); });
    if (!go_on) return cancelled();
    bool done = false;
    if (o.reconstruction == ReconstructionKind::smooth) {
      // Its share done reported too (the corners' fits and T-vertex walk take seconds at 10⁶).
      using Smooth = VertexRadiosity<ForestTraits>;
      const std::optional<Smooth> smooth = Smooth::make(
          forest, scene.faces(), o.smoothing, enclosed, exec,
          [&](double share) { return report("reconstruction", share); });
      if (!smooth) return cancelled();  // its last share, 1, ends the phase
      st.time_s.reconstruction = seconds_since(t);
      done = write_bake_outputs(scene, o, vis, forest, enclosure, enclosed, *smooth, report, out,
                                cut_lines);
    } else {
      st.time_s.reconstruction = seconds_since(t);
      if (!report("reconstruction", -1.0)) return cancelled();
      done = write_bake_outputs(scene, o, vis, forest, enclosure, enclosed,
                                ConstantRadiosity<ForestTraits>(forest, enclosed), report, out,
                                cut_lines);
    }
    if (!done) return cancelled();
  }
  st.time_s.total += st.time_s.escape + st.time_s.reconstruction + st.time_s.render +
                     st.time_s.export_gltf + st.time_s.lightmaps;
  st.peak_memory_bytes = peak_memory_bytes();
}

// What make() builds; an Error it throws (a classic solver's matrix too large for its limit)
// names the scene.
template <class Make>
auto naming_scene(const Scene& scene, Make make) {
  try {
    return make();
  } catch (const Error& e) {
    throw Error(scene.source() + ": " + e.what());
  }
}

// Every option, with the value used, for the statistics.
inline void record_options(const BakeOptions& o, double eps, Statistics& st) {
  auto& m = st.options;
  m["method"] = to_string(o.method);
  if (o.method == Method::hierarchical) {
    m["oracle"] = to_string(o.oracle);
    m["eps"] = detail::number(eps);
    m["min_area"] = detail::number(o.min_area);
    m["tolerance"] = detail::number(o.hierarchical.tolerance);
    m["max_iterations"] = std::to_string(o.hierarchical.max_iterations);
    m["visibility_samples"] = std::to_string(o.hierarchical.visibility_samples);
    m["hidden_link_samples"] = std::to_string(o.hierarchical.hidden_link_samples);
    m["clusters"] = o.hierarchical.clusters ? "on" : "off";
    m["merge"] = o.hierarchical.merge_coplanar ? "on" : "off";
    m["sampled_clusters"] = o.hierarchical.sampled_cluster_links ? "on" : "off";
    m["shaft_culling"] = o.hierarchical.shaft_culling ? "on" : "off";
    m["shaft_blocking"] = o.hierarchical.shaft_blocking ? "on" : "off";
    m["linear_irradiance"] = o.hierarchical.linear_irradiance ? "on" : "off";
    m["visibility_gradient"] = o.hierarchical.visibility_gradient ? "on" : "off";
    m["basis_error"] = o.hierarchical.basis_error ? "on" : "off";
    m["quadratic_irradiance"] = o.hierarchical.quadratic_irradiance ? "on" : "off";
    m["max_memory_bytes"] = std::to_string(o.hierarchical.max_memory_bytes);
    m["discontinuity_meshing"] = to_string(o.discontinuity_meshing);
    if (o.discontinuity_meshing != DiscontinuityMeshing::off) {
      m["discontinuity_min_area"] = detail::number(o.discontinuity_mesh.min_area);
      m["discontinuity_max_pieces"] = std::to_string(o.discontinuity_mesh.max_pieces);
      m["discontinuity_min_power_share"] = detail::number(o.discontinuities.min_power_share);
    }
  } else if (o.method == Method::classic) {
    m["elements"] = std::to_string(o.classic.elements);
    m["hemicube"] = std::to_string(o.classic.hemicube.resolution);
    m["tolerance"] = detail::number(o.classic.tolerance);
    m["max_iterations"] = std::to_string(o.classic.max_iterations);
    m["max_matrix_bytes"] = std::to_string(o.classic.max_matrix_bytes);
  } else {
    m["elements"] = std::to_string(o.progressive.elements);
    m["hemicube"] = std::to_string(o.progressive.hemicube.resolution);
    m["tolerance"] = detail::number(o.progressive.tolerance);
    m["max_shots"] = std::to_string(o.progressive.max_shots);
    m["max_bytes"] = std::to_string(o.progressive.max_bytes);
    m["subdivide_every"] = std::to_string(o.progressive.subdivide_every);
    if (o.progressive.subdivide_every > 0)
      m["max_elements"] = std::to_string(o.progressive.max_elements);
  }
  if (o.method != Method::hierarchical)
    m["hemisphere_rays"] = std::to_string(o.hemisphere_rays);
  m["reconstruction"] = to_string(o.reconstruction);
  m["interpolation"] =
      o.smoothing.interpolation == ReconstructionOptions::Interpolation::cubic ? "cubic" : "linear";
  m["crease"] = detail::number(o.smoothing.crease_degrees);
  m["width"] = std::to_string(o.render.width);
  m["height"] = std::to_string(o.render.height);
  m["spp"] = std::to_string(o.render.spp);
  m["camera"] = std::to_string(o.camera);
  m["export"] = o.gltf.string();
  m["lightmaps"] = o.lightmaps.string();
  m["texel_size"] = detail::number(o.lightmap_options.texel_size);
  m["lightmap_samples"] = std::to_string(o.lightmap_options.bake.samples_per_axis);
  m["exposure"] = o.gltf_options.exposure ? detail::number(*o.gltf_options.exposure) : "auto";
  m["escape_rays"] = std::to_string(o.escape.rays);
  m["threads"] = std::to_string(o.threads);
}

// Cuts the faces along the discontinuities BakeOptions::discontinuity_meshing asks for
// (hierarchical only): `cut` the cut scene (none when nothing was cut), `dstat` what was done,
// `cut_lines` the segments cut along when the images draw them. False when cancelled.
template <class Report>
bool cut_along_discontinuities(const Scene& input, const BakeOptions& options,
                               bake_clock::time_point t0, Report& report,
                               std::optional<DiscontinuityMesh>& cut,
                               Statistics::Discontinuities& dstat,
                               std::vector<OverlayLine>& cut_lines) {
  if (options.discontinuity_meshing != DiscontinuityMeshing::off &&
      options.method == Method::hierarchical) {
    DiscontinuityOptions d = options.discontinuities;
    d.shadows = d.shadows && options.discontinuity_meshing == DiscontinuityMeshing::all;
    // Contacts need no rays: the BVH is built for the shadow boundaries only.
    std::optional<EmbreeVisibility> input_vis;
    if (d.shadows) input_vis.emplace(input.faces());
    const DiscontinuitySet set = find_discontinuities(
        input.faces(), input.materials(), input_vis ? &*input_vis : nullptr, d);
    DiscontinuityMeshOptions mo = options.discontinuity_mesh;
    mo.eps = options.oracle == OracleKind::bf && options.eps ? *options.eps : BFOracle{}.eps;
    // The segments heavy enough to cut along that reach inside their receiver; with none (a
    // level whose props all stand on their faces' edges, or none at all), the scene as it is.
    for (const DiscontinuitySegment& s : set.segments)
      if (s.weight >= mo.eps &&
          reaches_inside(s, input.faces()[s.receiver].vertices(), 1e-6 * double(input.size())))
        cut_lines.push_back({glm::vec3(s.a), glm::vec3(s.b)});
    if (!cut_lines.empty()) cut = discontinuity_mesh(input, set, mo);
    if (!options.render_discontinuities) cut_lines.clear();
    const DiscontinuityMeshReport none;
    const DiscontinuityMeshReport& r = cut ? cut->report : none;
    dstat.on = true;
    dstat.segments = set.segments.size();
    dstat.light = std::size_t(std::count_if(
        set.segments.begin(), set.segments.end(),
        [&](const DiscontinuitySegment& s) { return !(s.weight >= mo.eps); }));
    dstat.used = r.used;
    dstat.limited = r.limited;
    dstat.skipped = set.skipped + set.skipped_faces;
    dstat.faces_cut = r.faces_cut;
    dstat.pieces = r.pieces;
    dstat.seconds = seconds_since(t0);
    if (cut && r.faces_cut == 0) cut.reset();  // nothing cut: the scene as it was
    if (!report("discontinuities", -1.0)) return false;
  }
  return true;
}

inline BakeResult bake_in_arena(const Scene& input, const BakeOptions& options) {
  const auto t0 = bake_clock::now();
  BakeResult out;
  // The last solve progress, so that output phases report the same counts.
  SolveProgress last;
  auto report = [&](const char* phase, double done) {
    if (!options.progress) return true;
    SolveProgress p = last;
    p.phase = phase;
    p.done = done;
    return options.progress(p);
  };
  auto forward = [&](const SolveProgress& p) {
    last = p;
    return options.progress ? options.progress(p) : true;
  };
  // Discontinuity meshing makes the scene that is solved and written: its faces cut along the
  // segments the light asks for.
  std::optional<DiscontinuityMesh> cut;
  Statistics::Discontinuities dstat;
  std::vector<OverlayLine> cut_lines;  // the segments heavy enough to cut along, for the images
  if (!cut_along_discontinuities(input, options, t0, report, cut, dstat, cut_lines)) {
    out.solve.status = SolveStatus::cancelled;
    out.statistics.status = to_string(SolveStatus::cancelled);
    return out;
  }
  const Scene& scene = cut ? cut->scene : input;

  const EmbreeVisibility vis(scene.faces());
  double eps = 0.0;
  if (options.method == Method::hierarchical) {
    // The quadratic basis on links of eight samples (QuadraticTraits); every other basis on the
    // default's four.
    auto run = [&]<class Traits>(auto oracle, std::type_identity<Traits>) {
      if (options.eps) oracle.eps = *options.eps;
      oracle.min_area = options.min_area;
      eps = oracle.eps;
      EmbreeHierarchicalSolver<decltype(oracle), Traits> solver(
          scene.faces(), scene.materials(), vis, oracle, options.hierarchical, {},
          TbbExecutor(options.threads));
      try {
        out.solve = solver.solve(forward);
      } catch (const OutOfMemoryError& e) {
        throw OutOfMemoryError(scene.source() + ": " + e.what(), e.bytes());
      }
      finish_bake(scene, options, vis, solver, out, seconds_since(t0), report, cut_lines);
    };
    auto with_traits = [&](auto oracle) {
      if (options.hierarchical.quadratic_irradiance)
        run(oracle, std::type_identity<QuadraticTraits>{});
      else
        run(oracle, std::type_identity<DefaultTraits>{});
    };
    if (options.oracle == OracleKind::f)
      with_traits(FOracle{});
    else
      with_traits(BFOracle{});
  } else if (options.method == Method::classic) {
    const std::unique_ptr<TbbGatheringSolver<>> made = naming_scene(scene, [&] {
      return std::make_unique<TbbGatheringSolver<>>(scene.faces(), scene.materials(),
                                                    options.classic, TbbExecutor(options.threads));
    });
    TbbGatheringSolver<>& solver = *made;
    if (options.hemisphere_rays > 0)
      solver.set_form_factor_rows(
          HemisphereFactors(vis, scene.faces(), options.hemisphere_rays));
    out.solve = solver.solve(forward);
    finish_bake(scene, options, vis, solver, out, seconds_since(t0), report);
  } else {
    const std::unique_ptr<ProgressiveSolver<>> made = naming_scene(scene, [&] {
      return std::make_unique<ProgressiveSolver<>>(scene.faces(), scene.materials(),
                                                   options.progressive);
    });
    ProgressiveSolver<>& solver = *made;
    if (options.hemisphere_rays > 0)
      solver.set_form_factor_rows(
          HemisphereFactors(vis, scene.faces(), options.hemisphere_rays));
    out.solve = solver.solve([&](const ProgressiveSolver<>&, const ShotProgress& s) {
      if (s.shot % 64 != 0) return true;
      SolveProgress p;
      p.phase = "shoot";
      p.iteration = s.shot;
      p.residual = s.unshot;
      p.leaves = solver.size();
      return forward(p);
    });
    finish_bake(scene, options, vis, solver, out, seconds_since(t0), report);
  }
  out.statistics.input_faces = input.faces().size();
  out.statistics.discontinuities = dstat;
  record_options(options, eps, out.statistics);
  if (!options.statistics.empty() && out.solve.status != SolveStatus::cancelled) {
    write_statistics(out.statistics, options.statistics);
    out.written.push_back(options.statistics);
  }
  return out;
}

}  // namespace detail

/// Solves `scene` and writes the outputs `options` asks for (see BakeOptions); returns how the
/// solve ended, the statistics and what was written.
///
/// Checks the options first (check_bake_options), so bad ones throw hrad::Error before any work.
/// A solve that reaches its iteration limit still writes its outputs (status iteration_limit);
/// a cancelled one (options.progress returned false) writes nothing further. Throws hrad::Error
/// when an output cannot be written (naming the file) or a classic solve's matrix would exceed
/// its memory limit (before anything large is allocated). Outputs are written atomically.
/// Results are the same for any thread count.
inline BakeResult bake(const Scene& scene, const BakeOptions& options) {
  check_bake_options(scene, options);
  // Every TBB loop inside, the render's too, runs on at most options.threads threads.
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  return arena.execute([&] { return detail::bake_in_arena(scene, options); });
}

}  // namespace hrad
