// The statistics (core/statistics.hpp) of a classic solve, from the solver: as for the
// hierarchical solver (hierarchical/statistics.hpp), so the two sit side by side in one JSON
// schema. Elements and leaves are the N uniform elements; links are the form factors the solve
// uses (gathering: the N² matrix entries; progressive: none are kept) and bytes_per_link their
// storage (4: a float).
#pragma once

#include <cstddef>

#include "hrad/classic/gathering.hpp"
#include "hrad/classic/progressive.hpp"
#include "hrad/core/solve_status.hpp"
#include "hrad/core/statistics.hpp"

namespace hrad {

namespace detail {
inline Statistics classic_statistics(const char* method, const ClassicCounts& c,
                                     const SolveResult& result) {
  Statistics st;
  st.method = method;
  st.elements = c.elements;
  st.leaves = c.elements;
  st.iterations = result.iterations;
  st.status = to_string(result.status);
  st.residual = result.residual;
  st.time_s.form_factors = c.time_form_factors;
  st.time_s.solve = c.time_solve;
  st.time_s.total = c.time_form_factors + c.time_solve;
  st.solver_bytes = c.memory_bytes;
  return st;
}
}  // namespace detail

template <class Traits, class Exec>
Statistics statistics_of(const GatheringSolver<Traits, Exec>& solver, const SolveResult& result) {
  Statistics st = detail::classic_statistics("classic", solver.counts(), result);
  st.links = solver.matrix().size();
  st.bytes_per_link = sizeof(float);
  set_energy(st, solver.energy());
  return st;
}

template <class Traits>
Statistics statistics_of(const ProgressiveSolver<Traits>& solver, const SolveResult& result) {
  Statistics st = detail::classic_statistics("progressive", solver.counts(), result);
  set_energy(st, solver.energy());
  return st;
}

}  // namespace hrad
