// A link of the hierarchy (Hanrahan, Salzman, Aupperle 1991): energy moves from a source node to a
// receiver node through it, as ρ_r · F · V · B_s. 20 bytes, so that the links of a fine solution fit
// in memory and a gather streams through them; the solver keeps them sorted by receiver.
#pragma once

#include <cstdint>

namespace hrad {

struct Link {
  std::uint32_t receiver = 0;  ///< node index
  std::uint32_t source = 0;    ///< node index
  float form_factor = 0.0f;    ///< F_rs, unoccluded, from the receiver to the source
  float visibility = 0.0f;     ///< fraction of the source visible from the receiver, in (0, 1]
  float variation = 0.0f;      ///< how much F varies over the receiver (the estimator's error)

  /// The factor the receiver gathers with: F · V.
  float transport() const { return form_factor * visibility; }
};

static_assert(sizeof(Link) == 20, "a link is 20 bytes");

}  // namespace hrad
