// The statistics of a hierarchical solve (core/statistics.hpp) from the solver itself: one place
// that fills them, for the command line, the benchmarks and users alike.
#pragma once

#include <cmath>

#include "hrad/core/color.hpp"
#include "hrad/core/solve_status.hpp"
#include "hrad/core/statistics.hpp"
#include "hrad/hierarchical/link.hpp"

namespace hrad {

/// Counts, times, memory and energy of `solver` after `result`. What the solver does not know is
/// left for the caller: the scene's name, the input face count, load and render times, the
/// process's peak memory, the options, and time_s.total (set here to link + refine + solve).
template <class Solver>
Statistics statistics_of(const Solver& solver, const SolveResult& result) {
  const auto& c = solver.counts();
  Statistics st;
  st.method = "hierarchical";
  st.roots = c.roots;
  st.merged_faces = c.merged_faces;
  st.merged_roots = c.merged_roots;
  st.regions_not_convex = c.regions_not_convex;
  st.elements = c.elements;
  st.leaves = c.leaves;
  st.links = c.links;
  st.clusters = c.clusters;
  st.cluster_links = c.cluster_links;
  st.sampled_links = c.sampled_links;
  st.shadow_rays = c.shadow_rays;
  st.shaft_culled = c.shaft_culled;
  st.shaft_blocked = c.shaft_blocked;
  st.hidden_sampled = c.hidden_sampled;
  st.hidden_kept = c.hidden_kept;
  st.iterations = result.iterations;
  st.rounds = result.rounds;
  st.status = to_string(result.status);
  st.residual = result.residual;
  st.time_s.link = c.time_link;
  st.time_s.refine = c.time_refine;
  st.time_s.solve = c.time_solve;
  st.time_s.total = c.time_link + c.time_refine + c.time_solve;
  st.solver_bytes = c.memory_bytes;
  st.bytes_per_link = sizeof(typename Solver::Link);
  set_energy(st, solver.energy());
  return st;
}

}  // namespace hrad
