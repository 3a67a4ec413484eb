// Refinement oracles: the policies that decide, for each link, whether it carries its energy
// accurately enough or must be pushed down the hierarchy, and on which side (Hanrahan, Salzman,
// Aupperle 1991, §4; Cohen & Wallace 1993, ch. 7).
//
// Requirements on an oracle O (checked by the RefinementOracle concept):
//   Refine o(const LinkState& link, const OracleContext& scene) const;
// and, optionally,
//   double o.error(const LinkState& link, const OracleContext& scene) const;
// the link's error on the scale of the oracle's threshold, which a memory-limited solve uses to
// make the refinements that mend the most error per byte first (HierarchicalOptions::
// max_memory_bytes); without it, those that carry the most power per byte.
// A link is refined only on a side that may still be split (its area over 4 is at least the
// minimum element area): `link.receiver_splittable`, `link.source_splittable` say which.
// Thresholds are relative (docs/design.md, "Units"): the oracles below compare fractions of the
// scene's total area or emitted power, so scaling the scene changes nothing.
#pragma once

#include <algorithm>
#include <concepts>

namespace hrad {

/// What to do with a link.
enum class Refine { keep, receiver, source };

/// Everything an oracle may look at for one link.
struct LinkState {
  double form_factor = 0.0;   ///< F_rs, unoccluded, from the estimator
  /// How much the point factor departs from F over the receiver (the norm of its deviations at
  /// the estimator's sample points, Link::variation): the error of the constant value.
  double variation = 0.0;
  /// The share of that variation the receiver's other links do not cancel, in [0, 1]. A receiver
  /// gathers from all its links at once, and their errors add with signs: in a closed room under
  /// even light, what one wall's factor loses towards a corner another's gains, and the sum does
  /// not vary at all. The solver projects this link's deviations (weighted by V·B_s) onto the sum
  /// of all of the receiver's: 1 when it alone decides the receiver's error, 0 when the others
  /// cancel it or it lowers the error.
  double uncancelled = 1.0;
  double visibility = 0.0;    ///< V in (0, 1]
  double receiver_area = 0.0;
  double source_area = 0.0;
  double source_radiosity = 0.0;     ///< the largest channel of the source's current B
  /// How much B varies over the source: the largest channel of max |B_leaf − B_source| over the
  /// leaves below a patch source (0 for a leaf), of max |B_child − B_source| over a cluster's
  /// children. The link carries the source's mean B, so a receiver that sees one part of the
  /// source better than another gathers too much or too little, by as much as that part's B
  /// differs from the mean.
  double source_radiosity_variation = 0.0;
  double receiver_reflectance = 0.0; ///< the largest channel of the receiver's ρ
  bool receiver_splittable = false;
  bool source_splittable = false;

  /// F_rs·A_r = F_sr·A_s (reciprocity): the form factor times the area, of either side.
  double transfer() const { return form_factor * receiver_area; }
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

/// The error of carrying a link with one constant factor F·V, as a factor. Two sources:
/// - shading: the part of its variation over the receiver that the receiver's other links do not
///   cancel, variation · uncancelled · V (Lischinski, Smits, Greenberg 1994 estimate a link's
///   error from samples of its kernel in the same way);
/// - visibility: when the sample rays disagree a shadow boundary crosses the link, and the visible
///   factor is anything from 0 to F over the receiver (Hanrahan et al. 1991, §4, refine partial
///   visibility): `shadow_factor` · F · min(V, 1 − V), which is largest for a half-hidden link and
///   small for one that is barely hidden or barely visible; when every ray was blocked, the most
///   that n blocked rays leave likely, F / (n + 1) (the link may be mostly, not wholly, hidden).
inline double factor_error(const LinkState& l, const OracleContext& c, double shadow_factor) {
  if (l.hidden()) return l.form_factor / (double(c.visibility_samples) + 1.0);
  double e = l.variation * l.uncancelled * l.visibility;
  if (l.partially_visible())
    e += shadow_factor * l.form_factor * std::min(l.visibility, 1.0 - l.visibility);
  return e;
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
/// see far more of the source than its centre), else the larger side; see split_larger. A link
/// some of whose rays were blocked (V < 1: a shadow boundary crosses it, or it may be mostly
/// hidden) splits the larger side whatever its variation: which part of the source is hidden
/// changes over the receiver, and which part of the receiver is in shadow over the source
/// (Hanrahan et al. 1991, §4), and its variation holds the visibility's across the receiver too
/// (HierarchicalOptions::visibility_gradient), which is often more than F where V is small. Always
/// splitting the receiver there left the sources coarse: the links a shadow crosses carried 9 to
/// 12 % less than ∫∫K·v·B(y) (bench_link_budget), and the furnished room's picture was 2 % too
/// dark (1 % with this rule).
inline Refine split_for_error(const LinkState& l) {
  if (l.variation > l.form_factor && !l.partially_visible() && l.receiver_splittable)
    return Refine::receiver;
  return split_larger(l);
}

/// The F-oracle: refine while a link's factor error (factor_error) times the receiver's area, as
/// a fraction of the scene's area, exceeds `eps`: Hanrahan et al.'s F_ε criterion, made relative,
/// with the error of the factor in place of the factor itself. Independent of the radiosities (the
/// solver cancels errors between a receiver's links as if every source were equally bright): one
/// refinement pass before solving suffices.
struct FOracle {
  double eps = 2e-5;
  double min_area = 1e-5;     ///< relative to the total area
  double shadow_factor = 4.0;
  static constexpr bool uses_radiosity = false;

  /// The factor error times the receiver's area, as a fraction of the scene's area.
  double error(const LinkState& l, const OracleContext& c) const {
    return factor_error(l, c, shadow_factor) * l.receiver_area / c.total_area;
  }
  Refine operator()(const LinkState& l, const OracleContext& c) const {
    return error(l, c) > eps ? split_for_error(l) : Refine::keep;
  }
};

/// The BF-oracle: refine while the power a link's error brings to the receiver, as a fraction of
/// the scene's emitted power, exceeds `eps`:
///   ρ_r · (B_s · factor_error + F·V · ΔB_s) · A_r,
/// the energy-weighted oracle of Hanrahan et al. §4.2 with the receiver's reflectance as in Cohen
/// & Wallace's BFA refinement, but with the errors of the link in place of the power it carries:
/// that of its factor (factor_error), and that of taking the source's mean radiosity when B varies
/// over the source by ΔB_s (LinkState::source_radiosity_variation). Links that carry little light
/// stay coarse however large their factor, and links whose errors cancel stay coarse however much
/// their factors vary, so the hierarchy deepens where the light changes; as radiosities sharpen
/// the solver refines again (multigridding).
struct BFOracle {
  double eps = 1e-5;
  double min_area = 1e-5;     ///< relative to the total area
  double shadow_factor = 4.0;
  static constexpr bool uses_radiosity = true;

  /// The power the link's errors bring to the receiver, as a fraction of the emitted power (0
  /// when nothing emits).
  double error(const LinkState& l, const OracleContext& c) const {
    if (c.emitted_power <= 0.0) return 0.0;
    return l.receiver_reflectance *
           (l.source_radiosity * factor_error(l, c, shadow_factor) +
            l.form_factor * l.visibility * l.source_radiosity_variation) *
           l.receiver_area / c.emitted_power;
  }
  Refine operator()(const LinkState& l, const OracleContext& c) const {
    if (!(error(l, c) > eps)) return Refine::keep;
    // The source's variation is the larger part: only splitting the source helps it.
    if (l.source_splittable && l.form_factor * l.visibility * l.source_radiosity_variation >
                                   l.source_radiosity * factor_error(l, c, shadow_factor))
      return Refine::source;
    return split_for_error(l);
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
