// What the tests of hrad/hierarchical share: the scenes of docs/reference/analytic_radiosity.md (a
// box of six quads, two opposed squares), solver types, a user's oracle that makes a uniform mesh,
// and the measurements the tests compare: per-leaf form-factor sums, leaves per surface, and a
// check that a hierarchy is consistent (after a cancelled solve, say).
#pragma once

#include <algorithm>
#include <array>
#include <iterator>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/random.hpp"
#include "hrad/core/region_sampler.hpp"
#include "hrad/core/visibility.hpp"
#include "hrad/embree/escape.hpp"
#include "hrad/embree/solvers.hpp"
#include "hrad/embree/tbb_executor.hpp"
#include "hrad/embree/visibility.hpp"
#include "hrad/hierarchical.hpp"
#include "hrad/openmesh/cornell_box.hpp"
#include "hrad/openmesh/scene_builder.hpp"

namespace hrad_test {

inline constexpr float kPi = std::numbers::pi_v<float>;
/// The emitted radiosity of the closed-form cases.
inline constexpr float kE = 1.0f;

/// A grey, one-sided material of reflectance `rho` emitting the radiosity `e` (L_e = e / π).
inline hrad::Material grey_material(const std::string& name, float rho, float e = 0.0f) {
  return {name, glm::vec3(rho), glm::vec3(e / kPi), false};
}

/// The box [0, s]³ as six quads, normals into the box, one mesh each, in the order floor (y = 0),
/// ceiling (y = s), x = 0, x = s, z = 0, z = s; face f gets materials[face_material[f]].
inline hrad::Scene box_scene(const std::vector<hrad::Material>& materials,
                             const std::array<std::uint32_t, 6>& face_material, float s = 1.0f) {
  hrad::SceneBuilder b("box");
  for (const hrad::Material& m : materials) b.add_material(m);
  using glm::vec3;
  // Each quad counter-clockwise seen from inside the box.
  const std::array<std::array<vec3, 4>, 6> quads = {{
      {{{0, 0, 1}, {1, 0, 1}, {1, 0, 0}, {0, 0, 0}}},  // y = 0, normal +y
      {{{1, 1, 0}, {1, 1, 1}, {0, 1, 1}, {0, 1, 0}}},  // y = 1, normal -y
      {{{0, 1, 0}, {0, 1, 1}, {0, 0, 1}, {0, 0, 0}}},  // x = 0, normal +x
      {{{1, 0, 1}, {1, 1, 1}, {1, 1, 0}, {1, 0, 0}}},  // x = 1, normal -x
      {{{1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 0}}},  // z = 0, normal +z
      {{{0, 1, 1}, {1, 1, 1}, {1, 0, 1}, {0, 0, 1}}},  // z = 1, normal -z
  }};
  const char* names[6] = {"floor", "ceiling", "x0", "x1", "z0", "z1"};
  for (std::size_t f = 0; f < 6; ++f) {
    std::vector<vec3> pos;
    for (const vec3& p : quads[f]) pos.push_back(p * s);
    const std::uint32_t idx[] = {0, 1, 2, 3}, sizes[] = {4}, mats[] = {face_material[f]};
    b.add_mesh({names[f], pos, idx, sizes, mats, {}});
  }
  return std::move(b).build("box");
}

/// Two directly opposed unit squares at distance 1 (docs/reference/analytic_radiosity.md, case 4): face 0 at z = 0
/// facing +z with material `a`, face 1 at z = 1 facing -z with material `b`.
inline hrad::Scene opposed_squares(const hrad::Material& a, const hrad::Material& b) {
  hrad::SceneBuilder sb("squares");
  const std::uint32_t ma = sb.add_material(a), mb = sb.add_material(b);
  const std::vector<glm::vec3> pa = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const std::vector<glm::vec3> pb = {{0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}};
  const std::uint32_t idx[] = {0, 1, 2, 3}, sizes[] = {4};
  sb.add_mesh({"a", pa, idx, sizes, std::span<const std::uint32_t>(&ma, 1), {}});
  sb.add_mesh({"b", pb, idx, sizes, std::span<const std::uint32_t>(&mb, 1), {}});
  return std::move(sb).build("squares");
}

/// A user's oracle (the RefinementOracle contract of hierarchical/oracle.hpp): refines every link
/// until both its sides are no larger than `max_area` (relative to the scene's area). The leaves
/// are then a uniform mesh and every link joins two leaves: classic radiosity's system, for which
/// the closed forms hold on any mesh.
struct UniformOracle {
  double max_area = 1.0;
  double min_area = 0.0;
  static constexpr bool uses_radiosity = false;
  hrad::Refine operator()(const hrad::LinkState& l, const hrad::OracleContext& c) const {
    if (l.receiver_splittable && l.receiver_area > max_area * c.total_area)
      return hrad::Refine::receiver;
    if (l.source_splittable && l.source_area > max_area * c.total_area) return hrad::Refine::source;
    return hrad::Refine::keep;
  }
};
static_assert(hrad::RefinementOracle<UniformOracle>);

/// The solver of the scenes where nothing occludes (closed convex boxes, facing squares); the
/// others use hrad::EmbreeHierarchicalSolver.
template <class Oracle, class Estimator = hrad::PointPolygonEstimator,
          class Traits = hrad::DefaultTraits>
using FreeSolver = hrad::HierarchicalSolver<Traits, Oracle, Estimator, hrad::Unoccluded>;

/// The leaves of a solver's forest, in for_each_leaf order.
template <class Solver>
std::vector<std::uint32_t> leaves_of(const Solver& s) {
  std::vector<std::uint32_t> out;
  out.reserve(s.forest().leaf_count());
  s.forest().for_each_leaf([&](std::uint32_t i) { out.push_back(i); });
  return out;
}

/// The centre of node `id` of a solver: a patch's, or a cluster's (hrad::cluster_id).
template <class Solver>
glm::vec3 node_centre(const Solver& s, std::uint32_t id) {
  return hrad::is_cluster_id(id) ? s.clusters().cluster(hrad::cluster_of_id(id)).centre
                                 : s.forest().node(id).centre;
}

/// For each leaf (for_each_leaf order), the receiver-side total of the factors it gathers with:
/// Σ F·V over the links whose receiver is the leaf or one of its ancestors, and over the links of
/// the clusters above its root, each by the root's cosine to it (G·V·max(0, n·u): the solver's
/// "Cluster links"). Each point of a closed scene sees the whole scene, so this is 1 there up to
/// the error of the estimates.
template <class Solver>
std::vector<double> leaf_factor_sums(const Solver& s) {
  const auto& forest = s.forest();
  const auto& tree = s.clusters();
  std::vector<double> own(forest.nodes().size(), 0.0);
  std::vector<double> from_clusters(forest.roots().size(), 0.0);
  for (const auto& l : s.links()) {
    const double fv = double(l.form_factor) * double(l.visibility);
    if (!hrad::is_cluster_id(l.receiver)) {
      own[l.receiver] += fv;
      continue;
    }
    const hrad::ClusterNode& c = tree.cluster(hrad::cluster_of_id(l.receiver));
    const glm::vec3 u = glm::normalize(node_centre(s, l.source) - c.centre);
    for (std::uint32_t k = c.first; k < c.first + c.count; ++k) {
      const std::uint32_t r = tree.members()[k];
      from_clusters[r] += fv * std::max(0.0, double(glm::dot(forest.roots()[r].normal, u)));
    }
  }
  std::vector<double> sums;
  sums.reserve(forest.leaf_count());
  forest.for_each_leaf([&](std::uint32_t i) {
    double t = from_clusters[forest.node(i).root];
    for (std::uint32_t a = i; a != hrad::PatchNode::none; a = forest.node(a).parent) t += own[a];
    sums.push_back(t);
  });
  return sums;
}

/// Leaves per input face's surface (mesh), indexed like scene.surfaces().
template <class Solver>
std::vector<std::size_t> leaves_per_surface(const Solver& s, const hrad::Scene& scene) {
  std::vector<std::size_t> n(scene.surfaces().size(), 0);
  const auto& forest = s.forest();
  forest.for_each_leaf([&](std::uint32_t i) {
    ++n[scene.faces()[forest.root_of(i).face].surface];
  });
  return n;
}

/// "floor 943, ceiling 568, ..." for a message.
inline std::string describe(const hrad::Scene& scene, const std::vector<std::size_t>& counts) {
  std::ostringstream o;
  for (std::size_t k = 0; k < counts.size(); ++k)
    o << (k ? ", " : "") << scene.surfaces()[k].name << ' ' << counts[k];
  return o.str();
}

/// True when every channel of c is finite and non-negative.
template <class Color>
bool finite_non_negative(const Color& c) {
  const glm::vec3 rgb = hrad::ColorTraits<Color>::to_rgb(c);
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(rgb[k]) || rgb[k] < 0.0f) return false;
  return true;
}

/// Checks that a solver's hierarchy is consistent: links name two existing nodes (patches or
/// clusters) that share no root patch and carry a finite positive factor (at most 1 for a patch
/// receiver; a cluster receiver's G may exceed it) and a visibility in [0, 1] (0: every sample ray
/// was blocked, a link that refinement will drop or push down; a solve cancelled before refinement
/// keeps them);
/// every inner node has four children
/// that name it as their parent and share its root; every B is finite and non-negative.
template <class Solver>
void check_consistent(const Solver& s) {
  const auto& f = s.forest();
  const std::size_t n = f.nodes().size();
  std::size_t bad_links = 0, bad_nodes = 0, bad_b = 0, leaves = 0;
  const auto& tree = s.clusters();
  // The root patches under node id: a cluster's members, a patch's root.
  auto roots_of = [&](std::uint32_t id) {
    std::vector<std::uint32_t> out;
    if (hrad::is_cluster_id(id)) {
      const hrad::ClusterNode& c = tree.cluster(hrad::cluster_of_id(id));
      out.assign(tree.members().begin() + c.first, tree.members().begin() + c.first + c.count);
    } else {
      out.push_back(f.node(id).root);
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  auto exists = [&](std::uint32_t id) {
    return hrad::is_cluster_id(id) ? hrad::cluster_of_id(id) < tree.clusters().size() : id < n;
  };
  for (const auto& l : s.links()) {
    bool ok = exists(l.receiver) && exists(l.source) && std::isfinite(l.form_factor) &&
              l.form_factor > 0.0f &&
              (hrad::is_cluster_id(l.receiver) || l.form_factor <= 1.0f) &&
              l.visibility >= 0.0f && l.visibility <= 1.0f;
    if (ok) {
      const auto a = roots_of(l.receiver), b = roots_of(l.source);
      std::vector<std::uint32_t> common;
      std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(common));
      ok = common.empty();
    }
    bad_links += !ok;
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    const hrad::PatchNode& node = f.node(i);
    bad_b += !finite_non_negative(f.radiosity()[i]);
    if (node.is_leaf()) continue;
    if (std::size_t(node.first_child) + 3 >= n) {
      ++bad_nodes;
      continue;
    }
    for (std::uint32_t k = 0; k < 4; ++k) {
      const hrad::PatchNode& c = f.node(node.first_child + k);
      bad_nodes += c.parent != i || c.root != node.root || c.depth != node.depth + 1;
    }
  }
  f.for_each_leaf([&](std::uint32_t) { ++leaves; });
  CAPTURE(n, s.links().size(), leaves, f.leaf_count());
  CHECK(bad_links == 0);
  CHECK(bad_nodes == 0);
  CHECK(bad_b == 0);
  CHECK(leaves == f.leaf_count());
}

}  // namespace hrad_test
