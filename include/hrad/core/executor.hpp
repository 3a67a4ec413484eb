// How a solver runs its parallel loops: a policy. The core has the serial one (GLM and std only);
// hrad/embree/tbb_executor.hpp has the TBB one. Every parallel loop in hrad writes only to its own
// index's slots and reduces serially afterwards, so the results do not depend on the executor.
#pragma once

#include <cstddef>

namespace hrad {

/// Requirements on an executor E: `e.for_each(n, f)` calls f(i) once for each i in [0, n), in any
/// order and on any threads, and returns when all calls have. f does not throw.
struct SerialExecutor {
  template <class F>
  void for_each(std::size_t n, F&& f) const {
    for (std::size_t i = 0; i < n; ++i) f(i);
  }
  int threads() const { return 1; }
};

}  // namespace hrad
