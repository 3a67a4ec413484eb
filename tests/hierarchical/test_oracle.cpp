// What the solver tells an oracle about a link (hrad/hierarchical/oracle.hpp, LinkState): the
// source's variation is how far B strays from the source's mean over all the leaves below it,
// not over its children's means alone. A small lamp just above one corner of a floor lights a
// spot narrower than a quarter of the floor; a ceiling sees the floor whole. An oracle that
// splits every receiver to a uniform mesh and keeps every source whole records what it is told
// about the links from the whole floor; the brute force is the floor's leaves' B.
// And what the solver does with an oracle's error(): under a memory limit, the refinements with
// the most error per byte are made first.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

#include <glm/vec3.hpp>

#include "hrad/form_factor/point_polygon.hpp"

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

// Splits every receiver larger than 1/10 of the floor (the floor to 16 leaves, the small lamp
// never), and says a link's error is 1/F: the links that carry the least light err the most,
// the opposite of the order of the power they carry.
struct InverseFactorOracle {
  double min_area = 0.0;
  static constexpr bool uses_radiosity = false;
  double error(const hrad::LinkState& l, const hrad::OracleContext&) const {
    return 1.0 / l.form_factor;
  }
  hrad::Refine operator()(const hrad::LinkState& l, const hrad::OracleContext&) const {
    return l.receiver_splittable && l.receiver_area > 0.1 ? hrad::Refine::receiver
                                                                 : hrad::Refine::keep;
  }
};
static_assert(hrad::RefinementOracle<InverseFactorOracle>);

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

TEST_CASE("Oracle: under a memory limit the refinements with the most error per byte come first",
          "[hierarchical][oracle][memory]") {
  // The floor [0, 1]² facing up, a lamp 0.1 wide facing down at z = 0.3 over its corner (0, 0):
  // the floor's quarters see it the less the further they are from that corner.
  std::vector<hrad::InputFace> faces;
  faces.push_back(hrad::make_input_face({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, 0));
  faces.push_back(hrad::make_input_face(
      {{0.05f, 0.05f, 0.3f}, {0.05f, 0.15f, 0.3f}, {0.15f, 0.15f, 0.3f}, {0.15f, 0.05f, 0.3f}}, 1));
  const std::vector<hrad::Material> materials = {grey_material("floor", 0.5f),
                                                 grey_material("lamp", 0.0f, hrad_test::kE)};
  const hrad::Unoccluded vis;
  auto solve = [&](std::size_t limit) {
    hrad::HierarchicalOptions options;
    options.clusters = false;
    options.max_memory_bytes = limit;
    auto s = std::make_unique<hrad_test::FreeSolver<InverseFactorOracle>>(
        faces, materials, vis, InverseFactorOracle{}, options);
    s->solve();
    return s;
  };
  const auto free = solve(0);
  const std::uint32_t floor = free->forest().root_of_face(hrad::FaceIndex(0), false).value();
  auto floor_leaves = [&](const hrad::PatchForest<>& f) {
    std::size_t n = 0;
    f.for_each_leaf([&](std::uint32_t i) { n += f.nodes()[i].root == f.nodes()[floor].root; });
    return n;
  };
  REQUIRE(floor_leaves(free->forest()) == 16);
  // The least limit from the unlimited solve's memory up that splits some quarters of the floor
  // and not all (the one round may take half the limit, and a pass's estimate counts its
  // transient sums: 1.6 times the memory, measured).
  const std::size_t full = free->counts().memory_bytes;
  std::unique_ptr<hrad_test::FreeSolver<InverseFactorOracle>> limited;
  for (std::size_t limit = full; limit <= 4 * full && !limited; limit += full / 400 + 1) {
    auto s = solve(limit);
    const std::size_t n = floor_leaves(s->forest());
    if (n > 4 && n < 16) limited = std::move(s);
  }
  REQUIRE(limited);
  const auto& f = limited->forest();
  const hrad::PatchNode& root = f.nodes()[floor];
  REQUIRE(!root.is_leaf());
  // Each quarter's factor to the lamp from its centre: the split ones must be the least lit.
  const std::uint32_t lamp = f.root_of_face(hrad::FaceIndex(1), false).value();
  double least_kept = 2.0, most_split = -1.0;
  int split = 0;
  for (std::uint32_t k = 0; k < 4; ++k) {
    const hrad::PatchNode& q = f.nodes()[root.first_child + k];
    const double factor = hrad::point_polygon_form_factor<double>(
        glm::dvec3(q.centre), glm::dvec3(0, 0, 1), f.nodes()[lamp].polygon());
    if (q.is_leaf()) {
      least_kept = std::min(least_kept, factor);
    } else {
      most_split = std::max(most_split, factor);
      ++split;
    }
  }
  WARN(split << " of the floor's quarters split under the limit; the most lit of them sees the "
             << "lamp with F " << most_split << ", the least lit quarter kept with " << least_kept);
  CHECK(split > 0);
  CHECK(split < 4);
  CHECK(most_split < least_kept);
  CHECK(limited->counts().memory_bytes < full);
}
