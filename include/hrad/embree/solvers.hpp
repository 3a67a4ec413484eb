// The usual solvers, spelled short: Embree visibility and TBB threads, the policies that a scene
// from a file needs (hierarchical/solver.hpp and classic/ list every policy).
//
//   const hrad::EmbreeVisibility vis(scene.faces());
//   hrad::EmbreeHierarchicalSolver<> solver(scene.faces(), scene.materials(), vis);
#pragma once

#include "hrad/classic/gathering.hpp"
#include "hrad/core/traits.hpp"
#include "hrad/embree/tbb_executor.hpp"
#include "hrad/embree/visibility.hpp"
#include "hrad/hierarchical/estimator.hpp"
#include "hrad/hierarchical/oracle.hpp"
#include "hrad/hierarchical/solver.hpp"

namespace hrad {

/// Hierarchical radiosity with Embree shadow rays on all cores (TbbExecutor; pass
/// TbbExecutor(n) as the constructor's last argument for n threads). The oracle comes first, as
/// it is the policy most often changed; then the traits (DoubleTraits, a grey colour) and the
/// form-factor estimator.
template <class Oracle = BFOracle, class Traits = DefaultTraits,
          class Estimator = PointPolygonEstimator>
using EmbreeHierarchicalSolver =
    HierarchicalSolver<Traits, Oracle, Estimator, EmbreeVisibility, TbbExecutor>;

/// Classic full-matrix gathering with its hemicubes on all cores.
template <class Traits = DefaultTraits>
using TbbGatheringSolver = GatheringSolver<Traits, TbbExecutor>;

}  // namespace hrad
