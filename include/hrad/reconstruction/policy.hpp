// Reconstruction is a policy (DESIGN.md, "outputs"): how a solution of constant elements becomes a
// function over the surfaces. Renderers, exporters and bakers take any type with this interface,
// so a higher-order reconstruction (quadratic or cubic patches against Mach bands) plugs in
// without touching them or the solvers.
#pragma once

#include <concepts>
#include <cstdint>

#include <glm/vec3.hpp>

#include "hrad/core/color.hpp"
#include "hrad/hierarchical/patch_forest.hpp"

namespace hrad {

/// Requirements on a reconstruction R of a forest whose colour is C:
/// - `r.corner(leaf, k)`: the value at corner k of leaf node `leaf` (what a glTF export writes
///   per vertex);
/// - `r.value(leaf, p)`: the value at point p of leaf `leaf` (p on its plane);
/// - `r.at(root, p)`: the value at point p of root patch `root` (its leaf found by locate).
/// All three are const and safe to call from many threads at once.
template <class R, class C>
concept Reconstruction = requires(const R& r, std::uint32_t i, glm::vec3 p) {
  { r.corner(i, i) } -> std::convertible_to<C>;
  { r.value(i, p) } -> std::convertible_to<C>;
  { r.at(i, p) } -> std::convertible_to<C>;
};

/// Constant elements: every point of a leaf shows the leaf's B (the solution as it is, facets
/// and all).
template <class Traits = DefaultTraits>
class ConstantRadiosity {
 public:
  using Color = typename Traits::Color;
  explicit ConstantRadiosity(const PatchForest<Traits>& forest) : forest_(&forest) {}
  Color corner(std::uint32_t leaf, std::uint32_t /*k*/) const { return forest_->radiosity()[leaf]; }
  Color value(std::uint32_t leaf, const glm::vec3& /*p*/) const { return forest_->radiosity()[leaf]; }
  Color at(std::uint32_t root, const glm::vec3& p) const {
    return forest_->radiosity()[forest_->locate(root, p)];
  }

 private:
  const PatchForest<Traits>* forest_;
};

}  // namespace hrad
