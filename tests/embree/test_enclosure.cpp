// The enclosure test (embree/enclosure.hpp): which floor points lie inside a solid standing on the
// floor. Under a closed box (its bottom coplanar with the floor) and under a box without a bottom:
// enclosed; beside them, on the top of a box, in the corners of a closed room whose walls face
// inwards, under a table top and under a wide double-sided plank: not. The same answers with the scene scaled by 1e-4 and 1e4 and moved 1e4 sizes away
// (the rays start at the EmbreeVisibility's relative offset). And leaf_enclosure measures the open
// fraction of a leaf that a box's edge crosses, reporting its progress in slices.
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/vec3.hpp>

#include "hrad/embree/enclosure.hpp"
#include "hrad/embree/visibility.hpp"
#include "hrad/core/patch_forest.hpp"

namespace {

struct Scene {
  std::vector<hrad::InputFace> faces;
  std::vector<hrad::Material> materials = {{"grey", glm::vec3(0.5f), glm::vec3(0.0f), false},
                                           {"two", glm::vec3(0.5f), glm::vec3(0.0f), true}};
};

// A closed room [0, 4] × [0, 2] × [0, 4] facing inwards, a closed box [1, 1.5] × [0, 0.5] ×
// [1, 3] facing outwards, and a box without a bottom [2.5, 3] × [0, 0.5] × [1, 3]; all scaled by
// `s` and moved by `t`.
Scene make_scene(float s, glm::vec3 t) {
  Scene sc;
  auto quad = [&](glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, std::uint32_t m = 0) {
    sc.faces.push_back(hrad::make_input_face({a * s + t, b * s + t, c * s + t, d * s + t}, m));
  };
  // A box [x0, x1] × [y0, y1] × [z0, z1]; outward = true: normals out, else in.
  auto box = [&](glm::vec3 lo, glm::vec3 hi, bool outward, bool bottom) {
    const glm::vec3 p[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, lo.y, hi.z},
                            {lo.x, lo.y, hi.z}, {lo.x, hi.y, lo.z}, {hi.x, hi.y, lo.z},
                            {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
    const int q[6][4] = {{4, 7, 6, 5}, {0, 1, 2, 3}, {0, 3, 7, 4},
                         {1, 5, 6, 2}, {0, 4, 5, 1}, {3, 2, 6, 7}};  // outward; [1] the bottom
    for (int f = 0; f < 6; ++f) {
      if (f == 1 && !bottom) continue;
      if (outward)
        quad(p[q[f][0]], p[q[f][1]], p[q[f][2]], p[q[f][3]]);
      else
        quad(p[q[f][3]], p[q[f][2]], p[q[f][1]], p[q[f][0]]);
    }
  };
  box({0, 0, 0}, {4, 2, 4}, false, true);
  box({1, 0, 1}, {1.5f, 0.5f, 3}, true, true);
  box({2.5f, 0, 1}, {3, 0.5f, 3}, true, false);
  // A table top: one plane 0.75 up, facing up, seen from below by the floor under it.
  quad({0.2f, 0.75f, 3.2f}, {0.2f, 0.75f, 3.9f}, {0.9f, 0.75f, 3.9f}, {0.9f, 0.75f, 3.2f});
  // A wide double-sided plank 0.1 up: wide enough that every ray from under it meets it.
  quad({3.1f, 0.1f, 0.1f}, {3.1f, 0.1f, 3.9f}, {3.95f, 0.1f, 3.9f}, {3.95f, 0.1f, 0.1f}, 1);
  return sc;
}

}  // namespace

TEST_CASE("Enclosure: under boxes standing on a floor, and nowhere else", "[enclosure]") {
  struct Probe {
    glm::vec3 p, n;
    bool enclosed;
    const char* what;
  };
  const glm::vec3 up(0, 1, 0);
  const std::vector<Probe> probes = {
      {{1.25f, 0, 2}, up, true, "under the closed box"},
      {{1.01f, 0, 1.01f}, up, true, "under the closed box, by its corner"},
      {{2.75f, 0, 2}, up, true, "under the box without a bottom"},
      {{0.99f, 0, 2}, up, false, "beside the closed box"},
      {{1.25f, 0, 0.99f}, up, false, "beside its end"},
      {{1.25f, 0.5f, 2}, up, false, "on the top of the closed box"},
      {{0.01f, 0, 0.01f}, up, false, "in a corner of the room"},
      {{2, 1, 0}, {0, 0, 1}, false, "on a wall of the room"},
      {{1.5f, 0.25f, 2}, {1, 0, 0}, false, "on a side of the closed box"},
      {{0.55f, 0, 3.55f}, up, false, "under a table top (a plane, open at its sides)"},
      {{3.5f, 0, 2}, up, false, "under a wide double-sided plank (it bounds no solid)"},
  };
  for (const auto& [s, t, name] :
       {std::tuple{1.0f, glm::vec3(0.0f), "as built"}, std::tuple{1e-4f, glm::vec3(0.0f), "x 1e-4"},
        std::tuple{1e4f, glm::vec3(0.0f), "x 1e4"},
        std::tuple{1.0f, glm::vec3(5e4f, -3e4f, 2e4f), "moved 1e4 sizes"}}) {
    const Scene sc = make_scene(s, t);
    const hrad::EmbreeVisibility vis(sc.faces);
    const hrad::Enclosure enclosure(vis, sc.faces, sc.materials);
    for (const Probe& pr : probes) {
      INFO(name << ": " << pr.what << " (ray offset " << vis.ray_offset() / s << " of the unit)");
      // The corner probe lies 0.01 from two walls; moved 1e4 sizes away, float positions resolve
      // the scene only to the ray offset (VisibilityOptions: 1% of its size there), within which
      // surfaces count as touching. There it is reported, not asserted.
      if (std::string(pr.what).find("corner") != std::string::npos && 0.01f * s < vis.ray_offset()) {
        WARN(name << ": " << pr.what << ": enclosed " << enclosure.enclosed(pr.p * s + t, pr.n)
                  << " (within the ray offset of the walls: either answer is right)");
        continue;
      }
      CHECK(enclosure.enclosed(pr.p * s + t, pr.n) == pr.enclosed);
    }
  }
}

TEST_CASE("Enclosure: leaf_enclosure measures what a box's edge leaves open", "[enclosure]") {
  const Scene sc = make_scene(1.0f, glm::vec3(0.0f));
  const hrad::EmbreeVisibility vis(sc.faces);
  hrad::PatchForest<> forest(sc.faces, sc.materials);
  // The room's floor, cut to 1 m squares: the square [1, 2] × [1, 2] is half under the closed box.
  hrad::RootIndex floor_root;
  for (std::uint32_t r = 0; r < forest.roots().size(); ++r)
    if (forest.roots()[r].normal.y > 0.5f && forest.node(r).centre.y < 0.01f)
      floor_root = hrad::RootIndex(r);
  const std::uint32_t c = forest.subdivide(forest.root_node(floor_root));
  for (std::uint32_t k = 0; k < 4; ++k) forest.subdivide(c + k);
  const std::vector<hrad::LeafEnclosure> e = hrad::Enclosure(vis, sc.faces, sc.materials).leaf_enclosure(forest);
  const std::uint32_t half = forest.locate(floor_root, {1.5f, 0.0f, 1.5f});
  const std::uint32_t open = forest.locate(floor_root, {0.5f, 0.0f, 0.5f});
  const std::uint32_t covered = forest.locate(floor_root, {1.5f, 0.0f, 2.5f});
  INFO("leaf at (1.5, 1.5): open fraction " << e[half].open_fraction << ", open centre x "
                                            << e[half].open_centre.x);
  CHECK(e[half].mixed);
  CHECK(e[half].open_fraction == 0.5f);  // 8 of the 16 grid points
  CHECK(e[half].open_centre.x > 1.5f);
  // [0, 1]²: all open (its corner (1, 1) touches the box's, so it may be marked mixed).
  CHECK(e[open].open_fraction == 1.0f);
  // [1, 2] × [2, 3]: x in [1, 1.5] is under the box, the rest open: also half.
  CHECK(e[covered].open_fraction == 0.5f);
}

TEST_CASE("Enclosure: leaf_enclosure reports its progress in slices and can be cancelled",
          "[enclosure]") {
  const Scene sc = make_scene(1.0f, glm::vec3(0.0f));
  const hrad::EmbreeVisibility vis(sc.faces);
  hrad::PatchForest<> forest(sc.faces, sc.materials);
  // Every root cut twice: 16 leaves a root.
  for (std::uint32_t r = 0; r < forest.roots().size(); ++r) {
    const std::uint32_t c = forest.subdivide(forest.root_node(hrad::RootIndex(r)));
    for (std::uint32_t k = 0; k < 4; ++k) forest.subdivide(c + k);
  }
  const std::size_t leaves = forest.leaf_count();
  REQUIRE(leaves >= 200);
  const hrad::Enclosure enclosure(vis, sc.faces, sc.materials);
  const std::vector<hrad::LeafEnclosure> whole = enclosure.leaf_enclosure(forest);
  // Slices of 32 leaves: ceil(leaves / 32) calls, the share rising to exactly 1, and the same
  // result to the bit as in one go.
  std::vector<double> shares;
  const std::vector<hrad::LeafEnclosure> sliced = enclosure.leaf_enclosure(
      forest, hrad::SerialExecutor{},
      [&](double done) {
        shares.push_back(done);
        return true;
      },
      32);
  CHECK(shares.size() == (leaves + 31) / 32);
  CHECK(std::is_sorted(shares.begin(), shares.end()));
  CHECK(shares.front() == Approx(32.0 / double(leaves)));
  CHECK(shares.back() == 1.0);
  REQUIRE(sliced.size() == whole.size());
  std::size_t differ = 0, enclosed = 0;
  for (std::size_t i = 0; i < whole.size(); ++i) {
    differ += sliced[i].open_fraction != whole[i].open_fraction ||
              sliced[i].mixed != whole[i].mixed || sliced[i].open_centre != whole[i].open_centre;
    enclosed += whole[i].open_fraction < 1.0f;
  }
  CHECK(differ == 0);
  CHECK(enclosed > 0);  // the floor under the box: the comparison sees enclosed leaves
  // Cancelled after the third slice: nothing is returned, and no slice runs after it.
  shares.clear();
  const std::vector<hrad::LeafEnclosure> cancelled = enclosure.leaf_enclosure(
      forest, hrad::SerialExecutor{},
      [&](double done) {
        shares.push_back(done);
        return shares.size() < 3;
      },
      32);
  CHECK(cancelled.empty());
  CHECK(shares.size() == 3);
  // With the default slice (16 384 leaves at least), a scene this small is one slice.
  shares.clear();
  (void)enclosure.leaf_enclosure(forest, hrad::SerialExecutor{}, [&](double done) {
    shares.push_back(done);
    return true;
  });
  CHECK(shares == std::vector<double>{1.0});
}
