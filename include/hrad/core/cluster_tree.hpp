// The cluster hierarchy above the patch hierarchies: a binary tree of bounding boxes over the root
// patches, so that the solver can start from one link (the root cluster to itself) instead of one
// per pair of root patches (Smits, Arvo, Greenberg, "A clustering algorithm for radiosity in
// complex environments", SIGGRAPH 1994; Sillion, "A unified hierarchical algorithm for global
// illumination with scattering volumes and object clusters", IEEE TVCG 1995).
//
// Built top down: a cluster's roots are cut in two at the median of their centres along the
// longest axis of those centres' bounds (ties by root index), until a side holds one root, which
// is then the child itself. So every cluster has two children, each a cluster or a root patch;
// n roots make n − 1 clusters in O(n log² n) (a median per level), and the tree is the same on
// every machine and for any thread count. (A surface-area split would give tighter boxes for
// ray tracing; the solver asks of a cluster only that its bounding sphere be small next to the
// distance it transfers over, which the median keeps balanced.)
//
// What the solver needs of a cluster, kept here: its box and bounding sphere, its members' total
// area A and vector area a = Σ A_i n_i (for the projected-area estimate of projected_area), a cone
// about a/|a| that holds every member's normal (cone_side: when all members face a direction, or
// all face away, the cluster's projected area towards it is w·a or 0, exactly, without visiting
// them: the cone of normals of Shirman and Abi-Ezzi, Eurographics 1993), and the largest
// reflectance among its members (the oracle's ρ).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/bounds.hpp"
#include "hrad/core/check.hpp"
#include "hrad/core/color.hpp"
#include "hrad/core/patch_forest.hpp"

namespace hrad {

/// Node ids of the solver: a patch node's index in the PatchForest, or a cluster's index with
/// this bit set. Patch node indices stay below it (PatchForest checks the arena's size).
inline constexpr std::uint32_t kClusterBit = std::uint32_t(1) << 31;
inline constexpr bool is_cluster_id(std::uint32_t id) { return (id & kClusterBit) != 0; }
inline constexpr std::uint32_t cluster_id(std::uint32_t c) { return c | kClusterBit; }
inline constexpr std::uint32_t cluster_of_id(std::uint32_t id) { return id & ~kClusterBit; }

/// One cluster: two children (node ids: clusters or root patch nodes) and what its members add up
/// to.
struct ClusterNode {
  Bounds bounds;
  glm::vec3 centre{0.0f};  ///< of the box
  float radius = 0.0f;     ///< of the box's bounding sphere about `centre`
  float area = 0.0f;       ///< Σ A of its root patches
  glm::vec3 vector_area{0.0f};  ///< Σ A·n of its root patches
  /// Every root patch's normal n has n·cone_axis ≥ cone_cos (cone_axis = vector_area/|…|); the
  /// cone's half-angle θ has cosine cone_cos and sine cone_sin. cone_cos ≤ 0 when the members'
  /// normals span a half-space or more (a closed cluster, a = 0): no bound then.
  glm::vec3 cone_axis{0.0f};
  float cone_cos = -1.0f;
  float cone_sin = 0.0f;
  float reflectance = 0.0f;     ///< the largest channel of the largest ρ among them
  std::array<std::uint32_t, 2> child{};
  std::uint32_t parent = PatchNode::none;  ///< a cluster index, none for the root cluster
  std::uint32_t first = 0, count = 0;      ///< its root patches: members()[first, first + count)
  std::uint32_t depth = 0;
};

/// The cluster tree over a forest's root patches. Cluster 0 is the root; a cluster's children
/// come after it. A forest of one root patch has no clusters.
class ClusterTree {
 public:
  ClusterTree() = default;

  template <class Traits>
  explicit ClusterTree(const PatchForest<Traits>& forest) {
    const auto n = static_cast<std::uint32_t>(forest.roots().size());
    root_parent_.assign(n, PatchNode::none);
    members_.resize(n);
    std::vector<glm::vec3> centre(n);
    root_bounds_.resize(n);
    for (std::uint32_t r = 0; r < n; ++r) {
      members_[r] = r;
      const PatchNode& p = forest.node(r);
      for (const glm::vec3& c : p.polygon()) root_bounds_[r].extend(c);
      centre[r] = 0.5f * (root_bounds_[r].lo + root_bounds_[r].hi);
    }
    if (n < 2) return;
    clusters_.reserve(n - 1);
    clusters_.emplace_back();
    clusters_[0].first = 0;
    clusters_[0].count = n;
    // Top down, in creation order: each cluster's children are made after it, so a pass from the
    // last cluster to the first visits children before parents (pull).
    for (std::uint32_t c = 0; c < clusters_.size(); ++c) {
      const std::uint32_t first = clusters_[c].first, count = clusters_[c].count;
      Bounds cb;
      for (std::uint32_t k = first; k < first + count; ++k) cb.extend(centre[members_[k]]);
      const glm::vec3 ext = cb.hi - cb.lo;
      const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
      const std::uint32_t half = count / 2;
      auto begin = members_.begin() + first;
      std::nth_element(begin, begin + half, begin + count, [&](std::uint32_t a, std::uint32_t b) {
        return centre[a][axis] != centre[b][axis] ? centre[a][axis] < centre[b][axis] : a < b;
      });
      const std::array<std::uint32_t, 2> part_first = {first, first + half},
                                         part_count = {half, count - half};
      for (int side = 0; side < 2; ++side) {
        if (part_count[side] == 1) {
          const std::uint32_t r = members_[part_first[side]];
          clusters_[c].child[side] = r;  // the root patch's node (roots are the first nodes)
          root_parent_[r] = c;
        } else {
          ClusterNode child;
          child.first = part_first[side];
          child.count = part_count[side];
          child.parent = c;
          child.depth = clusters_[c].depth + 1;
          clusters_[c].child[side] = cluster_id(std::uint32_t(clusters_.size()));
          clusters_.push_back(child);
        }
      }
    }
    refit(forest);
  }

  /// Recomputes every box, area, vector area, normal cone and reflectance from the forest as it
  /// is now, keeping the tree (after roots moved: PatchForest::transform_roots, or materials
  /// changed). The tree may fit the moved roots more loosely than one built anew; every bound
  /// still holds.
  template <class Traits>
  void refit(const PatchForest<Traits>& forest) {
    using Color = typename Traits::Color;
    for (std::uint32_t r = 0; r < root_bounds_.size(); ++r) {
      root_bounds_[r] = Bounds{};
      for (const glm::vec3& c : forest.node(r).polygon()) root_bounds_[r].extend(c);
    }
    // Bottom up: boxes, areas, vector areas, reflectances.
    for (std::uint32_t c = std::uint32_t(clusters_.size()); c-- > 0;) {
      ClusterNode& k = clusters_[c];
      k.bounds = Bounds{};
      k.area = 0.0f;
      k.vector_area = glm::vec3(0.0f);
      k.reflectance = 0.0f;
      k.cone_axis = ClusterNode{}.cone_axis;
      k.cone_cos = ClusterNode{}.cone_cos;
      k.cone_sin = ClusterNode{}.cone_sin;
      for (std::uint32_t id : k.child) {
        if (is_cluster_id(id)) {
          const ClusterNode& s = clusters_[cluster_of_id(id)];
          k.bounds.extend(s.bounds.lo);
          k.bounds.extend(s.bounds.hi);
          k.area += s.area;
          k.vector_area += s.vector_area;
          k.reflectance = std::max(k.reflectance, s.reflectance);
        } else {
          const PatchNode& p = forest.node(id);
          k.bounds.extend(root_bounds_[id].lo);
          k.bounds.extend(root_bounds_[id].hi);
          k.area += p.area;
          k.vector_area += p.area * forest.roots()[id].normal;
          k.reflectance = std::max(
              k.reflectance, float(ColorTraits<Color>::max_channel(forest.roots()[id].reflectance)));
        }
      }
      k.centre = 0.5f * (k.bounds.lo + k.bounds.hi);
      k.radius = 0.5f * k.bounds.diagonal();
      // The normal cone, over the members themselves (not the children's cones, whose union
      // cone would be wider): O(n log n) dot products in all, the tree being balanced.
      const float len = glm::length(k.vector_area);
      if (len > 1e-6f * k.area) {
        k.cone_axis = k.vector_area / len;
        float lo = 1.0f;
        for (std::uint32_t m = k.first; m < k.first + k.count; ++m)
          lo = std::min(lo, glm::dot(k.cone_axis, forest.roots()[members_[m]].normal));
        // Less a few roundings of the dot products, so that the bound holds for the normals'
        // float products in cone_side's callers too.
        k.cone_cos = std::min(1.0f, lo - 4.0f * std::numeric_limits<float>::epsilon());
        k.cone_sin = std::sqrt(std::max(0.0f, 1.0f - k.cone_cos * k.cone_cos));
      }
    }
  }

  std::span<const ClusterNode> clusters() const { return clusters_; }
  const ClusterNode& cluster(std::uint32_t c) const { return clusters_[c]; }
  bool empty() const { return clusters_.empty(); }
  /// The root patches in tree order: cluster c's are members()[first, first + count).
  std::span<const std::uint32_t> members() const { return members_; }
  /// The cluster whose child root patch r is (none when there are no clusters).
  std::uint32_t parent_of_root(std::uint32_t r) const { return root_parent_[r]; }
  /// The bounding box of root patch r.
  const Bounds& root_bounds(std::uint32_t r) const { return root_bounds_[r]; }

  std::size_t memory_bytes() const {
    return clusters_.capacity() * sizeof(ClusterNode) +
           (members_.capacity() + root_parent_.capacity()) * sizeof(std::uint32_t) +
           root_bounds_.capacity() * sizeof(Bounds);
  }

 private:
  std::vector<ClusterNode> clusters_;
  std::vector<std::uint32_t> members_;
  std::vector<std::uint32_t> root_parent_;
  std::vector<Bounds> root_bounds_;
};

/// The estimate of a cluster's projected area towards unit direction w (Σ A_i·max(0, n_i·w) over
/// its members) from its area A and vector area a alone: (A − |a|)/4 + max(0, w·a). Exact for a
/// flat cluster (|a| = A: one oriented patch) and, on average over directions, for a closed one
/// (a = 0: a convex closed surface's mean projected area is A/4, Cauchy's formula); between the
/// two it splits the members into an oriented part and an isotropic remainder.
inline float estimated_projected_area(const ClusterNode& c, const glm::vec3& w) {
  const float a = glm::length(c.vector_area);
  return std::max(0.0f, 0.25f * (c.area - a)) + std::max(0.0f, glm::dot(w, c.vector_area));
}

/// Where a cluster's members face, seen along unit direction w.
enum class ConeSide {
  front,  ///< every member has n·w > 0: its projected area towards w is w·vector_area
  back,   ///< every member has n·w < 0: its projected area towards w is 0
  mixed   ///< some may face w and some not (or the cone bounds nothing)
};

/// From the cluster's normal cone: with φ the angle between w and the cone's axis and θ the
/// cone's half-angle, every normal is within θ of the axis, so every n·w is at least cos(φ + θ)
/// (front when that is positive, φ + θ < π/2) and at most cos(φ − θ) (back when that is negative,
/// φ − θ > π/2). A margin of 1e-5 keeps rounding from deciding.
inline ConeSide cone_side(const ClusterNode& c, const glm::vec3& w) {
  if (!(c.cone_cos > 0.0f)) return ConeSide::mixed;
  const float cw = glm::dot(c.cone_axis, w);
  const float sw = std::sqrt(std::max(0.0f, 1.0f - cw * cw));
  constexpr float margin = 1e-5f;
  if (cw > 0.0f && cw * c.cone_cos - sw * c.cone_sin > margin) return ConeSide::front;
  if (cw < 0.0f && cw * c.cone_cos + sw * c.cone_sin < -margin) return ConeSide::back;
  return ConeSide::mixed;
}

}  // namespace hrad
