// libFuzzer target for the glTF path: bytes → hrad::load_gltf → Scene (tinygltf's parser, our
// checks of the JSON, buffers, accessors, nodes and images, and SceneBuilder). Built only with
// -DHRAD_FUZZ=ON and clang (make fuzz). The loader refusing an input with an hrad::Error is the
// expected outcome; a crash, a sanitizer report, any other exception, a timeout or memory beyond
// -rss_limit_mb is a finding.
#include <cstddef>
#include <cstdint>

#include "fuzz_gltf.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)hrad_fuzz::load_bytes(data, size);
  return 0;
}
