// The statistics of a solve, with the names of docs/design.md's statistics JSON (io/statistics_json.hpp
// writes them; benchmarks and tests read them).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

namespace hrad {

struct Statistics {
  std::string scene;
  std::string method = "hierarchical";
  std::size_t input_faces = 0;
  std::size_t elements = 0;  ///< nodes of the hierarchy (all levels)
  std::size_t leaves = 0;
  std::size_t links = 0;
  std::uint64_t shadow_rays = 0;
  int iterations = 0;
  int rounds = 0;            ///< refinement rounds
  std::string status = "converged";
  double residual = 0.0;
  struct Times {
    double load = 0, link = 0, refine = 0, solve = 0, render = 0, total = 0;  ///< seconds
    double form_factors = 0;  ///< the classic solvers' hemicubes (gathering: the whole matrix)
    double reconstruction = 0;  ///< smoothing: enclosure tests and corner fits
    double export_gltf = 0;     ///< writing the glTF export
    double lightmaps = 0;       ///< baking and writing the lightmaps
  } time_s;
  std::size_t peak_memory_bytes = 0;  ///< the process's peak resident set
  std::size_t solver_bytes = 0;       ///< what the hierarchy and links hold
  std::size_t bytes_per_link = 0;
  /// Power in W, the mean over the colour channels. Escaped is what leaves the surfaces minus what
  /// arrives on them; balance_error = |emitted − absorbed − escaped| / emitted.
  struct Energy {
    double emitted_w = 0, absorbed_w = 0, escaped_w = 0, balance_error = 0;
  } energy;
  /// Every option, with the value used (as text).
  std::map<std::string, std::string> options;
};

/// Fills st.energy from a forest's energy bookkeeping (PatchForest::Energy), channels averaged.
template <class Energy>
void set_energy(Statistics& st, const Energy& e) {
  auto mean = [](const auto& v) {
    double s = 0.0;
    for (int c = 0; c < v.length(); ++c) s += v[c];
    return s / double(v.length());
  };
  st.energy.emitted_w = mean(e.emitted);
  st.energy.absorbed_w = mean(e.absorbed);
  st.energy.escaped_w = mean(e.leaving - e.arriving);
  st.energy.balance_error =
      st.energy.emitted_w > 0.0
          ? std::abs(st.energy.emitted_w - st.energy.absorbed_w - st.energy.escaped_w) /
                st.energy.emitted_w
          : 0.0;
}

}  // namespace hrad
