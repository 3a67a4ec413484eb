// Uses every part of hrad: the built-in scene through the io entry point (openmesh, io) and a
// visibility query across it (embree). Exits non-zero unless the numbers are the expected ones.
#include <cstdio>

#include <hrad/hrad.hpp>

int main() {
  const hrad::Scene scene = hrad::load_scene("cornell");
  const hrad::EmbreeVisibility vis(scene.faces());
  // From the middle of the floor, the middle of the ceiling is hidden by nothing.
  const bool open = vis.visible({0.278f, 0.0f, 0.1f}, {0.278f, 0.5488f, 0.1f});
  // Across the tall block, 10 cm above the floor: the block is in the way.
  const bool blocked = !vis.visible({0.5f, 0.1f, 0.3f}, {0.25f, 0.1f, 0.45f});
  std::printf("hrad %s: %zu faces, open %d, blocked %d\n", hrad::version_string,
              scene.faces().size(), open, blocked);
  return scene.faces().size() == 17 && open && blocked ? 0 : 1;
}
