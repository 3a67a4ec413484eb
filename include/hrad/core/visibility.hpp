// The visibility policy of the solvers, and the trivial one. The Embree one is
// hrad/embree/visibility.hpp.
//
// Requirements on a visibility policy V (checked by the VisibilityPolicy concept):
//   VisibilityEstimate v.fraction(std::span<const glm::vec3> a, std::span<const glm::vec3> b,
//                                 int samples, std::uint64_t seed) const;
// the fraction of region b visible from region a (symmetric), from `samples` ray pairs seeded by
// `seed`, thread-safe and deterministic. The regions are planar convex polygons of 3 to 8 corners:
// two patches, or what of each lies in front of the other's plane (a quad clipped to a pentagon),
// which is what the hierarchical solver passes for a pair that straddles.
#pragma once

#include <concepts>
#include <cstdint>
#include <span>

#include <glm/vec3.hpp>

namespace hrad {

/// The result of a visibility estimate: the fraction of the sample pairs that see each other, and
/// the counts behind it (shadow_rays sums into the statistics).
struct VisibilityEstimate {
  float fraction = 0.0f;  ///< visible_pairs / samples, in [0, 1]: the area-averaged visibility
  std::uint32_t visible_pairs = 0;
  /// Rays traced (a pair closer than the ray offset needs none and counts as visible).
  std::uint32_t shadow_rays = 0;
  /// The visibility weighted by the form factor's kernel, Σ K_i·v_i / Σ K_i over the pairs, with
  /// K = |cos θ_a|·|cos θ_b| / d² (EmbreeVisibility::fraction); negative when the policy does not
  /// estimate it. Exactly 0 when no pair sees the other and 1 when every pair does, strictly
  /// between otherwise.
  float weighted = -1.0f;
  /// How the visibility changes across region a (the first region as the caller passed it, the
  /// receiver of a link): the least-squares plane v(x) ≈ v̄ + gradient·(x − centre) through the
  /// pairs' points on a, each pair's v 0 or 1, `centre` the mean of those points (left 0 for a
  /// single pair) and `gradient` per unit length, in a's plane. It says on which side of a receiver a shadow boundary lies,
  /// which one fraction cannot. Zero when every pair agrees, when the pairs do not show a slope
  /// beyond their noise (EmbreeVisibility::kGradientSignificance), or when the policy does not
  /// estimate it.
  glm::vec3 gradient{0.0f};
  glm::vec3 centre{0.0f};

  /// What a link carries: F_unoccluded · V is the occluded factor when V is the kernel-weighted
  /// visibility, ∫∫K·v / ∫∫K; the area average is that only where K varies little across the pair.
  float transfer_fraction() const { return weighted >= 0.0f ? weighted : fraction; }
};

/// Nothing occludes anything: for scenes that are convex enclosures or have no occluders (two
/// facing squares, a furnace box), and for a lightmapper that takes only hrad::core.
struct Unoccluded {
  VisibilityEstimate fraction(std::span<const glm::vec3>, std::span<const glm::vec3>, int samples,
                              std::uint64_t) const {
    return {1.0f, std::uint32_t(samples), 0};
  }
};

template <class V>
concept VisibilityPolicy = requires(const V v, std::span<const glm::vec3> a, int n,
                                    std::uint64_t seed) {
  { v.fraction(a, a, n, seed) } -> std::convertible_to<VisibilityEstimate>;
};

}  // namespace hrad
