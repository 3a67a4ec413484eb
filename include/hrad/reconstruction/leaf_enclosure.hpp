// What is known of the part of a leaf that lies inside a solid, such as the floor under a box
// standing on it (hrad/embree/enclosure.hpp measures it), and the radiosity of the part that is
// open: the reconstructions use both so that neither light nor shadow leaks across a contact.
#pragma once

#include <cstdint>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/color.hpp"
#include "hrad/core/patch_forest.hpp"

namespace hrad {

/// What is known of the part of a leaf that lies inside a solid, such as the floor under a box
/// standing on it (hrad/embree/enclosure.hpp measures it): no light reaches that part, so the
/// leaf's B, an area average, spreads the light of its open part over the whole leaf.
struct LeafEnclosure {
  float open_fraction = 1.0f;   ///< the share of the leaf's area outside every solid
  glm::vec3 open_centre{0.0f};  ///< the centroid of that share (when open_fraction > 0)
  bool mixed = false;  ///< a solid's edge crosses the leaf: a sampler tests its points one by one

  /// The leaf counts as inside a solid (and is smoothed only with such leaves).
  bool enclosed() const { return open_fraction < 0.5f; }
};

/// The radiosity of the open part of leaf `leaf`, which carries all of its reflected light:
/// (B − (1 − a)·E) / a for open fraction a > 0 (E where nothing is open), at least 0.
template <class Traits>
typename ColorTraits<typename Traits::Color>::Accum open_part_radiosity(
    const PatchForest<Traits>& forest, std::uint32_t leaf, const LeafEnclosure& e) {
  using Accum = typename ColorTraits<typename Traits::Color>::Accum;
  const Accum emission(forest.root_of(leaf).emission);
  if (!(e.open_fraction > 0.0f)) return emission;
  const double a = e.open_fraction;
  return glm::max((Accum(forest.radiosity()[leaf]) - (1.0 - a) * emission) / a, Accum(0.0));
}

}  // namespace hrad
