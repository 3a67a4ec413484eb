// The parallel executor of hrad's solvers on TBB (which comes with hrad::embree, as Embree itself
// runs on it). A thread count of 0 means TBB's default (all cores).
#pragma once

#include <cstddef>

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace hrad {

/// Executor policy (core/executor.hpp) running loops with tbb::parallel_for in an arena of
/// `threads` threads. Thread-safe; results are the same for any thread count by the executor
/// contract (each index writes only its own slots).
class TbbExecutor {
 public:
  TbbExecutor() : TbbExecutor(0) {}
  explicit TbbExecutor(int threads)
      : arena_(threads > 0 ? threads : tbb::task_arena::automatic) {}
  TbbExecutor(const TbbExecutor& o) : arena_(o.arena_.max_concurrency()) {}

  template <class F>
  void for_each(std::size_t n, F&& f) const {
    arena_.execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n),
                        [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i) f(i);
                        });
    });
  }
  int threads() const { return arena_.max_concurrency(); }

 private:
  mutable tbb::task_arena arena_;
};

}  // namespace hrad
