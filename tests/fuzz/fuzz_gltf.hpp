// The fuzz harness's one step, shared by the libFuzzer target (fuzz_gltf.cpp) and the replay
// program that runs in every build (replay_main.cpp): bytes in, hrad::load_gltf on them.
//
// load_gltf reads a path (and the files a .gltf names beside it), so the bytes go to a file in a
// directory of this process's own: input.glb when they begin with the GLB magic, else input.gltf
// (the replay passes a stored file's own extension instead). The directory holds nothing else, so
// a relative uri in the input names nothing that exists, and parallel fuzzing jobs (separate
// processes) never share a file.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>

#include "hrad/core/error.hpp"
#include "hrad/io/gltf.hpp"

namespace hrad_fuzz {

inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    const char* base = std::getenv("TMPDIR");
    std::string t = std::string(base && *base ? base : "/tmp") + "/hrad_fuzz_XXXXXX";
    if (::mkdtemp(t.data()) == nullptr) {
      std::perror("hrad fuzz harness: mkdtemp");
      std::abort();  // not a finding: the harness cannot run at all
    }
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch_dir(), ec);
    });
    return std::filesystem::path(t);
  }();
  return dir;
}

/// What became of one input: the scene's face count, or the message of the hrad::Error it gave.
struct Outcome {
  std::optional<std::size_t> faces;
  std::string error;
};

/// Loads `size` bytes as a glTF file named input`ext` (".glb" or ".gltf"; empty: ".glb" when the
/// bytes begin with the GLB magic, else ".gltf"). An hrad::Error is the loader refusing the input,
/// which is fine; anything else (another exception, a crash, a sanitizer report) escapes or
/// aborts, and is a finding.
inline Outcome load_bytes(const std::uint8_t* data, std::size_t size, std::string ext = {}) {
  if (ext.empty()) ext = size >= 4 && std::memcmp(data, "glTF", 4) == 0 ? ".glb" : ".gltf";
  const std::filesystem::path path = scratch_dir() / ("input" + ext);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr || (size > 0 && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
    std::perror(path.c_str());
    std::abort();
  }
  Outcome out;
  try {
    out.faces = hrad::load_gltf(path).faces().size();
  } catch (const hrad::Error& e) {
    out.error = e.what();
  }
  // libFuzzer ends a run without calling atexit handlers: what is left then is an empty directory.
  std::error_code ec;
  std::filesystem::remove(path, ec);
  return out;
}

}  // namespace hrad_fuzz
