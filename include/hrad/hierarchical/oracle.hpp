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
  double variation = 0.0;     ///< how much F varies over the receiver, from the estimator
  double visibility = 0.0;    ///< V in (0, 1]
  double receiver_area = 0.0;
  double source_area = 0.0;
  double source_radiosity = 0.0;     ///< the largest channel of the source's current B
  double receiver_reflectance = 0.0; ///< the largest channel of the receiver's ρ
  bool receiver_splittable = false;
  bool source_splittable = false;

  /// F_rs·A_r = F_sr·A_s (reciprocity): the form factor times the area, of either side.
  double transfer() const { return form_factor * receiver_area; }
  /// An upper estimate of it: (F + its variation over the receiver)·A_r.
  double transfer_bound() const { return (form_factor + variation) * receiver_area; }
  bool partially_visible() const { return visibility < 1.0; }
  bool hidden() const { return !(visibility > 0.0); }
};

/// The scene-wide quantities thresholds are relative to.
struct OracleContext {
  double total_area = 0.0;      ///< of all root patches
  double emitted_power = 0.0;   ///< Σ A·E, largest channel
  double min_area = 0.0;        ///< absolute: min_area (relative) × total_area
  int visibility_samples = 16;  ///< ray pairs behind each link's visibility
};

/// The share of a link's unoccluded transfer an oracle should count, given its visibility: all of
/// it in full view, `shadow_factor` times it when partly occluded (shadow boundaries deserve finer
/// elements), and, when every sample ray was blocked, the most that n blocked rays leave likely:
/// about 1/(n + 1) (the link may be mostly, not wholly, hidden).
inline double visibility_weight(const LinkState& l, const OracleContext& c, double shadow_factor) {
  if (l.hidden()) return 1.0 / (double(c.visibility_samples) + 1.0);
  return l.partially_visible() ? shadow_factor : 1.0;
}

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

/// Splits the receiver when the factor varies over it by more than its value (one value cannot
/// stand for it, and splitting the source would not help: the receiver's corners near a shared edge
/// see far more of the source than its centre), else the larger side; see split_larger.
inline Refine split_for_error(const LinkState& l) {
  if (l.variation > l.form_factor && l.receiver_splittable) return Refine::receiver;
  return split_larger(l);
}

/// The F-oracle: refine while the link's F·A, as a fraction of the scene's area, exceeds `eps`
/// (Hanrahan et al.'s F_ε, made relative), F counting its variation over the receiver. The
/// visibility weight (visibility_weight) refines shadow boundaries further. Independent of the radiosities: one
/// refinement pass before solving suffices.
struct FOracle {
  double eps = 2e-4;
  double min_area = 1e-5;     ///< relative to the total area
  double shadow_factor = 4.0;
  static constexpr bool uses_radiosity = false;

  Refine operator()(const LinkState& l, const OracleContext& c) const {
    const double error = l.transfer_bound() / c.total_area * visibility_weight(l, c, shadow_factor);
    return error > eps ? split_for_error(l) : Refine::keep;
  }
};

/// The BF-oracle: refine while the power the link brings to the receiver, ρ_r·B_s·F·A (F counting
/// its variation over the receiver), as a fraction of the scene's emitted power, exceeds `eps` (the energy-weighted oracle of Hanrahan et
/// al. §4.2, with the receiver's reflectance as in Cohen & Wallace's BFA refinement). Links that
/// carry little light stay coarse however large their form factor, so the hierarchy deepens where
/// the light is; as radiosities sharpen the solver refines again (multigridding).
struct BFOracle {
  double eps = 5e-5;
  double min_area = 1e-5;     ///< relative to the total area
  double shadow_factor = 4.0;
  static constexpr bool uses_radiosity = true;

  Refine operator()(const LinkState& l, const OracleContext& c) const {
    if (c.emitted_power <= 0.0) return Refine::keep;
    const double error = l.receiver_reflectance * l.source_radiosity * l.transfer_bound() /
                         c.emitted_power * visibility_weight(l, c, shadow_factor);
    return error > eps ? split_for_error(l) : Refine::keep;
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
