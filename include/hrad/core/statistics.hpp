// The statistics of a solve, with the names of docs/design.md's statistics JSON (io/statistics_json.hpp
// writes them; benchmarks and tests read them).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace hrad {

struct Statistics {
  std::string scene;
  std::string method = "hierarchical";
  std::size_t input_faces = 0;
  std::size_t roots = 0;          ///< root patches (hierarchical; both sides of a double-sided face)
  std::size_t merged_faces = 0;   ///< input faces merged with coplanar neighbours (hierarchical)
  std::size_t merged_roots = 0;   ///< the polygons they were merged into
  std::size_t regions_not_convex = 0;  ///< coplanar regions whose union is no convex triangle or quad
  std::size_t elements = 0;  ///< nodes of the hierarchy (all levels)
  std::size_t leaves = 0;
  std::size_t links = 0;
  std::size_t clusters = 0;       ///< clusters above the root patches (hierarchical)
  std::size_t cluster_links = 0;  ///< links with a cluster at either end (of `links`)
  std::size_t sampled_links = 0;  ///< of those, made by the sampled model of near ends
  std::uint64_t shadow_rays = 0;
  std::uint64_t shaft_culled = 0;  ///< patch links whose empty shaft spared their rays
  std::uint64_t shaft_blocked = 0;  ///< patch links dropped unrayed: one surface cut their shaft
  std::uint64_t hidden_sampled = 0;  ///< patch links whose rays were all blocked, sampled again
  std::uint64_t hidden_kept = 0;     ///< of those, the links kept: some new ray got through
  /// Discontinuity meshing (hierarchical, when asked for; openmesh/discontinuity_mesh.hpp): the
  /// segments found and cut along, the faces cut and their pieces, and the time it all took.
  struct Discontinuities {
    bool on = false;
    std::size_t segments = 0;  ///< found (after duplicates), heaviest first
    std::size_t light = 0;     ///< lighter than ε: not cut along
    std::size_t used = 0;      ///< cut at least one piece
    std::size_t limited = 0;   ///< not cut along for the smallest piece or the pieces per face
    std::size_t skipped = 0;   ///< past the segment limit, or the whole scene when too large
    std::size_t faces_cut = 0;
    std::size_t pieces = 0;
    double seconds = 0;        ///< finding and cutting
  } discontinuities;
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
    double escape = 0;          ///< counting the escaping light (embree/escape.hpp)
  } time_s;
  std::size_t peak_memory_bytes = 0;  ///< the process's peak resident set
  std::size_t solver_bytes = 0;       ///< what the hierarchy and links hold
  std::size_t bytes_per_link = 0;
  /// Power in W, the mean over the colour channels. Emitted and absorbed come from the solution
  /// (Σ A·E and Σ A·(1 − ρ)·H over the leaves); escaped is counted apart from it, by rays
  /// (embree/escape.hpp), and is NaN when it was not measured, as are the balance fields.
  /// balance_error = |emitted − absorbed − escaped| / emitted: the solution's energy error, since
  /// nothing else can make the three disagree; balance_standard_error is the count's noise in
  /// the same units, so a balance_error of a few of those is noise, not error.
  struct Energy {
    double emitted_w = 0, absorbed_w = 0;
    double escaped_w = std::numeric_limits<double>::quiet_NaN();
    double escaped_standard_error_w = std::numeric_limits<double>::quiet_NaN();
    double balance_error = std::numeric_limits<double>::quiet_NaN();
    double balance_standard_error = std::numeric_limits<double>::quiet_NaN();
    std::uint64_t escape_rays = 0;  ///< rays of the count (0: not measured)
  } energy;
  /// Every option, with the value used (as text).
  std::map<std::string, std::string> options;
  /// The frames of an animation (pipeline/animate.hpp; empty otherwise): frame 0 is the solve
  /// the fields above describe, each later one an incremental update after a move.
  struct Frame {
    int frame = 0;
    double time_s = 0;  ///< the move's update and the solve (not the picture)
    std::size_t links_reevaluated = 0;  ///< traced again, their shaft meeting the move
    std::size_t links_made = 0;         ///< made again, an end on the moved surface
    std::size_t links_merged = 0;       ///< coarsened away after the move
    std::size_t leaves = 0, links = 0;
    int iterations = 0;
    std::string status = "converged";
  };
  std::vector<Frame> frames;
};

namespace detail {
template <class V>
double channel_mean(const V& v) {
  double s = 0.0;
  for (int c = 0; c < v.length(); ++c) s += double(v[c]);
  return s / double(v.length());
}
}  // namespace detail

/// Fills st.energy's emitted and absorbed power from a forest's bookkeeping (PatchForest::Energy),
/// channels averaged. The escape is not known from the solution; set_escape gives it.
template <class Energy>
void set_energy(Statistics& st, const Energy& e) {
  st.energy.emitted_w = detail::channel_mean(e.emitted);
  st.energy.absorbed_w = detail::channel_mean(e.absorbed);
}

/// Fills st.energy's escape, counted apart from the solution (EscapeEstimate of
/// embree/escape.hpp: its escaped() and standard_error, per channel), and the balance.
template <class V>
void set_escape(Statistics& st, const V& escaped, const V& standard_error, std::uint64_t rays) {
  st.energy.escaped_w = detail::channel_mean(escaped);
  st.energy.escaped_standard_error_w = detail::channel_mean(standard_error);
  st.energy.escape_rays = rays;
  const double emitted = st.energy.emitted_w;
  st.energy.balance_error =
      emitted > 0.0 ? std::abs(emitted - st.energy.absorbed_w - st.energy.escaped_w) / emitted : 0.0;
  st.energy.balance_standard_error =
      emitted > 0.0 ? st.energy.escaped_standard_error_w / emitted : 0.0;
}

}  // namespace hrad
