// What an output path names, found before anything is written: a file to be replaced atomically,
// or something that must be written through and never replaced (a device, a pipe, a socket, an
// open descriptor such as /dev/stdout). Writing a temporary beside /dev/full and renaming it over
// the device replaces the device with a file; renaming over a symbolic link replaces the link.
// So the path is followed link by link to what it finally names, and the writers
// (io/output_file.hpp) act on that.
#pragma once

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>

#include <sys/stat.h>
#include <unistd.h>

#include "hrad/core/error.hpp"

namespace hrad {

/// The kinds of place an output path can name (after following symbolic links).
enum class OutputKind {
  new_file,      ///< nothing there yet: made atomically
  regular_file,  ///< an existing file: replaced atomically, its permission bits kept
  stream,        ///< a character device or a FIFO (/dev/null, /dev/full, a terminal, a named pipe)
  socket,        ///< a Unix-domain stream socket a reader listens on
  descriptor,    ///< an open descriptor of this process: /dev/stdout, /dev/fd/N, /proc/self/fd/N
  directory,     ///< refused for a file output
  other          ///< a block device or anything else: refused
};

/// Where an output goes: its kind, the path it finally names (links followed) and, for a
/// descriptor, its number.
struct OutputTarget {
  OutputKind kind = OutputKind::new_file;
  std::filesystem::path path;  ///< the final path (for new_file and regular_file: where to rename)
  int fd = -1;                 ///< for OutputKind::descriptor
};

namespace detail {

/// N when `p` is /dev/fd/N, /proc/self/fd/N or /proc/<this pid>/fd/N. /dev/stdout and friends
/// are links to these, and what they name in turn ("pipe:[123]", "socket:[456]") is no path:
/// the descriptor itself is the target.
inline std::optional<int> own_descriptor(const std::filesystem::path& p) {
  const std::string s = p.lexically_normal().string();
  const std::string prefixes[] = {"/dev/fd/", "/proc/self/fd/",
                                  "/proc/" + std::to_string(::getpid()) + "/fd/"};
  for (const std::string& prefix : prefixes) {
    if (s.size() <= prefix.size() || s.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string n = s.substr(prefix.size());
    if (n.size() > 9 || n.find_first_not_of("0123456789") != std::string::npos) return {};
    return std::stoi(n);
  }
  return {};
}

}  // namespace detail

/// Follows `path` link by link (at most 40, as the kernel does) to what it names. Throws
/// hrad::InputError (source `path`) for a loop of links or a path that cannot be examined (a component
/// that is not a directory, no permission). A link to nothing (a dangling link) names the new
/// file it points to, which is then made there and the link kept.
inline OutputTarget resolve_output(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  OutputTarget t;
  fs::path p = path;
  for (int links = 0;; ++links) {
    if (auto fd = detail::own_descriptor(p)) {
      t.kind = OutputKind::descriptor;
      t.path = p;
      t.fd = *fd;
      return t;
    }
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0) {
      if (errno == ENOENT) {
        t.kind = OutputKind::new_file;
        t.path = p;
        return t;
      }
      throw InputError(path.string(), "cannot examine " +
                                          (p == path ? std::string("it") : "'" + p.string() + "'") +
                                          ": " + std::strerror(errno));
    }
    if (S_ISLNK(st.st_mode)) {
      if (links == 40) throw InputError(path.string(), "too many levels of symbolic links");
      std::error_code ec;
      const fs::path to = fs::read_symlink(p, ec);
      if (ec)
        throw InputError(path.string(),
                         "cannot read the link '" + p.string() + "': " + ec.message());
      p = to.is_absolute() ? to : p.parent_path() / to;
      continue;
    }
    t.path = p;
    if (S_ISREG(st.st_mode)) t.kind = OutputKind::regular_file;
    else if (S_ISDIR(st.st_mode)) t.kind = OutputKind::directory;
    else if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) t.kind = OutputKind::stream;
    else if (S_ISSOCK(st.st_mode)) t.kind = OutputKind::socket;
    else t.kind = OutputKind::other;
    return t;
  }
}

/// What `t` is, in words, for messages ("a character device", "a FIFO").
inline std::string describe_output(const OutputTarget& t) {
  struct stat st {};
  switch (t.kind) {
    case OutputKind::new_file: return "a new file";
    case OutputKind::regular_file: return "a file";
    case OutputKind::directory: return "a directory";
    case OutputKind::socket: return "a socket";
    case OutputKind::descriptor: return "descriptor " + std::to_string(t.fd);
    case OutputKind::stream:
      if (::stat(t.path.c_str(), &st) == 0 && S_ISFIFO(st.st_mode)) return "a FIFO";
      return "a character device";
    case OutputKind::other:
      if (::stat(t.path.c_str(), &st) == 0 && S_ISBLK(st.st_mode)) return "a block device";
      return "neither a file, a device, a pipe nor a socket";
  }
  return "unknown";
}

}  // namespace hrad
