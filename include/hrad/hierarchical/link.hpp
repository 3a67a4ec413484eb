// A link of the hierarchy (Hanrahan, Salzman, Aupperle 1991): energy moves from a source node to a
// receiver node through it, as ρ_r · F · V · B_s. 28 bytes in float (the default Traits::Real),
// so that the links of a fine solution fit in memory and a gather streams through them; 40 in
// double (DoubleTraits), for solutions whose factor rounding would show (ρ near 1: B = E/(1 − ρΣF)
// amplifies a factor's float rounding by ρ/(1 − ρ)). The solver keeps them sorted by receiver.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "hrad/hierarchical/estimator.hpp"

namespace hrad {

/// `Samples`: the departures it holds, 4 (at the receiver's corners) or 8 (and its edges, for a
/// quadratic receiver basis: Traits::link_samples), 8 bytes more.
template <class Real, int Samples = kVariationSamples>
struct BasicLink {
  static_assert(Samples == kVariationSamples || Samples == kMaxVariationSamples);
  static constexpr int samples = Samples;
  std::uint32_t receiver = 0;  ///< node index
  std::uint32_t source = 0;    ///< node index
  Real form_factor = 0;        ///< F_rs, unoccluded, from the receiver to the source
  Real visibility = 0;         ///< fraction of the source visible from the receiver, in (0, 1]
  /// How the point factor departs from F at the estimator's sample points of the receiver
  /// (FormFactorEstimate::deviation): deviation_scale · deviation[k] / 32767. Sixteen bits a
  /// sample: the solver adds the deviations of a receiver's links, and where they cancel (a
  /// closed room under even light) eight bits would leave a rounding residue of about 1 % of one
  /// link's, enough to refine a furnace that needs no refinement. Its sign bit says which model
  /// made a link with a cluster end: set (sampled()) for the solver's sampled model of two ends
  /// whose kernel is even ("Sampled cluster links" in hierarchical/solver.hpp), clear for the point
  /// model; a link costs no byte more for it.
  Real deviation_scale = 0;
  std::array<std::int16_t, Samples> deviation{};

  /// The factor the receiver gathers with: F · V.
  Real transport() const { return form_factor * visibility; }

  /// The departure at sample k, as a factor.
  double deviation_at(int k) const {
    return double(std::abs(deviation_scale)) * deviation[k] / 32767.0;
  }
  /// Made by the sampled model (the sign bit of deviation_scale).
  bool sampled() const { return std::signbit(deviation_scale); }
  /// Marks the link as made by the sampled model; after set_deviation.
  void set_sampled() { deviation_scale = -std::abs(deviation_scale); }
  /// The norm of the departures over the sample points, scaled to four samples
  /// (point_estimate's): the link's own error estimate.
  double variation() const {
    double s = 0.0;
    for (int k = 0; k < Samples; ++k) s += deviation_at(k) * deviation_at(k);
    return std::sqrt(s * double(kVariationSamples) / double(Samples));
  }
  /// Stores an estimate's departures.
  void set_deviation(const FormFactorEstimate& e) {
    double m = 0.0;
    for (int k = 0; k < Samples; ++k) m = std::max(m, std::abs(e.deviation[std::size_t(k)]));
    deviation_scale = Real(m);
    for (int k = 0; k < Samples; ++k)
      deviation[k] = m > 0.0 ? std::int16_t(std::lround(32767.0 * e.deviation[k] / m)) : 0;
  }
};

/// The link of the default traits (float).
using Link = BasicLink<float>;
static_assert(sizeof(Link) == 28, "a link is 28 bytes");
static_assert(sizeof(BasicLink<float, kMaxVariationSamples>) == 36, "eight samples: 36 bytes");

}  // namespace hrad
