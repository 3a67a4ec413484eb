// Lightmaps for a scene (docs/design.md, "outputs: lightmaps"): one float EXR of radiosity per surface
// that has lightmap coordinates (glTF TEXCOORD_1), baked by bake_lightmap, and a lightmaps.json
// that lists them. Every file is written atomically (write_output).
#pragma once

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>

#include "hrad/bake/lightmap.hpp"
#include "hrad/core/error.hpp"
#include "hrad/core/version.hpp"
#include "hrad/io/output_file.hpp"
#include "hrad/io/exr.hpp"
#include "hrad/openmesh/scene.hpp"

namespace hrad {

/// How write_lightmaps() sizes and bakes the maps.
///
/// | field      | type            | default | meaning                                               |
/// |------------|-----------------|---------|-------------------------------------------------------|
/// | texel_size | double          | 0       | texel edge in scene units; 0: scene.size() / 256      |
/// | max_size   | int             | 4096    | largest map edge; a surface that asks for more gets it |
/// | bake       | LightmapOptions |         | samples per texel, padding                            |
struct LightmapsOptions {
  double texel_size = 0.0;
  int max_size = 4096;
  LightmapOptions bake;
};

/// One written lightmap.
struct LightmapFile {
  std::uint32_t surface = 0;
  std::string name;  ///< the surface's
  std::string file;  ///< its file name in the directory
  int width = 0, height = 0;
  double texel_size = 0.0;  ///< the texel edge achieved, in scene units (√(area / uv area) / size)
  std::size_t covered = 0, padded = 0;
};

struct LightmapsReport {
  double texel_size = 0.0;  ///< the texel size asked for, in scene units
  std::vector<LightmapFile> maps;
  std::size_t samples = 0;
  /// options.bake.progress said to stop: the maps listed were written, the rest and the index
  /// (lightmaps.json) were not.
  bool cancelled = false;
};

/// The triangles of surface `surface` of `scene` in its lightmap (the mesh faces with their
/// TEXCOORD_1, a quad as two triangles along its 0-2 diagonal), each with its index in
/// scene.faces(). Empty when the surface has no lightmap coordinates.
inline std::vector<LightmapTriangle> lightmap_triangles(const Scene& scene, std::uint32_t surface) {
  std::vector<LightmapTriangle> out;
  if (!scene.surfaces()[surface].has_uv1) return out;
  // scene.faces() is in surface order: the surface's faces are one range.
  const auto faces = scene.faces();
  const auto first = std::lower_bound(faces.begin(), faces.end(), surface,
                                      [](const InputFace& f, std::uint32_t s) { return f.surface < s; });
  for (auto it = first; it != faces.end() && it->surface == surface; ++it) {
    const InputFace& f = *it;
    const std::array<glm::vec2, 4> uv = scene.uv1_of(f);
    const auto index = static_cast<std::uint32_t>(it - faces.begin());
    for (std::uint32_t i = 1; i + 1 < f.vertex_count; ++i)
      out.push_back({{uv[0], uv[i], uv[i + 1]}, {f.vertex[0], f.vertex[i], f.vertex[i + 1]}, index});
  }
  return out;
}

namespace detail {

// A file name from a surface name: letters, digits, '-', '_' and '.' kept, the rest '_'.
inline std::string file_stem(const std::string& name) {
  std::string out;
  for (const char c : name.substr(0, 64))
    out += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? c : '_';
  return out.empty() ? std::string("surface") : out;
}

}  // namespace detail

/// Bakes and writes a lightmap for every surface of `scene` with lightmap coordinates into
/// directory `dir` (made if missing; its parent must exist), as `lightmap_NNN_NAME.exr` (NNN the
/// surface index; linear float RGB of radiosity B in W/m², never tone-mapped), and then
/// `lightmaps.json`:
/// `{"hrad_version", "quantity", "texel_size", "maps": [{"surface", "name", "file", "width",
/// "height", "texel_size", "texels_covered", "texels_padded"}]}`.
///
/// Size: a surface's map is square, its edge √(surface area / lightmap-coordinate area) /
/// texel_size texels, rounded up, at least 4 and at most max_size. `sample(face, point)` gives
/// the radiosity at a point of a face (index into scene.faces()); it is called from this thread.
///
/// Throws hrad::Error naming the file when the directory cannot be made or written, or a
/// surface's lightmap coordinates cover no area (nothing is written for that surface, nor the
/// index). Each file is written atomically, so an existing lightmap is replaced only by a
/// complete new one. options.bake.progress, when set, is told the share of all the maps' texels
/// done; returning false stops before the next file is written (LightmapsReport::cancelled).
template <LightmapSample Sample>
LightmapsReport write_lightmaps(const Scene& scene, const std::filesystem::path& dir,
                                const Sample& sample, const LightmapsOptions& options = {}) {
  namespace fs = std::filesystem;
  HRAD_CHECK_GT(options.max_size, 0);
  LightmapsReport report;
  report.texel_size = options.texel_size > 0.0 ? options.texel_size : double(scene.size()) / 256.0;
  HRAD_CHECK_MSG(report.texel_size > 0.0 && std::isfinite(report.texel_size),
                 "the lightmap texel size must be positive, not " << report.texel_size);
  std::error_code ec;
  // A link to a directory is followed (also one to a directory still to be made), never replaced.
  const fs::path target = resolve_output(dir).path;
  fs::create_directory(target, ec);
  if (ec && !fs::is_directory(target))
    throw Error(dir.string() + ": cannot make the lightmap directory: " + ec.message());

  nlohmann::json index = {{"hrad_version", version_string},
                          {"quantity", "radiosity B in W/m^2, linear RGB (divide by pi for "
                                       "radiance); TEXCOORD_1 (0, 0) is the first texel of the "
                                       "first row"},
                          {"texel_size", report.texel_size},
                          {"maps", nlohmann::json::array()}};
  // Every surface is sized (and checked) before any file is written, so a bad surface leaves the
  // directory as it was.
  struct Planned {
    std::uint32_t surface;
    std::vector<LightmapTriangle> triangles;
    double world_per_uv;
    int size;
    std::string file;
  };
  std::vector<Planned> plan;
  for (std::uint32_t si = 0; si < scene.surfaces().size(); ++si) {
    const Surface& surface = scene.surfaces()[si];
    std::vector<LightmapTriangle> tris = lightmap_triangles(scene, si);
    if (tris.empty()) continue;
    double area = 0.0, uv_area = 0.0;
    for (const LightmapTriangle& t : tris) {
      area += 0.5 * glm::length(glm::cross(glm::dvec3(t.position[1] - t.position[0]),
                                           glm::dvec3(t.position[2] - t.position[0])));
      const glm::dvec2 e1(t.uv[1] - t.uv[0]), e2(t.uv[2] - t.uv[0]);
      uv_area += 0.5 * std::abs(e1.x * e2.y - e1.y * e2.x);
    }
    char number[16];
    std::snprintf(number, sizeof number, "%03u", si);
    const std::string file =
        std::string("lightmap_") + number + "_" + detail::file_stem(surface.name) + ".exr";
    if (!(uv_area > 0.0) || !std::isfinite(uv_area))
      throw Error((dir / file).string() + ": surface '" + surface.name +
                  "': its lightmap coordinates (TEXCOORD_1) cover no area");
    const double world_per_uv = std::sqrt(area / uv_area);
    const double edge = world_per_uv / report.texel_size;
    const int size = int(std::clamp(std::ceil(edge), 4.0, double(options.max_size)));
    plan.push_back({si, std::move(tris), world_per_uv, size, file});
  }
  // options.bake.progress is told the share of all the maps' texels, each map's as it bakes.
  double all_texels = 0.0, done_texels = 0.0;
  for (const Planned& p : plan) all_texels += double(p.size) * double(p.size);
  for (const Planned& p : plan) {
    LightmapOptions bake = options.bake;
    const double texels = double(p.size) * double(p.size);
    if (options.bake.progress)
      bake.progress = [&](double share) {
        return options.bake.progress((done_texels + share * texels) / all_texels);
      };
    const Lightmap map = bake_lightmap(p.triangles, p.size, p.size, sample, bake);
    if (map.cancelled) {
      report.cancelled = true;
      return report;
    }
    done_texels += texels;
    write_exr(map.image, dir / p.file);
    LightmapFile lf;
    lf.surface = p.surface;
    lf.name = scene.surfaces()[p.surface].name;
    lf.file = p.file;
    lf.width = lf.height = p.size;
    lf.texel_size = p.world_per_uv / p.size;
    lf.covered = map.covered;
    lf.padded = map.padded;
    report.samples += map.samples;
    index["maps"].push_back({{"surface", lf.surface},
                             {"name", lf.name},
                             {"file", lf.file},
                             {"width", lf.width},
                             {"height", lf.height},
                             {"texel_size", lf.texel_size},
                             {"texels_covered", lf.covered},
                             {"texels_padded", lf.padded}});
    report.maps.push_back(std::move(lf));
  }
  // Names that are not UTF-8 are written with U+FFFD in place of their bad bytes.
  const std::string text =
      index.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  write_output(dir / "lightmaps.json", [&](std::ostream& out) { out << text; });
  return report;
}

}  // namespace hrad
