// Statistics (core/statistics.hpp) as the JSON object of docs/design.md, written by write_output
// (atomically to a file, through to /dev/stdout or a pipe).
#pragma once

#include <cmath>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "hrad/core/statistics.hpp"
#include "hrad/core/version.hpp"
#include "hrad/io/output_file.hpp"

namespace hrad {

inline nlohmann::json to_json(const Statistics& s) {
  nlohmann::json j;
  j["hrad_version"] = version_string;
  j["scene"] = s.scene;
  j["method"] = s.method;
  j["input_faces"] = s.input_faces;
  j["roots"] = s.roots;
  j["merged_faces"] = s.merged_faces;
  j["merged_roots"] = s.merged_roots;
  j["regions_not_convex"] = s.regions_not_convex;
  j["elements"] = s.elements;
  j["leaves"] = s.leaves;
  j["links"] = s.links;
  j["clusters"] = s.clusters;
  j["cluster_links"] = s.cluster_links;
  j["sampled_links"] = s.sampled_links;
  j["shadow_rays"] = s.shadow_rays;
  j["shaft_culled"] = s.shaft_culled;
  j["shaft_blocked"] = s.shaft_blocked;
  j["hidden_sampled"] = s.hidden_sampled;
  j["hidden_kept"] = s.hidden_kept;
  if (s.discontinuities.on) {
    const auto& d = s.discontinuities;
    j["discontinuities"] = {{"segments", d.segments}, {"light", d.light},
                            {"used", d.used},         {"limited", d.limited},
                            {"skipped", d.skipped},   {"faces_cut", d.faces_cut},
                            {"pieces", d.pieces},     {"seconds", d.seconds}};
  }
  j["iterations"] = s.iterations;
  j["rounds"] = s.rounds;
  j["status"] = s.status;
  j["residual"] = s.residual;
  j["time_s"] = {{"load", s.time_s.load},     {"link", s.time_s.link},
                 {"refine", s.time_s.refine}, {"solve", s.time_s.solve},
                 {"render", s.time_s.render}, {"form_factors", s.time_s.form_factors},
                 {"reconstruction", s.time_s.reconstruction},
                 {"export", s.time_s.export_gltf}, {"lightmaps", s.time_s.lightmaps},
                 {"escape", s.time_s.escape},
                 {"total", s.time_s.total}};
  j["peak_memory_bytes"] = s.peak_memory_bytes;
  j["solver_bytes"] = s.solver_bytes;
  j["bytes_per_link"] = s.bytes_per_link;
  // Not measured (NaN) is null: JSON has no NaN.
  auto measured = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  j["energy"] = {{"emitted_w", s.energy.emitted_w},
                 {"absorbed_w", s.energy.absorbed_w},
                 {"escaped_w", measured(s.energy.escaped_w)},
                 {"escaped_standard_error_w", measured(s.energy.escaped_standard_error_w)},
                 {"balance_error", measured(s.energy.balance_error)},
                 {"balance_standard_error", measured(s.energy.balance_standard_error)},
                 {"escape_rays", s.energy.escape_rays}};
  j["options"] = nlohmann::json::object();
  for (const auto& [k, v] : s.options) j["options"][k] = v;
  if (!s.frames.empty()) {
    j["frames"] = nlohmann::json::array();
    for (const Statistics::Frame& f : s.frames)
      j["frames"].push_back({{"frame", f.frame},
                             {"time_s", f.time_s},
                             {"links_reevaluated", f.links_reevaluated},
                             {"links_made", f.links_made},
                             {"links_merged", f.links_merged},
                             {"leaves", f.leaves},
                             {"links", f.links},
                             {"iterations", f.iterations},
                             {"status", f.status}});
  }
  return j;
}

/// Writes the statistics as one JSON object (2-space indented) to `path` (write_output).
inline void write_statistics(const Statistics& s, const std::filesystem::path& path) {
  const std::string text =
      to_json(s).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  write_output(path, [&](std::ostream& out) { out << text; });
}

}  // namespace hrad
