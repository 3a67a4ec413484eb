// Tests of the smooth reconstruction (reconstruction/vertex_radiosity.hpp), with both
// interpolations: a linear field is reproduced exactly on a mesh with T-vertices, within a face
// and across faces; the reconstructed surface is continuous for any field (no cracks at
// T-vertices, nor between quads and triangles); a constant field stays constant; and nothing is
// smoothed across a crease or between materials. The cubic interpolation is C¹ across the edges
// of equal leaves, quads or triangles (Gouraud's has kinks there), and shows a smooth
// closed-form field as closely.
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

// Splits node into quadrants `depth` times over.
void split_all(Forest& f, std::uint32_t node, int depth) {
  if (depth == 0) return;
  const std::uint32_t c = f.subdivide(node);
  for (std::uint32_t k = 0; k < 4; ++k) split_all(f, c + k, depth - 1);
}

// Subdivides unevenly: root 0 to depth 2, root 1 to depth 1, one child of root 2 twice more, root
// 3 and the wall left whole, so quadtrees of different depths meet within the floor.
void refine(Forest& f) {
  split_all(f, 0, 2);
  split_all(f, 1, 1);
  const std::uint32_t c = f.subdivide(2);
  split_all(f, c + 1, 2);
}

// The floor [0, 2]² as eight triangles (each unit square cut along a diagonal, the diagonals
// alternating), normal +z, material 0.
std::vector<hrad::InputFace> triangle_floor() {
  std::vector<hrad::InputFace> f;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      const float x = float(i), y = float(j);
      const glm::vec3 a(x, y, 0), b(x + 1, y, 0), c(x + 1, y + 1, 0), d(x, y + 1, 0);
      if ((i + j) % 2 == 0) {
        f.push_back(hrad::make_input_face({a, b, c}, 0));
        f.push_back(hrad::make_input_face({a, c, d}, 0));
      } else {
        f.push_back(hrad::make_input_face({a, b, d}, 0));
        f.push_back(hrad::make_input_face({b, c, d}, 0));
      }
    }
  return f;
}

// Whether p lies on the boundary of leaf n (a triangle or a quad).
bool on_boundary(const hrad::PatchNode& n, const glm::vec3& p) {
  for (std::uint32_t k = 0; k < n.count; ++k) {
    const glm::vec3 a = n.corner[k], ab = n.corner[(k + 1) % n.count] - a;
    const float t = glm::dot(p - a, ab) / glm::dot(ab, ab);
    if (t >= -1e-6f && t <= 1.0f + 1e-6f && glm::length(a + t * ab - p) < 1e-6f) return true;
  }
  return false;
}

double linear(const glm::vec3& p) { return 1.0 + 2.0 * p.x + 3.0 * p.y; }

using Interpolation = hrad::ReconstructionOptions::Interpolation;
const char* name(Interpolation i) { return i == Interpolation::cubic ? "cubic" : "linear"; }
hrad::ReconstructionOptions with(Interpolation i) {
  hrad::ReconstructionOptions o;
  o.interpolation = i;
  return o;
}

}  // namespace

TEST_CASE("Reconstruction reproduces a linear field exactly, T-vertices and boundaries included",
          "[reconstruction]") {
  for (const Interpolation interpolation : {Interpolation::linear, Interpolation::cubic})
  for (const std::uint32_t wall_material : {0u, 1u}) {
    const auto faces = scene(wall_material);
    Forest f(faces, materials);
    refine(f);
    f.for_each_leaf([&](std::uint32_t i) {
      const bool wall = f.node(i).root == 4;
      f.radiosity()[i] = glm::vec3(float(wall ? 100.0 : linear(f.node(i).centre)));
    });
    const hrad::VertexRadiosity<> r(f, faces, with(interpolation));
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
    WARN(name(interpolation) << ": linear field over 4 faces with T-vertices (wall material "
                             << wall_material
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
  for (const Interpolation interpolation : {Interpolation::linear, Interpolation::cubic}) {
  const hrad::VertexRadiosity<> r(f, faces, with(interpolation));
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
  WARN(name(interpolation) << ": linear field from the leaves' gradients: worst relative error "
                           << worst << ", of a leaf's own field " << worst_own);
  CHECK(worst < 1e-5);
  CHECK(worst_own < 1e-5);
  }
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
  // Random B, and random gradients too (the cubic patches take them at the corners).
  for (const Interpolation interpolation : {Interpolation::linear, Interpolation::cubic})
  for (const bool slopes : {false, true}) {
  const auto faces = scene(1);
  Forest f(faces, materials);
  refine(f);
  f.enable_slopes(slopes);
  hrad::Pcg32 rng(11);
  f.for_each_leaf([&](std::uint32_t i) {
    f.radiosity()[i] = glm::vec3(rng.uniform_float());
    if (slopes)
      f.slope()[i] = {glm::vec3(rng.uniform_float() - 0.5f), glm::vec3(rng.uniform_float() - 0.5f)};
  });
  const hrad::VertexRadiosity<> r(f, faces, with(interpolation));
  // Every point on the boundary of a floor leaf, interpolated by each floor leaf whose boundary
  // holds it, gives one value.
  std::vector<std::uint32_t> floor;
  f.for_each_leaf([&](std::uint32_t i) {
    if (f.node(i).root < 4) floor.push_back(i);
  });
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
  WARN(name(interpolation) << (slopes ? ", with gradients" : "") << ": continuity: " << pairs
                           << " pairs of leaves sharing a boundary point; worst jump " << worst);
  CHECK(pairs > 100);
  CHECK(worst < 1e-6);
  }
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
  for (std::uint32_t root = 0; root < 4; ++root) split_all(f, root, root < 2 ? 7 : 6);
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
  // The index, three slices of fits, then three T-vertex walks (two steps and an end each) with
  // a mean sweep between them (ReconstructionOptions::mean_sweeps, 2): 1 is said last, once.
  CHECK(shares.size() == 1 + 3 + 3 * (2 + 1) + 2);
  CHECK(std::is_sorted(shares.begin(), shares.end()));
  CHECK(shares.front() > 0.0);
  CHECK(shares.back() == 1.0);
  CHECK(std::count(shares.begin(), shares.end(), 1.0) == 1);

  // Stopped at the index, in the fits, in the first walk, at the first sweep, in the last walk.
  for (const std::size_t stop_at : {std::size_t(0), std::size_t(2), std::size_t(5), std::size_t(7),
                                    std::size_t(12)}) {
    std::size_t calls = 0;
    const auto stopped = hrad::VertexRadiosity<>::make(f, faces, {}, {}, hrad::SerialExecutor{},
                                                       [&](double) { return calls++ < stop_at; });
    CAPTURE(stop_at);
    CHECK_FALSE(stopped.has_value());
    CHECK(calls == stop_at + 1);  // asked no more after it said to stop
  }
}

namespace {

// The leaves of the floor (roots 0 to 3) of `f` that share a whole edge, with its ends.
struct SharedEdge {
  std::uint32_t a, b;
  glm::vec3 p, q;
};
std::vector<SharedEdge> shared_edges(const Forest& f, std::uint32_t roots) {
  std::vector<std::uint32_t> leaves;
  f.for_each_leaf([&](std::uint32_t i) {
    if (f.node(i).root < roots) leaves.push_back(i);
  });
  std::vector<SharedEdge> out;
  for (std::size_t x = 0; x < leaves.size(); ++x)
    for (std::size_t y = x + 1; y < leaves.size(); ++y) {
      const hrad::PatchNode &m = f.node(leaves[x]), &n = f.node(leaves[y]);
      std::vector<glm::vec3> common;
      for (std::uint32_t k = 0; k < m.count; ++k)
        for (std::uint32_t c = 0; c < n.count; ++c)
          if (m.corner[k] == n.corner[c]) common.push_back(m.corner[k]);
      if (common.size() == 2) out.push_back({leaves[x], leaves[y], common[0], common[1]});
    }
  return out;
}

// The largest jump of the derivative across the edges (a's side against b's, in the floor's
// plane), one-sided from either leaf over 1/1000 of the edge at three points along it, with
// Gouraud's interpolation and the cubic; and the steepest derivative seen.
struct Jumps {
  double linear = 0.0, cubic = 0.0, steepest = 0.0;
};
Jumps derivative_jumps(const Forest& f, const std::vector<hrad::InputFace>& faces,
                       const std::vector<SharedEdge>& edges) {
  Jumps out;
  for (const Interpolation interpolation : {Interpolation::linear, Interpolation::cubic}) {
    const hrad::VertexRadiosity<> r(f, faces, with(interpolation));
    double& jump = interpolation == Interpolation::cubic ? out.cubic : out.linear;
    for (const SharedEdge& e : edges) {
      const glm::vec3 along = e.q - e.p;
      // Across the edge, towards b's centre.
      glm::vec3 across = glm::normalize(glm::cross(glm::vec3(0, 0, 1), along));
      if (glm::dot(across, f.node(e.b).centre - e.p) < 0.0f) across = -across;
      const float h = 1e-3f * glm::length(along);
      for (const float t : {0.2f, 0.5f, 0.8f}) {
        const glm::vec3 p = e.p + t * along;
        const double in_a =
            (double(r.value(e.a, p).x) - double(r.value(e.a, p - h * across).x)) / h;
        const double in_b =
            (double(r.value(e.b, p + h * across).x) - double(r.value(e.b, p).x)) / h;
        jump = std::max(jump, std::abs(in_a - in_b));
        out.steepest = std::max({out.steepest, std::abs(in_a), std::abs(in_b)});
      }
    }
  }
  return out;
}

// A smooth bump, as the light of a lamp over a floor, and its gradient.
double bump(const glm::dvec3& p) {
  const double r2 = (p.x - 0.8) * (p.x - 0.8) + (p.y - 1.1) * (p.y - 1.1);
  return 1.0 / ((1.0 + r2 / 0.5) * (1.0 + r2 / 0.5));
}
glm::dvec3 bump_gradient(const glm::dvec3& p) {
  const double r2 = (p.x - 0.8) * (p.x - 0.8) + (p.y - 1.1) * (p.y - 1.1);
  const double d = -2.0 / std::pow(1.0 + r2 / 0.5, 3) / 0.5;  // d bump / d r2
  return {d * 2.0 * (p.x - 0.8), d * 2.0 * (p.y - 1.1), 0.0};
}

}  // namespace

TEST_CASE("Cubic reconstruction is C1 across the edges of equal leaves: Gouraud's has kinks",
          "[reconstruction][cubic]") {
  // Random B in [0.5, 1.5] and random gradients (or none: the fits' then), so that nothing is
  // clamped at 0; the derivative across each whole edge two floor leaves share, one-sided from
  // either leaf over 1/1000 of the edge. The floor as quads (refined unevenly), and as eight
  // triangles, each cut twice.
  for (const int variant : {0, 1, 2, 3}) {
    const bool triangles = variant >= 2, slopes = variant % 2 == 1;
    const auto faces = triangles ? triangle_floor() : scene(1);
    Forest f(faces, materials);
    if (triangles)
      for (std::uint32_t root = 0; root < 8; ++root) split_all(f, root, 2);
    else
      refine(f);
    f.enable_slopes(slopes);
    hrad::Pcg32 rng(21);
    f.for_each_leaf([&](std::uint32_t i) {
      f.radiosity()[i] = glm::vec3(0.5f + rng.uniform_float());
      if (slopes)
        f.slope()[i] = {glm::vec3(rng.uniform_float() - 0.5f),
                        glm::vec3(rng.uniform_float() - 0.5f)};
    });
    const auto edges = shared_edges(f, triangles ? 8 : 4);
    REQUIRE(edges.size() > 20);
    const Jumps j = derivative_jumps(f, faces, edges);
    const double kink[2] = {j.linear, j.cubic}, steepest = j.steepest;
    WARN((triangles ? "triangles, " : "quads, ")
         << (slopes ? "with" : "without") << " the leaves' gradients, " << edges.size()
                                       << " shared edges: largest jump of the derivative across "
                                       << "them, linear " << kink[0] << ", cubic " << kink[1]
                                       << " (steepest derivative " << steepest << ")");
    CHECK(kink[0] > 0.2 * steepest);
    // What is left is the one-sided differences' own error (the patch's curvature times h, in
    // float): measured 0.4 % and 0.5 % of the steepest on the quads, 0.9 % and 1.4 % on the
    // smaller triangles, whose Bézier triangles before the Clough–Tocher split jumped by 119 %
    // and 133 %, as Gouraud's do.
    CHECK(kink[1] < (triangles ? 0.02 : 0.01) * steepest);
  }
}

TEST_CASE("Cubic reconstruction: triangles meet C1 at T-vertices too", "[reconstruction][cubic]") {
  // The triangle floor, half its triangles cut twice and half once: along the edges where they
  // meet, each small leaf's edge lies on half a larger leaf's, its far end a T-vertex. The larger
  // edge's derivative across it is linear between its ends', and the T-vertex takes the mean of
  // theirs, so the smaller edges' linear cross derivatives are pieces of the same line.
  const auto faces = triangle_floor();
  Forest f(faces, materials);
  for (std::uint32_t root = 0; root < 8; ++root) split_all(f, root, root % 2 == 0 ? 2 : 1);
  f.enable_slopes(true);
  hrad::Pcg32 rng(23);
  f.for_each_leaf([&](std::uint32_t i) {
    f.radiosity()[i] = glm::vec3(0.5f + rng.uniform_float());
    f.slope()[i] = {glm::vec3(rng.uniform_float() - 0.5f), glm::vec3(rng.uniform_float() - 0.5f)};
  });
  // Pairs (larger leaf, smaller leaf, the smaller's edge p–q on the larger's edge).
  std::vector<SharedEdge> halves;
  std::vector<std::uint32_t> leaves;
  f.for_each_leaf([&](std::uint32_t i) { leaves.push_back(i); });
  auto on_segment = [](glm::vec3 a, glm::vec3 b, glm::vec3 x) {
    const glm::vec3 ab = b - a;
    const float t = glm::dot(x - a, ab) / glm::dot(ab, ab);
    return t >= -1e-6f && t <= 1.0f + 1e-6f && glm::length(a + t * ab - x) < 1e-6f;
  };
  for (const std::uint32_t big : leaves)
    for (const std::uint32_t small : leaves) {
      const hrad::PatchNode &b = f.node(big), &s = f.node(small);
      if (!(b.area > 2.0f * s.area)) continue;
      for (std::uint32_t k = 0; k < 3; ++k)
        for (std::uint32_t e = 0; e < 3; ++e) {
          const glm::vec3 p = s.corner[k], q = s.corner[(k + 1) % 3];
          const glm::vec3 a = b.corner[e], c = b.corner[(e + 1) % 3];
          if (on_segment(a, c, p) && on_segment(a, c, q)) halves.push_back({big, small, p, q});
        }
    }
  REQUIRE(halves.size() >= 8);
  const Jumps j = derivative_jumps(f, faces, halves);
  const double kink[2] = {j.linear, j.cubic}, steepest = j.steepest;
  WARN(halves.size() << " halves of larger edges: largest jump of the derivative across them, "
                     << "linear " << kink[0] << ", cubic " << kink[1] << " (steepest "
                     << steepest << ")");
  CHECK(kink[0] > 0.2 * steepest);
  CHECK(kink[1] < 0.02 * steepest);
}

TEST_CASE("Cubic reconstruction: quads and triangles meet without a crack, T-vertices included",
          "[reconstruction][cubic]") {
  // A unit quad and a triangle sharing its edge x = 1, cut to depths 2 and 1: the quad's edge
  // has three T-vertices, the triangle's one.
  std::vector<hrad::InputFace> faces = {
      hrad::make_input_face({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, 0),
      hrad::make_input_face({{1, 0, 0}, {2, 0.5f, 0}, {1, 1, 0}}, 0)};
  Forest f(faces, materials);
  for (std::uint32_t c = f.subdivide(0), k = 0; k < 4; ++k) f.subdivide(c + k);
  f.subdivide(1);
  f.enable_slopes();
  hrad::Pcg32 rng(17);
  f.for_each_leaf([&](std::uint32_t i) {
    f.radiosity()[i] = glm::vec3(0.5f + rng.uniform_float());
    f.slope()[i] = {glm::vec3(rng.uniform_float() - 0.5f), glm::vec3(rng.uniform_float() - 0.5f)};
  });
  const hrad::VertexRadiosity<> r(f, faces, with(Interpolation::cubic));
  std::vector<std::uint32_t> leaves;
  f.for_each_leaf([&](std::uint32_t i) { leaves.push_back(i); });
  double worst = 0.0;
  std::size_t pairs = 0, across_faces = 0;
  for (const std::uint32_t i : leaves) {
    const auto& n = f.node(i);
    for (std::uint32_t k = 0; k < n.count; ++k)
      for (const float t : {0.0f, 0.2f, 0.5f, 0.7f}) {
        const glm::vec3 p = n.corner[k] + t * (n.corner[(k + 1) % n.count] - n.corner[k]);
        for (const std::uint32_t j : leaves) {
          if (j == i || !on_boundary(f.node(j), p)) continue;
          worst = std::max(worst, std::abs(double(r.value(j, p).x) - double(r.value(i, p).x)));
          ++pairs;
          across_faces += f.node(j).root != n.root;
        }
      }
  }
  WARN("quads and triangles: " << pairs << " pairs sharing a boundary point (" << across_faces
                               << " across the two faces); worst jump " << worst);
  CHECK(across_faces >= 10);
  CHECK(worst < 1e-6);
}

TEST_CASE("Reconstruction of a smooth closed-form field: the leaves' means kept, the cubic closest",
          "[reconstruction][cubic]") {
  // A bump like a lamp's light over the floor, on leaves of 1/8 (two faces) and 1/4 (the other
  // two, T-vertices between): each leaf's B the field's mean over it (Gauss-Legendre 4 × 4), its
  // gradient the field's at its centre (as the solver's linear irradiance gives), or none (the
  // corner fits'). Relative RMS error over the floor against the field itself, and of the
  // display's mean over each leaf (the same quadrature) against the leaf's B, with the mean
  // sweeps (ReconstructionOptions::mean_sweeps, 2) and without.
  const auto faces = scene(1);
  Forest f(faces, materials);
  for (std::uint32_t root = 0; root < 4; ++root) split_all(f, root, root < 2 ? 3 : 2);
  const double g[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                       0.8611363115940526};
  const double w[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                       0.3478548451374538};
  // The mean over leaf n of field(p), by the 4 × 4 Gauss-Legendre rule (exact for bicubics).
  auto mean_over = [&](const hrad::PatchNode& n, auto&& field) {
    const glm::dvec3 c0(n.corner[0]), du = glm::dvec3(n.corner[1]) - c0,
                     dv = glm::dvec3(n.corner[3]) - c0;
    double mean = 0.0;
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b)
        mean += 0.25 * w[a] * w[b] * field(c0 + 0.5 * (1 + g[a]) * du + 0.5 * (1 + g[b]) * dv);
    return mean;
  };
  for (const bool slopes : {true, false}) {
    f.enable_slopes(slopes);
    f.for_each_leaf([&](std::uint32_t i) {
      const hrad::PatchNode& n = f.node(i);
      if (n.root == 4) return;
      f.radiosity()[i] = glm::vec3(float(mean_over(n, bump)));
      if (!slopes) return;
      const auto t = hrad::tangent_frame(f.root_of(i).normal);
      const glm::dvec3 grad = bump_gradient(glm::dvec3(n.centre));
      f.slope()[i] = {glm::vec3(float(glm::dot(grad, glm::dvec3(t[0])))),
                      glm::vec3(float(glm::dot(grad, glm::dvec3(t[1]))))};
    });
    double error[2][2] = {}, off_mean[2][2] = {};  // [cubic][sweeps > 0]
    for (const Interpolation interpolation : {Interpolation::linear, Interpolation::cubic})
      for (const int sweeps : {0, 2}) {
        hrad::ReconstructionOptions o = with(interpolation);
        o.mean_sweeps = sweeps;
        const hrad::VertexRadiosity<> r(f, faces, o);
        hrad::Pcg32 rng(29);
        double e2 = 0.0, n2 = 0.0;
        for (int s = 0; s < 4000; ++s) {
          const glm::vec3 p(2.0f * rng.uniform_float(), 2.0f * rng.uniform_float(), 0.0f);
          const std::uint32_t root = p.x < 1.0f ? (p.y < 1.0f ? 0u : 1u) : (p.y < 1.0f ? 2u : 3u);
          const double d = double(r.at(hrad::RootIndex(root), p).x) - bump(glm::dvec3(p));
          e2 += d * d;
          n2 += bump(glm::dvec3(p)) * bump(glm::dvec3(p));
        }
        double m2 = 0.0;
        std::size_t leaves = 0;
        f.for_each_leaf([&](std::uint32_t i) {
          if (f.node(i).root == 4) return;
          const double shown = mean_over(f.node(i), [&](const glm::dvec3& p) {
            return double(r.value(i, glm::vec3(p)).x);
          });
          m2 += std::pow(shown / double(f.radiosity()[i].x) - 1.0, 2);
          ++leaves;
        });
        const bool c = interpolation == Interpolation::cubic;
        error[c][sweeps > 0] = std::sqrt(e2 / n2);
        off_mean[c][sweeps > 0] = std::sqrt(m2 / double(leaves));
      }
    WARN((slopes ? "with" : "without")
         << " the leaves' gradients: relative RMS error, without / with the mean sweeps: linear "
         << error[0][0] << " / " << error[0][1] << ", cubic " << error[1][0] << " / "
         << error[1][1] << "; of the leaves' means: linear " << off_mean[0][0] << " / "
         << off_mean[0][1] << ", cubic " << off_mean[1][0] << " / " << off_mean[1][1]);
    // The corners are off by the curvature (the mean of the leaves' linear fields at a corner,
    // or the fit's), by −k·h²/6 for curvature k on leaves of side h, and the display with them;
    // Gouraud's interpolation bends the other way inside a leaf and hides some of it, the cubic
    // does not. The sweeps take the corners back towards what the leaves' means say (two of
    // them: measured 0.61 % → 0.23 % and 1.15 % → 0.29 % with the gradients, 7.6 % → 1.3 %
    // without).
    for (const int c : {0, 1}) CHECK(off_mean[c][1] < 0.4 * off_mean[c][0]);
    if (slopes) {
      CHECK(error[1][1] < 0.7 * error[1][0]);  // measured 0.60 % against 1.21 %
      CHECK(error[1][1] < 0.75 * error[0][1]);  // against Gouraud's 0.98 %
    } else {
      for (const int c : {0, 1}) CHECK(error[c][1] < 0.25 * error[c][0]);  // 1.7 % against 10 %
    }
  }
}
