// hrad: the command line (docs/design.md, "The command line"), a parser over hrad::bake().
//
//   hrad solve SCENE [options]    SCENE: a .gltf/.glb file, or `cornell` for the built-in box
//   hrad animate SCENE --node NAME --translate DX,DY,DZ --frames K [solve's options]
//        --render OUT_%04d.png --stats OUT.json: a node moved a step a frame, each frame an
//        incremental update (dynamic radiosity), a picture per frame
//
// Loads the scene, solves it with the method asked for, and writes what was asked for: images
// from a scene camera (linear EXR storing B/π, or a tone-mapped sRGB PNG), the solved scene as
// glTF, lightmaps and the statistics JSON. Progress goes to stderr; a short summary to stdout;
// errors name the input and what is wrong and exit non-zero, before any work where the options
// alone show it. Every default is the library's own (BakeOptions and the structs it holds).
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include <hrad/hrad.hpp>

namespace {

namespace fs = std::filesystem;
using clock_type = std::chrono::steady_clock;

double seconds_since(clock_type::time_point t) {
  return std::chrono::duration<double>(clock_type::now() - t).count();
}

// What the command line reads that is not a BakeOptions field as it stands: names that map to
// enums, a camera that may be negative (refused), values given for several solvers at once.
struct Options {
  std::string scene;
  std::string method = hrad::to_string(hrad::BakeOptions{}.method);
  std::string oracle = hrad::to_string(hrad::BakeOptions{}.oracle);
  std::string reconstruction = hrad::to_string(hrad::BakeOptions{}.reconstruction);
  std::string interpolation = "cubic";
  std::string discontinuity_meshing = hrad::to_string(hrad::BakeOptions{}.discontinuity_meshing);
  double eps = 0.0;  // 0: the oracle's default
  double tolerance = hrad::HierarchicalOptions{}.tolerance;
  int max_iterations = hrad::HierarchicalOptions{}.max_iterations;
  std::size_t elements = hrad::GatheringOptions{}.elements;
  int hemicube = hrad::HemicubeOptions{}.resolution;
  double max_memory_mib = double(hrad::GatheringOptions{}.max_matrix_bytes) / double(1 << 20);
  std::vector<std::string> render;
  int camera = 0;
  float exposure = 0.0f;  // 0: automatic
  bool quiet = false;
};

// Progress on stderr: one line redrawn in place on a terminal, a line per phase otherwise (a log
// file gets no carriage returns), nothing with --quiet.
class Progress {
 public:
  explicit Progress(bool quiet)
      : mode_(quiet ? Mode::silent : isatty(STDERR_FILENO) ? Mode::redraw : Mode::lines) {}
  bool operator()(const hrad::SolveProgress& p) {
    const double t = seconds_since(start_);
    const std::string phase = p.phase;
    const bool iterating = phase == "solve" || phase == "shoot";
    // The load's phases (hrad::load_scene) and the discontinuity mesh: no leaves or links yet.
    const bool loading = phase == "read" || phase == "faces" || phase == "overlaps" ||
                         phase == "discontinuities";
    // A slice of a phase that knows its share done: the link phase (candidate links), the
    // enclosure test (leaves), the reconstruction, the load's faces.
    const bool partial = p.done >= 0.0 && p.done < 1.0;
    if (mode_ == Mode::redraw && partial) {
      std::fprintf(stderr, "\r%-14s %3.0f %% of the %s done  links %zu  %.2fs   ", p.phase,
                   100.0 * p.done, noun(phase), p.links, t);
      std::fflush(stderr);
      redrawn_ = true;
    } else if (mode_ == Mode::redraw && loading) {
      std::fprintf(stderr, "\r%-14s done  %.2fs   ", p.phase, t);
      std::fflush(stderr);
      redrawn_ = true;
    } else if (mode_ == Mode::lines && loading && !partial) {
      std::fprintf(stderr, "%s: %.2fs\n", p.phase, t);
    } else if (mode_ == Mode::redraw) {
      std::fprintf(stderr,
                   "\r%-9s round %d  iteration %4d  residual %.2e  leaves %zu  links %zu  %.2fs   ",
                   p.phase, p.round, p.iteration, p.residual, p.leaves, p.links, t);
      std::fflush(stderr);
      redrawn_ = true;
    } else if (mode_ == Mode::lines && !iterating && !partial) {
      std::fprintf(stderr, "%s: round %d, %zu leaves, %zu links, %.2fs\n", p.phase, p.round,
                   p.leaves, p.links, t);
    }
    return true;
  }
  void done() {
    if (redrawn_) std::fprintf(stderr, "\n");
    redrawn_ = false;
  }

 private:
  static const char* noun(const std::string& phase) {
    if (phase == "link") return "candidate links";
    if (phase == "refine") return "pass's links";
    if (phase == "enclosure") return "leaves";
    if (phase == "reconstruction") return "corners";
    if (phase == "export") return "export";
    if (phase == "lightmaps") return "texels";
    if (phase == "faces") return "input faces";
    if (phase == "read") return "file";
    if (phase == "overlaps") return "overlap search";
    return "phase";
  }

  enum class Mode { silent, redraw, lines } mode_;
  bool redrawn_ = false;
  clock_type::time_point start_ = clock_type::now();
};

// Whether an output goes to this process's stdout (--stats /dev/stdout, or a path naming what
// stdout is): the summary then goes to stderr, so that `--stats /dev/stdout | jq` reads JSON only.
bool output_on_stdout(const hrad::BakeOptions& bo) {
  std::vector<fs::path> paths = bo.images;
  if (!bo.gltf.empty()) paths.push_back(bo.gltf);
  if (!bo.statistics.empty()) paths.push_back(bo.statistics);
  struct stat out {};
  const bool have_out = ::fstat(1, &out) == 0;
  for (const fs::path& p : paths) {
    const hrad::OutputTarget t = hrad::resolve_output(p);
    if (t.kind == hrad::OutputKind::descriptor && t.fd == 1) return true;
    struct stat st {};
    if (have_out && t.kind != hrad::OutputKind::descriptor && ::stat(t.path.c_str(), &st) == 0 &&
        st.st_dev == out.st_dev && st.st_ino == out.st_ino)
      return true;
  }
  return false;
}

// The summary, on stdout unless an output goes there.
void print_summary(const hrad::BakeResult& r, std::FILE* f) {
  const hrad::Statistics& st = r.statistics;
  std::fprintf(f, "%s (%s): %s after %d %s, residual %.2e\n", st.scene.c_str(), st.method.c_str(),
              st.status.c_str(), st.iterations,
              st.method == "progressive" ? "shots" : "iterations", st.residual);
  // Smoothing (enclosure tests and corner fits), the glTF export and the lightmaps.
  const double outputs = st.time_s.reconstruction + st.time_s.export_gltf + st.time_s.lightmaps;
  if (st.method == "hierarchical") {
    std::fprintf(f, "  %zu input faces, %zu elements, %zu leaves, %zu links (%zu bytes each), %llu "
                "shadow rays (%llu links needed none, their shafts empty; %llu none, their shafts "
                "cut through), %d refinement rounds\n",
                st.input_faces, st.elements, st.leaves, st.links, st.bytes_per_link,
                static_cast<unsigned long long>(st.shadow_rays),
                static_cast<unsigned long long>(st.shaft_culled),
                static_cast<unsigned long long>(st.shaft_blocked), st.rounds);
    if (st.merged_faces > 0)
      std::fprintf(f, "  %zu coplanar faces merged into %zu polygons: %zu root patches\n",
                   st.merged_faces, st.merged_roots, st.roots);
    std::fprintf(f, "  time: load %.3fs, link %.3fs, refine %.3fs, solve %.3fs, render %.3fs, other "
                "outputs %.3fs, total %.3fs\n",
                st.time_s.load, st.time_s.link, st.time_s.refine, st.time_s.solve,
                st.time_s.render, outputs, st.time_s.total);
  } else {
    std::fprintf(f, "  %zu input faces, %zu elements, %zu form factors stored\n", st.input_faces,
                st.elements, st.links);
    std::fprintf(f, "  time: load %.3fs, form factors %.3fs, solve %.3fs, render %.3fs, other outputs "
                "%.3fs, total %.3fs\n",
                st.time_s.load, st.time_s.form_factors, st.time_s.solve, st.time_s.render,
                outputs, st.time_s.total);
  }
  if (st.discontinuities.on) {
    const auto& d = st.discontinuities;
    std::fprintf(f, "  discontinuities: %zu segments, %zu cut along (%zu light, %zu limited, %zu "
                 "skipped); %zu faces cut into %zu pieces; %.3fs\n", d.segments, d.used,
                 d.light, d.limited, d.skipped, d.faces_cut, d.pieces, d.seconds);
  }
  std::fprintf(f, "  memory: solver %.1f MB, process peak %.1f MB\n", double(st.solver_bytes) / 1e6,
              double(st.peak_memory_bytes) / 1e6);
  if (st.energy.escape_rays > 0)
    std::fprintf(f, "  energy: emitted %.4g W, absorbed %.4g W, escaped %.4g W (+- %.2g, %llu rays); "
                "balance error %.2e (+- %.1e)\n",
                st.energy.emitted_w, st.energy.absorbed_w, st.energy.escaped_w,
                st.energy.escaped_standard_error_w,
                static_cast<unsigned long long>(st.energy.escape_rays), st.energy.balance_error,
                st.energy.balance_standard_error);
  else
    std::fprintf(f, "  energy: emitted %.4g W, absorbed %.4g W (escape not counted)\n",
                st.energy.emitted_w, st.energy.absorbed_w);
}

// `hrad animate`: the frames, a line each on stderr, frame 0's summary and the frames' table on
// stdout.
int run_animation(const hrad::Scene& scene, const hrad::BakeOptions& bo, hrad::AnimateOptions ao,
                  const Options& o, Progress& bar) {
  ao.bake = bo;
  ao.on_frame = [&](const hrad::Statistics::Frame& f) {
    bar.done();
    if (!o.quiet)
      std::fprintf(stderr, "frame %d: %.3fs, %zu links traced again, %zu made again, %zu merged; "
                           "%zu leaves, %zu links\n",
                   f.frame, f.time_s, f.links_reevaluated, f.links_made, f.links_merged,
                   f.leaves, f.links);
    return true;
  };
  const hrad::AnimateResult a = hrad::animate(scene, ao);
  bar.done();
  if (!o.quiet)
    for (const fs::path& p : a.written) std::fprintf(stderr, "wrote %s\n", p.c_str());
  hrad::BakeResult r;
  r.solve = a.solve;
  r.statistics = a.statistics;
  std::FILE* f = output_on_stdout(bo) ? stderr : stdout;
  print_summary(r, f);
  double later = 0.0;
  for (const hrad::Statistics::Frame& x : a.statistics.frames)
    if (x.frame > 0) later += x.time_s;
  const std::size_t n = a.statistics.frames.size();
  if (n > 1)
    std::fprintf(f, "  frames: %zu; frame 0 (full solve) %.3fs, later frames %.3fs each on "
                    "average (%.1f %% of frame 0)\n",
                 n, a.statistics.frames[0].time_s, later / double(n - 1),
                 100.0 * later / double(n - 1) / a.statistics.frames[0].time_s);
  return a.solve.status == hrad::SolveStatus::cancelled ? 3 : 0;
}

// The options of `solve`, which `animate` takes too.
void add_solve_options(CLI::App* cmd, Options& o, hrad::BakeOptions& bo) {
  cmd->add_option("SCENE", o.scene, "a .gltf/.glb file, or 'cornell' for the built-in box")
      ->required();
  cmd->add_option("--method", o.method,
                    "hierarchical, classic (full-matrix gathering) or progressive (shooting)")
      ->capture_default_str();
  cmd->add_option("--oracle", o.oracle, "bf (energy-weighted) or f (form factor only)")
      ->capture_default_str();
  std::ostringstream eps_help;
  eps_help << "refinement threshold, relative (bf: share of the emitted power a link's error may "
              "bring, default "
           << hrad::BFOracle{}.eps << "; f: share of the scene's area, default "
           << hrad::FOracle{}.eps << ")";
  cmd->add_option("--eps", o.eps, eps_help.str());
  cmd->add_option("--elements", o.elements, "classic and progressive: element count N")
      ->capture_default_str();
  cmd->add_option("--subdivide-every", bo.progressive.subdivide_every,
                    "progressive: adaptive subdivision every N shots once the light is "
                    "representative: elements whose radiosity differs from a neighbour's are "
                    "split (0: the uniform mesh as it is)")
      ->capture_default_str();
  cmd->add_option("--max-elements", bo.progressive.max_elements,
                    "progressive, --subdivide-every: the most elements (0: 4 x --elements)")
      ->capture_default_str();
  cmd->add_option("--hemicube", o.hemicube, "classic and progressive: hemicube resolution")
      ->capture_default_str();
  cmd->add_option("--hemisphere-rays", bo.hemisphere_rays,
                    "classic and progressive: form factors by this many rays per element "
                    "instead of the hemicube");
  cmd->add_option("--max-memory", o.max_memory_mib,
                    "classic: largest form-factor matrix allowed, in MiB; progressive: most the "
                    "elements may take; hierarchical (only when given): most the solver may "
                    "hold, refinement stopping short of it (status memory_limit)")
      ->capture_default_str();
  cmd->add_option("--min-area", bo.min_area, "smallest element, relative to the scene's area")
      ->capture_default_str();
  cmd->add_option("--tolerance", o.tolerance,
                    "converged when B changes by less than this (relative to the brightest emitter)")
      ->capture_default_str();
  cmd->add_option("--max-iterations", o.max_iterations,
                    "gather iterations at most (progressive: shots)")
      ->capture_default_str();
  cmd->add_option("--visibility-samples", bo.hierarchical.visibility_samples,
                    "ray pairs per link")
      ->capture_default_str();
  cmd->add_option("--hidden-link-samples", bo.hierarchical.hidden_link_samples,
                    "hierarchical: ray pairs with which a link whose rays were all blocked is "
                    "sampled again before it is dropped (0: dropped at once)")
      ->capture_default_str();
  cmd->add_flag("--clusters,!--no-clusters", bo.hierarchical.clusters,
                  "hierarchical: start from a cluster hierarchy over the input faces (one link, "
                  "the whole scene to itself, opened where the light asks); --no-clusters links "
                  "every pair of faces instead (O(N^2)), for comparison")
      ->capture_default_str();
  cmd->add_flag("--merge,!--no-merge", bo.hierarchical.merge_coplanar,
                  "hierarchical: merge adjacent coplanar faces of one material into the convex "
                  "triangle or quad their union is, one root patch each (--no-merge: a root per face)")
      ->capture_default_str();
  cmd->add_flag("--sampled-clusters,!--no-sampled-clusters",
                  bo.hierarchical.sampled_cluster_links,
                  "hierarchical: link two near clusters whose kernel is even (a curved surface's "
                  "inside) by samples of it; --no-sampled-clusters opens every near pair")
      ->capture_default_str();
  cmd->add_flag("--shaft-culling,!--no-shaft-culling", bo.hierarchical.shaft_culling,
                  "hierarchical: a link whose shaft no other surface enters traces no ray (the "
                  "same solution, faster); --no-shaft-culling traces them all")
      ->capture_default_str();
  cmd->add_flag("--linear-irradiance,!--no-linear-irradiance",
                  bo.hierarchical.linear_irradiance,
                  "hierarchical: each element's gathered light is a linear field over it, pushed "
                  "down to its children, and the leaves' gradients are shown; "
                  "--no-linear-irradiance keeps one value per element")
      ->capture_default_str();
  cmd->add_flag("--visibility-gradient,!--no-visibility-gradient",
                  bo.hierarchical.visibility_gradient,
                  "hierarchical, with linear irradiance: where a shadow boundary crosses a link, "
                  "its gradient is that of the visible light, so the light falls on the side that "
                  "sees the source; --no-visibility-gradient takes the form factor's alone")
      ->capture_default_str();
  cmd->add_flag("--quadratic-irradiance,!--no-quadratic-irradiance",
                  bo.hierarchical.quadratic_irradiance,
                  "hierarchical, with linear irradiance: each element's gathered light is a "
                  "quadratic field (links of eight samples, 36 bytes); --no-quadratic-irradiance "
                  "a linear one (28 bytes)")
      ->capture_default_str();
  cmd->add_option("--discontinuity-meshing", o.discontinuity_meshing,
                    "hierarchical: first cut the faces along the contact lines (contacts: where "
                    "a solid stands on a surface), also along the main emitters' shadow "
                    "boundaries (all), where the light asks (segments weighed against eps), so "
                    "that no element straddles them; or off")
      ->capture_default_str();
  cmd->add_option("--discontinuity-min-area", bo.discontinuity_mesh.min_area,
                    "--discontinuity-meshing: the smallest piece, a share of the scene's area")
      ->capture_default_str();
  cmd->add_option("--discontinuity-max-pieces", bo.discontinuity_mesh.max_pieces,
                    "--discontinuity-meshing: the most pieces a face is cut into")
      ->capture_default_str();
  cmd->add_flag("--basis-error,!--no-basis-error", bo.hierarchical.basis_error,
                  "hierarchical, with linear irradiance: the oracle judges a link by what an "
                  "element's linear field leaves of its variation (coarser; no better on the "
                  "study scenes); --no-basis-error by all of it")
      ->capture_default_str();
  cmd->add_option("--render", o.render, "image from the scene camera: OUT.exr (linear B/π) or "
                                          "OUT.png (tone-mapped); may be given more than once");
  cmd->add_flag("--render-discontinuities", bo.render_discontinuities,
                  "--render: draw the discontinuity segments cut along (red) and the elements' "
                  "edges (grey) over the pictures");
  cmd->add_option("--reconstruction", o.reconstruction,
                    "images: smooth (corner radiosities interpolated over each element) or "
                    "constant (each element flat)")
      ->capture_default_str();
  cmd->add_option("--interpolation", o.interpolation,
                    "smooth: how an element is filled from its corners: cubic (a C1 patch from "
                    "the corners' values and gradients) or linear (Gouraud: bilinear, kinks at "
                    "every element edge)")
      ->capture_default_str();
  cmd->add_option("--crease", bo.smoothing.crease_degrees,
                    "smooth: normals further apart than this many degrees are not smoothed across")
      ->capture_default_str();
  cmd->add_option("--width", bo.render.width, "image width")->capture_default_str();
  cmd->add_option("--height", bo.render.height, "image height (0: from the camera's aspect)")
      ->capture_default_str();
  cmd->add_option("--spp", bo.render.spp, "samples per pixel")->capture_default_str();
  cmd->add_option("--camera", o.camera, "which of the scene's cameras")->capture_default_str();
  cmd->add_option("--export", bo.gltf,
                    "the solved scene as OUT.gltf or OUT.glb, radiosity per vertex (COLOR_0)");
  cmd->add_option("--exposure", o.exposure,
                    "--export: COLOR_0 = exposure * B/pi, clamped to [0, 1] (default: automatic)");
  cmd->add_option("--lightmaps", bo.lightmaps,
                    "a float EXR lightmap of radiosity per mesh with TEXCOORD_1, and "
                    "lightmaps.json, into this directory (made if missing)");
  cmd->add_option("--texel-size", bo.lightmap_options.texel_size,
                    "--lightmaps: texel edge in scene units (default: the scene's size / 256)");
  cmd->add_option("--lightmap-samples", bo.lightmap_options.bake.samples_per_axis,
                    "--lightmaps: samples per texel along each axis")
      ->capture_default_str();
  cmd->add_option("--stats", bo.statistics, "statistics JSON to write");
  cmd->add_option("--escape-rays", bo.escape.rays,
                    "rays that count the light escaping the solution, for the energy balance "
                    "(0: not counted)")
      ->capture_default_str();
  cmd->add_option("--threads", bo.threads, "threads (0: all cores)")->capture_default_str();
  cmd->add_flag("--quiet", o.quiet, "no progress on stderr");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hrad: hierarchical radiosity on glTF scenes and the built-in Cornell box"};
  app.require_subcommand(1);
  Options o;
  hrad::BakeOptions bo;
  CLI::App* solve = app.add_subcommand("solve", "solve a scene and write images and statistics");
  add_solve_options(solve, o, bo);
  hrad::AnimateOptions ao;
  std::vector<float> translate;
  CLI::App* animate = app.add_subcommand(
      "animate",
      "move a node a step a frame, each frame an incremental update of the solution (dynamic "
      "radiosity), and write a picture per frame; frame 0 is the scene as loaded");
  add_solve_options(animate, o, bo);
  animate->add_option("--node", ao.node,
                      "the glTF node (or surface, NODE:MESH) that moves; cornell: floor, "
                      "short_block, tall_block, ...")
      ->required();
  animate->add_option("--translate", translate, "DX,DY,DZ: the step a frame, in scene units")
      ->delimiter(',')
      ->expected(3)
      ->required();
  animate->add_option("--frames", ao.frames, "frames 0 .. K-1")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  try {
    CLI::App* cmd = animate->parsed() ? animate : solve;
    // Everything the options alone can show is checked before any work, with the option's name.
    if (o.method == "hierarchical")
      bo.method = hrad::Method::hierarchical;
    else if (o.method == "classic")
      bo.method = hrad::Method::classic;
    else if (o.method == "progressive")
      bo.method = hrad::Method::progressive;
    else
      throw hrad::Error("--method " + o.method + ": unknown (hierarchical, classic, progressive)");
    if (o.oracle != "bf" && o.oracle != "f")
      throw hrad::Error("--oracle " + o.oracle + ": unknown (bf or f)");
    bo.oracle = o.oracle == "f" ? hrad::OracleKind::f : hrad::OracleKind::bf;
    if (o.reconstruction != "smooth" && o.reconstruction != "constant")
      throw hrad::Error("--reconstruction " + o.reconstruction + ": unknown (smooth or constant)");
    bo.reconstruction = o.reconstruction == "smooth" ? hrad::ReconstructionKind::smooth
                                                     : hrad::ReconstructionKind::constant;
    // A moving block's contacts move with it: animate cuts nothing unless asked to.
    if (cmd == animate && !cmd->count("--discontinuity-meshing")) o.discontinuity_meshing = "off";
    if (o.discontinuity_meshing == "off")
      bo.discontinuity_meshing = hrad::DiscontinuityMeshing::off;
    else if (o.discontinuity_meshing == "contacts")
      bo.discontinuity_meshing = hrad::DiscontinuityMeshing::contacts;
    else if (o.discontinuity_meshing == "all")
      bo.discontinuity_meshing = hrad::DiscontinuityMeshing::all;
    else
      throw hrad::Error("--discontinuity-meshing " + o.discontinuity_meshing +
                        ": unknown (off, contacts or all)");
    if (o.interpolation != "cubic" && o.interpolation != "linear")
      throw hrad::Error("--interpolation " + o.interpolation + ": unknown (cubic or linear)");
    bo.smoothing.interpolation = o.interpolation == "cubic"
                                     ? hrad::ReconstructionOptions::Interpolation::cubic
                                     : hrad::ReconstructionOptions::Interpolation::linear;
    if (o.elements < 1) throw hrad::Error("--elements must be at least 1");
    if (!(bo.smoothing.crease_degrees >= 0.0 && bo.smoothing.crease_degrees <= 180.0))
      throw hrad::Error("--crease must be between 0 and 180 degrees");
    if (o.hemicube < 2 || o.hemicube > 4096)
      throw hrad::Error("--hemicube must be between 2 and 4096 pixels across");
    if (cmd->count("--hemisphere-rays") && bo.hemisphere_rays < 1)
      throw hrad::Error("--hemisphere-rays must be at least 1 (rays per element)");
    if (!(o.max_memory_mib > 0.0) || !std::isfinite(o.max_memory_mib))
      throw hrad::Error("--max-memory must be a positive number of MiB");
    if (!(o.eps >= 0.0) || !std::isfinite(o.eps) || (o.eps == 0.0 && cmd->count("--eps")))
      throw hrad::Error("--eps must be a positive number");
    if (!(bo.min_area > 0.0 && bo.min_area < 1.0))
      throw hrad::Error("--min-area must be in (0, 1): a fraction of the scene's area");
    if (!(o.tolerance > 0.0 && std::isfinite(o.tolerance)))
      throw hrad::Error("--tolerance must be a positive number");
    if (o.max_iterations < 1) throw hrad::Error("--max-iterations must be at least 1");
    if (bo.hierarchical.visibility_samples < 1)
      throw hrad::Error("--visibility-samples must be at least 1");
    if (bo.hierarchical.hidden_link_samples < 0)
      throw hrad::Error("--hidden-link-samples must be 0 or more");
    if (bo.render.width < 1 || bo.render.height < 0 || bo.render.spp < 1)
      throw hrad::Error("--width and --spp must be at least 1, --height at least 0");
    if (bo.render.width > hrad::max_image_side || bo.render.height > hrad::max_image_side)
      throw hrad::Error("--width and --height must be at most " +
                        std::to_string(hrad::max_image_side) + " pixels");
    if (bo.render.spp > 4096) throw hrad::Error("--spp must be at most 4096 samples per pixel");
    if (bo.threads < 0) throw hrad::Error("--threads must be 0 (all cores) or more");
    if (o.camera < 0) throw hrad::Error("--camera must be 0 or more");
    if (cmd->count("--texel-size") &&
        !(bo.lightmap_options.texel_size > 0.0 && std::isfinite(bo.lightmap_options.texel_size)))
      throw hrad::Error("--texel-size must be a positive length in scene units");
    if (bo.lightmap_options.bake.samples_per_axis < 1 ||
        bo.lightmap_options.bake.samples_per_axis > 64)
      throw hrad::Error("--lightmap-samples must be between 1 and 64");
    if (cmd->count("--exposure") && !(o.exposure > 0.0f && std::isfinite(o.exposure)))
      throw hrad::Error("--exposure must be a positive number");

    if (cmd->count("--eps")) bo.eps = o.eps;
    bo.hierarchical.tolerance = bo.classic.tolerance = bo.progressive.tolerance = o.tolerance;
    bo.hierarchical.max_iterations = bo.classic.max_iterations = o.max_iterations;
    // Shots are not iterations: progressive keeps its own default unless asked.
    if (cmd->count("--max-iterations")) bo.progressive.max_shots = o.max_iterations;
    bo.classic.elements = bo.progressive.elements = o.elements;
    bo.classic.hemicube.resolution = bo.progressive.hemicube.resolution = o.hemicube;
    bo.classic.max_matrix_bytes = bo.progressive.max_bytes =
        std::size_t(o.max_memory_mib * double(1 << 20));
    // The hierarchical solver grows with what the light needs, so it has no limit by default.
    if (cmd->count("--max-memory")) bo.hierarchical.max_memory_bytes = bo.classic.max_matrix_bytes;
    if (cmd == animate) {
      if (o.render.size() > 1)
        throw hrad::Error("--render: animate takes one pattern, OUT_%04d.png or .exr");
      if (!o.render.empty()) ao.render = o.render[0];
      ao.translate = glm::vec3(translate[0], translate[1], translate[2]);
    } else {
      for (const std::string& r : o.render) bo.images.emplace_back(r);
    }
    bo.camera = std::size_t(o.camera);
    if (o.exposure > 0.0f) bo.gltf_options.exposure = o.exposure;
    if (o.scene != "cornell") bo.read_only.emplace_back(o.scene);

    // The outputs' paths, before the scene is even loaded; then, with the scene, everything.
    hrad::BakeOptions outputs = bo;
    if (!ao.render.empty())
      for (int k = 0; k < std::max(ao.frames, 1); ++k)
        outputs.images.push_back(hrad::frame_path(ao.render, k));
    hrad::check_bake_outputs(outputs);
    const auto t0 = clock_type::now();
    Progress bar(o.quiet);
    const hrad::Scene scene =
        *hrad::load_scene(o.scene, [&](const hrad::SolveProgress& p) { return bar(p); });
    bar.done();
    bo.load_seconds = seconds_since(t0);
    for (const std::string& w : scene.report().warnings)
      std::fprintf(stderr, "warning: %s\n", w.c_str());

    bo.progress = [&](const hrad::SolveProgress& p) { return bar(p); };
    if (cmd == animate) return run_animation(scene, bo, ao, o, bar);
    if (!o.quiet && bo.method == hrad::Method::classic)
      std::fprintf(stderr, "classic: about %zu elements, at most %.0f MiB of form factors\n",
                   bo.classic.elements, o.max_memory_mib);
    hrad::BakeResult r = hrad::bake(scene, bo);
    bar.done();
    if (!o.quiet)
      for (const fs::path& p : r.written) std::fprintf(stderr, "wrote %s\n", p.c_str());
    if (r.gltf && !o.quiet)
      std::fprintf(stderr, "glTF export: %zu triangles, %zu vertices, exposure %.4g\n",
                   r.gltf->triangles, r.gltf->vertices, double(r.gltf->exposure));
    if (r.lightmaps && r.lightmaps->maps.empty())
      std::fprintf(stderr, "warning: %s: no mesh has lightmap coordinates (TEXCOORD_1): "
                           "%s/lightmaps.json lists no maps\n",
                   o.scene.c_str(), bo.lightmaps.c_str());
    else if (r.lightmaps && !o.quiet)
      std::fprintf(stderr, "lightmaps: %zu maps (texel %.3g)\n", r.lightmaps->maps.size(),
                   r.lightmaps->texel_size);
    print_summary(r, output_on_stdout(bo) ? stderr : stdout);
    if (r.solve.status == hrad::SolveStatus::memory_limit)
      std::fprintf(stderr, "warning: refinement stopped short of --max-memory %g MiB: the "
                           "solution is coarser than --eps asks\n", o.max_memory_mib);
    return r.solve.status == hrad::SolveStatus::cancelled ? 3 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hrad: error: %s\n", e.what());
    return 1;
  }
}
