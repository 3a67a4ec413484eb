// Tests of the smooth reconstruction (reconstruction/vertex_radiosity.hpp): a linear field is
// reproduced exactly on a mesh with T-vertices, within a face and across faces; the reconstructed
// surface is continuous for any field (no cracks at T-vertices); a constant field stays constant;
// and nothing is smoothed across a crease or between materials.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/hemisphere.hpp"
#include "hrad/core/random.hpp"
#include "hrad/core/patch_forest.hpp"
#include "hrad/reconstruction/vertex_radiosity.hpp"

namespace {

using Forest = hrad::PatchForest<>;

// A 2 x 2 floor of unit quads at z = 0 (normal +z, material 0) and a wall at x = 2 (normal -x,
// material `wall_material`) sharing the floor's edge x = 2.
std::vector<hrad::InputFace> scene(std::uint32_t wall_material) {
  std::vector<hrad::InputFace> f;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      const float x = float(i), y = float(j);
      f.push_back(hrad::make_input_face({{x, y, 0}, {x + 1, y, 0}, {x + 1, y + 1, 0}, {x, y + 1, 0}}, 0));
    }
  f.push_back(hrad::make_input_face({{2, 0, 0}, {2, 2, 0}, {2, 2, 1}, {2, 0, 1}}, wall_material));
  return f;
}

const std::vector<hrad::Material> materials = {{"a", glm::vec3(0.5f), glm::vec3(0.0f), false},
                                               {"b", glm::vec3(0.5f), glm::vec3(0.0f), false}};

// Subdivides unevenly: root 0 to depth 2, root 1 to depth 1, one child of root 2 twice more, root
// 3 and the wall left whole, so quadtrees of different depths meet within the floor.
void refine(Forest& f) {
  auto split_all = [&](std::uint32_t node, int depth, auto&& self) -> void {
    if (depth == 0) return;
    const std::uint32_t c = f.subdivide(node);
    for (std::uint32_t k = 0; k < 4; ++k) self(c + k, depth - 1, self);
  };
  split_all(0, 2, split_all);
  split_all(1, 1, split_all);
  const std::uint32_t c = f.subdivide(2);
  split_all(c + 1, 2, split_all);
}

double linear(const glm::vec3& p) { return 1.0 + 2.0 * p.x + 3.0 * p.y; }

}  // namespace

TEST_CASE("Reconstruction reproduces a linear field exactly, T-vertices and boundaries included",
          "[reconstruction]") {
  for (const std::uint32_t wall_material : {0u, 1u}) {
    const auto faces = scene(wall_material);
    Forest f(faces, materials);
    refine(f);
    f.for_each_leaf([&](std::uint32_t i) {
      const bool wall = f.node(i).root == 4;
      f.radiosity()[i] = glm::vec3(float(wall ? 100.0 : linear(f.node(i).centre)));
    });
    const hrad::VertexRadiosity<> r(f, faces);
    hrad::Pcg32 rng(7);
    double worst = 0.0;
    for (std::uint32_t root = 0; root < 4; ++root) {
      const auto& n = f.node(root);
      for (int s = 0; s < 500; ++s) {
        const float u = rng.uniform_float(), v = rng.uniform_float();
        const glm::vec3 p = n.corner[0] + u * (n.corner[1] - n.corner[0]) + v * (n.corner[3] - n.corner[0]);
        worst = std::max(worst, std::abs(double(r.at(hrad::RootIndex(root), p).x) - linear(p)) / linear(p));
      }
    }
    WARN("linear field over 4 faces with T-vertices (wall material " << wall_material
                                                                      << "): worst relative error "
                                                                      << worst);
    CHECK(worst < 1e-5);  // the wall (B = 100, across a 90-degree crease) never bleeds in
  }
}

TEST_CASE("Reconstruction from the leaves' own gradients reproduces a linear field exactly",
          "[reconstruction]") {
  // A solver that gives each leaf its gradient (PatchForest::slope) is shown by the mean of the
  // leaves' own linear fields at each corner: exact for a linear field, with T-vertices, at the
  // face's boundary (nothing extrapolated), and so is each leaf's own field (linear_radiosity).
  const auto faces = scene(1);
  Forest f(faces, materials);
  refine(f);
  f.enable_slopes();
  const glm::vec3 g(2.0f, 3.0f, 0.0f);  // the gradient of linear()
  f.for_each_leaf([&](std::uint32_t i) {
    const bool wall = f.node(i).root == 4;
    const auto t = hrad::tangent_frame(f.root_of(i).normal);
    f.radiosity()[i] = glm::vec3(float(wall ? 100.0 : linear(f.node(i).centre)));
    f.slope()[i] = wall ? Forest::Slope{}
                        : Forest::Slope{glm::vec3(glm::dot(g, t[0])), glm::vec3(glm::dot(g, t[1]))};
  });
  const hrad::VertexRadiosity<> r(f, faces);
  hrad::Pcg32 rng(11);
  double worst = 0.0, worst_own = 0.0;
  for (std::uint32_t root = 0; root < 4; ++root) {
    const auto& n = f.node(root);
    for (int s = 0; s < 500; ++s) {
      const float u = rng.uniform_float(), v = rng.uniform_float();
      const glm::vec3 p =
          n.corner[0] + u * (n.corner[1] - n.corner[0]) + v * (n.corner[3] - n.corner[0]);
      worst = std::max(worst, std::abs(double(r.at(hrad::RootIndex(root), p).x) - linear(p)) /
                                  linear(p));
      const std::uint32_t leaf = f.locate(hrad::RootIndex(root), p);
      worst_own = std::max(worst_own,
                           std::abs(double(f.linear_radiosity(leaf, p).x) - linear(p)) / linear(p));
    }
  }
  WARN("linear field from the leaves' gradients: worst relative error " << worst
                                                                         << ", of a leaf's own field "
                                                                         << worst_own);
  CHECK(worst < 1e-5);
  CHECK(worst_own < 1e-5);
  // Without the gradients the same leaves show their constant values: off by up to half a leaf's
  // change (the largest leaf, 1 x 1, changes by 5 across).
  f.enable_slopes(false);
  double worst_constant = 0.0;
  f.for_each_leaf([&](std::uint32_t i) {
    if (f.node(i).root == 4) return;
    const glm::vec3 p = f.node(i).corner[0];
    worst_constant = std::max(
        worst_constant, std::abs(double(f.linear_radiosity(i, p).x) - linear(p)) / linear(p));
  });
  CHECK(worst_constant > 0.3);
}

TEST_CASE("Reconstruction is continuous across T-vertices for any field", "[reconstruction]") {
  const auto faces = scene(1);
  Forest f(faces, materials);
  refine(f);
  hrad::Pcg32 rng(11);
  f.for_each_leaf([&](std::uint32_t i) { f.radiosity()[i] = glm::vec3(rng.uniform_float()); });
  const hrad::VertexRadiosity<> r(f, faces);
  // Every point on the boundary of a floor leaf, interpolated by each floor leaf whose boundary
  // holds it, gives one value.
  std::vector<std::uint32_t> floor;
  f.for_each_leaf([&](std::uint32_t i) {
    if (f.node(i).root < 4) floor.push_back(i);
  });
  auto on_boundary = [&](const hrad::PatchNode& n, const glm::vec3& p) {
    for (std::uint32_t k = 0; k < 4; ++k) {
      const glm::vec3 a = n.corner[k], b = n.corner[(k + 1) % 4];
      const glm::vec3 ab = b - a;
      const float t = glm::dot(p - a, ab) / glm::dot(ab, ab);
      if (t >= -1e-6f && t <= 1.0f + 1e-6f && glm::length(a + t * ab - p) < 1e-6f) return true;
    }
    return false;
  };
  double worst = 0.0;
  std::size_t pairs = 0;
  for (const std::uint32_t i : floor) {
    const auto& n = f.node(i);
    for (std::uint32_t k = 0; k < 4; ++k)
      for (const float t : {0.0f, 0.25f, 0.5f, 0.75f}) {
        const glm::vec3 p = n.corner[k] + t * (n.corner[(k + 1) % 4] - n.corner[k]);
        const double here = r.value(i, p).x;
        for (const std::uint32_t j : floor) {
          if (j == i || !on_boundary(f.node(j), p)) continue;
          worst = std::max(worst, std::abs(double(r.value(j, p).x) - here));
          ++pairs;
        }
      }
  }
  WARN("continuity: " << pairs << " pairs of leaves sharing a boundary point; worst jump " << worst);
  CHECK(pairs > 100);
  CHECK(worst < 1e-6);
}

TEST_CASE("Reconstruction keeps a constant field constant", "[reconstruction]") {
  const auto faces = scene(0);
  Forest f(faces, materials);
  refine(f);
  f.for_each_leaf([&](std::uint32_t i) { f.radiosity()[i] = glm::vec3(0.7f, 0.2f, 0.1f); });
  const hrad::VertexRadiosity<> r(f, faces);
  double worst = 0.0;
  f.for_each_leaf([&](std::uint32_t i) {
    for (std::uint32_t k = 0; k < f.node(i).count; ++k)
      worst = std::max(worst, double(glm::length(r.corner(i, k) - glm::vec3(0.7f, 0.2f, 0.1f))));
    worst = std::max(worst, double(glm::length(r.value(i, f.node(i).centre) -
                                               glm::vec3(0.7f, 0.2f, 0.1f))));
  });
  CHECK(worst < 1e-6);
}

TEST_CASE("Reconstruction with enclosure: inside and outside apart, open parts at their own B",
          "[reconstruction][enclosure]") {
  // The linear field on the floor, as if a solid stood on the part x > 1.5 of the floor: the
  // leaves there are inside (B = 0), and the leaves that the line x = 1.5 crosses carry the open
  // part's light spread over the whole leaf, B = a·field(open centroid) for open fraction a.
  const auto faces = scene(1);
  Forest f(faces, materials);
  refine(f);
  std::vector<hrad::LeafEnclosure> enc(f.nodes().size());
  std::size_t crossed = 0;
  f.for_each_leaf([&](std::uint32_t i) {
    const hrad::PatchNode& n = f.node(i);
    if (n.root == 4) {
      f.radiosity()[i] = glm::vec3(100.0f);
      return;
    }
    float x0 = n.corner[0].x, x1 = n.corner[0].x;
    for (const glm::vec3& c : n.polygon()) {
      x0 = std::min(x0, c.x);
      x1 = std::max(x1, c.x);
    }
    hrad::LeafEnclosure& e = enc[i];
    if (x0 >= 1.5f) {
      e.open_fraction = 0.0f;
      f.radiosity()[i] = glm::vec3(0.0f);
    } else if (x1 > 1.5f) {  // an axis-aligned square leaf: the open part is [x0, 1.5] wide
      e.open_fraction = (1.5f - x0) / (x1 - x0);
      e.open_centre = n.centre;
      e.open_centre.x = 0.5f * (x0 + 1.5f);
      e.mixed = true;
      f.radiosity()[i] = glm::vec3(float(e.open_fraction * linear(e.open_centre)));
      ++crossed;
    } else {
      f.radiosity()[i] = glm::vec3(float(linear(n.centre)));
    }
  });
  REQUIRE(crossed > 0);
  const hrad::VertexRadiosity<> with(f, faces, {}, enc);
  const hrad::VertexRadiosity<> without(f, faces);
  // On the open floor away from the crossed leaves (x < 1), the field is exact with the
  // enclosure, and pulled down without it.
  double worst_with = 0.0, worst_without = 0.0, worst_inside = 0.0;
  hrad::Pcg32 rng(3);
  for (int s = 0; s < 2000; ++s) {
    const glm::vec3 p(2.0f * rng.uniform_float(), 2.0f * rng.uniform_float(), 0.0f);
    const std::uint32_t root = p.x < 1.0f ? (p.y < 1.0f ? 0u : 1u) : (p.y < 1.0f ? 2u : 3u);
    const std::uint32_t leaf = f.locate(hrad::RootIndex(root), p);
    if (enc[leaf].open_fraction == 0.0f) {
      worst_inside = std::max(worst_inside, double(with.value(leaf, p).x));
      continue;
    }
    if (p.x >= 1.0f) continue;
    worst_with = std::max(worst_with, std::abs(double(with.value(leaf, p).x) - linear(p)) / linear(p));
    worst_without =
        std::max(worst_without, std::abs(double(without.value(leaf, p).x) - linear(p)) / linear(p));
  }
  WARN(crossed << " crossed leaves; worst relative error on the open floor " << worst_with
               << " (without the enclosure " << worst_without << "); brightest point inside "
               << worst_inside);
  CHECK(worst_with < 1e-5);
  CHECK(worst_without > 0.01);
  CHECK(worst_inside < 1e-6);
}

TEST_CASE("Reconstruction with progress: the same corners, shares rising to 1, a cancel stops it",
          "[reconstruction][progress]") {
  // The floor's four quads, two cut uniformly to depth 7 and two to depth 6 beside them (T-vertices
  // along their shared edges): 40 960 leaves, so the fits come in three slices of 16 384 and the
  // T-vertex walk in three steps, and a random field.
  const auto faces = scene(1);
  Forest f(faces, materials);
  auto split_all = [&](std::uint32_t node, int depth, auto&& self) -> void {
    if (depth == 0) return;
    const std::uint32_t c = f.subdivide(node);
    for (std::uint32_t k = 0; k < 4; ++k) self(c + k, depth - 1, self);
  };
  for (std::uint32_t root = 0; root < 4; ++root) split_all(root, root < 2 ? 7 : 6, split_all);
  hrad::Pcg32 rng(11);
  std::size_t leaves = 0;
  f.for_each_leaf([&](std::uint32_t i) {
    f.radiosity()[i] = glm::vec3(rng.uniform_float(), rng.uniform_float(), rng.uniform_float());
    ++leaves;
  });
  REQUIRE(leaves == 2 * 16384 + 2 * 4096 + 1);  // and the wall

  const hrad::VertexRadiosity<> plain(f, faces);
  std::vector<double> shares;
  const auto made = hrad::VertexRadiosity<>::make(f, faces, {}, {}, hrad::SerialExecutor{},
                                                  [&](double s) {
                                                    shares.push_back(s);
                                                    return true;
                                                  });
  REQUIRE(made.has_value());
  std::size_t differ = 0;
  f.for_each_leaf([&](std::uint32_t i) {
    for (std::uint32_t k = 0; k < f.node(i).count; ++k)
      differ += made->corner(i, k) != plain.corner(i, k);
  });
  CHECK(differ == 0);  // to the bit
  // The index, three slices of fits, two steps of the walk and its end.
  CHECK(shares.size() == 1 + 3 + 2 + 1);
  CHECK(std::is_sorted(shares.begin(), shares.end()));
  CHECK(shares.front() > 0.0);
  CHECK(shares.back() == 1.0);

  for (const std::size_t stop_at : {std::size_t(0), std::size_t(2), std::size_t(5)}) {
    std::size_t calls = 0;
    const auto stopped = hrad::VertexRadiosity<>::make(f, faces, {}, {}, hrad::SerialExecutor{},
                                                       [&](double) { return calls++ < stop_at; });
    CAPTURE(stop_at);
    CHECK_FALSE(stopped.has_value());
    CHECK(calls == stop_at + 1);  // asked no more after it said to stop
  }
}
