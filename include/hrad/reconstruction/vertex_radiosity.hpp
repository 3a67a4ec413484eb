// Smooth reconstruction of a radiosity solution (Cohen & Wallace, "Radiosity and Realistic Image
// Synthesis", 1993, ch. 9): a radiosity per leaf corner, then bilinear (Gouraud) interpolation of
// the corner values over each leaf.
//
// Corner values from the leaves' own gradients. When the solver gave each leaf a linear field
// (PatchForest::slope: the hierarchical solver's linear irradiance), the value at corner v is the
// area-weighted mean of what the compatible leaves that have v as a corner say B is at v, each
// its own linear field there. A linear field is reproduced exactly, and nothing is extrapolated:
// a corner on a face's boundary takes its leaves' gradients, which come from the kernel, not from
// centroids on one side of it. On the Cornell box at the default ε the picture's error in 2 × 2
// blocks is 1.9 % this way against 3.5 % with the fit below on the same solution. A corner of a
// leaf that a solid's edge crosses (LeafEnclosure) is fitted as below instead: the leaf's light
// lands on its open part at one value, and its neighbours' B says how it falls off towards the
// solid (a penumbra the leaves' gradients, which leave visibility out, do not see).
//
// Corner values without gradients. The value at corner v of leaf L is a least-squares linear
// fit, weighted by area, of the B of the leaves around v (those with v as a corner, and the leaves
// around their corners: two rings, so that a vertex on a boundary, whose first ring of centroids
// lies on a line, is extrapolated rather than averaged), evaluated at v. It reproduces a linear
// field exactly and is the plain area-weighted average where the neighbourhood is symmetric. Only leaves of the
// same material whose normals lie within `crease_degrees` of L's take part, so light does not
// bleed across a crease or between materials; values are clamped at 0 (a fit can overshoot
// below it at a sharp shadow).
//
// T-vertices. A corner v that lies inside an edge (a, b) of a larger compatible leaf N (quadtrees
// of different depths side by side, within a face or across a shared edge of two faces) takes
// the value N's interpolation gives there, lerp(value_N(a), value_N(b), t), larger edges first,
// so the reconstructed surface has no cracks.
//
// Sampling: value(leaf, p) interpolates over the leaf: barycentric on a triangle, inverse bilinear
// on a quad.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <optional>
#include <span>
#include <unordered_map>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/check.hpp"
#include "hrad/core/color.hpp"
#include "hrad/core/executor.hpp"
#include "hrad/core/hemisphere.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/patch_forest.hpp"
#include "hrad/reconstruction/leaf_enclosure.hpp"
#include "hrad/reconstruction/policy.hpp"

namespace hrad {

struct ReconstructionOptions {
  double crease_degrees = 30.0;  ///< normals further apart than this are not smoothed across
};

template <class Traits = DefaultTraits>
class VertexRadiosity {
 public:
  using Color = typename Traits::Color;
  using Accum = typename ColorTraits<Color>::Accum;

  /// Computes the corner values of every leaf of `forest` from its leaves' B. `faces` are those
  /// the forest was built from (for the materials). `enclosure`, when not empty, has one entry per
  /// node of the forest (Enclosure::leaf_enclosure gives it), and stops leaks at solids standing
  /// on a surface:
  /// - leaves inside a solid (LeafEnclosure::enclosed) are smoothed only among themselves, so
  ///   their darkness does not leak into the lit leaves beside them, nor the light into them;
  /// - a lit leaf that a solid's edge crosses takes part in its neighbours' fits with the B of
  ///   its open part, (B − (1 − a)·E) / a for open fraction a, placed at that part's centroid
  ///   and weighted by its area: its light lands on the open part only (open_part_radiosity);
  ///   the enclosed leaves' fits take their E (no light reaches inside a solid).
  /// `exec` fits the leaves' corners in parallel (each leaf writes only its own corners, so the
  /// values are the same for any executor).
  template <class Exec = SerialExecutor>
  VertexRadiosity(const PatchForest<Traits>& forest, std::span<const InputFace> faces,
                  ReconstructionOptions options = {},
                  std::span<const LeafEnclosure> enclosure = {}, const Exec& exec = {})
      : VertexRadiosity(Unbuilt{}, forest, faces, options, enclosure) {
    build(exec, {});
    enclosure_ = {};  // read only while the corners are computed: the caller's may now go
  }

  /// As the constructor, telling `progress` the share done (in [0, 1]: the corners' index, the
  /// fits in slices of at least 16 384 leaves, the T-vertex walk in sixteenths; at 10⁶ leaves
  /// the whole takes seconds); nothing when progress returned false. The values do not depend
  /// on the slicing.
  template <class Exec = SerialExecutor, class Progress>
  static std::optional<VertexRadiosity> make(const PatchForest<Traits>& forest,
                                             std::span<const InputFace> faces,
                                             ReconstructionOptions options,
                                             std::span<const LeafEnclosure> enclosure,
                                             const Exec& exec, Progress&& progress) {
    std::optional<VertexRadiosity> out(
        VertexRadiosity(Unbuilt{}, forest, faces, options, enclosure));
    if (!out->build(exec, std::function<bool(double)>(std::forward<Progress>(progress))))
      return std::nullopt;
    out->enclosure_ = {};
    return out;
  }

  /// The value at corner k of leaf `node`.
  const Color& corner(std::uint32_t node, std::uint32_t k) const {
    return values_[std::size_t(index_[node]) * 4 + k];
  }

  /// The reconstructed radiosity at point p of leaf `node` (p on the leaf's plane).
  Color value(std::uint32_t node, const glm::vec3& p) const {
    const PatchNode& n = forest_->node(node);
    const std::array<double, 4> w = corner_weights(n.polygon(), p);
    Accum s{};
    for (std::uint32_t k = 0; k < n.count; ++k) s += w[k] * Accum(corner(node, k));
    return Color(glm::max(s, Accum(0.0)));
  }

  /// The reconstructed radiosity at point p of root `root` (its leaf found by locate).
  Color at(RootIndex root, const glm::vec3& p) const {
    return value(forest_->locate(root, p), p);
  }

 private:
  // The members, without the corners yet (build makes them).
  struct Unbuilt {};
  VertexRadiosity(Unbuilt, const PatchForest<Traits>& forest, std::span<const InputFace> faces,
                  ReconstructionOptions options, std::span<const LeafEnclosure> enclosure)
      : forest_(&forest), faces_(faces), options_(options), enclosure_(enclosure) {
    HRAD_CHECK_MSG(enclosure.empty() || enclosure.size() == forest.nodes().size(),
                   "VertexRadiosity: " << enclosure.size() << " enclosure entries for "
                                       << forest.nodes().size() << " nodes");
  }

  struct Key {
    std::uint32_t x, y, z;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = k.x * 0x9e3779b97f4a7c15ull;
      h ^= (k.y + 0x7f4a7c15ull) * 0xbf58476d1ce4e5b9ull;
      h ^= (k.z + 0x1ce4e5b9ull) * 0x94d049bb133111ebull;
      return std::size_t(h ^ (h >> 31));
    }
  };
  // Corner positions of leaves meet bit for bit: subdivision takes midpoints as 0.5f · (a + b),
  // the same for either order of a and b, and faces that share an edge share its vertices.
  static Key key(const glm::vec3& p) {
    auto bits = [](float f) { return std::bit_cast<std::uint32_t>(f == 0.0f ? 0.0f : f); };
    return {bits(p.x), bits(p.y), bits(p.z)};
  }

  bool compatible(std::uint32_t a, std::uint32_t b) const {
    if (!enclosure_.empty() && enclosure_[a].enclosed() != enclosure_[b].enclosed()) return false;
    const auto& ra = forest_->root_of(a);
    const auto& rb = forest_->root_of(b);
    if (faces_[ra.face].material != faces_[rb.face].material) return false;
    return double(glm::dot(ra.normal, rb.normal)) >= cos_crease_;
  }

  // Computes the corners; false when `progress` (if any) returned false.
  template <class Exec>
  bool build(const Exec& exec, const std::function<bool(double)>& progress) {
    auto go_on = [&](double done) { return !progress || progress(done); };
    cos_crease_ = std::cos(options_.crease_degrees * std::numbers::pi / 180.0);
    const auto& f = *forest_;
    index_.assign(f.nodes().size(), PatchNode::none);
    f.for_each_leaf([&](std::uint32_t i) {
      index_[i] = static_cast<std::uint32_t>(leaves_.size());
      leaves_.push_back(i);
    });
    // Which leaves have each position as a corner.
    std::unordered_map<Key, std::vector<std::uint32_t>, KeyHash> star;
    for (const std::uint32_t i : leaves_) {
      const PatchNode& n = f.node(i);
      for (std::uint32_t k = 0; k < n.count; ++k) star[key(n.corner[k])].push_back(i);
    }
    // Each leaf corner's entry, looked up once: the rings below visit every corner of every leaf
    // around a corner, about 25 lookups a corner (10⁸ at 10⁶ leaves) if each were hashed again.
    std::vector<const std::vector<std::uint32_t>*> corner_star(leaves_.size() * 4, nullptr);
    for (std::size_t x = 0; x < leaves_.size(); ++x) {
      const PatchNode& n = f.node(leaves_[x]);
      for (std::uint32_t k = 0; k < n.count; ++k)
        corner_star[x * 4 + k] = &star.find(key(n.corner[k]))->second;
    }
    if (!go_on(0.1)) return false;
    values_.assign(leaves_.size() * 4, Color{});
    // The fits, in slices: each leaf writes only its own corners.
    const std::size_t slice = std::max<std::size_t>(16384, (leaves_.size() + 63) / 64);
    for (std::size_t begin = 0; begin < leaves_.size(); begin += slice) {
      const std::size_t end = std::min(leaves_.size(), begin + slice);
      exec.for_each(end - begin,
                    [&](std::size_t offset) { fit_corners(begin + offset, corner_star); });
      if (!go_on((1.0 + 7.0 * double(end) / double(leaves_.size())) / 10.0)) return false;
    }
    return fix_t_vertices(star, [&](double done) { return go_on((8.0 + 2.0 * done) / 10.0); });
  }

  // The corner values of leaf leaves_[x]: each the mean of the leaves' own fields around the
  // corner (average), or a fit over the compatible leaves of two rings around it (fit).
  void fit_corners(std::size_t x,
                   const std::vector<const std::vector<std::uint32_t>*>& corner_star) {
    const auto& f = *forest_;
    const std::uint32_t i = leaves_[x];
    const PatchNode& n = f.node(i);
    std::vector<std::uint32_t> ring;
    for (std::uint32_t k = 0; k < n.count; ++k) {
      // The compatible leaves with this corner, then those around their corners.
      ring.clear();
      for (const std::uint32_t j : *corner_star[std::size_t(index_[i]) * 4 + k])
        if (compatible(i, j)) ring.push_back(j);
      const std::size_t first = ring.size();
      bool by_solid = false;
      if (!enclosure_.empty())
        for (std::size_t r = 0; r < first; ++r)
          by_solid = by_solid || enclosure_[ring[r]].open_fraction < 1.0f;
      if (f.has_slopes() && !by_solid) {
        values_[x * 4 + k] = average(n.corner[k], ring);
        continue;
      }
      for (std::size_t r = 0; r < first; ++r) {
        const PatchNode& m = f.node(ring[r]);
        for (std::uint32_t c = 0; c < m.count; ++c)
          for (const std::uint32_t j : *corner_star[std::size_t(index_[ring[r]]) * 4 + c])
            if (compatible(i, j)) ring.push_back(j);
      }
      std::sort(ring.begin(), ring.end());
      ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
      values_[x * 4 + k] = fit(i, n.corner[k], ring);
    }
  }

  // With the leaves' own gradients (PatchForest::slope): the area-weighted mean of what the
  // leaves around corner v say B is at v, each its own linear field there. Nothing is
  // extrapolated from centroids, so a corner on a face's boundary is what its leaves give it.
  // (A ring with a leaf that a solid's edge crosses is fitted instead: fit_corners.)
  Color average(const glm::vec3& v, std::span<const std::uint32_t> ring) const {
    const auto& f = *forest_;
    Accum sum{};
    double weight = 0.0;
    for (const std::uint32_t j : ring) {
      const double w = f.node(j).area;
      sum += w * Accum(f.linear_radiosity(j, v));
      weight += w;
    }
    HRAD_CHECK(weight > 0.0);
    return Color(glm::max(sum / weight, Accum(0.0)));
  }

  // The area-weighted least-squares plane B = a + g·(x − v) through the leaves' centroids, in
  // the tangent plane of leaf i, evaluated at v (a); the weighted mean when the centroids do not
  // span the plane.
  Color fit(std::uint32_t i, const glm::vec3& v, const std::vector<std::uint32_t>& ring) const {
    const auto& f = *forest_;
    const glm::dvec3 normal(f.root_of(i).normal);
    const auto [t0, t1] = tangent_frame(normal);
    // Normal equations of [1 x y] with weights w.
    double m[3][3] = {};
    Accum r[3] = {};
    for (const std::uint32_t j : ring) {
      const PatchNode& n = f.node(j);
      glm::vec3 centre = n.centre;
      double w = n.area;
      Accum b(f.radiosity()[j]);
      if (!enclosure_.empty() && enclosure_[j].enclosed()) {
        b = Accum(f.root_of(j).emission);  // inside a solid no light arrives
      } else if (!enclosure_.empty() && enclosure_[j].open_fraction < 1.0f) {
        // Only the open part of the leaf is lit (LeafEnclosure).
        b = open_part_radiosity(f, j, enclosure_[j]);
        centre = enclosure_[j].open_centre;
        w *= enclosure_[j].open_fraction;
      }
      const glm::dvec3 d = glm::dvec3(centre) - glm::dvec3(v);
      const double row[3] = {1.0, glm::dot(d, t0), glm::dot(d, t1)};
      for (int a = 0; a < 3; ++a) {
        for (int c = 0; c < 3; ++c) m[a][c] += w * row[a] * row[c];
        r[a] += w * row[a] * b;
      }
    }
    HRAD_CHECK(m[0][0] > 0.0);
    const Accum mean = r[0] / m[0][0];
    // Solve by Cramer's rule; fall back to the mean when the system is near singular.
    auto det3 = [](const double a[3][3]) {
      return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
             a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
             a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    };
    const double det = det3(m);
    const double scale = m[0][0] * m[1][1] * m[2][2];
    if (!(std::abs(det) > 1e-9 * std::abs(scale)) || !(scale > 0.0))
      return Color(glm::max(mean, Accum(0.0)));
    // a = det(M with column 0 replaced by r) / det, per channel.
    Accum a{};
    for (int ch = 0; ch < Accum::length(); ++ch) {
      double mc[3][3];
      for (int p = 0; p < 3; ++p) {
        mc[p][0] = r[p][ch];
        mc[p][1] = m[p][1];
        mc[p][2] = m[p][2];
      }
      a[ch] = det3(mc) / det;
    }
    return Color(glm::max(a, Accum(0.0)));
  }

  // A corner of a leaf that lies inside an edge of a larger compatible leaf takes that leaf's
  // interpolated value there: found by walking each leaf edge's midpoints (the positions the
  // finer neighbour's subdivision made) while they are some leaf's corner; larger edges first.
  // `progress(done)` after each sixteenth of the leaves (false stops: returns false).
  template <class Star, class Progress>
  bool fix_t_vertices(const Star& star, Progress&& progress) {
    const auto& f = *forest_;
    std::vector<std::uint32_t> order = leaves_;
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
      return f.node(a).area > f.node(b).area;
    });
    struct Segment {
      glm::vec3 a, b;
      Color va, vb;
    };
    std::vector<Segment> stack;
    const std::size_t step = std::max<std::size_t>(16384, (order.size() + 15) / 16);
    for (std::size_t o = 0; o < order.size(); ++o) {
      if (o > 0 && o % step == 0 && !progress(double(o) / double(order.size()))) return false;
      const std::uint32_t big = order[o];
      const PatchNode& n = f.node(big);
      for (std::uint32_t k = 0; k < n.count; ++k) {
        const std::uint32_t k1 = (k + 1) % n.count;
        stack.clear();
        stack.push_back({n.corner[k], n.corner[k1], corner(big, k), corner(big, k1)});
        while (!stack.empty()) {
          const Segment s = stack.back();
          stack.pop_back();
          const glm::vec3 mid = 0.5f * (s.a + s.b);
          const auto it = star.find(key(mid));
          if (it == star.end()) continue;
          const Color vm = Color(0.5 * (Accum(s.va) + Accum(s.vb)));
          bool any = false;
          for (const std::uint32_t j : it->second) {
            if (j == big || !compatible(big, j) || f.node(j).area >= n.area) continue;
            const PatchNode& m = f.node(j);
            for (std::uint32_t c = 0; c < m.count; ++c)
              if (key(m.corner[c]) == key(mid)) values_[std::size_t(index_[j]) * 4 + c] = vm;
            any = true;
          }
          if (!any) continue;
          stack.push_back({s.a, mid, s.va, vm});
          stack.push_back({mid, s.b, vm, s.vb});
        }
      }
    }
    return progress(1.0);
  }

  const PatchForest<Traits>* forest_;
  std::span<const InputFace> faces_;
  ReconstructionOptions options_;
  std::span<const LeafEnclosure> enclosure_;  ///< per node, or empty; only during build()
  double cos_crease_ = 0.0;
  std::vector<std::uint32_t> leaves_, index_;
  std::vector<Color> values_;  ///< 4 per leaf, in leaf order
};

static_assert(Reconstruction<VertexRadiosity<>, Rgb>);
static_assert(Reconstruction<ConstantRadiosity<>, Rgb>);

}  // namespace hrad
