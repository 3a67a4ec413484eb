// Which points of a surface lie inside a closed solid: the floor under a box that stands on it,
// the part of a wall behind another wall that touches it. Light cannot reach such a point, and a
// reconstruction or a lightmap that mixes it with its lit neighbours leaks shadow into the light
// (and light into the shadow): the classic light and shadow leaks of radiosity meshes (Cohen &
// Wallace 1993, ch. 8; Baum, Mann, Smith, Winget, "Making radiosity usable", SIGGRAPH 1991).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/check.hpp"
#include "hrad/core/color.hpp"
#include "hrad/core/hemisphere.hpp"
#include "hrad/core/executor.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/material.hpp"
#include "hrad/core/region_sampler.hpp"
#include "hrad/core/patch_forest.hpp"
#include "hrad/reconstruction/leaf_enclosure.hpp"
#include "hrad/embree/visibility.hpp"

namespace hrad {

/// The enclosure test: a point p on a face with normal n is enclosed when (nearly) every ray
/// leaving it into its hemisphere first meets the back of a one-sided face: nine rays, along n,
/// tilted 45° from n towards four tangent directions and 80° towards four more, at least eight of
/// them. From inside a closed, outward-facing solid every ray meets a back face; from a lit floor
/// beside it, the rays meet front faces or escape. So a box standing on a floor encloses the floor
/// under it (with or without a bottom face: the bottom, coplanar with the floor, lies within the
/// ray offset and is not met), while a floor point next to the box, or in a corner of a room, is
/// not enclosed. The near-grazing rays are what keeps the floor under a table top (a plane seen
/// from behind, open at its sides) from counting as enclosed: they leave under its edge unless
/// the top is more than about 5.7 times as wide as it is high. A double-sided face bounds no
/// solid: its back counts as a front. One ray may slip along a face at a grazing angle without
/// deciding.
///
/// The rays start ray_offset() along the ray (EmbreeVisibility's relative offset), so the answer does
/// not change when the scene is scaled.
///
/// Thread-safe: const queries on a committed EmbreeVisibility.
class Enclosure {
 public:
  /// `faces` must be those `visibility` was built from (for the triangles' faces and normals);
  /// `materials` are the scene's (which faces are double-sided). Both must outlive it.
  Enclosure(const EmbreeVisibility& visibility, std::span<const InputFace> faces,
            std::span<const Material> materials)
      : vis_(&visibility), faces_(faces), face_of_triangle_(triangulate(faces).face_of_triangle) {
    HRAD_CHECK_MSG(face_of_triangle_.size() == visibility.triangle_count(),
                   "Enclosure: the faces make " << face_of_triangle_.size()
                                                << " triangles, the EmbreeVisibility holds "
                                                << visibility.triangle_count());
    one_sided_.resize(faces.size());
    for (std::size_t f = 0; f < faces.size(); ++f) {
      HRAD_CHECK_LT(faces[f].material, materials.size());
      one_sided_[f] = materials[faces[f].material].double_sided ? 0 : 1;
    }
  }

  /// Whether p (on a surface whose receiving side faces the unit normal n) is enclosed.
  bool enclosed(const glm::vec3& p, const glm::vec3& n) const {
    const auto [t0, t1] = tangent_frame(n);
    const float c45 = 0.70710678f, c80 = 0.17364818f, s80 = 0.98480775f;
    const glm::vec3 d0 = c45 * (t0 + t1), d1 = c45 * (t0 - t1);
    const std::array<glm::vec3, 9> dirs = {
        n,
        c45 * n + c45 * t0, c45 * n - c45 * t0, c45 * n + c45 * t1, c45 * n - c45 * t1,
        c80 * n + s80 * d0, c80 * n - s80 * d0, c80 * n + s80 * d1, c80 * n - s80 * d1};
    int backs = 0;
    for (std::size_t k = 0; k < dirs.size(); ++k) {
      const glm::vec3& d = dirs[k];
      const auto hit = vis_->nearest_hit(p, d, vis_->ray_offset());
      const std::uint32_t f = hit ? face_of_triangle_[hit->triangle] : 0;
      if (hit && one_sided_[f] && glm::dot(faces_[f].normal, d) > 0.0f) ++backs;
      if (int(k) + 1 - backs > 1) return false;  // two rays already left: not enclosed
    }
    return backs >= 8;
  }

  /// Per node of `forest` (built from the same faces), what is enclosed of each leaf (interior
  /// nodes keep the default, open): the open fraction and its centroid from the enclosure test at
  /// the centres of a 4 × 4 grid of equal-area strata of the leaf (RegionSampler), and `mixed`
  /// when those 16 points and the leaf's corners do not all agree. 21 points of up to nine rays
  /// per leaf; `exec` runs the leaves in parallel. `progress`, when given, is called with the
  /// share of the leaves done after each slice of them (a 64th, at least `min_slice` leaves: at
  /// 10⁶ leaves the test takes seconds); returning false stops there and returns an empty vector.
  template <class Traits, class Exec = SerialExecutor>
  std::vector<LeafEnclosure> leaf_enclosure(const PatchForest<Traits>& forest,
                                            const Exec& exec = {},
                                            const std::function<bool(double)>& progress = {},
                                            std::size_t min_slice = 16384) const {
    HRAD_CHECK_GE(min_slice, std::size_t(1));
    std::vector<std::uint32_t> leaves;
    forest.for_each_leaf([&](std::uint32_t i) { leaves.push_back(i); });
    std::vector<LeafEnclosure> out(forest.nodes().size());
    const std::size_t slice = std::max(min_slice, leaves.size() / 64);
    for (std::size_t first = 0; first < leaves.size(); first += slice) {
      const std::size_t count = std::min(slice, leaves.size() - first);
      exec.for_each(count, [&](std::size_t k) { enclose_leaf(forest, leaves[first + k], out); });
      if (progress && !progress(double(first + count) / double(leaves.size())))
        return {};
    }
    return out;
  }

 private:
  // leaf_enclosure for leaf i.
  template <class Traits>
  void enclose_leaf(const PatchForest<Traits>& forest, std::uint32_t i,
                    std::vector<LeafEnclosure>& out) const {
    const PatchNode& node = forest.node(i);
    const glm::vec3 n = forest.root_of(i).normal;
    const RegionSampler region(node.polygon());
    constexpr std::uint32_t grid = 16;
    glm::dvec3 open_sum(0.0);
    std::uint32_t open = 0;
    for (std::uint32_t s = 0; s < grid; ++s) {
      const glm::vec3 p = region.map(RegionSampler::stratum(s, grid, glm::vec2(0.5f)));
      if (!enclosed(p, n)) {
        open_sum += glm::dvec3(p);
        ++open;
      }
    }
    bool mixed = open != 0 && open != grid;
    for (std::uint32_t c = 0; c < node.count && !mixed; ++c)
      mixed = enclosed(node.corner[c], n) != (open == 0);
    LeafEnclosure& e = out[i];
    e.open_fraction = float(open) / float(grid);
    e.open_centre = open > 0 ? glm::vec3(open_sum / double(open)) : node.centre;
    e.mixed = mixed;
  }

  const EmbreeVisibility* vis_;
  std::span<const InputFace> faces_;
  std::vector<std::uint32_t> face_of_triangle_;
  std::vector<std::uint8_t> one_sided_;  ///< per face
};

/// A sampler of a solved forest for bakers (bake_lightmap's sample function): at point p of
/// input face `face` (its front root), value(leaf, p) for the leaf holding p, except where p is
/// enclosed, which gets the root's own emission (no light reaches it). Whether p is enclosed comes
/// from `enclosure` (Enclosure::leaf_enclosure of the same forest) for a leaf whose points all
/// agree, and from its own enclosure test in a mixed leaf, so that a texel under the edge of a box
/// standing on a floor gets no light from the part of its leaf that is outside. The references
/// must outlive the sampler. Thread-safe when `value` is.
template <class Traits, class LeafValue>
auto enclosure_aware_sampler(const Enclosure& enclosure, const PatchForest<Traits>& forest,
                             std::span<const LeafEnclosure> leaves, LeafValue value) {
  HRAD_CHECK_MSG(leaves.size() == forest.nodes().size(),
                 "enclosure_aware_sampler: " << leaves.size() << " entries for "
                                             << forest.nodes().size() << " nodes");
  using CT = ColorTraits<typename Traits::Color>;
  return [&enclosure, &forest, leaves, value](std::uint32_t face, glm::vec3 p) -> glm::vec3 {
    const RootIndex root = forest.root_of_face(FaceIndex(face), false);
    const std::uint32_t leaf = forest.locate(root, p);
    const LeafEnclosure& e = leaves[leaf];
    const bool inside = e.mixed ? enclosure.enclosed(p, forest.root(root).normal)
                                : e.open_fraction == 0.0f;
    if (inside) return CT::to_rgb(forest.root(root).emission);
    return CT::to_rgb(value(leaf, p));
  };
}

/// A temporary's entries would dangle in the sampler: keep the vector in a variable.
template <class Traits, class LeafValue>
auto enclosure_aware_sampler(const Enclosure&, const PatchForest<Traits>&,
                             std::vector<LeafEnclosure>&&, LeafValue) = delete;

}  // namespace hrad
