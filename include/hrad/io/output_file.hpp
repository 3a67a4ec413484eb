// Writing an output without losing what was there. What the path names decides how
// (io/output_target.hpp):
// - a file, or a new name: the content goes to a temporary file beside it, renamed over it when
//   complete (rename is atomic on POSIX file systems), so an interrupted or failed run leaves the
//   old file whole and no temporary behind; an existing file keeps its permission bits;
// - a symbolic link: followed, and the file it points to is replaced that way, the link kept;
// - a character device, a FIFO, a Unix socket or an open descriptor (/dev/null, /dev/full,
//   /dev/stdout, a named pipe): written through, as a stream, never replaced, and every write
//   error (no space on /dev/full, a reader that closed its pipe) is an error;
// - a directory or a block device: refused.
// No temporary is made anywhere but beside the file being replaced.
#pragma once

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <system_error>

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include "hrad/core/error.hpp"
#include "hrad/io/output_target.hpp"

namespace hrad {
namespace detail {

/// Replaces the file `target` (a regular file or a new name) with what `write` gives, through a
/// temporary beside it. `shown` is the path the user gave, for messages.
inline void replace_file_atomically(const std::filesystem::path& target,
                                    const std::filesystem::path& shown,
                                    const std::function<void(std::ostream&)>& write,
                                    std::ios::openmode mode) {
  namespace fs = std::filesystem;
  static std::atomic<unsigned> counter{0};
  fs::path tmp = target;
  tmp += ".tmp" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
  auto fail = [&](const std::string& why) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw Error(shown.string() + ": cannot write: " + why);
  };
  std::error_code ec;
  const fs::file_status old = fs::status(target, ec);
  {
    std::ofstream out(tmp, mode | std::ios::out | std::ios::trunc);
    if (!out)
      fail("cannot create a file in " + (target.parent_path().empty()
                                             ? std::string(".")
                                             : target.parent_path().string()));
    try {
      write(out);
    } catch (...) {
      out.close();
      fs::remove(tmp, ec);
      throw;
    }
    out.flush();
    if (!out) fail("write error (disk full?)");
    out.close();
    if (!out) fail("write error on closing (disk full?)");
  }
  // A file the user had made private (0600) stays private.
  if (fs::is_regular_file(old)) fs::permissions(tmp, old.permissions(), ec);
  fs::rename(tmp, target, ec);
  if (ec) fail(ec.message());
}

/// Writes `bytes` through to the stream, socket or descriptor `t`. SIGPIPE is blocked in this
/// thread meanwhile, so that a reader that goes away is a write error (EPIPE) and not the end
/// of the program.
inline void write_through(const OutputTarget& t, const std::filesystem::path& shown,
                          const std::string& bytes) {
  auto fail = [&](const std::string& why) {
    throw Error(shown.string() + ": cannot write to " + describe_output(t) + ": " + why);
  };
  int fd = -1;
  bool own = true;
  if (t.kind == OutputKind::descriptor) {
    const int flags = ::fcntl(t.fd, F_GETFL);
    if (flags < 0) fail("it is not open");
    if ((flags & O_ACCMODE) == O_RDONLY) fail("it is open for reading only");
    fd = t.fd;
    own = false;
    // What this process printed before must come out before the output, not after it.
    std::cout.flush();
    std::cerr.flush();
    std::fflush(nullptr);
  } else if (t.kind == OutputKind::socket) {
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    const std::string name = t.path.string();
    if (name.size() >= sizeof addr.sun_path) fail("its path is too long for a socket address");
    std::memcpy(addr.sun_path, name.c_str(), name.size() + 1);
    fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) fail(std::strerror(errno));
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      const int e = errno;
      ::close(fd);
      fail(std::string("cannot connect: ") + std::strerror(e));
    }
  } else {
    // A FIFO blocks here until its reader opens it, as it does for any writer.
    do fd = ::open(t.path.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY);
    while (fd < 0 && errno == EINTR);
    if (fd < 0) fail(std::strerror(errno));
  }

  sigset_t pipe_signal, old_mask, pending;
  sigemptyset(&pipe_signal);
  sigaddset(&pipe_signal, SIGPIPE);
  sigemptyset(&pending);
  sigpending(&pending);
  const bool was_pending = sigismember(&pending, SIGPIPE) == 1;
  pthread_sigmask(SIG_BLOCK, &pipe_signal, &old_mask);
  int error = 0;
  for (std::size_t done = 0; done < bytes.size();) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n >= 0) {
      done += std::size_t(n);
    } else if (errno == EAGAIN || errno == EWOULDBLOCK) {
      pollfd p{fd, POLLOUT, 0};  // a descriptor the caller made non-blocking
      ::poll(&p, 1, -1);
    } else if (errno != EINTR) {
      error = errno;
      break;
    }
  }
  if (own && ::close(fd) != 0 && error == 0) error = errno;
  if (error == EPIPE && !was_pending) {
    // Take the SIGPIPE our write raised, so that it is not delivered once unblocked.
    const timespec now{0, 0};
    sigtimedwait(&pipe_signal, nullptr, &now);
  }
  pthread_sigmask(SIG_SETMASK, &old_mask, nullptr);
  if (error == EPIPE) fail("the reader closed it before the end");
  if (error != 0) fail(std::strerror(error));
}

}  // namespace detail

/// Writes what `write(stream)` gives to the output `path`, which is kept whatever happens: a file
/// is replaced atomically (the file a link points to, for a link), a device, pipe, socket or
/// descriptor is written through (see the top of this header). On any failure an hrad::Error
/// naming `path` is thrown (or the writer's exception passes through) and a file output is left
/// as it was. For a stream the content is composed in memory first, since some writers seek
/// back (OpenEXR fills in its table of line offsets last), which a pipe cannot.
inline void write_output(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& write,
                         std::ios::openmode mode = std::ios::out) {
  const OutputTarget t = resolve_output(path);
  switch (t.kind) {
    case OutputKind::new_file:
    case OutputKind::regular_file:
      detail::replace_file_atomically(t.path, path, write, mode);
      return;
    case OutputKind::directory:
      throw Error(path.string() + ": cannot write: it is a directory");
    case OutputKind::other:
      throw Error(path.string() + ": cannot write: it is " + describe_output(t) +
                  "; outputs go to files, character devices, pipes and sockets");
    case OutputKind::stream:
    case OutputKind::socket:
    case OutputKind::descriptor:
      break;
  }
  std::ostringstream content(mode | std::ios::out);
  write(content);
  if (!content) throw Error(path.string() + ": cannot write: composing the content failed");
  detail::write_through(t, path, content.str());
}

}  // namespace hrad
