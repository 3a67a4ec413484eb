// A link of the hierarchy (Hanrahan, Salzman, Aupperle 1991): energy moves from a source node to a
// receiver node through it, as ρ_r · F · V · B_s. 28 bytes, so that the links of a fine solution fit
// in memory and a gather streams through them; the solver keeps them sorted by receiver.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "hrad/hierarchical/estimator.hpp"

namespace hrad {

struct Link {
  std::uint32_t receiver = 0;  ///< node index
  std::uint32_t source = 0;    ///< node index
  float form_factor = 0.0f;    ///< F_rs, unoccluded, from the receiver to the source
  float visibility = 0.0f;     ///< fraction of the source visible from the receiver, in (0, 1]
  /// How the point factor departs from F at the estimator's sample points of the receiver
  /// (FormFactorEstimate::deviation): deviation_scale · deviation[k] / 32767. Sixteen bits a
  /// sample: the solver adds the deviations of a receiver's links, and where they cancel (a
  /// closed room under even light) eight bits would leave a rounding residue of about 1 % of one
  /// link's, enough to refine a furnace that needs no refinement.
  float deviation_scale = 0.0f;
  std::array<std::int16_t, kVariationSamples> deviation{};

  /// The factor the receiver gathers with: F · V.
  float transport() const { return form_factor * visibility; }

  /// The departure at sample k, as a factor.
  double deviation_at(int k) const { return double(deviation_scale) * deviation[k] / 32767.0; }
  /// The norm of the departures over the sample points: the link's own error estimate.
  double variation() const {
    double s = 0.0;
    for (int k = 0; k < kVariationSamples; ++k) s += deviation_at(k) * deviation_at(k);
    return std::sqrt(s);
  }
  /// Stores an estimate's departures.
  void set_deviation(const FormFactorEstimate& e) {
    double m = 0.0;
    for (double d : e.deviation) m = std::max(m, std::abs(d));
    deviation_scale = float(m);
    for (int k = 0; k < kVariationSamples; ++k)
      deviation[k] = m > 0.0 ? std::int16_t(std::lround(32767.0 * e.deviation[k] / m)) : 0;
  }
};

static_assert(sizeof(Link) == 28, "a link is 28 bytes");

}  // namespace hrad
