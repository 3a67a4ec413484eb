// Checks on the paths outputs go to, made before any work so that a typo costs no solve, and
// nothing the user gave is overwritten by mistake.
#pragma once

#include <filesystem>
#include <string>
#include <system_error>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "hrad/core/error.hpp"
#include "hrad/io/output_target.hpp"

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

namespace detail {

/// resolve_output(p), its error (a loop of links, a path that cannot be examined) told after
/// `head` ("P: cannot write the image: ").
inline OutputTarget resolve_checked(const std::filesystem::path& p, const std::string& head) {
  try {
    return resolve_output(p);
  } catch (const InputError& e) {
    throw Error(head + e.detail());
  }
}

}  // namespace detail

/// Throws hrad::Error unless an output can go to `p` (io/output_file.hpp says how each kind of
/// place is written): a file or a new name in a writable directory, a link to one, or a writable
/// character device, FIFO, socket or open descriptor. A directory, a block device and a
/// descriptor that is not open for writing are refused. `what` names the output in the message
/// ("image", "statistics").
inline void check_output_file(const std::filesystem::path& p, const std::string& what) {
  namespace fs = std::filesystem;
  const std::string head = p.string() + ": cannot write the " + what + ": ";
  const OutputTarget t = detail::resolve_checked(p, head);
  const std::string via =
      t.path == p ? std::string() : " (where the link '" + p.string() + "' points)";
  switch (t.kind) {
    case OutputKind::new_file:
    case OutputKind::regular_file: {
      const fs::path dir = t.path.parent_path().empty() ? fs::path(".") : t.path.parent_path();
      std::error_code ec;
      if (!fs::is_directory(dir, ec))
        throw Error(head + "directory '" + dir.string() + "' does not exist" + via);
      if (::access(dir.c_str(), W_OK) != 0)
        throw Error(head + "directory '" + dir.string() + "' is not writable" + via);
      return;
    }
    case OutputKind::directory:
      throw Error(head + (t.path == p ? "it is a directory"
                                      : "it is a link to a directory ('" + t.path.string() + "')"));
    case OutputKind::stream:
      if (::access(t.path.c_str(), W_OK) != 0)
        throw Error(head + describe_output(t) + " that is not writable" + via);
      return;
    case OutputKind::descriptor: {
      const int flags = ::fcntl(t.fd, F_GETFL);
      if (flags < 0) throw Error(head + describe_output(t) + " is not open");
      if ((flags & O_ACCMODE) == O_RDONLY)
        throw Error(head + describe_output(t) + " is open for reading only");
      return;
    }
    case OutputKind::socket:
      return;  // whether a reader listens is known only on connecting
    case OutputKind::other:
      throw Error(head + "it is " + describe_output(t) + via +
                  "; outputs go to files, character devices, pipes and sockets");
  }
}

/// Whether outputs `a` and `b` would overwrite or garble each other: they name one file, FIFO or
/// descriptor. One character device is no collision: it takes both (/dev/null twice).
inline bool outputs_collide(const std::filesystem::path& a, const std::filesystem::path& b) {
  if (!same_file(a, b)) return false;
  try {
    const OutputTarget t = resolve_output(a);
    struct stat st {};
    if (t.kind == OutputKind::stream && ::stat(t.path.c_str(), &st) == 0 && S_ISCHR(st.st_mode))
      return false;
  } catch (const Error&) {
  }
  return true;
}

/// Throws hrad::Error unless directory `d` can be written into: it is a writable directory (or a
/// link to one), or it does not exist and its parent is one (it is then made by the writer).
inline void check_output_directory(const std::filesystem::path& d, const std::string& what) {
  namespace fs = std::filesystem;
  const std::string head = d.string() + ": cannot write the " + what + ": ";
  const OutputTarget t = detail::resolve_checked(d, head);
  std::error_code ec;
  if (t.kind == OutputKind::directory) {
    if (::access(t.path.c_str(), W_OK) != 0) throw Error(head + "not writable");
    return;
  }
  if (t.kind != OutputKind::new_file)
    throw Error(head + "it needs a directory, and this is " + describe_output(t));
  const fs::path parent = t.path.parent_path().empty() ? fs::path(".") : t.path.parent_path();
  if (!fs::is_directory(parent, ec))
    throw Error(head + "directory '" + parent.string() + "' does not exist");
  if (::access(parent.c_str(), W_OK) != 0) throw Error(head + "not writable");
}

}  // namespace hrad
