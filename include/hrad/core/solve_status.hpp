// How a solve ended: a numerical outcome, returned rather than thrown (Eigen's ComputationInfo).
#pragma once

#include <functional>
#include <string>

namespace hrad {

enum class SolveStatus {
  converged,        ///< the largest change of B fell below the tolerance
  iteration_limit,  ///< the iteration limit came first; the solution is the last iterate
  cancelled,        ///< the progress callback asked to stop; the hierarchy is consistent
  /// refinement stopped where its next pass would have passed the memory limit
  /// (HierarchicalOptions::max_memory_bytes); B is converged on the hierarchy it had then
  memory_limit,
};

inline const char* to_string(SolveStatus s) {
  switch (s) {
    case SolveStatus::converged: return "converged";
    case SolveStatus::iteration_limit: return "iteration_limit";
    case SolveStatus::cancelled: return "cancelled";
    case SolveStatus::memory_limit: return "memory_limit";
  }
  return "unknown";
}

/// The result of a solve: how it ended, after how many gather iterations and refinement rounds,
/// and the last iteration's largest change of B (relative to the brightest emitter).
struct SolveResult {
  SolveStatus status = SolveStatus::converged;
  int iterations = 0;
  int rounds = 0;
  double residual = 0.0;
};

/// What a progress callback is told. It returns false to cancel.
struct SolveProgress {
  const char* phase = "";     ///< "link", "refine", "solve"
  int round = 0;              ///< refinement round (BF-oracle multigridding)
  int iteration = 0;          ///< gather iterations so far, in all rounds
  double residual = 0.0;      ///< the last iteration's largest change of B, relative
  std::size_t leaves = 0;
  std::size_t links = 0;
  /// The share of the phase done, in [0, 1], where it is known (the hierarchical solver's link
  /// phase, bake's enclosure test, reconstruction and outputs, the load's faces, reported in
  /// slices on large scenes); within the refine phase, the share of the current pass (in slices
  /// of at least 65 536 decisions, its first half, and 16 384 children's links, its second);
  /// negative otherwise (the end of a refine pass, whose number is not known ahead, or of a
  /// phase).
  double done = -1.0;
};

using ProgressCallback = std::function<bool(const SolveProgress&)>;

}  // namespace hrad
