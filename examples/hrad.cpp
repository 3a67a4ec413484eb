// hrad: the command line (docs/design.md, "The command line").
//
//   hrad solve SCENE [options]    SCENE: a .gltf/.glb file, or `cornell` for the built-in box
//
// Loads the scene, solves it with hierarchical radiosity, and writes what was asked for: images
// from a scene camera (linear EXR storing B/π, or a tone-mapped sRGB PNG) and the statistics JSON.
// Progress goes to stderr; a short summary to stdout; errors name the input and what is wrong and
// exit non-zero, before any work where the options alone show it.
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <memory>
#include <numbers>
#include <span>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include <hrad/hrad.hpp>
#include <hrad/io/statistics_json.hpp>

namespace {

namespace fs = std::filesystem;
using clock_type = std::chrono::steady_clock;

double seconds_since(clock_type::time_point t) {
  return std::chrono::duration<double>(clock_type::now() - t).count();
}

std::size_t peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return std::size_t(u.ru_maxrss) * 1024;  // Linux reports kilobytes
}

struct Options {
  std::string scene;
  std::string method = "hierarchical";
  std::string oracle = "bf";
  double eps = 0.0;       // 0: the oracle's default
  double min_area = 1e-5;
  double tolerance = 1e-4;
  int max_iterations = 2000;
  bool max_iterations_given = false;  // progressive: shots are not iterations; its own default
  int visibility_samples = 16;
  std::size_t elements = 1000;
  int hemicube = 128;
  int hemisphere_rays = 0;
  double max_memory_mb = 4096.0;
  std::vector<std::string> render;
  std::string reconstruction = "smooth";
  double crease = 30.0;
  int width = 512, height = 0, spp = 16;
  int camera = 0;
  std::string stats;
  std::string export_path;
  std::string lightmaps;
  double texel_size = 0.0;  // 0: the scene's size / 256
  int lightmap_samples = 4;
  float exposure = 0.0f;  // 0: automatic
  int threads = 0;
  bool quiet = false;
};

// An output file must be .exr or .png (images) or anything (stats), in a directory that exists and
// can be written: checked before the solve, so a typo costs no time.
void check_output(const std::string& path, const char* what) {
  const fs::path p(path);
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw hrad::Error(path + ": cannot write the " + what + ": directory '" + dir.string() +
                      "' does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw hrad::Error(path + ": cannot write the " + what + ": directory '" + dir.string() +
                      "' is not writable");
  if (fs::is_directory(p, ec))
    throw hrad::Error(path + ": cannot write the " + what + ": it is a directory");
}

// The same file, whether or not it exists yet: "out/./a.png", "out/a.png" and a symbolic link to
// it are one output. (Made absolute first: weakly_canonical leaves a relative path to a file that
// does not exist yet as it is, so "a.png" and "./a.png" would differ.)
bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec1, ec2;
  const fs::path ca = fs::weakly_canonical(fs::absolute(a), ec1).lexically_normal();
  const fs::path cb = fs::weakly_canonical(fs::absolute(b), ec2).lexically_normal();
  return !ec1 && !ec2 && ca == cb;
}

// Nothing the user gave is overwritten unless asked: no output may be the scene being read, and
// no two outputs the same file (the second would silently replace the first).
void check_outputs_distinct(const Options& o) {
  std::vector<std::pair<std::string, std::string>> outputs;  // path, option
  for (const std::string& r : o.render) outputs.emplace_back(r, "--render");
  if (!o.stats.empty()) outputs.emplace_back(o.stats, "--stats");
  if (!o.export_path.empty()) outputs.emplace_back(o.export_path, "--export");
  const bool scene_is_file = o.scene != "cornell";
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& [path, option] = outputs[i];
    if (scene_is_file && same_file(path, o.scene))
      throw hrad::Error(path + ": " + option + " would overwrite the scene file being solved");
    for (std::size_t k = 0; k < i; ++k)
      if (same_file(path, outputs[k].first))
        throw hrad::Error(path + ": given twice as an output (" + outputs[k].second + " and " +
                          option + "); the second would overwrite the first");
  }
}

// Images are at most this many pixels across and down: larger ones are typos (a 2,000,000-pixel
// wide image is 24 GB and would fail only after the solve).
constexpr int max_image_side = 16384;

// Progress on stderr: one line redrawn in place on a terminal, a line per phase otherwise (a log
// file gets no carriage returns), nothing with --quiet.
class Progress {
 public:
  explicit Progress(bool quiet)
      : mode_(quiet ? Mode::silent : isatty(STDERR_FILENO) ? Mode::redraw : Mode::lines) {}
  bool operator()(const hrad::SolveProgress& p) {
    const double t = seconds_since(start_);
    if (mode_ == Mode::redraw) {
      std::fprintf(stderr,
                   "\r%-6s round %d  iteration %4d  residual %.2e  leaves %zu  links %zu  %.2fs   ",
                   p.phase, p.round, p.iteration, p.residual, p.leaves, p.links, t);
      std::fflush(stderr);
    } else if (mode_ == Mode::lines && std::string(p.phase) != "solve") {
      std::fprintf(stderr, "%s: round %d, %zu leaves, %zu links, %.2fs\n", p.phase, p.round,
                   p.leaves, p.links, t);
    }
    return true;
  }
  void done() {
    if (mode_ == Mode::redraw) std::fprintf(stderr, "\n");
  }

 private:
  enum class Mode { silent, redraw, lines } mode_;
  clock_type::time_point start_ = clock_type::now();
};

// Seconds spent on each output.
struct OutputTimes {
  double reconstruction = 0.0, render = 0.0, export_gltf = 0.0, lightmaps = 0.0;
};

// The picture, the glTF export and the lightmaps, from any reconstruction of the forest
// (hrad::Reconstruction: smooth or constant).
template <class Forest, hrad::Reconstruction<hrad::Rgb> Rec>
void write_outputs(const Options& o, const hrad::Scene& scene, const hrad::EmbreeVisibility& vis,
                   const Forest& forest, const hrad::Enclosure& enclosure,
                   std::span<const hrad::LeafEnclosure> enclosed, const Rec& rec,
                   OutputTimes& times) {
  auto t = clock_type::now();
  if (!o.render.empty()) {
    const hrad::Camera& cam = scene.cameras()[std::size_t(o.camera)];
    hrad::RenderOptions ro;
    ro.width = o.width;
    ro.height = o.height;
    ro.spp = o.spp;
    const float inv_pi = 1.0f / std::numbers::pi_v<float>;
    // Images store radiance B/π. The back of a one-sided face neither emits nor reflects: black.
    auto radiance = [&](std::uint32_t face, glm::vec3 p, bool front) -> glm::vec3 {
      const hrad::Material& m = scene.materials()[scene.faces()[face].material];
      if (!front && !m.double_sided) return glm::vec3(0.0f);
      return rec.at(forest.root_of_face(face, !front), p) * inv_pi;
    };
    const hrad::Image image = hrad::render(vis, scene.faces(), cam, radiance, ro);
    for (const std::string& path : o.render) {
      if (fs::path(path).extension() == ".exr")
        hrad::write_exr(image, path);
      else
        hrad::write_png(image, path);
      if (!o.quiet) std::fprintf(stderr, "wrote %s\n", path.c_str());
    }
    times.render = seconds_since(t);
  }
  if (!o.export_path.empty()) {
    t = clock_type::now();
    hrad::GltfExportOptions eo;
    if (o.exposure > 0.0f) eo.exposure = o.exposure;
    auto corner = [&](std::uint32_t leaf, std::uint32_t k) { return rec.corner(leaf, k); };
    const hrad::GltfExportReport r = hrad::export_gltf(scene, forest, corner, o.export_path, eo);
    if (!o.quiet)
      std::fprintf(stderr, "wrote %s: %zu triangles, %zu vertices, exposure %.4g\n",
                   o.export_path.c_str(), r.triangles, r.vertices, double(r.exposure));
    times.export_gltf = seconds_since(t);
  }
  if (!o.lightmaps.empty()) {
    t = clock_type::now();
    hrad::LightmapsOptions lo;
    lo.texel_size = o.texel_size;
    lo.bake.samples_per_axis = o.lightmap_samples;
    const auto sample = hrad::enclosure_aware_sampler(
        enclosure, forest, enclosed,
        [&](std::uint32_t leaf, const glm::vec3& p) { return rec.value(leaf, p); });
    const hrad::LightmapsReport r = hrad::write_lightmaps(scene, o.lightmaps, sample, lo);
    if (r.maps.empty())
      std::fprintf(stderr, "warning: %s: no mesh has lightmap coordinates (TEXCOORD_1): "
                           "%s/lightmaps.json lists no maps\n",
                   o.scene.c_str(), o.lightmaps.c_str());
    else if (!o.quiet)
      std::fprintf(stderr, "wrote %zu lightmaps and lightmaps.json to %s (texel %.3g)\n",
                   r.maps.size(), o.lightmaps.c_str(), r.texel_size);
    times.lightmaps = seconds_since(t);
  }
}

// Writes the outputs, the statistics and the summary: the same for every method.
template <class Solver>
int finish(const Options& o, const hrad::Scene& scene, const hrad::EmbreeVisibility& vis,
           const Solver& solver, const hrad::SolveResult& result, double load_time,
           double solve_total, std::map<std::string, std::string> options) {
  OutputTimes times;
  const auto t = clock_type::now();
  // What of each leaf lies inside a solid (the floor under a box): smoothing and baking keep it
  // apart, so that neither light nor shadow leaks across a contact.
  const auto& forest = solver.forest();
  if (!o.render.empty() || !o.export_path.empty() || !o.lightmaps.empty()) {
    const hrad::Enclosure enclosure(vis, scene.faces(), scene.materials());
    const std::vector<hrad::LeafEnclosure> enclosed =
        enclosure.leaf_enclosure(forest, hrad::TbbExecutor(o.threads));
    if (o.reconstruction == "smooth") {
      // Corner radiosities interpolated over each leaf.
      const hrad::VertexRadiosity<> smooth(forest, scene.faces(),
                                           hrad::ReconstructionOptions{o.crease}, enclosed);
      times.reconstruction = seconds_since(t);
      write_outputs(o, scene, vis, forest, enclosure, enclosed, smooth, times);
    } else {
      times.reconstruction = seconds_since(t);
      write_outputs(o, scene, vis, forest, enclosure, enclosed,
                    hrad::ConstantRadiosity<>(forest, enclosed), times);
    }
  }

  hrad::Statistics st = hrad::statistics_of(solver, result);
  st.scene = scene.name();
  st.input_faces = scene.faces().size();
  st.time_s.load = load_time;
  st.time_s.reconstruction = times.reconstruction;
  st.time_s.render = times.render;
  st.time_s.export_gltf = times.export_gltf;
  st.time_s.lightmaps = times.lightmaps;
  st.time_s.total = load_time + solve_total + times.reconstruction + times.render +
                    times.export_gltf + times.lightmaps;
  st.peak_memory_bytes = peak_rss_bytes();
  options.insert({{"method", o.method},
                  {"reconstruction", o.reconstruction},
                  {"crease", std::to_string(o.crease)},
                  {"tolerance", std::to_string(o.tolerance)},
                  {"width", std::to_string(o.width)},
                  {"height", std::to_string(o.height)},
                  {"spp", std::to_string(o.spp)},
                  {"camera", std::to_string(o.camera)},
                  {"export", o.export_path},
                  {"lightmaps", o.lightmaps},
                  {"texel_size", std::to_string(o.texel_size)},
                  {"lightmap_samples", std::to_string(o.lightmap_samples)},
                  {"exposure", o.exposure > 0.0f ? std::to_string(o.exposure) : "auto"},
                  {"threads", std::to_string(o.threads)}});
  st.options = std::move(options);
  if (!o.stats.empty()) {
    hrad::write_statistics(st, o.stats);
    if (!o.quiet) std::fprintf(stderr, "wrote %s\n", o.stats.c_str());
  }
  std::printf("%s (%s): %s after %d %s, residual %.2e\n", scene.name().c_str(), st.method.c_str(),
              st.status.c_str(), st.iterations,
              st.method == "progressive" ? "shots" : "iterations", st.residual);
  // Smoothing (enclosure tests and corner fits), the glTF export and the lightmaps.
  const double outputs = st.time_s.reconstruction + st.time_s.export_gltf + st.time_s.lightmaps;
  if (st.method == "hierarchical") {
    std::printf("  %zu input faces, %zu elements, %zu leaves, %zu links (%zu bytes each), %llu "
                "shadow rays, %d refinement rounds\n",
                st.input_faces, st.elements, st.leaves, st.links, st.bytes_per_link,
                static_cast<unsigned long long>(st.shadow_rays), st.rounds);
    std::printf("  time: load %.3fs, link %.3fs, refine %.3fs, solve %.3fs, render %.3fs, other "
                "outputs %.3fs, total %.3fs\n",
                st.time_s.load, st.time_s.link, st.time_s.refine, st.time_s.solve,
                st.time_s.render, outputs, st.time_s.total);
  } else {
    std::printf("  %zu input faces, %zu elements, %zu form factors stored\n", st.input_faces,
                st.elements, st.links);
    std::printf("  time: load %.3fs, form factors %.3fs, solve %.3fs, render %.3fs, other outputs "
                "%.3fs, total %.3fs\n",
                st.time_s.load, st.time_s.form_factors, st.time_s.solve, st.time_s.render,
                outputs, st.time_s.total);
  }
  std::printf("  memory: solver %.1f MB, process peak %.1f MB; energy: emitted %.4g W, "
              "absorbed %.4g W, escaped %.4g W\n",
              double(st.solver_bytes) / 1e6, double(st.peak_memory_bytes) / 1e6,
              st.energy.emitted_w, st.energy.absorbed_w, st.energy.escaped_w);
  return result.status == hrad::SolveStatus::cancelled ? 3 : 0;
}

template <class Oracle>
int run_hierarchical(const Options& o, const hrad::Scene& scene, double load_time,
                     Oracle oracle) {
  const auto t_start = clock_type::now();
  if (o.eps > 0.0) oracle.eps = o.eps;
  oracle.min_area = o.min_area;
  hrad::HierarchicalOptions ho;
  ho.tolerance = o.tolerance;
  ho.max_iterations = o.max_iterations;
  ho.visibility_samples = o.visibility_samples;

  const hrad::EmbreeVisibility vis(scene.faces());
  hrad::HierarchicalSolver<hrad::DefaultTraits, Oracle, hrad::PointPolygonEstimator,
                           hrad::EmbreeVisibility, hrad::TbbExecutor>
      solver(scene.faces(), scene.materials(), vis, oracle, ho, {}, hrad::TbbExecutor(o.threads));
  Progress bar(o.quiet);
  const hrad::SolveResult result = solver.solve([&](const hrad::SolveProgress& p) { return bar(p); });
  bar.done();
  return finish(o, scene, vis, solver, result, load_time, seconds_since(t_start),
                {{"oracle", o.oracle},
                 {"eps", std::to_string(oracle.eps)},
                 {"min_area", std::to_string(o.min_area)},
                 {"max_iterations", std::to_string(o.max_iterations)},
                 {"visibility_samples", std::to_string(o.visibility_samples)}});
}

int run_classic(const Options& o, const hrad::Scene& scene, double load_time) {
  const auto t_start = clock_type::now();
  const hrad::EmbreeVisibility vis(scene.faces());  // for the picture
  const std::map<std::string, std::string> options = {
      {"elements", std::to_string(o.elements)},
      {"hemicube", std::to_string(o.hemicube)},
      {"hemisphere_rays", std::to_string(o.hemisphere_rays)},
      {"max_memory_mb", std::to_string(o.max_memory_mb)},
      {"max_iterations", std::to_string(o.max_iterations)}};
  if (o.method == "classic") {
    hrad::GatheringOptions go;
    go.elements = o.elements;
    go.hemicube.resolution = o.hemicube;
    go.tolerance = o.tolerance;
    go.max_iterations = o.max_iterations;
    go.max_matrix_bytes = std::size_t(o.max_memory_mb * 1e6);
    // Refuses (throws) an N whose matrix would not fit, before anything large is allocated.
    using Gathering = hrad::GatheringSolver<hrad::DefaultTraits, hrad::TbbExecutor>;
    std::unique_ptr<Gathering> made;
    try {
      made = std::make_unique<Gathering>(scene.faces(), scene.materials(), go,
                                         hrad::TbbExecutor(o.threads));
    } catch (const hrad::Error& e) {
      throw hrad::Error(o.scene + ": " + e.what());
    }
    Gathering& solver = *made;
    if (o.hemisphere_rays > 0)
      solver.set_form_factor_rows(hrad::HemisphereFactors(vis, scene.faces(), o.hemisphere_rays));
    if (!o.quiet)
      std::fprintf(stderr, "classic: %zu elements, form-factor matrix %.1f MB (limit %.0f MB)\n",
                   solver.size(), double(hrad::form_factor_matrix_bytes(solver.size())) / 1e6,
                   o.max_memory_mb);
    Progress bar(o.quiet);
    const hrad::SolveResult result =
        solver.solve([&](const hrad::SolveProgress& p) { return bar(p); });
    bar.done();
    return finish(o, scene, vis, solver, result, load_time, seconds_since(t_start), options);
  }
  hrad::ProgressiveOptions po;
  po.elements = o.elements;
  po.hemicube.resolution = o.hemicube;
  po.tolerance = o.tolerance;
  po.max_bytes = std::size_t(o.max_memory_mb * 1e6);
  if (o.max_iterations_given) po.max_shots = o.max_iterations;  // else ProgressiveOptions' default
  std::unique_ptr<hrad::ProgressiveSolver<>> made;
  try {
    made = std::make_unique<hrad::ProgressiveSolver<>>(scene.faces(), scene.materials(), po);
  } catch (const hrad::Error& e) {
    throw hrad::Error(o.scene + ": " + e.what());
  }
  hrad::ProgressiveSolver<>& solver = *made;
  if (o.hemisphere_rays > 0)
    solver.set_form_factor_rows(hrad::HemisphereFactors(vis, scene.faces(), o.hemisphere_rays));
  if (!o.quiet) std::fprintf(stderr, "progressive: %zu elements\n", solver.size());
  const bool tty = !o.quiet && isatty(STDERR_FILENO);
  const hrad::SolveResult result =
      solver.solve([&](const hrad::ProgressiveSolver<>&, const hrad::ShotProgress& p) {
        if (tty && p.shot % 64 == 0)
          std::fprintf(stderr, "\rshot %6d  unshot %.2e   ", p.shot, p.unshot);
        return true;
      });
  if (tty) std::fprintf(stderr, "\n");
  return finish(o, scene, vis, solver, result, load_time, seconds_since(t_start), options);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hrad: hierarchical radiosity on glTF scenes and the built-in Cornell box"};
  app.require_subcommand(1);
  Options o;
  CLI::App* solve = app.add_subcommand("solve", "solve a scene and write images and statistics");
  solve->add_option("SCENE", o.scene, "a .gltf/.glb file, or 'cornell' for the built-in box")
      ->required();
  solve->add_option("--method", o.method,
                    "hierarchical, classic (full-matrix gathering) or progressive (shooting)")
      ->capture_default_str();
  solve->add_option("--oracle", o.oracle, "bf (energy-weighted) or f (form factor only)")
      ->capture_default_str();
  std::ostringstream eps_help;
  eps_help << "refinement threshold, relative (bf: share of the emitted power a link's error may "
              "bring, default "
           << hrad::BFOracle{}.eps << "; f: share of the scene's area, default "
           << hrad::FOracle{}.eps << ")";
  solve->add_option("--eps", o.eps, eps_help.str());
  solve->add_option("--elements", o.elements, "classic and progressive: element count N")
      ->capture_default_str();
  solve->add_option("--hemicube", o.hemicube, "classic and progressive: hemicube resolution")
      ->capture_default_str();
  solve->add_option("--hemisphere-rays", o.hemisphere_rays,
                    "classic and progressive: form factors by this many rays per element "
                    "instead of the hemicube");
  solve->add_option("--max-memory", o.max_memory_mb,
                    "classic: largest form-factor matrix allowed, in MB; progressive: most the "
                    "elements may take")
      ->capture_default_str();
  solve->add_option("--min-area", o.min_area, "smallest element, relative to the scene's area")
      ->capture_default_str();
  solve->add_option("--tolerance", o.tolerance,
                    "converged when B changes by less than this (relative to the brightest emitter)")
      ->capture_default_str();
  solve->add_option("--max-iterations", o.max_iterations, "gather iterations at most (progressive: shots)")
      ->capture_default_str();
  solve->add_option("--visibility-samples", o.visibility_samples, "ray pairs per link")
      ->capture_default_str();
  solve->add_option("--render", o.render, "image from the scene camera: OUT.exr (linear B/π) or "
                                          "OUT.png (tone-mapped); may be given more than once");
  solve->add_option("--reconstruction", o.reconstruction,
                    "images: smooth (corner radiosities interpolated over each element) or "
                    "constant (each element flat)")
      ->capture_default_str();
  solve->add_option("--crease", o.crease,
                    "smooth: normals further apart than this many degrees are not smoothed across")
      ->capture_default_str();
  solve->add_option("--width", o.width, "image width")->capture_default_str();
  solve->add_option("--height", o.height, "image height (0: from the camera's aspect)")
      ->capture_default_str();
  solve->add_option("--spp", o.spp, "samples per pixel")->capture_default_str();
  solve->add_option("--camera", o.camera, "which of the scene's cameras")->capture_default_str();
  solve->add_option("--export", o.export_path,
                    "the solved scene as OUT.gltf or OUT.glb, radiosity per vertex (COLOR_0)");
  solve->add_option("--exposure", o.exposure,
                    "--export: COLOR_0 = exposure * B/pi, clamped to [0, 1] (default: automatic)");
  solve->add_option("--lightmaps", o.lightmaps,
                    "a float EXR lightmap of radiosity per mesh with TEXCOORD_1, and "
                    "lightmaps.json, into this directory (made if missing)");
  solve->add_option("--texel-size", o.texel_size,
                    "--lightmaps: texel edge in scene units (default: the scene's size / 256)");
  solve->add_option("--lightmap-samples", o.lightmap_samples,
                    "--lightmaps: samples per texel along each axis")
      ->capture_default_str();
  solve->add_option("--stats", o.stats, "statistics JSON to write");
  solve->add_option("--threads", o.threads, "threads (0: all cores)")->capture_default_str();
  solve->add_flag("--quiet", o.quiet, "no progress on stderr");
  CLI11_PARSE(app, argc, argv);
  o.max_iterations_given = solve->count("--max-iterations") > 0;

  try {
    // Everything the options alone can show is checked before any work.
    if (o.method != "hierarchical" && o.method != "classic" && o.method != "progressive")
      throw hrad::Error("--method " + o.method + ": unknown (hierarchical, classic, progressive)");
    if (o.elements < 1) throw hrad::Error("--elements must be at least 1");
    if (o.reconstruction != "smooth" && o.reconstruction != "constant")
      throw hrad::Error("--reconstruction " + o.reconstruction + ": unknown (smooth or constant)");
    if (!(o.crease >= 0.0 && o.crease <= 180.0))
      throw hrad::Error("--crease must be between 0 and 180 degrees");
    if (o.hemicube < 2 || o.hemicube > 4096)
      throw hrad::Error("--hemicube must be between 2 and 4096 pixels across");
    if (solve->count("--hemisphere-rays") && o.hemisphere_rays < 1)
      throw hrad::Error("--hemisphere-rays must be at least 1 (rays per element)");
    if (!(o.max_memory_mb > 0.0) || !std::isfinite(o.max_memory_mb))
      throw hrad::Error("--max-memory must be a positive number of MB");
    if (o.oracle != "bf" && o.oracle != "f")
      throw hrad::Error("--oracle " + o.oracle + ": unknown (bf or f)");
    if (!(o.eps >= 0.0) || !std::isfinite(o.eps) || (o.eps == 0.0 && solve->count("--eps")))
      throw hrad::Error("--eps must be a positive number");
    if (!(o.min_area > 0.0 && o.min_area < 1.0))
      throw hrad::Error("--min-area must be in (0, 1): a fraction of the scene's area");
    if (!(o.tolerance > 0.0 && std::isfinite(o.tolerance)))
      throw hrad::Error("--tolerance must be a positive number");
    if (o.max_iterations < 1) throw hrad::Error("--max-iterations must be at least 1");
    if (o.visibility_samples < 1) throw hrad::Error("--visibility-samples must be at least 1");
    if (o.width < 1 || o.height < 0 || o.spp < 1)
      throw hrad::Error("--width and --spp must be at least 1, --height at least 0");
    if (o.width > max_image_side || o.height > max_image_side)
      throw hrad::Error("--width and --height must be at most " + std::to_string(max_image_side) +
                        " pixels");
    if (o.spp > 4096) throw hrad::Error("--spp must be at most 4096 samples per pixel");
    if (o.threads < 0) throw hrad::Error("--threads must be 0 (all cores) or more");
    if (o.camera < 0) throw hrad::Error("--camera must be 0 or more");
    for (const std::string& r : o.render) {
      const std::string ext = fs::path(r).extension().string();
      if (ext != ".exr" && ext != ".png")
        throw hrad::Error(r + ": --render writes .exr or .png files");
      check_output(r, "image");
    }
    if (!o.stats.empty()) check_output(o.stats, "statistics");
    if (!o.export_path.empty()) {
      const std::string ext = fs::path(o.export_path).extension().string();
      if (ext != ".gltf" && ext != ".glb")
        throw hrad::Error(o.export_path + ": --export writes .gltf or .glb files");
      check_output(o.export_path, "glTF export");
    }
    if (!o.lightmaps.empty()) {
      const fs::path d(o.lightmaps);
      std::error_code ec;
      const fs::path parent = d.parent_path().empty() ? fs::path(".") : d.parent_path();
      if (fs::exists(d, ec) && !fs::is_directory(d, ec))
        throw hrad::Error(o.lightmaps + ": --lightmaps needs a directory, and this is a file");
      if (!fs::exists(d, ec) && !fs::is_directory(parent, ec))
        throw hrad::Error(o.lightmaps + ": cannot write the lightmaps: directory '" +
                          parent.string() + "' does not exist");
      if (::access((fs::exists(d, ec) ? d : parent).c_str(), W_OK) != 0)
        throw hrad::Error(o.lightmaps + ": cannot write the lightmaps: not writable");
    }
    if (solve->count("--texel-size") && !(o.texel_size > 0.0 && std::isfinite(o.texel_size)))
      throw hrad::Error("--texel-size must be a positive length in scene units");
    if (o.lightmap_samples < 1 || o.lightmap_samples > 64)
      throw hrad::Error("--lightmap-samples must be between 1 and 64");
    if (solve->count("--exposure") && !(o.exposure > 0.0f && std::isfinite(o.exposure)))
      throw hrad::Error("--exposure must be a positive number");
    check_outputs_distinct(o);

    const auto t0 = clock_type::now();
    const hrad::Scene scene = hrad::load_scene(o.scene);
    const double load_time = seconds_since(t0);
    for (const std::string& w : scene.report().warnings)
      std::fprintf(stderr, "warning: %s\n", w.c_str());
    if (!o.render.empty() && std::size_t(o.camera) >= scene.cameras().size())
      throw hrad::Error(o.scene + ": --camera " + std::to_string(o.camera) + ", but the scene has " +
                        std::to_string(scene.cameras().size()) + " cameras");
    if (!o.render.empty() && o.height == 0) {
      // The height follows from the camera's aspect ratio (hrad::render); a file's aspect of
      // 1e-6 would ask for a 512 × 512,000,000 image, after the solve.
      const hrad::Camera& cam = scene.cameras()[std::size_t(o.camera)];
      const double h = std::round(double(o.width) / double(cam.aspect));
      if (!(h <= double(max_image_side)))
        throw hrad::Error(o.scene + ": camera '" + cam.name + "' has aspect ratio " +
                          std::to_string(cam.aspect) + ", so a " + std::to_string(o.width) +
                          "-pixel-wide image would be more than " +
                          std::to_string(max_image_side) + " pixels tall; give --height");
    }
    if (o.method != "hierarchical") return run_classic(o, scene, load_time);
    if (o.oracle == "f") return run_hierarchical(o, scene, load_time, hrad::FOracle{});
    return run_hierarchical(o, scene, load_time, hrad::BFOracle{});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hrad: error: %s\n", e.what());
    return 1;
  }
}
