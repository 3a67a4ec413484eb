// Replays inputs through the fuzz harness (fuzz_gltf.hpp) without libFuzzer, so that the stored
// corpus and every past finding stay tested in the ordinary build (gcc, `make test`).
//
//   fuzz_gltf_replay MANIFEST...
//
// A manifest (tests/data/bad/expected.txt, tests/fuzz/regressions/expected.txt) lists inputs of
// its own directory, one per line: "FILE | FRAGMENT" — loading FILE must fail with an hrad::Error
// whose message contains FRAGMENT — or "FILE | loads" — it must load. Every other file of the
// directory (but the manifest, *.py and *.md) must be listed, so no input goes unchecked. Each
// input's outcome and time are printed. Exit 1 when any input does other than expected: another
// exception escaping (std::bad_alloc included: the address space is limited to 2 GiB, as the
// fuzzer's -rss_limit_mb), a wrong message, an unlisted file. A crash ends the program, and CTest
// sees it fail.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <typeinfo>
#include <vector>

#include "fuzz_gltf.hpp"

namespace fs = std::filesystem;

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  const auto e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

// FILE → FRAGMENT (or "loads"), from one manifest; a malformed line counts as a failure.
std::map<std::string, std::string> read_manifest(const fs::path& manifest, int& failures) {
  std::ifstream in(manifest);
  if (!in) {
    std::printf("%s: cannot be read\n", manifest.c_str());
    ++failures;
    return {};
  }
  std::map<std::string, std::string> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (trim(line).empty() || trim(line)[0] == '#') continue;
    const auto bar = line.find('|');
    const std::string file = trim(line.substr(0, bar)), want = bar == std::string::npos
                                                                   ? std::string()
                                                                   : trim(line.substr(bar + 1));
    if (file.empty() || want.empty()) {
      std::printf("%s:%d: not 'FILE | FRAGMENT': %s\n", manifest.c_str(), n, line.c_str());
      ++failures;
      continue;
    }
    out[file] = want;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MANIFEST...\n", argv[0]);
    return 2;
  }
  // The fuzzer runs with -rss_limit_mb=2048; here the same bound makes an unbounded allocation
  // a std::bad_alloc, which is reported below as a finding.
  // Under AddressSanitizer (the asan preset) the address space holds its shadow memory, terabytes
  // reserved up front, so no such limit can be set; there the asan test preset's
  // max_allocation_size_mb=4096 makes ASan report a larger allocation as an error.
#if defined(__SANITIZE_ADDRESS__)  // GCC
#define HRAD_REPLAY_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)  // clang
#define HRAD_REPLAY_ASAN 1
#endif
#endif
#ifndef HRAD_REPLAY_ASAN
  const rlim_t limit = rlim_t(2048) << 20;
  rlimit rl{limit, limit};
  if (setrlimit(RLIMIT_AS, &rl) != 0) std::perror("setrlimit");
#endif

  int failures = 0, inputs = 0;
  for (int a = 1; a < argc; ++a) {
    const fs::path manifest = argv[a];
    const std::map<std::string, std::string> expected = read_manifest(manifest, failures);
    std::vector<fs::path> files;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(manifest.parent_path(), ec))
      if (e.is_regular_file() && e.path() != manifest && e.path().extension() != ".py" &&
          e.path().extension() != ".md")
        files.push_back(e.path());
    if (ec) {
      std::printf("%s: cannot list its directory: %s\n", manifest.c_str(), ec.message().c_str());
      ++failures;
    }
    std::sort(files.begin(), files.end());
    for (const auto& [listed, want] : expected) {
      if (!fs::exists(manifest.parent_path() / listed)) {
        std::printf("%s: lists %s, which is not there\n", manifest.c_str(), listed.c_str());
        ++failures;
      }
    }
    for (const fs::path& p : files) {
      ++inputs;
      const std::string name = p.filename().string();
      std::ifstream in(p, std::ios::binary);
      const std::vector<unsigned char> bytes(std::istreambuf_iterator<char>(in), {});
      const auto it = expected.find(name);
      const auto t0 = std::chrono::steady_clock::now();
      std::string got;
      bool ok = false;
      try {
        const hrad_fuzz::Outcome o = hrad_fuzz::load_bytes(bytes.data(), bytes.size(),
                                                              p.extension().string());
        got = o.faces ? "loads (" + std::to_string(*o.faces) + " faces)" : "rejected: " + o.error;
        if (it == expected.end())
          got += "  [NOT IN THE MANIFEST]";
        else if (it->second == "loads")
          ok = o.faces.has_value();
        else
          ok = !o.faces && o.error.find(it->second) != std::string::npos;
        if (!ok && it != expected.end()) got += "  [EXPECTED: " + it->second + "]";
      } catch (const std::exception& e) {
        got = std::string("FINDING: a ") + typeid(e).name() + " escaped: " + e.what();
      } catch (...) {
        got = "FINDING: a non-std exception escaped";
      }
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      std::printf("%s %s (%zu bytes, %.1f ms): %s\n", ok ? "ok  " : "FAIL", name.c_str(),
                  bytes.size(), ms, got.c_str());
      if (!ok) ++failures;
    }
  }
  std::printf("%d inputs, %d failures\n", inputs, failures);
  return failures == 0 ? 0 : 1;
}
