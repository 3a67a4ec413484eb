// write_file_atomically: the target is either the complete new content or what it was before.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "hrad/io/atomic_file.hpp"

namespace fs = std::filesystem;

static std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

static std::size_t files_in(const fs::path& dir) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

TEST_CASE("atomic writes replace a file only with complete content", "[atomic_file]") {
  const fs::path dir = fs::path(HRAD_TEST_OUTPUT_DIR) / "atomic";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path target = dir / "stats.json";

  hrad::write_file_atomically(target, [](std::ostream& o) { o << "first"; });
  CHECK(slurp(target) == "first");
  hrad::write_file_atomically(target, [](std::ostream& o) { o << "second, longer"; });
  CHECK(slurp(target) == "second, longer");

  // A writer that fails half-way leaves the old file and no temporary behind.
  CHECK_THROWS_AS(hrad::write_file_atomically(target,
                                              [](std::ostream& o) {
                                                o << "half";
                                                throw std::runtime_error("interrupted");
                                              }),
                  std::runtime_error);
  CHECK(slurp(target) == "second, longer");
  CHECK(files_in(dir) == 1);

  // A directory that does not exist: an hrad::Error naming the target, nothing written.
  const fs::path nowhere = dir / "no" / "such" / "dir" / "out.json";
  CHECK_THROWS_WITH(hrad::write_file_atomically(nowhere, [](std::ostream& o) { o << "x"; }),
                    Catch::Contains(nowhere.string()) && Catch::Contains("cannot write"));
  CHECK_FALSE(fs::exists(nowhere));
  CHECK(files_in(dir) == 1);
}
