// write_output: the target is either the complete new content or what it was before.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "hrad/io/output_file.hpp"

namespace fs = std::filesystem;

static std::string file_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

static std::size_t entries_in(const fs::path& dir) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

TEST_CASE("atomic writes replace a file only with complete content", "[atomic_file]") {
  const fs::path dir = fs::path(HRAD_TEST_OUTPUT_DIR) / "atomic";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path target = dir / "stats.json";

  hrad::write_output(target, [](std::ostream& o) { o << "first"; });
  CHECK(file_text(target) == "first");
  hrad::write_output(target, [](std::ostream& o) { o << "second, longer"; });
  CHECK(file_text(target) == "second, longer");

  // A writer that fails half-way leaves the old file and no temporary behind.
  CHECK_THROWS_AS(hrad::write_output(target,
                                              [](std::ostream& o) {
                                                o << "half";
                                                throw std::runtime_error("interrupted");
                                              }),
                  std::runtime_error);
  CHECK(file_text(target) == "second, longer");
  CHECK(entries_in(dir) == 1);

  // A directory that does not exist: an hrad::Error naming the target, nothing written.
  const fs::path nowhere = dir / "no" / "such" / "dir" / "out.json";
  CHECK_THROWS_WITH(hrad::write_output(nowhere, [](std::ostream& o) { o << "x"; }),
                    Catch::Contains(nowhere.string()) && Catch::Contains("cannot write"));
  CHECK_FALSE(fs::exists(nowhere));
  CHECK(entries_in(dir) == 1);
}

// ---------------------------------------------------------------------------------------------
// What the path names decides how it is written (hrad/io/output_target.hpp): nothing the user
// gave is replaced but a regular file, and nothing is left beside what is written through.

#include <chrono>
#include <future>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <unistd.h>

#include "hrad/io/exr.hpp"
#include "hrad/io/output_path.hpp"

namespace {

fs::path fresh(const std::string& name) {
  const fs::path dir = fs::path(HRAD_TEST_OUTPUT_DIR) / "output_targets" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

mode_t kind_of(const fs::path& p) {
  struct stat st {};
  REQUIRE(::lstat(p.c_str(), &st) == 0);
  return st.st_mode & S_IFMT;
}

// The temporaries write_output would leave: their names end in .tmpPID_N.
std::size_t temporaries_in(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp" + std::to_string(::getpid())) !=
        std::string::npos)
      ++n;
  return n;
}

// Reads everything from `fd` until end of file, on another thread.
std::future<std::string> read_all(int fd) {
  return std::async(std::launch::async, [fd] {
    std::string got;
    char buf[65536];
    for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;) got.append(buf, std::size_t(n));
    ::close(fd);
    return got;
  });
}

// /dev/NAME, or as root a copy of it made in `dir` (the same device numbers: the same device), so
// that a regression replaces the copy and not the machine's /dev/null. Without root /dev cannot
// be written, and the real one is safe to use.
fs::path device(const fs::path& dir, const char* name, unsigned major, unsigned minor) {
  if (::geteuid() != 0) return fs::path("/dev") / name;
  const fs::path p = dir / name;
  REQUIRE(::mknod(p.c_str(), S_IFCHR | 0666, makedev(major, minor)) == 0);
  return p;
}

std::string pattern(std::size_t n) {
  std::string s(n, '\0');
  for (std::size_t i = 0; i < n; ++i) s[i] = char('a' + (i * 7919) % 26);
  return s;
}

}  // namespace

TEST_CASE("a link to a file: the file is replaced, the link kept", "[atomic_file][targets]") {
  const fs::path dir = fresh("links");
  fs::create_directories(dir / "real");
  const fs::path file = dir / "real" / "stats.json";
  {
    std::ofstream(file) << "old";
  }
  fs::permissions(file, fs::perms::owner_read | fs::perms::owner_write);
  fs::create_symlink("real/stats.json", dir / "relative");  // relative to the link's directory
  fs::create_symlink(dir / "relative", dir / "chain");      // a link to a link

  hrad::write_output(dir / "relative", [](std::ostream& o) { o << "through a link"; });
  CHECK(kind_of(dir / "relative") == S_IFLNK);
  CHECK(fs::read_symlink(dir / "relative") == fs::path("real/stats.json"));
  CHECK(file_text(file) == "through a link");
  // The file the user had made private stays private.
  CHECK(fs::status(file).permissions() == (fs::perms::owner_read | fs::perms::owner_write));

  hrad::write_output(dir / "chain", [](std::ostream& o) { o << "through two"; });
  CHECK(kind_of(dir / "chain") == S_IFLNK);
  CHECK(kind_of(dir / "relative") == S_IFLNK);
  CHECK(file_text(file) == "through two");
  CHECK(entries_in(dir) == 3);
  CHECK(entries_in(dir / "real") == 1);

  // A link to nothing yet: the file is made where it points, and the link kept.
  fs::create_symlink("real/new.json", dir / "dangling");
  hrad::check_output_file(dir / "dangling", "statistics");
  hrad::write_output(dir / "dangling", [](std::ostream& o) { o << "new"; });
  CHECK(kind_of(dir / "dangling") == S_IFLNK);
  CHECK(file_text(dir / "real" / "new.json") == "new");

  // A link to a directory is refused before any work and by the writer, and nothing changes.
  fs::create_symlink("real", dir / "to_dir");
  CHECK_THROWS_WITH(hrad::check_output_file(dir / "to_dir", "image"),
                    Catch::Contains("to_dir: cannot write the image: it is a link to a directory"));
  CHECK_THROWS_WITH(hrad::write_output(dir / "to_dir", [](std::ostream& o) { o << "x"; }),
                    Catch::Contains("it is a directory"));
  CHECK(kind_of(dir / "to_dir") == S_IFLNK);
  CHECK(entries_in(dir / "real") == 2);
  // ... and is a place for lightmaps.
  hrad::check_output_directory(dir / "to_dir", "lightmaps");

  // A loop of links is an error, not a hang.
  fs::create_symlink("loop_b", dir / "loop_a");
  fs::create_symlink("loop_a", dir / "loop_b");
  CHECK_THROWS_WITH(hrad::write_output(dir / "loop_a", [](std::ostream& o) { o << "x"; }),
                    Catch::Contains("loop_a: too many levels of symbolic links"));
  CHECK_THROWS_WITH(hrad::check_output_file(dir / "loop_a", "statistics"),
                    Catch::EndsWith("loop_a: cannot write the statistics: too many levels of "
                                    "symbolic links"));
}

TEST_CASE("devices are written through, never replaced", "[atomic_file][targets]") {
  const fs::path dir = fresh("devices");
  const fs::path null = device(dir, "null", 1, 3);
  const std::size_t temporaries = temporaries_in(dir) + temporaries_in("/dev");
  REQUIRE(kind_of(null) == S_IFCHR);
  hrad::check_output_file(null, "statistics");
  hrad::write_output(null, [](std::ostream& o) { o << pattern(100000); });
  CHECK(kind_of(null) == S_IFCHR);
  CHECK(temporaries_in(dir) + temporaries_in("/dev") == temporaries);
  // /dev/null takes two outputs without losing either; one file or FIFO does not.
  CHECK_FALSE(hrad::outputs_collide(null, null));
  CHECK(hrad::outputs_collide("/tmp/hrad_same.json", "/tmp/../tmp/hrad_same.json"));
  // A lightmap directory cannot be a device.
  CHECK_THROWS_WITH(hrad::check_output_directory(null, "lightmaps"),
                    Catch::Contains("it needs a directory, and this is a character device"));

  // /dev/full (1, 7) takes nothing: every write fails with ENOSPC.
  const fs::path full = device(dir, "full", 1, 7);
  struct stat st {};
  if (::stat(full.c_str(), &st) == 0 && S_ISCHR(st.st_mode)) {
    hrad::check_output_file(full, "statistics");  // writable; that it is full shows later
    CHECK_THROWS_WITH(hrad::write_output(full, [](std::ostream& o) { o << "{}"; }),
                      Catch::Contains(full.string() + ": cannot write to a character device") &&
                          Catch::Contains("No space left"));
    CHECK(kind_of(full) == S_IFCHR);
    CHECK(temporaries_in(dir) + temporaries_in("/dev") == temporaries);
  } else {
    WARN("no /dev/full on this machine: the full-device case is not run");
  }

  // A block device is refused, before any work and by the writer (as root, a node made here
  // with the numbers of /dev/loop0, which is never opened).
  fs::path block;
  if (::geteuid() == 0) {
    block = dir / "loop0";
    REQUIRE(::mknod(block.c_str(), S_IFBLK | 0600, makedev(7, 0)) == 0);
  } else {
    for (const auto& e : fs::directory_iterator("/dev"))
      if (::lstat(e.path().c_str(), &st) == 0 && S_ISBLK(st.st_mode)) {
        block = e.path();
        break;
      }
  }
  if (block.empty()) {
    WARN("no block device on this machine: that case is not run");
    return;
  }
  CHECK_THROWS_WITH(hrad::check_output_file(block, "image"),
                    Catch::Contains("it is a block device"));
  CHECK_THROWS_WITH(hrad::write_output(block, [](std::ostream& o) { o << "x"; }),
                    Catch::Contains("it is a block device"));
  CHECK(kind_of(block) == S_IFBLK);
}

TEST_CASE("a FIFO is written through to its reader", "[atomic_file][targets]") {
  const fs::path dir = fresh("fifo");
  const fs::path fifo = dir / "stats.fifo";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  hrad::check_output_file(fifo, "statistics");  // examines it without opening it
  CHECK(hrad::outputs_collide(fifo, fifo));

  // More than a pipe holds (64 KiB), so that the writer waits on the reader.
  const std::string content = pattern(3'000'000);
  auto got = std::async(std::launch::async, [&] {
    std::ifstream in(fifo, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  });
  hrad::write_output(fifo, [&](std::ostream& o) { o << content; }, std::ios::binary);
  CHECK(got.get() == content);
  CHECK(kind_of(fifo) == S_IFIFO);
  CHECK(entries_in(dir) == 1);

  // A reader that goes away early: an error naming the path, and this process lives on (a
  // SIGPIPE would have ended it).
  auto early = std::async(std::launch::async, [&] {
    const int fd = ::open(fifo.c_str(), O_RDONLY);
    char buf[1000];
    const ssize_t n = ::read(fd, buf, sizeof buf);
    ::close(fd);
    return n;
  });
  CHECK_THROWS_WITH(
      hrad::write_output(fifo, [&](std::ostream& o) { o << content; }, std::ios::binary),
      Catch::Contains("stats.fifo: cannot write to a FIFO: the reader closed it before the end"));
  CHECK(early.get() > 0);
  CHECK(kind_of(fifo) == S_IFIFO);
  CHECK(entries_in(dir) == 1);
}

TEST_CASE("an EXR through a pipe is the same bytes as the file", "[atomic_file][targets][exr]") {
  const fs::path dir = fresh("exr_pipe");
  hrad::Image im(37, 5);
  for (int y = 0; y < im.height(); ++y)
    for (int x = 0; x < im.width(); ++x) im.at(x, y) = glm::vec3(float(x), float(y), -1.5f);
  hrad::write_exr(im, dir / "file.exr");

  // OpenEXR seeks back to fill in its offset table, which a pipe cannot: write_output composes
  // the file in memory first.
  int fds[2];
  REQUIRE(::pipe(fds) == 0);
  auto got = read_all(fds[0]);
  hrad::write_exr(im, "/dev/fd/" + std::to_string(fds[1]));
  ::close(fds[1]);
  CHECK(got.get() == file_text(dir / "file.exr"));
}

TEST_CASE("descriptors: /dev/fd/N and /proc/self/fd/N are written, not replaced",
          "[atomic_file][targets]") {
  for (const std::string prefix : {"/dev/fd/", "/proc/self/fd/"}) {
    int fds[2];
    REQUIRE(::pipe(fds) == 0);
    const fs::path path = prefix + std::to_string(fds[1]);
    hrad::check_output_file(path, "statistics");
    auto got = read_all(fds[0]);
    hrad::write_output(path, [](std::ostream& o) { o << "{\"a\": 1}\n"; });
    hrad::write_output(path, [](std::ostream& o) { o << "second\n"; });  // appends, a stream
    ::close(fds[1]);
    CHECK(got.get() == "{\"a\": 1}\nsecond\n");
    // A descriptor that is not open is no output.
    CHECK_THROWS_WITH(hrad::check_output_file(prefix + std::to_string(fds[0]) + "0000", "image"),
                      Catch::Contains("is not open"));
  }
  int fds[2];
  REQUIRE(::pipe(fds) == 0);
  CHECK_THROWS_WITH(hrad::check_output_file("/dev/fd/" + std::to_string(fds[0]), "image"),
                    Catch::Contains("descriptor " + std::to_string(fds[0]) +
                                    " is open for reading only"));
  CHECK_THROWS_WITH(
      hrad::write_output("/dev/fd/" + std::to_string(fds[0]), [](std::ostream& o) { o << "x"; }),
      Catch::Contains("it is open for reading only"));
  ::close(fds[0]);
  ::close(fds[1]);
}

TEST_CASE("a Unix socket is connected to and written through", "[atomic_file][targets]") {
  const fs::path dir = fresh("socket");
  const fs::path path = dir / "s";
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  REQUIRE(path.string().size() < sizeof addr.sun_path);
  std::strcpy(addr.sun_path, path.c_str());

  // Nobody listening: a clear error, and the socket file stays.
  {
    const int s = ::socket(AF_UNIX, SOCK_STREAM, 0);
    REQUIRE(::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
    ::close(s);
    CHECK_THROWS_WITH(hrad::write_output(path, [](std::ostream& o) { o << "x"; }),
                      Catch::Contains("cannot write to a socket: cannot connect"));
    CHECK(kind_of(path) == S_IFSOCK);
    fs::remove(path);
  }
  const int s = ::socket(AF_UNIX, SOCK_STREAM, 0);
  REQUIRE(::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
  REQUIRE(::listen(s, 1) == 0);
  auto got = std::async(std::launch::async, [s] {
    const int c = ::accept(s, nullptr, nullptr);
    std::string text;
    char buf[4096];
    for (ssize_t n; (n = ::read(c, buf, sizeof buf)) > 0;) text.append(buf, std::size_t(n));
    ::close(c);
    return text;
  });
  const std::string content = pattern(500'000);
  hrad::check_output_file(path, "statistics");
  hrad::write_output(path, [&](std::ostream& o) { o << content; });
  CHECK(got.get() == content);
  CHECK(kind_of(path) == S_IFSOCK);
  CHECK(entries_in(dir) == 1);
  ::close(s);
}
