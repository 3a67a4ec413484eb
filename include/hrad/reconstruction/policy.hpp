// Reconstruction is a policy (docs/design.md, "outputs"): how a solution of constant elements becomes a
// function over the surfaces. Renderers, exporters and bakers take any type with this interface,
// so a higher-order reconstruction (quadratic or cubic patches against Mach bands) plugs in
// without touching them or the solvers.
#pragma once

#include <concepts>
#include <cstdint>
#include <span>

#include <glm/vec3.hpp>

#include "hrad/core/color.hpp"
#include "hrad/core/check.hpp"
#include "hrad/core/index.hpp"
#include "hrad/core/patch_forest.hpp"
#include "hrad/reconstruction/leaf_enclosure.hpp"

namespace hrad {

/// Requirements on a reconstruction R of a forest whose colour is C:
/// - `r.corner(leaf, k)`: the value at corner k of leaf node `leaf` (what a glTF export writes
///   per vertex);
/// - `r.value(leaf, p)`: the value at point p of leaf `leaf` (p on its plane);
/// - `r.at(root, p)`: the value at point p of root patch `root` (its leaf found by locate).
/// All three are const and safe to call from many threads at once.
template <class R, class C>
concept Reconstruction = requires(const R& r, std::uint32_t i, RootIndex root, glm::vec3 p) {
  { r.corner(i, i) } -> std::convertible_to<C>;
  { r.value(i, p) } -> std::convertible_to<C>;
  { r.at(root, p) } -> std::convertible_to<C>;
};

/// Constant elements: every point of a leaf shows the leaf's B (the solution as it is, facets
/// and all). With the leaves' enclosure (Enclosure::leaf_enclosure), a leaf that a solid's edge
/// crosses shows the B of its open part, which carries all of its light (open_part_radiosity).
template <class Traits = DefaultTraits>
class ConstantRadiosity {
 public:
  using Color = typename Traits::Color;
  /// `enclosure`: empty, or one entry per node of `forest`; both must outlive this object.
  explicit ConstantRadiosity(const PatchForest<Traits>& forest,
                             std::span<const LeafEnclosure> enclosure = {})
      : forest_(&forest), enclosure_(enclosure) {
    HRAD_CHECK(enclosure.empty() || enclosure.size() == forest.nodes().size());
  }
  Color corner(std::uint32_t leaf, std::uint32_t /*k*/) const { return of(leaf); }
  Color value(std::uint32_t leaf, const glm::vec3& /*p*/) const { return of(leaf); }
  Color at(RootIndex root, const glm::vec3& p) const { return of(forest_->locate(root, p)); }

 private:
  Color of(std::uint32_t leaf) const {
    if (enclosure_.empty() || enclosure_[leaf].open_fraction >= 1.0f ||
        enclosure_[leaf].enclosed())
      return forest_->radiosity()[leaf];
    return Color(open_part_radiosity(*forest_, leaf, enclosure_[leaf]));
  }

  const PatchForest<Traits>* forest_;
  std::span<const LeafEnclosure> enclosure_;
};

}  // namespace hrad
