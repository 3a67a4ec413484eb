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
#include "hrad/hierarchical/patch_forest.hpp"

namespace hrad {

/// Subdivides every root of `forest` (whose roots must still be leaves) to the depth d that puts
/// its leaf area A_root / 4^d nearest, in log scale, to total_area / `target`. Returns the leaves,
/// in for_each_leaf order. A root smaller than the target area stays one element, so the count
/// is about `target`, not exactly.
template <class Traits>
std::vector<std::uint32_t> mesh_uniformly(PatchForest<Traits>& forest, std::size_t target) {
  HRAD_CHECK_GT(target, 0u);
  const double element_area = forest.total_area() / double(target);
  const auto roots = static_cast<std::uint32_t>(forest.roots().size());
  for (std::uint32_t r = 0; r < roots; ++r) {
    const std::uint32_t root = forest.root_node(r);
    HRAD_CHECK_MSG(forest.node(root).is_leaf(), "mesh_uniformly needs an unrefined forest");
    const double ratio = double(forest.node(root).area) / element_area;
    const int depth = ratio > 1.0 ? std::min(PatchForest<Traits>::max_depth,
                                             int(std::lround(std::log(ratio) / std::log(4.0))))
                                  : 0;
    std::vector<std::uint32_t> level = {root}, next;
    for (int d = 0; d < depth; ++d) {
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

}  // namespace hrad
