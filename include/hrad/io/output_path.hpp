// Checks on the paths outputs go to, made before any work so that a typo costs no solve, and
// nothing the user gave is overwritten by mistake.
#pragma once

#include <filesystem>
#include <string>
#include <system_error>

#include <unistd.h>

#include "hrad/core/error.hpp"

namespace hrad {

/// Whether a and b name the same file, whether or not it exists yet: "out/./a.png", "out/a.png"
/// and a symbolic link to it are one. (Made absolute first: weakly_canonical leaves a relative
/// path to a file that does not exist yet as it is, so "a.png" and "./a.png" would differ.)
inline bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  namespace fs = std::filesystem;
  std::error_code ec1, ec2;
  const fs::path ca = fs::weakly_canonical(fs::absolute(a), ec1).lexically_normal();
  const fs::path cb = fs::weakly_canonical(fs::absolute(b), ec2).lexically_normal();
  return !ec1 && !ec2 && ca == cb;
}

/// Throws hrad::Error unless file `p` can be written: its directory exists and is writable, and
/// p is not a directory. `what` names the output in the message ("image", "statistics").
inline void check_output_file(const std::filesystem::path& p, const std::string& what) {
  namespace fs = std::filesystem;
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw Error(p.string() + ": cannot write the " + what + ": directory '" + dir.string() +
                "' does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw Error(p.string() + ": cannot write the " + what + ": directory '" + dir.string() +
                "' is not writable");
  if (fs::is_directory(p, ec))
    throw Error(p.string() + ": cannot write the " + what + ": it is a directory");
}

/// Throws hrad::Error unless directory `d` can be written into: it is a writable directory, or
/// it does not exist and its parent is one (it is then made by the writer).
inline void check_output_directory(const std::filesystem::path& d, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path parent = d.parent_path().empty() ? fs::path(".") : d.parent_path();
  if (fs::exists(d, ec) && !fs::is_directory(d, ec))
    throw Error(d.string() + ": cannot write the " + what +
                ": it needs a directory, and this is a file");
  if (!fs::exists(d, ec) && !fs::is_directory(parent, ec))
    throw Error(d.string() + ": cannot write the " + what + ": directory '" + parent.string() +
                "' does not exist");
  if (::access((fs::exists(d, ec) ? d : parent).c_str(), W_OK) != 0)
    throw Error(d.string() + ": cannot write the " + what + ": not writable");
}

}  // namespace hrad
