// What the classic solvers share: a PatchForest meshed uniformly (classic/uniform_mesh.hpp), its
// leaves as the N elements of the radiosity system, and their polygons as the hemicube sees them.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "hrad/classic/hemicube.hpp"
#include "hrad/classic/uniform_mesh.hpp"
#include "hrad/core/check.hpp"
#include "hrad/core/color.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/material.hpp"
#include "hrad/core/traits.hpp"
#include "hrad/core/patch_forest.hpp"

namespace hrad {

template <class Traits = DefaultTraits>
class ElementMesh {
 public:
  using Color = typename Traits::Color;
  using Accum = typename ColorTraits<Color>::Accum;

  /// About `elements` leaves of equal size over the faces (both sides of a double-sided face).
  /// `check`, when given, is called with the planned element count before anything is
  /// subdivided, and may throw to refuse it (a count whose storage would not fit).
  ElementMesh(std::span<const InputFace> faces, std::span<const Material> materials,
              std::size_t elements, const std::function<void(std::size_t)>& check = {})
      : forest_(faces, materials) {
    const UniformMeshPlan plan = plan_uniform_mesh(forest_, elements);
    if (check) check(plan.elements);
    leaves_ = mesh_uniformly(forest_, plan);
    polygons_.reserve(leaves_.size());
    element_of_.assign(forest_.nodes().size(), none);
    for (std::uint32_t k = 0; k < leaves_.size(); ++k) element_of_[leaves_[k]] = k;
    for (const std::uint32_t i : leaves_) {
      const PatchNode& n = forest_.node(i);
      HemicubeElement e;
      e.count = n.count;
      for (std::uint32_t k = 0; k < n.count; ++k) e.corner[k] = n.corner[k];
      e.one_sided = true;  // a patch reflects on its own side; its back still hides
      polygons_.push_back(e);
    }
  }

  std::size_t size() const { return leaves_.size(); }
  /// About what one element costs: its node and its parents' share (a third more), its colours
  /// in the forest, its polygon and index, and a solver's three colour vectors.
  static constexpr std::size_t bytes_per_element =
      (sizeof(PatchNode) + 3 * sizeof(Color)) * 4 / 3 + sizeof(HemicubeElement) +
      2 * sizeof(std::uint32_t) + 3 * sizeof(Color);
  const PatchForest<Traits>& forest() const { return forest_; }
  PatchForest<Traits>& forest() { return forest_; }
  /// Element k is leaf leaves()[k] of the forest.
  std::span<const std::uint32_t> leaves() const { return leaves_; }
  std::span<const HemicubeElement> polygons() const { return polygons_; }

  /// The element that is leaf `node` of the forest (none for an inner node).
  std::uint32_t element_of(std::uint32_t node) const { return element_of_[node]; }
  static constexpr std::uint32_t none = PatchNode::none;

  const PatchNode& node(std::size_t k) const { return forest_.node(leaves_[k]); }
  const RootPatch<Color>& root(std::size_t k) const { return forest_.root_of(leaves_[k]); }
  double area(std::size_t k) const { return node(k).area; }

  /// The form factors from element k's centre to every element (the hemicube's, k itself left
  /// out), into `row` (size()).
  void form_factors(const Hemicube& h, std::size_t k, std::span<double> row) const {
    h.form_factors(glm::dvec3(node(k).centre), glm::dvec3(root(k).normal), polygons_, row,
                   static_cast<std::uint32_t>(k));
  }

  /// Splits element k in four (PatchForest::subdivide): k becomes the first child and the
  /// other three are appended, so every other element keeps its index. Returns the four.
  std::array<std::size_t, 4> split(std::size_t k) {
    HRAD_CHECK_LT(k, leaves_.size());
    const std::uint32_t first = forest_.subdivide(leaves_[k]);
    element_of_.resize(forest_.nodes().size(), none);
    std::array<std::size_t, 4> out{k, leaves_.size(), leaves_.size() + 1, leaves_.size() + 2};
    for (std::uint32_t c = 0; c < 4; ++c) {
      const PatchNode& n = forest_.node(first + c);
      HemicubeElement e;
      e.count = n.count;
      for (std::uint32_t j = 0; j < n.count; ++j) e.corner[j] = n.corner[j];
      e.one_sided = true;
      if (c == 0) {
        element_of_[leaves_[k]] = none;
        leaves_[k] = first;
        polygons_[k] = e;
      } else {
        leaves_.push_back(first + c);
        polygons_.push_back(e);
      }
      element_of_[first + c] = std::uint32_t(out[c]);
    }
    return out;
  }

  /// Writes each element's B and irradiance H into its leaf and pulls area-weighted means of B up
  /// the trees, so the forest reads as the hierarchical solver leaves it.
  void store(std::span<const Color> b, std::span<const Color> h) {
    HRAD_CHECK_EQ(b.size(), leaves_.size());
    HRAD_CHECK_EQ(h.size(), leaves_.size());
    for (std::size_t k = 0; k < leaves_.size(); ++k) {
      forest_.radiosity()[leaves_[k]] = b[k];
      forest_.irradiance()[leaves_[k]] = h[k];
    }
    for (std::uint32_t r = 0; r < forest_.roots().size(); ++r)
      pull(forest_.root_node(RootIndex(r)));
  }

 private:
  Color pull(std::uint32_t i) {
    const PatchNode& n = forest_.node(i);
    if (n.is_leaf()) return forest_.radiosity()[i];
    Accum sum{};
    double area = 0.0;
    for (std::uint32_t k = 0; k < 4; ++k) {
      const double a = forest_.node(n.first_child + k).area;
      sum += a * Accum(pull(n.first_child + k));
      area += a;
    }
    return forest_.radiosity()[i] = Color(sum / area);
  }

  PatchForest<Traits> forest_;
  std::vector<std::uint32_t> leaves_;
  std::vector<HemicubeElement> polygons_;
  std::vector<std::uint32_t> element_of_;
};

/// A source of form-factor rows other than the hemicube (hrad/embree/hemisphere_factors.hpp has
/// one): `rows(mesh, k, row)` sets row[j] to the factor from element k to element j. Called from
/// several threads at once by the gathering solver.
template <class Traits>
using FormFactorRows =
    std::function<void(const ElementMesh<Traits>&, std::size_t, std::span<double>)>;

}  // namespace hrad
