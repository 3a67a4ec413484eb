// bench_tradeoff: the speed/accuracy trade of every solver, on the same scenes, measured against
// an independent reference (embree/path_reference.hpp) that no solver grades for itself.
//
//   bench_tradeoff [--quick] [--out DIR] [--scenes a,b,c] [--references-only]
//   bench_tradeoff --run SCENE METHOD A B [--quick] [--out DIR] [--images DIR]
//     one configuration; METHOD hierarchical, hierarchical-f, hierarchical-basis-error,
//     hierarchical-quadratic, hierarchical-dm (cut along the discontinuities first; --dm-min-area,
//     --dm-max-pieces), hierarchical-dm-contact (the contact lines alone),
//     hierarchical-constant, hierarchical-clusters, hierarchical-roots, classic, progressive,
//     progressive-adaptive (A the elements it starts from, B the most it may split into)
//     (A, B: ε and minimum area; for classic and progressive the elements and the hemicube's
//     resolution), hierarchical-memory (A ε, B the solver's memory limit in MB) or
//     hierarchical-rounds (A ε, B the most refinement rounds);
//     --images writes its pictures (smooth and constant), the reference's and their differences
//     as PNG;
//     --interpolation linear|cubic and --mean-sweeps N set the smooth display's options
//
// For each scene (the Cornell box, a furnished room, an open yard: tests/support/scenes.hpp):
// 1. the reference: B at area-stratified surface points and at the scene camera's pixel centres,
//    by random walks with a standard error each (cached in DIR, keyed by the scene and the mode);
// 2. runs, each in a process of its own (so that its peak memory is its own): the hierarchical
//    solver over a grid of ε and minimum area, classic gathering over N and hemicube resolution,
//    progressive shooting measured after 16, 32, 64, ... shots;
// 3. per run: time, peak memory, links, the relative L2 and L∞ luminance errors of the smooth
//    reconstruction at the points (and of constant elements), the picture's relative RMSE per
//    pixel and in 2 x 2 blocks (smooth and constant; the blocks' mean bias), the energy balance,
//    beside the reference's own noise floor. Points on emitters, and pixels on or beside them,
//    are left out: their B is mostly their own E, known exactly, which would swamp the sums;
// 4. per scene and method: the least time to reach 5, 2 and 1 % luminance L2 error (the noise
//    removed in quadrature), and the speed-up of hierarchical over classic at equal error;
// 5. scaling: links and time against leaves, with log-log slopes.
// Writes DIR/tradeoff.csv, DIR/tradeoff_targets.csv and DIR/scaling.csv; plot_tradeoff.py draws
// them. Prints everything; asserts nothing.
#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include <tbb/parallel_for.h>

#include <hrad/classic.hpp>
#include <hrad/core.hpp>
#include <hrad/embree.hpp>
#include <hrad/io/exr.hpp>
#include <hrad/io/png.hpp>
#include <hrad/openmesh.hpp>
#include <hrad/pipeline/peak_memory.hpp>

#include "../tests/support/scenes.hpp"

namespace fs = std::filesystem;
using clock_type = std::chrono::steady_clock;

namespace {

double seconds_since(clock_type::time_point t) {
  return std::chrono::duration<double>(clock_type::now() - t).count();
}

double peak_mb() { return double(hrad::peak_memory_bytes()) / double(1 << 20); }

// How much work the reference and the image take: quick for make bench, full for RESULTS.md.
struct Mode {
  bool quick = true;
  std::size_t points() const { return quick ? 1000 : 2000; }
  int paths() const { return quick ? 16384 : 65536; }
  int image_width() const { return quick ? 64 : 128; }
  int image_paths() const { return quick ? 2048 : 8192; }
  const char* name() const { return quick ? "quick" : "full"; }
};

// The reference of one scene: B and its standard error at the points, and the image's radiance
// and its standard error per pixel.
struct Reference {
  std::vector<hrad::SurfaceSample> points;
  std::vector<glm::dvec3> b, b_err;
  int width = 0, height = 0;
  std::vector<glm::dvec3> image, image_err;
};

int image_height(const hrad::Scene& scene, int width) {
  return std::max(1, int(std::lround(width / scene.cameras()[0].aspect)));
}

// The cache's name carries a version: bump it when a scene or the estimator changes, so an old
// reference is never read as a new one.
constexpr const char* kReferenceVersion = "v2";

fs::path reference_path(const fs::path& dir, const std::string& scene, const Mode& m) {
  return dir / ("reference_" + scene + "_" + m.name() + "_" + kReferenceVersion + ".txt");
}

void save_reference(const Reference& r, const fs::path& path) {
  // Written beside, then renamed: an interrupted run leaves no half reference to be read later.
  const fs::path tmp = path.string() + ".tmp";
  std::ofstream out(tmp);
  out.precision(17);
  out << r.points.size() << ' ' << r.width << ' ' << r.height << '\n';
  for (std::size_t i = 0; i < r.points.size(); ++i)
    out << r.points[i].face << ' ' << r.points[i].point.x << ' ' << r.points[i].point.y << ' '
        << r.points[i].point.z << ' ' << r.b[i].x << ' ' << r.b[i].y << ' ' << r.b[i].z << ' '
        << r.b_err[i].x << ' ' << r.b_err[i].y << ' ' << r.b_err[i].z << '\n';
  for (std::size_t i = 0; i < r.image.size(); ++i)
    out << r.image[i].x << ' ' << r.image[i].y << ' ' << r.image[i].z << ' ' << r.image_err[i].x
        << ' ' << r.image_err[i].y << ' ' << r.image_err[i].z << '\n';
  out.close();
  if (!out) throw hrad::Error(tmp.string() + ": cannot write the reference");
  fs::rename(tmp, path);
}

bool load_reference(Reference& r, const fs::path& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  if (!(in >> n >> r.width >> r.height)) return false;
  r.points.resize(n);
  r.b.resize(n);
  r.b_err.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    in >> r.points[i].face >> r.points[i].point.x >> r.points[i].point.y >> r.points[i].point.z >>
        r.b[i].x >> r.b[i].y >> r.b[i].z >> r.b_err[i].x >> r.b_err[i].y >> r.b_err[i].z;
  const std::size_t pixels = std::size_t(r.width) * std::size_t(r.height);
  r.image.resize(pixels);
  r.image_err.resize(pixels);
  for (std::size_t i = 0; i < pixels; ++i)
    in >> r.image[i].x >> r.image[i].y >> r.image[i].z >> r.image_err[i].x >> r.image_err[i].y >>
        r.image_err[i].z;
  return bool(in);
}

// Radiance B/π through each pixel centre of the scene camera: `shade(face, point, front)`.
template <class Shade>
std::vector<glm::dvec3> pixel_values(const hrad::EmbreeVisibility& vis, const hrad::Scene& scene,
                                     int width, const Shade& shade) {
  hrad::RenderOptions ro;
  ro.width = width;
  ro.height = image_height(scene, width);
  ro.spp = 1;
  ro.jitter = false;
  const hrad::Image img = hrad::render(vis, scene.faces(), scene.cameras()[0], shade, ro);
  std::vector<glm::dvec3> out;
  for (const glm::vec3& p : img.pixels()) out.emplace_back(p);
  return out;
}

Reference make_reference(const hrad::Scene& scene, const Mode& m) {
  const hrad::EmbreeVisibility vis(scene.faces());
  hrad::PathReferenceOptions po;
  po.paths = m.paths();
  const hrad::PathReference ref(vis, scene.faces(), scene.materials(), po);
  Reference r;
  // Points on the faces that do not emit: an emitter's B is mostly its own E, which every solver
  // knows exactly, and its square would swamp the sums of the relative errors.
  std::vector<hrad::InputFace> lit;
  std::vector<std::uint32_t> index;
  for (std::uint32_t f = 0; f < scene.faces().size(); ++f)
    if (!scene.material_of(scene.faces()[f]).emits()) {
      lit.push_back(scene.faces()[f]);
      index.push_back(f);
    }
  r.points = hrad::stratified_surface_samples(lit, m.points(), 2026);
  for (hrad::SurfaceSample& p : r.points) p.face = index[p.face];
  r.b.resize(r.points.size());
  r.b_err.resize(r.points.size());
  tbb::parallel_for(std::size_t(0), r.points.size(), [&](std::size_t i) {
    const hrad::SurfaceSample& s = r.points[i];
    const hrad::ReferenceEstimate e =
        ref.radiosity(s.face, s.point, false, hrad::PathReference::stream_of(s.face, s.point));
    r.b[i] = e.mean;
    r.b_err[i] = e.std_error;
  });
  hrad::PathReferenceOptions pi = po;
  pi.paths = m.image_paths();
  const hrad::PathReference iref(vis, scene.faces(), scene.materials(), pi);
  const double inv_pi = 1.0 / std::numbers::pi;
  auto estimate = [&](std::uint32_t face, glm::vec3 p, bool front) {
    if (scene.material_of(scene.faces()[face]).emits()) return hrad::ReferenceEstimate{};
    return iref.radiosity(face, p, !front, hrad::PathReference::stream_of(face, p));
  };
  r.width = m.image_width();
  r.height = image_height(scene, r.width);
  // One walk set per pixel: the first pass (the means) keeps each hit's standard error, which
  // the second pass, hitting the same points (pixel centres, no jitter), only looks up.
  std::mutex mutex;
  std::map<std::array<std::uint32_t, 4>, glm::dvec3> errors;
  auto key = [](std::uint32_t f, const glm::vec3& p) {
    return std::array<std::uint32_t, 4>{f, std::bit_cast<std::uint32_t>(p.x),
                                        std::bit_cast<std::uint32_t>(p.y),
                                        std::bit_cast<std::uint32_t>(p.z)};
  };
  r.image = pixel_values(vis, scene, r.width, [&](std::uint32_t f, glm::vec3 p, bool front) {
    const hrad::ReferenceEstimate e = estimate(f, p, front);
    const std::lock_guard<std::mutex> lock(mutex);
    errors[key(f, p)] = e.std_error;
    return glm::vec3(e.mean * inv_pi);
  });
  r.image_err = pixel_values(vis, scene, r.width, [&](std::uint32_t f, glm::vec3 p, bool) {
    const std::lock_guard<std::mutex> lock(mutex);
    return glm::vec3(errors.at(key(f, p)) * inv_pi);
  });
  return r;
}

// One measured configuration (a CSV row).
struct Row {
  std::string scene, method;
  double eps = 0, min_area = 0;
  std::size_t elements = 0;
  int hemicube = 0, shots = 0;
  double time = 0, setup = 0, solve = 0, peak = 0, solver_mb = 0;
  std::size_t leaves = 0, links = 0, bytes_per_link = 0;
  hrad::ErrorMetrics points, constant, image;
  // The picture as RenderPark's figures are measured: luminance in 2 x 2 blocks of pixels, a
  // block left out when one of its pixels shows an emitter, touches one (8 neighbours) or sees
  // nothing; smooth (the default display) and constant elements. `bias`: the blocks' mean
  // relative luminance difference, Σ (s − r) / Σ r.
  hrad::ErrorMetrics blocks, blocks_constant;
  double bias = 0, bias_constant = 0;
  double balance = 0;
  std::string status;
  // The picture's error in 2 x 2 blocks near a shadow boundary on the floor (a band 2 cm wide
  // in the Cornell box around every VE and EV segment of find_discontinuities there, whichever
  // the solver; measure() says how wide elsewhere), smooth and constant; `band_blocks`: how many
  // blocks that is.
  hrad::ErrorMetrics band, band_constant;
  std::size_t band_blocks = 0;
  // The same within the same distance of a contact line on the floor (the blocks' bases).
  hrad::ErrorMetrics base;
  std::size_t base_blocks = 0;
};

const char* kHeader =
    "scene,method,eps,min_area,elements,hemicube,shots,time_s,setup_s,solve_s,peak_mb,solver_mb,"
    "leaves,links,bytes_per_link,l2_lum,l2_lum_corrected,noise_l2_lum,linf_lum,l2_r,l2_g,l2_b,"
    "l2_lum_constant,image_rmse,image_rmse_corrected,image_noise,balance_error,status,"
    "blocks_rmse_corrected,blocks_rmse_constant_corrected,blocks_noise,blocks_bias,"
    "blocks_bias_constant,band_rmse_corrected,band_rmse_constant_corrected,band_noise,band_blocks,"
    "base_rmse_corrected,base_blocks";

std::string to_csv(const Row& r) {
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "%s,%s,%.3g,%.3g,%zu,%d,%d,%.5f,%.5f,%.5f,%.2f,%.3f,%zu,%zu,%zu,%.6f,%.6f,%.6f,"
                "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.3e,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,"
                "%.6f,%.6f,%zu,%.6f,%zu",
                r.scene.c_str(), r.method.c_str(), r.eps, r.min_area, r.elements, r.hemicube,
                r.shots, r.time, r.setup, r.solve, r.peak, r.solver_mb, r.leaves, r.links,
                r.bytes_per_link, r.points.l2_luminance, r.points.corrected_l2_luminance,
                r.points.noise_l2_luminance, r.points.linf_luminance, r.points.l2.x, r.points.l2.y,
                r.points.l2.z, r.constant.l2_luminance, r.image.l2_luminance,
                r.image.corrected_l2_luminance, r.image.noise_l2_luminance, r.balance,
                r.status.c_str(), r.blocks.corrected_l2_luminance,
                r.blocks_constant.corrected_l2_luminance, r.blocks.noise_l2_luminance, r.bias,
                r.bias_constant, r.band.corrected_l2_luminance,
                r.band_constant.corrected_l2_luminance, r.band.noise_l2_luminance,
                r.band_blocks, r.base.corrected_l2_luminance, r.base_blocks);
  return buf;
}

Row from_csv(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
  Row r;
  if (f.size() < 28) return r;
  r.scene = f[0];
  r.method = f[1];
  r.eps = std::stod(f[2]);
  r.min_area = std::stod(f[3]);
  r.elements = std::stoul(f[4]);
  r.hemicube = std::stoi(f[5]);
  r.shots = std::stoi(f[6]);
  r.time = std::stod(f[7]);
  r.setup = std::stod(f[8]);
  r.solve = std::stod(f[9]);
  r.peak = std::stod(f[10]);
  r.solver_mb = std::stod(f[11]);
  r.leaves = std::stoul(f[12]);
  r.links = std::stoul(f[13]);
  r.bytes_per_link = std::stoul(f[14]);
  r.points.l2_luminance = std::stod(f[15]);
  r.points.corrected_l2_luminance = std::stod(f[16]);
  r.points.noise_l2_luminance = std::stod(f[17]);
  r.points.linf_luminance = std::stod(f[18]);
  r.points.l2 = {std::stod(f[19]), std::stod(f[20]), std::stod(f[21])};
  r.constant.l2_luminance = std::stod(f[22]);
  r.image.l2_luminance = std::stod(f[23]);
  r.image.corrected_l2_luminance = std::stod(f[24]);
  r.image.noise_l2_luminance = std::stod(f[25]);
  r.balance = std::stod(f[26]);
  r.status = f[27];
  if (f.size() >= 33) {
    r.blocks.corrected_l2_luminance = std::stod(f[28]);
    r.blocks_constant.corrected_l2_luminance = std::stod(f[29]);
    r.blocks.noise_l2_luminance = std::stod(f[30]);
    r.bias = std::stod(f[31]);
    r.bias_constant = std::stod(f[32]);
  }
  return r;
}

// Which pixels the picture's error counts: those whose centre sees a face that does not emit,
// with no emitter among their 8 neighbours (an emitter's outline is the camera's business, not
// the solver's: its pixels are mostly E, known exactly).
struct PictureMask {
  int width = 0, height = 0;
  std::vector<char> counted;  // per pixel
  std::vector<int> face;      // per pixel: the face its centre sees, −1 for none
};

PictureMask picture_mask(const hrad::EmbreeVisibility& vis, const hrad::Scene& scene, int width,
                         int height) {
  // 2: an emitter, 1: a face that does not emit, 0: nothing.
  const auto kind = pixel_values(vis, scene, width, [&](std::uint32_t f, glm::vec3, bool) {
    return glm::vec3(scene.material_of(scene.faces()[f]).emits() ? 2.0f : 1.0f);
  });
  const auto seen = pixel_values(vis, scene, width, [&](std::uint32_t f, glm::vec3, bool) {
    return glm::vec3(float(f) + 1.0f);  // exact in float below 2^24 faces
  });
  PictureMask m{width, height, std::vector<char>(kind.size(), 0), std::vector<int>(kind.size())};
  for (std::size_t i = 0; i < seen.size(); ++i) m.face[i] = int(seen[i].x) - 1;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      bool keep = kind[std::size_t(y) * width + x].x == 1.0;
      for (int dy = -1; dy <= 1 && keep; ++dy)
        for (int dx = -1; dx <= 1 && keep; ++dx) {
          const int u = x + dx, v = y + dy;
          if (u >= 0 && v >= 0 && u < width && v < height &&
              kind[std::size_t(v) * width + u].x == 2.0)
            keep = false;
        }
      m.counted[std::size_t(y) * width + x] = keep;
    }
  return m;
}

// The pixels the mask counts, one by one.
hrad::ErrorMetrics compare_pixels(std::span<const glm::dvec3> img, const Reference& ref,
                                  const PictureMask& mask) {
  std::vector<glm::dvec3> s, r, e;
  for (std::size_t i = 0; i < img.size(); ++i)
    if (mask.counted[i]) {
      s.push_back(img[i]);
      r.push_back(ref.image[i]);
      e.push_back(ref.image_err[i]);
    }
  return hrad::compare(s, r, e);
}

struct BlockErrors {
  hrad::ErrorMetrics metrics;
  double bias = 0;
};

// The means of 2 x 2 blocks of pixels that the mask counts whole (a block's standard error that
// of the mean of four independent pixels).
BlockErrors compare_blocks(std::span<const glm::dvec3> img, const Reference& ref,
                           const PictureMask& mask) {
  std::vector<glm::dvec3> s, r, e;
  double ds = 0, rs = 0;
  for (int y = 0; y + 1 < mask.height; y += 2)
    for (int x = 0; x + 1 < mask.width; x += 2) {
      const std::size_t i[4] = {std::size_t(y) * mask.width + x, std::size_t(y) * mask.width + x + 1,
                                std::size_t(y + 1) * mask.width + x,
                                std::size_t(y + 1) * mask.width + x + 1};
      if (!(mask.counted[i[0]] && mask.counted[i[1]] && mask.counted[i[2]] && mask.counted[i[3]]))
        continue;
      glm::dvec3 a(0.0), b(0.0), v(0.0);
      for (std::size_t k : i) {
        a += img[k] / 4.0;
        b += ref.image[k] / 4.0;
        v += ref.image_err[k] * ref.image_err[k] / 16.0;
      }
      s.push_back(a);
      r.push_back(b);
      e.push_back(glm::sqrt(v));
      ds += hrad::luminance(a) - hrad::luminance(b);
      rs += hrad::luminance(b);
    }
  return {hrad::compare(s, r, e), rs > 0 ? ds / rs : 0.0};
}

// --images DIR: each measured picture written beside the reference, for looking at the error.
struct PictureOutput {
  fs::path dir;
  std::string label;
};
PictureOutput g_images;

// --interpolation linear|cubic: how the smooth display fills a leaf from its corners
// (ReconstructionOptions::interpolation); --mean-sweeps N: how many sweeps take its corners
// towards the leaves' means (ReconstructionOptions::mean_sweeps).
hrad::ReconstructionOptions g_smooth;

// --dm-min-area S, --dm-max-pieces N: the discontinuity mesh's smallest piece and pieces per
// face (DiscontinuityMeshOptions) for hierarchical-dm.
hrad::DiscontinuityMeshOptions g_cut;
// --subdivide-every K, --subdivide-threshold T: progressive-adaptive's ProgressiveOptions.
hrad::ProgressiveOptions g_subdivide = [] {
  hrad::ProgressiveOptions o;
  o.subdivide_every = 16;
  return o;
}();
// --no-enclosure: the displays without the enclosure test's correction (every leaf open).
bool g_no_enclosure = false;

// The distance from p to face f's polygon, in its plane and off it.
double distance_to_face(const hrad::InputFace& f, const glm::vec3& p) {
  const glm::dvec3 n(f.normal), x(p);
  double out = 0.0;
  for (std::uint32_t i = 0; i < f.vertex_count; ++i) {
    const glm::dvec3 a(f.vertex[i]), e = glm::dvec3(f.vertex[(i + 1) % f.vertex_count]) - a;
    const glm::dvec3 k = glm::normalize(glm::cross(n, e));
    out = std::max(out, -glm::dot(k, x - a));  // beyond that edge by this much
  }
  return out + std::abs(glm::dot(n, x - glm::dvec3(f.vertex[0])));
}

// PATH.png and PATH.exr (the picture; the EXR for mitsuba_reference.py --image),
// PATH_reference.png (same exposure), PATH_difference.png (the relative luminance difference of
// each counted pixel, red where the picture is too bright, blue where too dark, full at ±20 %;
// grey where not counted) and PATH_luminance.txt (the numbers).
void write_pictures(const fs::path& path, std::span<const glm::dvec3> img, const Reference& ref,
                    const PictureMask& mask) {
  hrad::Image a(ref.width, ref.height), b(ref.width, ref.height), d(ref.width, ref.height);
  for (int y = 0; y < ref.height; ++y)
    for (int x = 0; x < ref.width; ++x) {
      const std::size_t i = std::size_t(y) * ref.width + x;
      a(x, y) = glm::vec3(img[i]);
      b(x, y) = glm::vec3(ref.image[i]);
      const double rl = hrad::luminance(ref.image[i]);
      if (!mask.counted[i] || !(rl > 0)) {
        d(x, y) = glm::vec3(0.2f);
        continue;
      }
      const float t = float(std::clamp((hrad::luminance(img[i]) - rl) / rl / 0.2, -1.0, 1.0));
      d(x, y) = t > 0 ? glm::vec3(1.0f, 1.0f - t, 1.0f - t) : glm::vec3(1.0f + t, 1.0f + t, 1.0f);
    }
  hrad::ToneMap tone;
  tone.exposure = hrad::auto_exposure(b);
  hrad::write_png(a, path.string() + ".png", tone);
  hrad::write_exr(a, path.string() + ".exr");
  hrad::write_png(b, path.string() + "_reference.png", tone);
  hrad::ToneMap unit;
  unit.exposure = 1.0f;
  hrad::write_png(d, path.string() + "_difference.png", unit);
  // The numbers behind the pictures, for scripts: x y face counted luminance reference
  // its_std_error.
  std::ofstream out(path.string() + "_luminance.txt");
  out << "x y face counted luminance reference reference_std_error\n";
  for (int y = 0; y < ref.height; ++y)
    for (int x = 0; x < ref.width; ++x) {
      const std::size_t i = std::size_t(y) * ref.width + x;
      out << x << ' ' << y << ' ' << mask.face[i] << ' ' << int(mask.counted[i]) << ' '
          << hrad::luminance(img[i]) << ' '
          << hrad::luminance(ref.image[i]) << ' ' << hrad::luminance(ref.image_err[i]) << '\n';
    }
}

// The errors of a forest's solution (any solver's), smooth and constant, against the reference.
// `enclosed`: the forest's Enclosure::leaf_enclosure (its geometry's, whatever its radiosities).
// The floor's shadow boundaries (`contacts` false: the VE and EV segments find_discontinuities
// gives on the faces of the surface named "floor") or its contact lines (true); none when there
// is no floor.
std::vector<hrad::WedgeTrace> floor_boundaries(const hrad::Scene& scene, bool contacts) {
  const hrad::EmbreeVisibility vis(scene.faces());
  const hrad::DiscontinuitySet set =
      hrad::find_discontinuities(scene.faces(), scene.materials(), vis);
  std::vector<hrad::WedgeTrace> out;
  for (const hrad::DiscontinuitySegment& d : set.segments)
    if ((d.kind == hrad::DiscontinuitySegment::Kind::contact) == contacts &&
        scene.surfaces()[scene.faces()[d.receiver].surface].name == "floor")
      out.push_back({d.a, d.b});
  return out;
}
std::vector<hrad::WedgeTrace> g_boundaries, g_contacts;

double distance_to_segment(const glm::dvec3& x, const hrad::WedgeTrace& t) {
  const glm::dvec3 d = t.b - t.a;
  const double l2 = glm::dot(d, d);
  const double u = l2 > 0.0 ? std::clamp(glm::dot(x - t.a, d) / l2, 0.0, 1.0) : 0.0;
  return glm::distance(x, t.a + u * d);
}

template <class Forest>
void measure(Row& row, const hrad::Scene& scene, const hrad::EmbreeVisibility& vis, const Forest& forest,
             const Reference& ref, const hrad::Enclosure& enclosure,
             std::span<const hrad::LeafEnclosure> enclosed) {
  // --no-enclosure: no leaf is taken to lie inside a solid (the enclosure test's correction off).
  const std::vector<hrad::LeafEnclosure> open(g_no_enclosure ? forest.nodes().size() : 0);
  if (g_no_enclosure) enclosed = open;
  const hrad::VertexRadiosity smooth(forest, scene.faces(), g_smooth, enclosed);
  // The solution as a baker samples it (enclosure_aware_sampler): a point inside a solid, such
  // as the floor under a block, gets no light (the reference gives it none either).
  const auto smooth_at = hrad::enclosure_aware_sampler(
      enclosure, forest, enclosed,
      [&](std::uint32_t leaf, const glm::vec3& p) { return smooth.value(leaf, p); });
  const hrad::ConstantRadiosity constant(forest, enclosed);
  const auto constant_at = hrad::enclosure_aware_sampler(
      enclosure, forest, enclosed,
      [&](std::uint32_t leaf, const glm::vec3& p) { return constant.value(leaf, p); });
  std::vector<glm::dvec3> s(ref.points.size()), c(ref.points.size());
  for (std::size_t i = 0; i < ref.points.size(); ++i) {
    s[i] = glm::dvec3(smooth_at(ref.points[i].face, ref.points[i].point));
    c[i] = glm::dvec3(constant_at(ref.points[i].face, ref.points[i].point));
  }
  row.points = hrad::compare(s, ref.b, ref.b_err);
  row.constant = hrad::compare(c, ref.b, ref.b_err);
  const float inv_pi = 1.0f / std::numbers::pi_v<float>;
  const auto img = pixel_values(vis, scene, ref.width, [&](std::uint32_t f, glm::vec3 p, bool front) {
    const hrad::Material& mat = scene.material_of(scene.faces()[f]);
    if ((!front && !mat.double_sided) || mat.emits()) return glm::vec3(0.0f);  // as the reference
    return smooth.at(forest.root_of_face(hrad::FaceIndex(f), !front), p) * inv_pi;
  });
  const auto img_constant =
      pixel_values(vis, scene, ref.width, [&](std::uint32_t f, glm::vec3 p, bool front) {
        const hrad::Material& mat = scene.material_of(scene.faces()[f]);
        if ((!front && !mat.double_sided) || mat.emits()) return glm::vec3(0.0f);
        return constant.at(forest.root_of_face(hrad::FaceIndex(f), !front), p) * inv_pi;
      });
  const PictureMask mask = picture_mask(vis, scene, ref.width, ref.height);
  row.image = compare_pixels(img, ref, mask);
  const BlockErrors b = compare_blocks(img, ref, mask), bc = compare_blocks(img_constant, ref, mask);
  row.blocks = b.metrics;
  row.bias = b.bias;
  row.blocks_constant = bc.metrics;
  row.bias_constant = bc.bias;
  // The band around the floor's shadow boundaries: the pixels whose point is on the floor within
  // 1/95 of the scene's diagonal of one (1 cm in the Cornell box, 7 cm in the furnished room,
  // whose pixels are 4 cm across at the reference's width).
  const double half_width = double(scene.size()) / 95.0;
  // The blocks of `img` whose pixels are all counted and see the floor within half_width of
  // one of `lines`; how many.
  auto near = [&](std::span<const hrad::WedgeTrace> lines) {
    const auto in_band =
        pixel_values(vis, scene, ref.width, [&](std::uint32_t f, glm::vec3 p, bool front) {
          if (!front || scene.surfaces()[scene.faces()[f].surface].name != "floor")
            return glm::vec3(0.0f);
          for (const hrad::WedgeTrace& t : lines)
            if (distance_to_segment(glm::dvec3(p), t) <= half_width) return glm::vec3(1.0f);
          return glm::vec3(0.0f);
        });
    PictureMask band = mask;
    for (std::size_t i = 0; i < band.counted.size(); ++i)
      band.counted[i] = band.counted[i] && in_band[i].x > 0.5;
    std::size_t blocks = 0;
    for (int y = 0; y + 1 < band.height; y += 2)
      for (int x = 0; x + 1 < band.width; x += 2) {
        const std::size_t i = std::size_t(y) * band.width + x;
        blocks += band.counted[i] && band.counted[i + 1] && band.counted[i + band.width] &&
                  band.counted[i + band.width + 1];
      }
    return std::pair{band, blocks};
  };
  const auto [band, band_blocks] = near(g_boundaries);
  row.band = compare_blocks(img, ref, band).metrics;
  row.band_constant = compare_blocks(img_constant, ref, band).metrics;
  row.band_blocks = band_blocks;
  const auto [base, base_blocks] = near(g_contacts);
  row.base = compare_blocks(img, ref, base).metrics;
  row.base_blocks = base_blocks;
  if (!g_images.dir.empty()) {
    write_pictures(g_images.dir / (g_images.label + "_smooth"), img, ref, mask);
    write_pictures(g_images.dir / (g_images.label + "_constant"), img_constant, ref, mask);
  }
}

// --run SCENE METHOD A B: one configuration, its rows printed as "ROW,..." lines.
int run_one(const std::string& scene_name, const std::string& method, double a, double b,
            const fs::path& dir, const Mode& mode) {
  const hrad::Scene input = bench::scene_by_name(scene_name);
  Reference ref;
  if (!load_reference(ref, reference_path(dir, scene_name, mode))) {
    std::fprintf(stderr, "no reference for %s in %s\n", scene_name.c_str(), dir.c_str());
    return 1;
  }
  // hierarchical-dm: the scene cut along its discontinuities first (openmesh/
  // discontinuity_mesh.hpp, segments lighter than ε left), its time counted in the run's; the
  // reference's points moved to the pieces they lie in. hierarchical-dm-contact: the contact
  // lines alone.
  std::optional<hrad::DiscontinuityMesh> cut;
  double cut_seconds = 0.0;
  if (method == "hierarchical-dm" || method == "hierarchical-dm-contact") {
    const auto t = clock_type::now();
    const hrad::EmbreeVisibility input_vis(input.faces());
    hrad::DiscontinuitySet set =
        hrad::find_discontinuities(input.faces(), input.materials(), input_vis);
    if (method == "hierarchical-dm-contact")
      std::erase_if(set.segments, [](const hrad::DiscontinuitySegment& s) {
        return s.kind != hrad::DiscontinuitySegment::Kind::contact;
      });
    hrad::DiscontinuityMeshOptions mo = g_cut;
    mo.eps = a;
    cut = hrad::discontinuity_mesh(input, set, mo);
    cut_seconds = seconds_since(t);
    std::fprintf(stderr, "%s: %zu segments, %zu cut along, %zu faces into %zu pieces, %.3f s\n",
                 scene_name.c_str(), set.segments.size(), cut->report.used,
                 cut->report.faces_cut, cut->report.pieces, cut_seconds);
    for (hrad::SurfaceSample& p : ref.points) {
      std::uint32_t best = 0;
      double nearest = HUGE_VAL;
      for (std::uint32_t g = 0; g < cut->input_face.size(); ++g) {
        if (cut->input_face[g] != p.face) continue;
        const double d = distance_to_face(cut->scene.faces()[g], p.point);
        if (d < nearest) {
          nearest = d;
          best = g;
        }
      }
      p.face = best;
    }
  }
  const hrad::Scene& scene = cut ? cut->scene : input;
  g_boundaries = floor_boundaries(input, false);
  g_contacts = floor_boundaries(input, true);
  const hrad::EmbreeVisibility vis(scene.faces());
  const hrad::Enclosure enclosure(vis, scene.faces(), scene.materials());
  Row row;
  row.scene = scene_name;
  row.method = method;
  const double emitted = [&] {
    const glm::dvec3 p = scene.emitted_power();
    return (p.x + p.y + p.z) / 3.0;
  }();
  // The energy balance with the escaping light counted by rays apart from the solution
  // (embree/escape.hpp), as the statistics report it: |emitted − absorbed − escaped| / emitted
  // of the channel means.
  auto balance = [&](const auto& solver) {
    const auto e = solver.energy();
    const hrad::EscapeEstimate esc = hrad::measure_escape(
        vis, scene.faces(), scene.materials(), solver.forest(), {}, hrad::TbbExecutor());
    const glm::dvec3 d = e.emitted - e.absorbed - esc.escaped();
    return std::abs(d.x + d.y + d.z) / 3.0 / emitted;
  };
  auto hierarchical = [&]<class Traits = hrad::DefaultTraits>(
                          auto oracle, hrad::HierarchicalOptions options = {},
                          std::type_identity<Traits> = {}) {
    row.eps = a;
    oracle.eps = a;
    if (method != "hierarchical-memory" && method != "hierarchical-rounds")
      oracle.min_area = b;  // else b was the limit or the rounds
    row.min_area = oracle.min_area;
    const auto t = clock_type::now();
    hrad::HierarchicalSolver<Traits, decltype(oracle), hrad::PointPolygonEstimator,
                             hrad::EmbreeVisibility, hrad::TbbExecutor>
        solver(scene.faces(), scene.materials(), vis, oracle, options);
    const hrad::SolveResult r = solver.solve();
    row.time = seconds_since(t) + cut_seconds;
    const auto& c = solver.counts();
    row.setup = c.time_link + c.time_refine + cut_seconds;
    row.solve = c.time_solve;
    row.leaves = c.leaves;
    row.links = c.links;
    row.solver_mb = double(c.memory_bytes) / 1e6;
    row.bytes_per_link = sizeof(typename decltype(solver)::Link);
    row.status = hrad::to_string(r.status);
    row.balance = balance(solver);
    row.peak = peak_mb();
    measure(row, scene, vis, solver.forest(), ref, enclosure,
            enclosure.leaf_enclosure(solver.forest(), hrad::TbbExecutor()));
    std::printf("ROW,%s\n", to_csv(row).c_str());
  };
  if (method == "hierarchical" || method == "hierarchical-dm" ||
      method == "hierarchical-dm-contact") {
    hierarchical(hrad::BFOracle{});
  } else if (method == "hierarchical-f") {
    hierarchical(hrad::FOracle{});
  } else if (method == "hierarchical-kernel-gradient") {
    // The gradients of the kernel alone (HierarchicalOptions::visibility_gradient off).
    hrad::HierarchicalOptions o;
    o.visibility_gradient = false;
    hierarchical(hrad::BFOracle{}, o);
  } else if (method == "hierarchical-basis-error") {
    // The oracle sees what the linear field leaves of each link's deviations
    // (HierarchicalOptions::basis_error).
    hrad::HierarchicalOptions o;
    o.basis_error = true;
    hierarchical(hrad::BFOracle{}, o);
  } else if (method == "hierarchical-quadratic" || method == "hierarchical-quadratic4" ||
             method == "hierarchical-linear8" || method == "hierarchical-quadratic-rest") {
    // Each node's gathered irradiance a quadratic field (HierarchicalOptions::
    // quadratic_irradiance) from links of eight samples (hrad::QuadraticTraits), or of four
    // (quadratic4); linear8 is the linear field from links of eight; quadratic-rest the oracle
    // judging what the quadratic leaves (HierarchicalOptions::basis_error).
    hrad::HierarchicalOptions o;
    o.quadratic_irradiance = method != "hierarchical-linear8";
    o.basis_error = method == "hierarchical-quadratic-rest";
    if (method == "hierarchical-quadratic4")
      hierarchical(hrad::BFOracle{}, o);
    else
      hierarchical(hrad::BFOracle{}, o, std::type_identity<hrad::QuadraticTraits>{});
  } else if (method == "hierarchical-rounds") {
    // The default with B refinement rounds at most (HierarchicalOptions::max_rounds), the
    // oracle's minimum area its default.
    hrad::HierarchicalOptions o;
    o.max_rounds = int(b);
    if (o.max_rounds < 1) {
      std::fprintf(stderr, "hierarchical-rounds: B is the most rounds, at least 1\n");
      return 2;
    }
    hierarchical(hrad::BFOracle{}, o);
  } else if (method == "hierarchical-memory") {
    // The default held to B megabytes of solver memory (HierarchicalOptions::max_memory_bytes),
    // the oracle's minimum area its default.
    hrad::HierarchicalOptions o;
    o.max_memory_bytes = std::size_t(b * 1e6);
    if (o.max_memory_bytes == 0) {
      std::fprintf(stderr, "hierarchical-memory: B is the limit in MB, more than 0\n");
      return 2;
    }
    hierarchical(hrad::BFOracle{}, o);
  } else if (method == "hierarchical-constant") {
    // One irradiance value per node, no gradients (HierarchicalOptions::linear_irradiance off).
    hrad::HierarchicalOptions o;
    o.linear_irradiance = false;
    hierarchical(hrad::BFOracle{}, o);
  } else if (method == "hierarchical-clusters" || method == "hierarchical-roots") {
    // The BF oracle with clusters on, or every pair of roots linked: for comparing the two.
    hrad::HierarchicalOptions o;
    o.clusters = method == "hierarchical-clusters";
    hierarchical(hrad::BFOracle{}, o);
  } else if (method == "classic") {
    row.elements = std::size_t(a);
    row.hemicube = int(b);
    hrad::GatheringOptions go;
    go.elements = row.elements;
    go.hemicube.resolution = row.hemicube;
    const auto t = clock_type::now();
    hrad::GatheringSolver<hrad::DefaultTraits, hrad::TbbExecutor> solver(
        scene.faces(), scene.materials(), go, hrad::TbbExecutor());
    const hrad::SolveResult r = solver.solve();
    row.time = seconds_since(t);
    const hrad::Statistics st = hrad::statistics_of(solver, r);
    row.setup = st.time_s.form_factors;
    row.solve = st.time_s.solve;
    row.leaves = solver.size();
    row.links = st.links;
    row.solver_mb = double(st.solver_bytes) / 1e6;
    row.bytes_per_link = 4;
    row.status = st.status;
    row.balance = balance(solver);
    row.peak = peak_mb();
    measure(row, scene, vis, solver.forest(), ref, enclosure,
            enclosure.leaf_enclosure(solver.forest(), hrad::TbbExecutor()));
    std::printf("ROW,%s\n", to_csv(row).c_str());
  } else if (method == "progressive" || method == "progressive-adaptive") {
    // progressive-adaptive: A the elements to start from, B the most (ProgressiveOptions::
    // max_elements), split every 16 shots (--subdivide-every, --subdivide-threshold); the
    // 128-pixel hemicube.
    const bool adaptive = method == "progressive-adaptive";
    row.elements = std::size_t(a);
    row.hemicube = adaptive ? 128 : int(b);
    hrad::ProgressiveOptions po;
    po.elements = row.elements;
    po.hemicube.resolution = row.hemicube;
    if (adaptive) {
      po.subdivide_every = g_subdivide.subdivide_every;
      po.subdivide_threshold = g_subdivide.subdivide_threshold;
      po.max_elements = std::size_t(b);
    }
    po.tolerance = 1e-5;
    po.max_shots = mode.quick ? 8192 : 32768;
    const auto t = clock_type::now();  // meshing included, as for classic
    hrad::ProgressiveSolver<> solver(scene.faces(), scene.materials(), po);
    row.leaves = solver.size();
    // The mesh does not change as it shoots: what is enclosed is found once (not timed).
    const auto t_enclosure = clock_type::now();
    std::vector<hrad::LeafEnclosure> enclosed =
        enclosure.leaf_enclosure(solver.forest(), hrad::TbbExecutor());
    const double enclosure_time = seconds_since(t_enclosure);
    int next = 16;
    double paused = enclosure_time;  // time spent measuring, not meshing or shooting
    int last_measured = 0;
    auto snapshot = [&](const hrad::ProgressiveSolver<>& s, int shot, const char* status) {
      last_measured = shot;
      const auto t_measure = clock_type::now();
      Row snap = row;
      snap.shots = shot;
      snap.leaves = s.size();
      if (enclosed.size() != s.forest().nodes().size())  // split since: found again
        enclosed = enclosure.leaf_enclosure(s.forest(), hrad::TbbExecutor());
      snap.time = seconds_since(t) - paused;
      snap.setup = snap.time;
      snap.solver_mb = double(s.counts().memory_bytes) / 1e6;
      snap.peak = peak_mb();
      snap.status = status;
      // What a viewer of the progressive solution sees: B plus the ambient term, as constant
      // elements and as the smooth reconstruction of those values.
      hrad::PatchForest<> shown = s.forest();
      for (std::size_t k = 0; k < s.size(); ++k)
        shown.radiosity()[s.mesh().leaves()[k]] = s.displayed_radiosity(k);
      measure(snap, scene, vis, shown, ref, enclosure, enclosed);
      std::printf("ROW,%s\n", to_csv(snap).c_str());
      std::fflush(stdout);
      paused += seconds_since(t_measure);
    };
    const hrad::SolveResult r =
        solver.solve([&](const hrad::ProgressiveSolver<>& s, const hrad::ShotProgress& p) {
          if (p.shot < next) return true;
          next *= 2;
          snapshot(s, p.shot, "running");
          return true;
        });
    if (r.iterations != last_measured) snapshot(solver, r.iterations, hrad::to_string(r.status));
  } else {
    std::fprintf(stderr, "unknown method %s\n", method.c_str());
    return 2;
  }
  return 0;
}

// The least time among rows of `method` whose corrected luminance L2 error is at most `target`
// (0 when none reaches it).
double time_to(const std::vector<Row>& rows, const std::string& scene, const std::string& method,
               double target) {
  double best = 0.0;
  for (const Row& r : rows)
    if (r.scene == scene && r.method == method && r.points.corrected_l2_luminance <= target &&
        (best == 0.0 || r.time < best))
      best = r.time;
  return best;
}

double slope(const std::vector<std::pair<double, double>>& xy) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (const auto& [x, y] : xy) {
    if (!(x > 0 && y > 0)) continue;
    const double lx = std::log(x), ly = std::log(y);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
    ++n;
  }
  if (n < 2) return 0.0;
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace

int main(int argc, char** argv) {
  Mode mode;
  mode.quick = false;
  fs::path dir = HRAD_BENCH_RESULTS_DIR;
  std::vector<std::string> scenes = {"cornell", "furnished_room", "open_yard"};
  std::vector<std::string> run_args;
  bool references_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick") {
      mode.quick = true;
    } else if (a == "--references-only") {
      references_only = true;
    } else if (a == "--out" && i + 1 < argc) {
      dir = argv[++i];
    } else if (a == "--scenes" && i + 1 < argc) {
      scenes.clear();
      std::stringstream ss(argv[++i]);
      for (std::string s; std::getline(ss, s, ',');) scenes.push_back(s);
    } else if (a == "--images" && i + 1 < argc) {
      g_images.dir = argv[++i];
    } else if (a == "--interpolation" && i + 1 < argc) {
      const std::string v = argv[++i];
      if (v != "linear" && v != "cubic") {
        std::fprintf(stderr, "%s: --interpolation takes linear or cubic, not '%s'\n", argv[0],
                     v.c_str());
        return 2;
      }
      g_smooth.interpolation = v == "cubic" ? hrad::ReconstructionOptions::Interpolation::cubic
                                            : hrad::ReconstructionOptions::Interpolation::linear;
    } else if (a == "--subdivide-every" && i + 1 < argc) {
      g_subdivide.subdivide_every = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--subdivide-threshold" && i + 1 < argc) {
      g_subdivide.subdivide_threshold = std::atof(argv[++i]);
    } else if (a == "--no-enclosure") {
      g_no_enclosure = true;
    } else if (a == "--dm-min-area" && i + 1 < argc) {
      g_cut.min_area = std::atof(argv[++i]);
    } else if (a == "--dm-max-pieces" && i + 1 < argc) {
      g_cut.max_pieces = std::size_t(std::max(2, std::atoi(argv[++i])));
    } else if (a == "--mean-sweeps" && i + 1 < argc) {
      g_smooth.mean_sweeps = std::max(0, std::atoi(argv[++i]));
    } else if (a == "--run" && i + 4 < argc) {
      for (int k = 0; k < 4; ++k) run_args.push_back(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: %s [--quick] [--out DIR] [--scenes a,b,c] [--references-only]\n"
                           "       %s --run SCENE METHOD A B [--quick] [--out DIR] [--images DIR]\n"
                           "       [--interpolation linear|cubic] [--mean-sweeps N]\n",
                   argv[0], argv[0]);
      return 2;
    }
  }
  try {
    fs::create_directories(dir);
    if (!g_images.dir.empty()) {
      fs::create_directories(g_images.dir);
      if (!run_args.empty())
        g_images.label = run_args[0] + "_" + run_args[1] + "_" + run_args[2] + "_" + run_args[3];
    }
    if (!run_args.empty())
      return run_one(run_args[0], run_args[1], std::stod(run_args[2]), std::stod(run_args[3]), dir,
                     mode);

    std::printf("bench_tradeoff (%s mode): %zu reference points of %d paths, %d-pixel-wide images "
                "of %d paths a pixel; results in %s\n",
                mode.name(), mode.points(), mode.paths(), mode.image_width(), mode.image_paths(),
                dir.c_str());
    std::vector<Row> rows;
    for (const std::string& name : scenes) {
      const hrad::Scene scene = bench::scene_by_name(name);
      const fs::path rp = reference_path(dir, name, mode);
      Reference probe;
      if (!load_reference(probe, rp)) {
        const auto t = clock_type::now();
        save_reference(make_reference(scene, mode), rp);
        std::printf("%s: reference made in %.1f s (%zu faces)\n", name.c_str(), seconds_since(t),
                    scene.faces().size());
      } else {
        std::printf("%s: reference from %s\n", name.c_str(), rp.c_str());
      }
      std::fflush(stdout);
      if (references_only) continue;
      // The configurations.
      std::vector<std::pair<std::string, std::pair<double, double>>> configs;
      // Quick: the grid that brackets 5, 2 and 1 % on the Cornell box in about two minutes a
      // scene; full: one step further each way.
      const std::vector<double> eps =
          mode.quick ? std::vector<double>{1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7}
                     : std::vector<double>{1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7};
      const std::vector<double> areas = mode.quick ? std::vector<double>{1e-5, 1e-6}
                                                   : std::vector<double>{1e-4, 1e-5, 1e-6};
      for (double e : eps)
        for (double m : areas) configs.push_back({"hierarchical", {e, m}});
      // One irradiance value per node (linear irradiance off), at the default minimum area: what
      // the linear field buys at each ε.
      if (!mode.quick)
        for (double e : eps) configs.push_back({"hierarchical-constant", {e, 1e-5}});
      // The quadratic basis on links of eight samples (hrad::QuadraticTraits), at the default
      // minimum area: its curve beside the default's.
      if (!mode.quick)
        for (double e : eps) configs.push_back({"hierarchical-quadratic", {e, 1e-5}});
      // Discontinuity meshing at the default minimum area: the contact lines alone (the bake's
      // default), and with the main emitters' shadow boundaries.
      if (!mode.quick)
        for (double e : eps)
          for (const char* m : {"hierarchical-dm-contact", "hierarchical-dm"})
            configs.push_back({m, {e, 1e-5}});
      // The F-oracle (the factor's error times the receiver's area, Hanrahan et al. 1991) over its
      // ε with a minimum area that never binds: the scaling of links with leaves at a fixed error
      // per link, which the theory puts at O(n).
      for (double e : mode.quick ? std::vector<double>{3e-4, 1e-4, 3e-5, 1e-5, 3e-6}
                                 : std::vector<double>{1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6})
        configs.push_back({"hierarchical-f", {e, 1e-8}});
      const std::vector<double> ns =
          mode.quick ? std::vector<double>{250, 500, 1000, 2000, 4000, 8000}
                     : std::vector<double>{250, 500, 1000, 2000, 4000, 8000, 16000};
      for (double n : ns) configs.push_back({"classic", {n, 128}});
      for (double n : mode.quick ? std::vector<double>{1000, 4000} : ns)
        configs.push_back({"classic", {n, 64}});
      if (!mode.quick)
        for (double n : {1000.0, 4000.0}) configs.push_back({"classic", {n, 256}});
      configs.push_back({"progressive", {mode.quick ? 2000.0 : 4000.0, 128.0}});
      for (const auto& [method, ab] : configs) {
        std::ostringstream cmd;
        cmd << '"' << argv[0] << "\" --run " << name << ' ' << method << ' ' << ab.first << ' '
            << ab.second << " --out \"" << dir.string() << '"' << (mode.quick ? " --quick" : "");
        FILE* p = popen(cmd.str().c_str(), "r");
        if (!p) continue;
        char line[4096];
        while (std::fgets(line, sizeof line, p)) {
          if (std::strncmp(line, "ROW,", 4) != 0) continue;
          std::string s(line + 4);
          while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
          const Row r = from_csv(s);
          rows.push_back(r);
          std::printf("  %-12s eps %-7.2g area %-7.2g N %-5zu R %-3d shots %-5d  %8.3f s  %7.1f MB"
                      "  %7zu leaves %10zu links  L2 %.4f (noise %.4f, constant %.4f)  Linf %.3f"
                      "  image %.4f  balance %.1e\n",
                      r.method.c_str(), r.eps, r.min_area, r.elements, r.hemicube, r.shots, r.time,
                      r.peak, r.leaves, r.links, r.points.corrected_l2_luminance,
                      r.points.noise_l2_luminance, r.constant.l2_luminance,
                      r.points.linf_luminance, r.image.corrected_l2_luminance, r.balance);
          std::fflush(stdout);
        }
        const int status = pclose(p);
        if (status != 0)
          std::printf("  %s %g %g: the run failed (status %d): left out\n", method.c_str(),
                      ab.first, ab.second, status);
      }
    }

    if (references_only) return 0;
    {
      std::ofstream out(dir / "tradeoff.csv");
      out << kHeader << '\n';
      for (const Row& r : rows) out << to_csv(r) << '\n';
    }
    // Time to reach 5, 2, 1 % luminance L2 error, and the speed-up at equal error.
    std::ofstream tg(dir / "tradeoff_targets.csv");
    tg << "scene,target,hierarchical_s,classic_s,progressive_s,speedup_vs_classic\n";
    std::printf("\ntime to reach a luminance L2 error (reference noise removed in quadrature); "
                "'-' = not reached\n");
    std::printf("%-16s %7s %14s %14s %14s %10s\n", "scene", "target", "hierarchical", "classic",
                "progressive", "speed-up");
    for (const std::string& name : scenes)
      for (const double target : {0.05, 0.02, 0.01}) {
        // Hierarchical: the faster of its two oracles.
        const double hb = time_to(rows, name, "hierarchical", target);
        const double hf = time_to(rows, name, "hierarchical-f", target);
        const double h = hb > 0 && hf > 0 ? std::min(hb, hf) : std::max(hb, hf);
        const double c = time_to(rows, name, "classic", target);
        const double p = time_to(rows, name, "progressive", target);
        auto cell = [](double t) {
          char b[32];
          if (t > 0) std::snprintf(b, sizeof b, "%.3f s", t); else std::snprintf(b, sizeof b, "-");
          return std::string(b);
        };
        char speed[32] = "-";
        if (h > 0 && c > 0) std::snprintf(speed, sizeof speed, "%.0fx", c / h);
        std::printf("%-16s %6.0f%% %14s %14s %14s %10s\n", name.c_str(), target * 100,
                    cell(h).c_str(), cell(c).c_str(), cell(p).c_str(), speed);
        tg << name << ',' << target << ',' << h << ',' << c << ',' << p << ','
           << (h > 0 && c > 0 ? c / h : 0.0) << '\n';
      }
    // Scaling: links and time against leaves.
    std::ofstream sc(dir / "scaling.csv");
    sc << "scene,method,fit,slope\n";
    std::printf("\nscaling (log-log slopes against leaves/elements)\n");
    for (const std::string& name : scenes)
      for (const std::string method : {"hierarchical", "hierarchical-f", "classic"}) {
        std::vector<std::pair<double, double>> links, time;
        for (const Row& r : rows)
          if (r.scene == name && r.method == method) {
            links.emplace_back(double(r.leaves), double(r.links));
            time.emplace_back(double(r.leaves), r.time);
          }
        const double sl = slope(links), st = slope(time);
        std::printf("%-16s %-12s links %.2f  time %.2f\n", name.c_str(), method.c_str(), sl, st);
        sc << name << ',' << method << ",links," << sl << '\n'
           << name << ',' << method << ",time," << st << '\n';
      }
    std::printf("\nwrote %s, tradeoff_targets.csv and scaling.csv\n", (dir / "tradeoff.csv").c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_tradeoff: %s\n", e.what());
    return 1;
  }
  return 0;
}
