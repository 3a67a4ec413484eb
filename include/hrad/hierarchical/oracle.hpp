// Refinement oracles: the policies that decide, for each link, whether it carries its energy
// accurately enough or must be pushed down the hierarchy, and on which side (Hanrahan, Salzman,
// Aupperle 1991, §4; Cohen & Wallace 1993, ch. 7).
//
// Requirements on an oracle O (checked by the RefinementOracle concept):
//   Refine o(const LinkState& link, const OracleContext& scene) const;
// A link is refined only on a side that may still be split (its area over 4 is at least the
// minimum element area): `link.receiver_splittable`, `link.source_splittable` say which.
// Thresholds are relative (DESIGN.md, "Units"): the oracles below compare fractions of the
// scene's total area or emitted power, so scaling the scene changes nothing.
#pragma once

#include <concepts>

namespace hrad {

/// What to do with a link.
enum class Refine { keep, receiver, source };

/// Everything an oracle may look at for one link.
struct LinkState {
  double form_factor = 0.0;   ///< F_rs, unoccluded, from the estimator
  double visibility = 0.0;    ///< V in (0, 1]
  double receiver_area = 0.0;
  double source_area = 0.0;
  double source_radiosity = 0.0;     ///< the largest channel of the source's current B
  double receiver_reflectance = 0.0; ///< the largest channel of the receiver's ρ
  bool receiver_splittable = false;
  bool source_splittable = false;

  /// F_rs·A_r = F_sr·A_s (reciprocity): the form factor times the area, of either side.
  double transfer() const { return form_factor * receiver_area; }
  bool partially_visible() const { return visibility < 1.0; }
};

/// The scene-wide quantities thresholds are relative to.
struct OracleContext {
  double total_area = 0.0;      ///< of all root patches
  double emitted_power = 0.0;   ///< Σ A·E, largest channel
  double min_area = 0.0;        ///< absolute: min_area (relative) × total_area
};

/// Splits the larger side that may be split (the receiver when they are equal), or keeps the link.
/// Areas equal to a relative 1e-5 count as equal: they are float sums of float corners, and two
/// patches of the same size (siblings, the same level of congruent faces) differ by rounding,
/// which would otherwise decide the tie and make the hierarchy change with the scene's scale.
inline Refine split_larger(const LinkState& l) {
  const bool r_first = l.receiver_area >= l.source_area * (1.0 - 1e-5);
  if (r_first ? l.receiver_splittable : l.source_splittable)
    return r_first ? Refine::receiver : Refine::source;
  if (r_first ? l.source_splittable : l.receiver_splittable)
    return r_first ? Refine::source : Refine::receiver;
  return Refine::keep;
}

/// The F-oracle: refine while the link's F·A, as a fraction of the scene's area, exceeds `eps`
/// (Hanrahan et al.'s F_ε, made relative). Partial visibility multiplies the estimate by
/// `shadow_factor`, so shadow boundaries are refined further. Independent of the radiosities: one
/// refinement pass before solving suffices.
struct FOracle {
  double eps = 2e-4;
  double min_area = 1e-5;     ///< relative to the total area
  double shadow_factor = 4.0;
  static constexpr bool uses_radiosity = false;

  Refine operator()(const LinkState& l, const OracleContext& c) const {
    double error = l.transfer() / c.total_area;
    if (l.partially_visible()) error *= shadow_factor;
    return error > eps ? split_larger(l) : Refine::keep;
  }
};

/// The BF-oracle: refine while the power the link brings to the receiver, ρ_r·B_s·F·A, as a
/// fraction of the scene's emitted power, exceeds `eps` (the energy-weighted oracle of Hanrahan et
/// al. §4.2, with the receiver's reflectance as in Cohen & Wallace's BFA refinement). Links that
/// carry little light stay coarse however large their form factor, so the hierarchy deepens where
/// the light is; as radiosities sharpen the solver refines again (multigridding).
struct BFOracle {
  double eps = 2e-5;
  double min_area = 1e-5;     ///< relative to the total area
  double shadow_factor = 4.0;
  static constexpr bool uses_radiosity = true;

  Refine operator()(const LinkState& l, const OracleContext& c) const {
    if (c.emitted_power <= 0.0) return Refine::keep;
    double error = l.receiver_reflectance * l.source_radiosity * l.transfer() / c.emitted_power;
    if (l.partially_visible()) error *= shadow_factor;
    return error > eps ? split_larger(l) : Refine::keep;
  }
};

/// Keeps every link as it is: the initial linking alone (for tests against closed forms).
struct NoRefinementOracle {
  double min_area = 1.0;
  static constexpr bool uses_radiosity = false;
  Refine operator()(const LinkState&, const OracleContext&) const { return Refine::keep; }
};

template <class O>
concept RefinementOracle = requires(const O o, const LinkState& l, const OracleContext& c) {
  { o(l, c) } -> std::convertible_to<Refine>;
  { o.min_area } -> std::convertible_to<double>;
  { O::uses_radiosity } -> std::convertible_to<bool>;
};

}  // namespace hrad
