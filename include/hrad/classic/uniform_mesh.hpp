// Uniform meshing for the classic back end: every root patch of a PatchForest subdivided to the
// depth that brings its leaves closest to one target area, so N elements of about the same size
// cover the scene. They are leaves of the same forest the hierarchical solver refines, so
// rendering, sampling, export and statistics are shared between the two.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "hrad/core/check.hpp"
#include "hrad/core/patch_forest.hpp"

namespace hrad {

/// The depth mesh_uniformly gives each root of a forest, and the element count they make: known
/// before anything is subdivided, so a caller can refuse a count that would not fit.
struct UniformMeshPlan {
  std::vector<int> depth;  ///< per root
  std::size_t elements = 0;
};

/// Plans a uniform mesh of about `target` elements of about one size: each root first to the
/// depth whose leaf area is at most total_area / target's four times over (⌊log₄(A_root / a)⌋),
/// then, while it brings the count nearer the target, the root with the largest leaves one level
/// deeper (ties to the lower root). Leaf areas then differ by a factor of 4 at most between roots
/// of equal area.
template <class Traits>
UniformMeshPlan plan_uniform_mesh(const PatchForest<Traits>& forest, std::size_t target) {
  HRAD_CHECK_GT(target, 0u);
  const double element_area = forest.total_area() / double(target);
  const auto roots = static_cast<std::uint32_t>(forest.roots().size());
  constexpr int max_depth = PatchForest<Traits>::max_depth;
  UniformMeshPlan plan;
  plan.depth.assign(roots, 0);
  std::vector<int>& depth = plan.depth;
  double count = 0.0;
  for (std::uint32_t r = 0; r < roots; ++r) {
    HRAD_CHECK_MSG(forest.node(forest.root_node(RootIndex(r))).is_leaf(),
                   "a uniform mesh needs an unrefined forest");
    const double ratio = double(forest.node(forest.root_node(RootIndex(r))).area) / element_area;
    depth[r] = ratio > 1.0 ? std::min(max_depth, int(std::floor(std::log(ratio) / std::log(4.0))))
                           : 0;
    count += std::pow(4.0, depth[r]);
  }
  for (;;) {
    std::uint32_t best = roots;
    double largest = 0.0;
    for (std::uint32_t r = 0; r < roots; ++r) {
      const double leaf =
          double(forest.node(forest.root_node(RootIndex(r))).area) / std::pow(4.0, depth[r]);
      if (depth[r] < max_depth && leaf > largest) {
        largest = leaf;
        best = r;
      }
    }
    if (best == roots) break;
    const double more = count + 3.0 * std::pow(4.0, depth[best]);
    if (!(std::abs(more - double(target)) < std::abs(count - double(target)))) break;
    count = more;
    ++depth[best];
  }
  plan.elements = static_cast<std::size_t>(count);
  return plan;
}

/// Subdivides every root of `forest` (still unrefined) as `plan` says. Returns the leaves, in
/// for_each_leaf order.
template <class Traits>
std::vector<std::uint32_t> mesh_uniformly(PatchForest<Traits>& forest,
                                          const UniformMeshPlan& plan) {
  HRAD_CHECK_EQ(plan.depth.size(), forest.roots().size());
  for (std::uint32_t r = 0; r < plan.depth.size(); ++r) {
    std::vector<std::uint32_t> level = {forest.root_node(RootIndex(r))}, next;
    for (int d = 0; d < plan.depth[r]; ++d) {
      next.clear();
      for (const std::uint32_t i : level) {
        const std::uint32_t first = forest.subdivide(i);
        for (std::uint32_t k = 0; k < 4; ++k) next.push_back(first + k);
      }
      std::swap(level, next);
    }
  }
  std::vector<std::uint32_t> leaves;
  leaves.reserve(forest.leaf_count());
  forest.for_each_leaf([&](std::uint32_t i) { leaves.push_back(i); });
  return leaves;
}

/// plan_uniform_mesh, then mesh_uniformly: about `target` elements of about one size.
template <class Traits>
std::vector<std::uint32_t> mesh_uniformly(PatchForest<Traits>& forest, std::size_t target) {
  return mesh_uniformly(forest, plan_uniform_mesh(forest, target));
}

}  // namespace hrad
