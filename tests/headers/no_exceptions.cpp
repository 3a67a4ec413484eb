// The core and Embree headers built as game engines build: -fno-exceptions -fno-rtti (the flags
// are set on this file by tests/headers/CMakeLists.txt). It solves a closed box of ρ = 0.5
// emitting E = 1 on every wall with the hierarchical solver (Embree visibility, TBB threads) and
// with classic gathering, and checks B = E / (1 − ρ) = 2 on every leaf and element (the furnace of
// docs/reference/analytic_radiosity.md). With the argument "bad" it gives EmbreeVisibility a NaN vertex:
// without exceptions that error goes to HRAD_ERROR_FAIL, defined here as an engine would (log,
// then leave), so the test sees the message and exit code 3.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <vector>

#define HRAD_ERROR_FAIL(error)                                   \
  do {                                                           \
    std::fprintf(stderr, "engine log: hrad: %s\n", (error).what()); \
    std::exit(3);                                                \
  } while (false)

#include "hrad/bake.hpp"
#include "hrad/classic.hpp"
#include "hrad/core.hpp"
#include "hrad/embree.hpp"
#include "hrad/hierarchical.hpp"
#include "hrad/reconstruction.hpp"

#if HRAD_EXCEPTIONS || defined(__GXX_RTTI)
#error "this file must be built with -fno-exceptions -fno-rtti"
#endif

namespace {

std::vector<hrad::InputFace> box() {
  using glm::vec3;
  // The unit cube's six faces, each counter-clockwise seen from inside.
  const vec3 q[6][4] = {
      {{0, 0, 1}, {1, 0, 1}, {1, 0, 0}, {0, 0, 0}}, {{1, 1, 0}, {1, 1, 1}, {0, 1, 1}, {0, 1, 0}},
      {{0, 1, 0}, {0, 1, 1}, {0, 0, 1}, {0, 0, 0}}, {{1, 0, 1}, {1, 1, 1}, {1, 1, 0}, {1, 0, 0}},
      {{1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 0}}, {{0, 1, 1}, {1, 1, 1}, {1, 0, 1}, {0, 0, 1}}};
  std::vector<hrad::InputFace> faces;
  for (std::uint32_t f = 0; f < 6; ++f) {
    faces.push_back(hrad::make_input_face({q[f][0], q[f][1], q[f][2], q[f][3]}));
    faces.back().surface = f;
  }
  return faces;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<hrad::InputFace> faces = box();
  if (argc > 1 && std::strcmp(argv[1], "bad") == 0) {
    faces[2].vertex[1].x = std::numeric_limits<float>::quiet_NaN();
    const hrad::EmbreeVisibility vis(faces);
    std::printf("Visibility accepted a NaN vertex\n");
    return 1;
  }
  const std::vector<hrad::Material> materials = {
      {"white", glm::vec3(0.5f), glm::vec3(1.0f / 3.14159265f), false}};
  const double want = double(materials[0].emission().x) / (1.0 - 0.5);
  const hrad::EmbreeVisibility vis(faces);
  hrad::HierarchicalSolver<hrad::DefaultTraits, hrad::BFOracle, hrad::PointPolygonEstimator,
                           hrad::EmbreeVisibility, hrad::TbbExecutor>
      h(faces, materials, vis, {}, {}, {}, hrad::TbbExecutor(2));
  const hrad::SolveResult rh = h.solve();
  double worst_h = 0.0;
  h.forest().for_each_leaf([&](std::uint32_t i) {
    worst_h = std::max(worst_h, std::abs(double(h.forest().radiosity()[i].x) / want - 1.0));
  });
  hrad::GatheringOptions go;
  go.elements = 96;
  hrad::GatheringSolver<> g(faces, materials, go);
  const hrad::SolveResult rg = g.solve();
  double worst_g = 0.0;
  g.forest().for_each_leaf([&](std::uint32_t i) {
    worst_g = std::max(worst_g, std::abs(double(g.forest().radiosity()[i].x) / want - 1.0));
  });
  const hrad::VertexRadiosity<> smooth(h.forest(), faces);
  std::uint32_t first = 0;
  h.forest().for_each_leaf([&](std::uint32_t i) { first = first ? first : i; });
  const double corner = smooth.corner(first, 0).x;
  std::printf("without exceptions or RTTI: hierarchical %s, %zu leaves, worst |B/B* - 1| %.3g; "
              "classic %s, %zu elements, worst %.3g; a smooth corner %.6f (want %.6f)\n",
              hrad::to_string(rh.status), h.counts().leaves, worst_h, hrad::to_string(rg.status),
              g.size(), worst_g, corner, want);
  const bool ok = rh.status == hrad::SolveStatus::converged &&
                  rg.status == hrad::SolveStatus::converged && worst_h < 1e-3 && worst_g < 1e-2 &&
                  std::abs(corner / want - 1.0) < 1e-3;
  return ok ? 0 : 1;
}
