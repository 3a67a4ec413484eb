// The patch hierarchy of hierarchical radiosity (Hanrahan, Salzman, Aupperle 1991): one quadtree
// per input face and side. A quad splits into four by its parametric midpoints (into four strips
// when it is more than twice as long as wide), a triangle into four by its edge midpoints. Children are made only when refinement asks for them, four at a
// time, in one arena (a vector of nodes, addressed by index), so no node is allocated on its own.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/check.hpp"
#include "hrad/core/hemisphere.hpp"
#include "hrad/core/color.hpp"
#include "hrad/core/index.hpp"
#include "hrad/core/coplanar_merge.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/material.hpp"
#include "hrad/core/polygon.hpp"
#include "hrad/core/traits.hpp"

namespace hrad {

/// One element of the hierarchy: a planar triangle or convex quad, a piece of its root patch.
struct PatchNode {
  static constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
  std::array<glm::vec3, 4> corner{};  ///< the first `count`, wound about the root's normal
  glm::vec3 centre{0.0f};             ///< the area centroid
  float area = 0.0f;
  /// Identity independent of the order nodes were made in: the root in the high 24 bits, the path
  /// from it (a leading 1, then 2 bits per level) in the low 40. Seeds visibility estimates.
  std::uint64_t key = 0;
  std::uint32_t root = 0;
  std::uint32_t parent = none;
  std::uint32_t first_child = none;  ///< the four children are first_child .. first_child + 3
  std::uint8_t count = 3;
  std::uint8_t depth = 0;

  bool is_leaf() const { return first_child == none; }
  std::span<const glm::vec3> polygon() const { return {corner.data(), count}; }
};

/// A root patch: one side of one input face, or of the union of coplanar faces merged into one
/// (core/coplanar_merge.hpp), with what the radiosity equation needs of it.
template <class Color>
struct RootPatch {
  std::uint32_t face = 0;   ///< index into the faces the forest was built from (a merged root's first)
  bool back = false;        ///< the back side of a double-sided face
  glm::vec3 normal{0.0f};   ///< the side it emits, reflects and receives on
  Color reflectance{};      ///< ρ
  Color emission{};         ///< E = π·L_e
};

/// The forest of quadtrees over a scene's faces, with B and the gathered irradiance per node.
template <class Traits = DefaultTraits>
class PatchForest {
 public:
  using TraitsType = Traits;
  using Color = typename Traits::Color;
  static_assert(ColorType<Color>, "Traits::Color must satisfy hrad::ColorType (core/color.hpp)");

  /// One root per face, two for a face whose material is double-sided (the back one wound the
  /// other way). B starts at E.
  PatchForest(std::span<const InputFace> faces, std::span<const Material> materials)
      : PatchForest(faces, materials, unmerged_faces(faces)) {}

  /// One root per group of `merge` (merge_coplanar_faces over `faces`: the polygon its faces'
  /// union is), two for a double-sided material; every face of a group maps to its group's root.
  PatchForest(std::span<const InputFace> faces, std::span<const Material> materials,
              const FaceMerge& merge) {
    HRAD_CHECK_EQ(merge.group_of_face.size(), faces.size());
    HRAD_CHECK_EQ(merge.groups.size(), merge.first_face.size());
    std::vector<std::uint32_t> root_of_group(merge.groups.size() * 2, PatchNode::none);
    for (std::uint32_t g = 0; g < merge.groups.size(); ++g) {
      const InputFace& face = merge.groups[g];
      HRAD_CHECK_LT(face.material, materials.size());
      HRAD_CHECK_LT(merge.first_face[g], faces.size());
      const Material& m = materials[face.material];
      root_of_group[2 * g] = std::uint32_t(roots_.size());
      add_root(face, merge.first_face[g], m, false);
      if (m.double_sided) {
        root_of_group[2 * g + 1] = std::uint32_t(roots_.size());
        add_root(face, merge.first_face[g], m, true);
      }
    }
    total_area_ = 0.0;
    for (std::uint32_t r = 0; r < roots_.size(); ++r) total_area_ += nodes_[r].area;
    root_index_.assign(faces.size() * 2, PatchNode::none);
    for (std::uint32_t f = 0; f < faces.size(); ++f) {
      const std::uint32_t g = merge.group_of_face[f];
      HRAD_CHECK_LT(g, merge.groups.size());
      root_index_[2 * f] = root_of_group[2 * g];
      root_index_[2 * f + 1] = root_of_group[2 * g + 1];
    }
  }

  /// The root patch of input face `face`, its back side when `back` (or the front when the face
  /// is one-sided). Thread-safe.
  RootIndex root_of_face(FaceIndex face, bool back) const {
    HRAD_CHECK_LT(2 * std::size_t(face.value()), root_index_.size());
    const std::uint32_t r = root_index_[2 * face.value() + (back ? 1 : 0)];
    return RootIndex(r == PatchNode::none ? root_index_[2 * face.value()] : r);
  }

  std::span<const RootPatch<Color>> roots() const { return roots_; }
  std::span<const PatchNode> nodes() const { return nodes_; }
  const PatchNode& node(std::uint32_t i) const { return nodes_[i]; }
  const RootPatch<Color>& root_of(std::uint32_t i) const { return roots_[nodes_[i].root]; }
  const RootPatch<Color>& root(RootIndex r) const { return roots_[r.value()]; }
  /// The node of root patch `root` (roots are the first nodes, in root order).
  static std::uint32_t root_node(RootIndex root) { return root.value(); }
  /// Total area of the roots (both sides of a double-sided face count).
  double total_area() const { return total_area_; }

  /// Radiosity of node i: a leaf's own, an inner node's the area-weighted mean of its children.
  std::span<Color> radiosity() { return b_; }
  std::span<const Color> radiosity() const { return b_; }
  /// Irradiance H gathered by node i's own links in the last gather (not its ancestors').
  std::span<Color> gathered() { return gathered_; }
  std::span<const Color> gathered() const { return gathered_; }
  /// Irradiance arriving at a leaf from all its links and its ancestors' (after push-pull).
  std::span<Color> irradiance() { return irradiance_; }
  std::span<const Color> irradiance() const { return irradiance_; }

  /// How B varies over a leaf: its gradient per unit length along the two axes t0, t1 of
  /// tangent_frame(root normal) (core/hemisphere.hpp), so that B(x) = B + slope[0]·((x − c)·t0) +
  /// slope[1]·((x − c)·t1) about the leaf's area centroid c, whose mean over the leaf is B.
  /// Empty unless a solver gives gradients (the hierarchical solver's linear irradiance,
  /// HierarchicalOptions::linear_irradiance); then one per node, meaningful at the leaves.
  using Slope = std::array<Color, 2>;
  std::span<Slope> slope() { return slope_; }
  std::span<const Slope> slope() const { return slope_; }
  bool has_slopes() const { return !slope_.empty(); }
  /// Gives every node a slope, 0 (or none, when `on` is false).
  void enable_slopes(bool on = true) {
    slope_.assign(on ? nodes_.size() : 0, Slope{});
    if (!on) slope_.shrink_to_fit();
  }
  /// How B curves over a leaf, when a solver gives curvatures (HierarchicalOptions::
  /// quadratic_irradiance): the Hessian {h_uu, h_uv, h_vv} of B along the slopes' axes, so that
  /// B(x) = B + slope·d + ½dᵀHd − ½⟨dᵀHd⟩ with d = x − c in the axes and ⟨·⟩ the mean over the
  /// leaf (second_moments), whose mean over the leaf is still B. Empty otherwise.
  using Curvature = std::array<Color, 3>;
  std::span<Curvature> curvature() { return curvature_; }
  std::span<const Curvature> curvature() const { return curvature_; }
  bool has_curvatures() const { return !curvature_.empty(); }
  /// Gives every node a curvature, 0 (or none, when `on` is false).
  void enable_curvatures(bool on = true) {
    curvature_.assign(on ? nodes_.size() : 0, Curvature{});
    if (!on) curvature_.shrink_to_fit();
  }

  /// The means over node i of d_u², d_u·d_v and d_v², d = x − centre in the axes of
  /// tangent_frame(root normal): exact, the quad taken as its two triangles (for a triangle the
  /// mean of x·xᵀ about any origin is (Σ p_k p_kᵀ + (Σ p_k)(Σ p_k)ᵀ)/12).
  std::array<double, 3> second_moments(std::uint32_t i) const {
    const PatchNode& n = nodes_[i];
    const auto t = tangent_frame(glm::dvec3(roots_[n.root].normal));
    std::array<glm::dvec2, 4> q{};
    for (std::uint32_t k = 0; k < n.count; ++k) {
      const glm::dvec3 d = glm::dvec3(n.corner[k]) - glm::dvec3(n.centre);
      q[k] = {glm::dot(d, t[0]), glm::dot(d, t[1])};
    }
    std::array<double, 3> m{};
    glm::dvec2 first(0.0);
    double area = 0.0;
    auto triangle = [&](const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c) {
      const double w = 0.5 * std::abs((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
      const glm::dvec2 s = a + b + c;
      m[0] += w * (a.x * a.x + b.x * b.x + c.x * c.x + s.x * s.x) / 12.0;
      m[1] += w * (a.x * a.y + b.x * b.y + c.x * c.y + s.x * s.y) / 12.0;
      m[2] += w * (a.y * a.y + b.y * b.y + c.y * c.y + s.y * s.y) / 12.0;
      first += w * s / 3.0;
      area += w;
    };
    triangle(q[0], q[1], q[2]);
    if (n.count == 4) triangle(q[0], q[2], q[3]);
    if (!(area > 0.0)) return {};
    // About the exact centroid (the float centre is within rounding of it).
    const glm::dvec2 c = first / area;
    return {m[0] / area - c.x * c.x, m[1] / area - c.x * c.y, m[2] / area - c.y * c.y};
  }

  /// B at point p (on the plane) of leaf i: its field (linear, or quadratic with curvatures) when
  /// the forest has slopes, else its constant B. Not clamped: a steep field may dip below 0 at a
  /// corner.
  Color linear_radiosity(std::uint32_t i, const glm::vec3& p) const {
    if (slope_.empty()) return b_[i];
    const auto t = tangent_frame(roots_[nodes_[i].root].normal);
    const glm::vec3 d = p - nodes_[i].centre;
    using Accum = typename ColorTraits<Color>::Accum;
    const double du = glm::dot(d, t[0]), dv = glm::dot(d, t[1]);
    Accum b = Accum(b_[i]) + Accum(slope_[i][0]) * du + Accum(slope_[i][1]) * dv;
    if (!curvature_.empty()) {
      const std::array<double, 3> m = second_moments(i);
      const Curvature& h = curvature_[i];
      b += Accum(h[0]) * (0.5 * (du * du - m[0])) + Accum(h[1]) * (du * dv - m[1]) +
           Accum(h[2]) * (0.5 * (dv * dv - m[2]));
    }
    return Color(b);
  }
  /// The gradient of leaf i's field at p, along the slopes' axes: its slope, plus H·d with
  /// curvatures.
  Slope slope_at(std::uint32_t i, const glm::vec3& p) const {
    if (slope_.empty()) return Slope{};
    if (curvature_.empty()) return slope_[i];
    const auto t = tangent_frame(roots_[nodes_[i].root].normal);
    const glm::vec3 d = p - nodes_[i].centre;
    using Accum = typename ColorTraits<Color>::Accum;
    const double du = glm::dot(d, t[0]), dv = glm::dot(d, t[1]);
    const Curvature& h = curvature_[i];
    return {Color(Accum(slope_[i][0]) + Accum(h[0]) * du + Accum(h[1]) * dv),
            Color(Accum(slope_[i][1]) + Accum(h[1]) * du + Accum(h[2]) * dv)};
  }

  /// Sets the emission of root r (a lighting change).
  void set_emission(std::uint32_t r, const Color& e) { roots_[r].emission = e; }
  /// Takes the emission of every root from `materials`, the faces being those the forest was
  /// built from (a lighting change).
  void set_emission(std::span<const InputFace> faces, std::span<const Material> materials) {
    for (std::uint32_t r = 0; r < roots_.size(); ++r) {
      HRAD_CHECK_LT(roots_[r].face, faces.size());
      const InputFace& f = faces[roots_[r].face];
      HRAD_CHECK_LT(f.material, materials.size());
      roots_[r].emission = ColorTraits<Color>::from_rgb(materials[f.material].emission());
    }
  }

  /// Moving roots (dynamic radiosity). After enable_motion(), each root has a transform (the
  /// identity at first) from its rest shape, the shape it was built with, to where it is; nodes
  /// made later are cut from the rest shape and placed by it. Costs 48 bytes a node; off until a
  /// solver moves something.
  void enable_motion() {
    if (!rest_.empty() || nodes_.empty()) return;
    rest_.resize(nodes_.size());
    for (std::size_t i = 0; i < nodes_.size(); ++i) rest_[i] = nodes_[i].corner;
    transform_.assign(roots_.size(), glm::mat4(1.0f));
    rest_normal_.resize(roots_.size());
    for (std::size_t r = 0; r < roots_.size(); ++r) rest_normal_[r] = roots_[r].normal;
  }
  /// Node i's corners unmoved (its corners when nothing was ever moved).
  std::span<const glm::vec3> rest_corners(std::uint32_t i) const {
    return {rest_.empty() ? nodes_[i].corner.data() : rest_[i].data(), nodes_[i].count};
  }
  /// Places roots `roots` (and every node below them) by `m`, an affine map of positive
  /// determinant from their rest shape (the caller checks it: HierarchicalSolver::set_transform).
  /// Areas, centres and normals follow; the total area too. Not thread-safe.
  void transform_roots(std::span<const std::uint32_t> roots, const glm::mat4& m) {
    enable_motion();
    const glm::mat3 normal_map = glm::transpose(glm::inverse(glm::mat3(m)));
    std::vector<std::uint32_t> stack;
    for (const std::uint32_t r : roots) {
      HRAD_CHECK_LT(r, roots_.size());
      transform_[r] = m;
      roots_[r].normal = glm::normalize(normal_map * rest_normal_[r]);
      stack.push_back(r);
      while (!stack.empty()) {
        const std::uint32_t i = stack.back();
        stack.pop_back();
        PatchNode& n = nodes_[i];
        n.corner = place(rest_[i], n.count, m);
        finish(n);
        if (!n.is_leaf())
          for (std::uint32_t k = 0; k < 4; ++k) stack.push_back(n.first_child + k);
      }
    }
    total_area_ = 0.0;
    for (std::uint32_t r = 0; r < roots_.size(); ++r) total_area_ += nodes_[r].area;
  }
  /// Takes the emission and the reflectance of every root from `materials`, the faces being
  /// those the forest was built from (a material change; which faces are double-sided may not
  /// change: the caller checks it).
  void set_materials(std::span<const InputFace> faces, std::span<const Material> materials) {
    for (std::uint32_t r = 0; r < roots_.size(); ++r) {
      HRAD_CHECK_LT(roots_[r].face, faces.size());
      const InputFace& f = faces[roots_[r].face];
      HRAD_CHECK_LT(f.material, materials.size());
      roots_[r].emission = ColorTraits<Color>::from_rgb(materials[f.material].emission());
      roots_[r].reflectance = ColorTraits<Color>::from_rgb(materials[f.material].reflectance);
    }
  }

  /// Makes the four children of leaf i; returns the index of the first. Not thread-safe.
  std::uint32_t subdivide(std::uint32_t i) {
    HRAD_CHECK(nodes_[i].is_leaf());
    HRAD_CHECK_MSG(nodes_[i].depth < max_depth, "a patch subdivided more than " << max_depth
                                                    << " times (is the minimum area 0?)");
    const PatchNode p = nodes_[i];
    // A moved root's children are cut from its rest shape and placed by its transform, so that a
    // node's corners are a function of the rest shape and the current transform alone (moving an
    // object and moving it back restores every node to the bit).
    const bool moving = !rest_.empty();
    const auto kids = split_corners(moving ? rest_[i] : p.corner, p.count);
    const auto first = static_cast<std::uint32_t>(nodes_.size());
    nodes_[i].first_child = first;
    for (std::uint32_t k = 0; k < 4; ++k) {
      PatchNode n;
      n.corner = moving ? place(kids[k], p.count, transform_[p.root]) : kids[k];
      n.count = p.count;
      n.root = p.root;
      n.parent = i;
      n.depth = static_cast<std::uint8_t>(p.depth + 1);
      n.key = (p.key & ~path_mask) | (((p.key & path_mask) << 2) | k);
      finish(n);
      nodes_.push_back(n);
      if (moving) rest_.push_back(kids[k]);
      b_.push_back(b_[i]);
      gathered_.push_back(Color{});
      irradiance_.push_back(irradiance_[i]);
      if (!slope_.empty()) slope_.push_back(slope_[i]);
      if (!curvature_.empty()) curvature_.push_back(curvature_[i]);
    }
    return first;
  }

  /// The leaf of root `root` that contains `p` (a point on the root's plane), by descending through
  /// the children whose polygon contains it (the nearest one when rounding puts it on no child).
  std::uint32_t locate(RootIndex root, const glm::vec3& p) const {
    std::uint32_t i = root_node(root);
    const glm::vec3 n = roots_[root.value()].normal;
    while (!nodes_[i].is_leaf()) {
      std::uint32_t best = nodes_[i].first_child;
      float best_inside = -std::numeric_limits<float>::infinity();
      for (std::uint32_t k = 0; k < 4; ++k) {
        const PatchNode& c = nodes_[nodes_[i].first_child + k];
        // The smallest signed distance of p inside the child's edges (positive: inside).
        float inside = std::numeric_limits<float>::infinity();
        for (std::uint32_t e = 0; e < c.count; ++e) {
          const glm::vec3 a = c.corner[e], b = c.corner[(e + 1) % c.count];
          const glm::vec3 inward = glm::cross(n, b - a);
          const float len = glm::length(inward);
          if (len > 0.0f) inside = std::min(inside, glm::dot(p - a, inward) / len);
        }
        if (inside > best_inside) {
          best_inside = inside;
          best = nodes_[i].first_child + k;
        }
      }
      i = best;
    }
    return i;
  }

  /// B at point p of root patch `root`: the radiosity of the leaf that contains it (constant
  /// elements; reconstruction/ gives smooth ones). Thread-safe.
  Color radiosity_at(RootIndex root, const glm::vec3& p) const { return b_[locate(root, p)]; }
  /// The area-weighted mean B over root patch `root` (its node's B).
  Color mean_radiosity(RootIndex root) const { return b_[root_node(root)]; }

  /// Calls f(i) for every leaf, in depth-first order from the roots (an order that does not
  /// depend on when nodes were made).
  template <class F>
  void for_each_leaf(F&& f) const {
    std::vector<std::uint32_t> stack;
    for (std::uint32_t r = 0; r < roots_.size(); ++r) {
      stack.push_back(root_node(RootIndex(r)));
      while (!stack.empty()) {
        const std::uint32_t i = stack.back();
        stack.pop_back();
        if (nodes_[i].is_leaf()) {
          f(i);
        } else {
          for (std::uint32_t k = 4; k-- > 0;) stack.push_back(nodes_[i].first_child + k);
        }
      }
    }
  }

  std::size_t leaf_count() const {
    std::size_t n = 0;
    for (const PatchNode& x : nodes_) n += x.is_leaf();
    return n;
  }

  /// Energy bookkeeping per channel, in W, from the leaves' B and irradiance H: emitted Σ A·E;
  /// absorbed Σ A·(1-ρ)·H; arriving Σ A·H; and leaving, Σ A·B. Shared by every solver on a forest.
  /// Since B = E + ρH at every leaf, leaving − arriving equals emitted − absorbed by algebra, so it
  /// says nothing of the solution's error; what escapes is counted by rays (embree/escape.hpp).
  struct Energy {
    typename ColorTraits<Color>::Accum emitted{}, absorbed{}, arriving{}, leaving{};
  };
  Energy energy() const {
    using Accum = typename ColorTraits<Color>::Accum;
    Energy e;
    for_each_leaf([&](std::uint32_t i) {
      const PatchNode& n = nodes_[i];
      const RootPatch<Color>& r = roots_[n.root];
      const double a = n.area;
      e.emitted += a * Accum(r.emission);
      e.absorbed += a * (Accum(Color(1.0f)) - Accum(r.reflectance)) * Accum(irradiance_[i]);
      e.arriving += a * Accum(irradiance_[i]);
      e.leaving += a * Accum(b_[i]);
    });
    return e;
  }

  /// Gives back what splitting reserved beyond the nodes there are: the per-node arrays grow by
  /// doubling, so a forest that has just grown may hold nearly twice what it needs (a solver
  /// under a memory limit counts capacity, not size).
  void shrink_to_fit() {
    nodes_.shrink_to_fit();
    b_.shrink_to_fit();
    gathered_.shrink_to_fit();
    irradiance_.shrink_to_fit();
    slope_.shrink_to_fit();
    curvature_.shrink_to_fit();
    rest_.shrink_to_fit();
  }

  /// Bytes held by the forest (nodes and their colours).
  std::size_t memory_bytes() const {
    return nodes_.capacity() * sizeof(PatchNode) + roots_.capacity() * sizeof(RootPatch<Color>) +
           (b_.capacity() + gathered_.capacity() + irradiance_.capacity()) * sizeof(Color) +
           slope_.capacity() * sizeof(Slope) + curvature_.capacity() * sizeof(Curvature) +
           rest_.capacity() * sizeof(rest_[0]) + transform_.capacity() * sizeof(glm::mat4) +
           rest_normal_.capacity() * sizeof(glm::vec3);
  }

  static constexpr int max_depth = 19;  // 2 bits per level in the 40-bit path of a key

 private:
  static constexpr std::uint64_t path_mask = (std::uint64_t(1) << 40) - 1;

  // The corners of the four children of a polygon of `count` corners c (subdivide's rule).
  static std::array<std::array<glm::vec3, 4>, 4> split_corners(const std::array<glm::vec3, 4>& c,
                                                               std::uint32_t count) {
    auto mid = [](const glm::vec3& a, const glm::vec3& b) { return 0.5f * (a + b); };
    std::array<std::array<glm::vec3, 4>, 4> kids{};
    // A quad more than twice as long as it is wide splits into four strips across its length:
    // quadrants of a 1:1e4 sliver are slivers again, and would need 4^k leaves to resolve it
    // 2^k times along its length; strips resolve it 4^k times and are squarer each level.
    const float along_u = glm::length(c[1] - c[0]) + glm::length(c[2] - c[3]),
                along_v = glm::length(c[3] - c[0]) + glm::length(c[2] - c[1]);
    if (count == 4 && (along_u > 2.0f * along_v || along_v > 2.0f * along_u)) {
      auto lerp = [](const glm::vec3& a, const glm::vec3& b, float t) { return a + t * (b - a); };
      const bool u = along_u > along_v;
      // Strip k spans [k/4, (k+1)/4] of the long direction, corners in the parent's order.
      for (std::uint32_t k = 0; k < 4; ++k) {
        const float t0 = float(k) / 4.0f, t1 = float(k + 1) / 4.0f;
        if (u) {
          kids[k] = {lerp(c[0], c[1], t0), lerp(c[0], c[1], t1), lerp(c[3], c[2], t1),
                     lerp(c[3], c[2], t0)};
        } else {
          kids[k] = {lerp(c[0], c[3], t0), lerp(c[1], c[2], t0), lerp(c[1], c[2], t1),
                     lerp(c[0], c[3], t1)};
        }
      }
    } else if (count == 4) {
      const glm::vec3 m01 = mid(c[0], c[1]), m12 = mid(c[1], c[2]), m23 = mid(c[2], c[3]),
                      m30 = mid(c[3], c[0]), mc = 0.25f * (c[0] + c[1] + c[2] + c[3]);
      kids = {{{c[0], m01, mc, m30},
               {m01, c[1], m12, mc},
               {mc, m12, c[2], m23},
               {m30, mc, m23, c[3]}}};
    } else {
      const glm::vec3 m01 = mid(c[0], c[1]), m12 = mid(c[1], c[2]), m20 = mid(c[2], c[0]);
      kids = {{{c[0], m01, m20, {}},
               {m01, c[1], m12, {}},
               {m20, m12, c[2], {}},
               {m12, m20, m01, {}}}};
    }
    return kids;
  }

  static std::array<glm::vec3, 4> place(const std::array<glm::vec3, 4>& rest, std::uint32_t count,
                                        const glm::mat4& m) {
    std::array<glm::vec3, 4> out{};
    for (std::uint32_t k = 0; k < count; ++k) out[k] = glm::vec3(m * glm::vec4(rest[k], 1.0f));
    return out;
  }

  static void finish(PatchNode& n) {
    const std::span<const glm::vec3> poly = n.polygon();
    // Area centroid: of the triangle, or of the quad's two triangles weighted by their areas.
    if (n.count == 3) {
      n.centre = (poly[0] + poly[1] + poly[2]) / 3.0f;
      n.area = float(polygon_area(poly));
    } else {
      const glm::vec3 t0[3] = {poly[0], poly[1], poly[2]}, t1[3] = {poly[0], poly[2], poly[3]};
      const double a0 = polygon_area(std::span<const glm::vec3>(t0, 3)),
                   a1 = polygon_area(std::span<const glm::vec3>(t1, 3));
      const glm::dvec3 c0 = (glm::dvec3(t0[0]) + glm::dvec3(t0[1]) + glm::dvec3(t0[2])) / 3.0,
                       c1 = (glm::dvec3(t1[0]) + glm::dvec3(t1[1]) + glm::dvec3(t1[2])) / 3.0;
      n.area = float(a0 + a1);
      n.centre = glm::vec3((a0 * c0 + a1 * c1) / (a0 + a1));
    }
  }

  void add_root(const InputFace& face, std::uint32_t index, const Material& m, bool back) {
    HRAD_CHECK_MSG(roots_.size() < (std::size_t(1) << 24), "more than 2^24 root patches");
    RootPatch<Color> r;
    r.face = index;
    r.back = back;
    r.normal = back ? -face.normal : face.normal;
    r.reflectance = ColorTraits<Color>::from_rgb(m.reflectance);
    r.emission = ColorTraits<Color>::from_rgb(m.emission());
    PatchNode n;
    n.count = static_cast<std::uint8_t>(face.vertex_count);
    for (std::uint32_t k = 0; k < face.vertex_count; ++k)
      n.corner[k] = face.vertex[back ? face.vertex_count - 1 - k : k];
    n.root = static_cast<std::uint32_t>(roots_.size());
    n.key = (std::uint64_t(n.root) << 40) | 1u;
    finish(n);
    roots_.push_back(r);
    nodes_.push_back(n);
    b_.push_back(r.emission);
    gathered_.push_back(Color{});
    irradiance_.push_back(Color{});
    if (!slope_.empty()) slope_.push_back(Slope{});
    if (!curvature_.empty()) curvature_.push_back(Curvature{});
  }

  std::vector<RootPatch<Color>> roots_;
  std::vector<PatchNode> nodes_;
  std::vector<Color> b_, gathered_, irradiance_;
  std::vector<Slope> slope_;
  std::vector<Curvature> curvature_;
  double total_area_ = 0.0;
  std::vector<std::uint32_t> root_index_;  ///< per face and side: its root patch
  std::vector<std::array<glm::vec3, 4>> rest_;  ///< per node, its corners unmoved (enable_motion)
  std::vector<glm::mat4> transform_;            ///< per root, rest shape → where it is
  std::vector<glm::vec3> rest_normal_;          ///< per root, its normal unmoved
};

}  // namespace hrad
