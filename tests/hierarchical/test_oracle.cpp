// What the solver tells an oracle about a link (hrad/hierarchical/oracle.hpp, LinkState): the
// source's variation is how far B strays from the source's mean over all the leaves below it,
// not over its children's means alone. A small lamp just above one corner of a floor lights a
// spot narrower than a quarter of the floor; a ceiling sees the floor whole. An oracle that
// splits every receiver to a uniform mesh and keeps every source whole records what it is told
// about the links from the whole floor; the brute force is the floor's leaves' B.
#include <algorithm>
#include <cmath>
#include <mutex>
#include <vector>

#include "hierarchical_test.hpp"

namespace {

using hrad_test::grey_material;

// Records, for the links whose source is the floor (area 1), the source's B and its variation;
// splits receivers larger than 1/64 of the floor, never a source. Its decisions depend on the
// areas alone, so the second round changes nothing and judges every link with the solved B.
struct RecordingOracle {
  struct Seen {
    double radiosity = 0, variation = 0;
  };
  std::mutex* lock = nullptr;
  std::vector<Seen>* seen = nullptr;
  double min_area = 0.0;
  static constexpr bool uses_radiosity = true;
  hrad::Refine operator()(const hrad::LinkState& l, const hrad::OracleContext&) const {
    if (std::abs(l.source_area - 1.0) < 1e-6) {
      const std::lock_guard<std::mutex> g(*lock);
      seen->push_back({l.source_radiosity, l.source_radiosity_variation});
    }
    return l.receiver_splittable && l.receiver_area > 1.5 / 64.0 ? hrad::Refine::receiver
                                                                 : hrad::Refine::keep;
  }
};
static_assert(hrad::RefinementOracle<RecordingOracle>);

}  // namespace

TEST_CASE("Oracle: a source's variation is over the leaves below it, not its children's means",
          "[hierarchical][oracle]") {
  std::vector<hrad::InputFace> faces;
  // The floor [0, 1]² at z = 0, facing up; the lamp 0.1 wide at z = 0.05 over (0.05, 0.15)²,
  // facing down; the ceiling over [0.5, 1] × [0, 1] at z = 1, facing down.
  faces.push_back(hrad::make_input_face({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, 0));
  faces.push_back(hrad::make_input_face(
      {{0.05f, 0.05f, 0.05f}, {0.05f, 0.15f, 0.05f}, {0.15f, 0.15f, 0.05f}, {0.15f, 0.05f, 0.05f}},
      1));
  faces.push_back(hrad::make_input_face({{0.5f, 0, 1}, {0.5f, 1, 1}, {1, 1, 1}, {1, 0, 1}}, 2));
  const std::vector<hrad::Material> materials = {grey_material("floor", 0.8f),
                                                 grey_material("lamp", 0.0f, hrad_test::kE),
                                                 grey_material("ceiling", 0.5f)};
  std::mutex lock;
  std::vector<RecordingOracle::Seen> seen;
  RecordingOracle oracle;
  oracle.lock = &lock;
  oracle.seen = &seen;
  hrad::HierarchicalOptions options;
  options.clusters = false;
  const hrad::Unoccluded vis;
  hrad_test::FreeSolver<RecordingOracle> s(faces, materials, vis, oracle, options);
  REQUIRE(s.solve().status == hrad::SolveStatus::converged);
  REQUIRE(!seen.empty());

  const auto& forest = s.forest();
  const std::uint32_t floor = forest.root_of_face(hrad::FaceIndex(0), false).value();
  const hrad::PatchNode& root = forest.nodes()[floor];
  REQUIRE(!root.is_leaf());
  const glm::vec3 b = forest.radiosity()[floor];
  auto max_channel = [](const glm::vec3& v) { return std::max({v.x, v.y, v.z}); };
  double leaves = 0.0, children = 0.0;
  std::size_t count = 0;
  forest.for_each_leaf([&](std::uint32_t i) {
    if (forest.nodes()[i].root != root.root) return;
    ++count;
    leaves = std::max(leaves, double(max_channel(glm::abs(forest.radiosity()[i] - b))));
  });
  for (std::uint32_t k = 0; k < 4; ++k)
    children = std::max(children, double(max_channel(
                                      glm::abs(forest.radiosity()[root.first_child + k] - b))));
  const RecordingOracle::Seen last = seen.back();
  WARN("floor: " << count << " leaves, mean B " << b.x << ", its leaves stray " << leaves
                 << " from it, its children " << children << "; the oracle was told "
                 << last.variation << " (B " << last.radiosity << ")");
  CHECK(count == 64);
  CHECK(last.radiosity == Approx(double(max_channel(b))).epsilon(1e-6));
  CHECK(last.variation == Approx(leaves).epsilon(1e-5));
  // The spot is narrower than a child: its children's means hide most of it.
  CHECK(leaves > 2.0 * children);
}
