// Writing a file so that it is either wholly the new content or untouched: the content goes to a
// temporary file beside the target, which is then renamed over it (rename is atomic on POSIX file
// systems). An interrupted run never leaves half a file, and an existing output is only replaced
// by a complete new one.
#pragma once

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <system_error>

#include <unistd.h>

#include "hrad/core/error.hpp"

namespace hrad {

/// Calls `write(stream)` on a temporary file beside `path`, then renames it to `path`. On any
/// failure (the directory cannot be written, the writer throws, the disk is full) the temporary
/// is removed, `path` is left as it was, and an hrad::Error naming `path` is thrown (or the
/// writer's exception passes through).
inline void write_file_atomically(const std::filesystem::path& path,
                                  const std::function<void(std::ostream&)>& write,
                                  std::ios::openmode mode = std::ios::out) {
  static std::atomic<unsigned> counter{0};
  std::filesystem::path tmp = path;
  tmp += ".tmp" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
  auto fail = [&](const std::string& why) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw Error(path.string() + ": cannot write: " + why);
  };
  {
    std::ofstream out(tmp, mode | std::ios::out | std::ios::trunc);
    if (!out)
      fail("cannot create a file in " +
           (path.parent_path().empty() ? std::string(".") : path.parent_path().string()));
    try {
      write(out);
    } catch (...) {
      out.close();
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw;
    }
    out.flush();
    if (!out) fail("write error (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) fail(ec.message());
}

}  // namespace hrad
