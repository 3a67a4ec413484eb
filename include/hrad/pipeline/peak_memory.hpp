// The process's peak resident memory, for the statistics and the benchmarks.
#pragma once

#include <cstddef>

#if defined(__unix__) || defined(__APPLE__)
#include <sys/resource.h>
#endif

namespace hrad {

/// The largest resident set the process has had, in bytes (getrusage's ru_maxrss; Linux counts
/// it in kilobytes, macOS in bytes); 0 where the system does not say.
inline std::size_t peak_memory_bytes() {
#if defined(__unix__) || defined(__APPLE__)
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) != 0) return 0;
#if defined(__APPLE__)
  return std::size_t(u.ru_maxrss);
#else
  return std::size_t(u.ru_maxrss) * 1024;
#endif
#else
  return 0;
#endif
}

}  // namespace hrad
