// Hemisphere form factors by rays (Nusselt's analogue, sampled): from an element's centre, rays in
// cosine-distributed directions; the share of them whose first hit is element j estimates F_ij,
// with visibility included. The alternative to the hemicube for the classic solvers
// (classic/gathering.hpp, classic/progressive.hpp), plugged in through set_form_factor_rows. It
// has no aliasing of a regular grid and no near-field bias of projection, but noise: each factor's
// standard error is about √(F (1 − F) / n) for n rays.
//
// The rays are stratified (a jittered √n × √n grid on the unit square, mapped to the cosine-
// weighted hemisphere by Malley's method: the disk point at radius √u₁, angle 2πu₂, lifted to the
// hemisphere) and seeded from the element's key, so a row is the same on any thread and any run.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <span>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/classic/element_mesh.hpp"
#include "hrad/core/check.hpp"
#include "hrad/core/hemisphere.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/random.hpp"
#include "hrad/embree/visibility.hpp"

namespace hrad {

/// Form-factor rows by `rays` stratified rays per element (rounded down to a square). The
/// visibility object (built from the same faces) and the faces must outlive it. Thread-safe.
class HemisphereFactors {
 public:
  HemisphereFactors(const EmbreeVisibility& vis, std::span<const InputFace> faces, int rays)
      : vis_(&vis), faces_(faces), soup_(triangulate(faces)) {
    HRAD_CHECK_GE(rays, 1);
    side_ = std::max(1, int(std::floor(std::sqrt(double(rays)))));
  }

  int rays() const { return side_ * side_; }

  template <class Traits>
  void operator()(const ElementMesh<Traits>& mesh, std::size_t k, std::span<double> row) const {
    HRAD_CHECK_EQ(row.size(), mesh.size());
    std::fill(row.begin(), row.end(), 0.0);
    const PatchNode& n = mesh.node(k);
    const glm::vec3 normal = mesh.root(k).normal;
    const std::array<glm::vec3, 2> frame = tangent_frame(normal);
    const glm::vec3 origin = n.centre;
    Pcg32 rng(mix64(n.key ^ 0x68656d6973706865ull));
    const double weight = 1.0 / double(side_ * side_);
    for (int i = 0; i < side_; ++i)
      for (int j = 0; j < side_; ++j) {
        const float u1 = (float(i) + rng.uniform_float()) / float(side_);
        const float u2 = (float(j) + rng.uniform_float()) / float(side_);
        const glm::vec3 d = cosine_direction(normal, frame, u1, u2);
        const std::uint32_t e = first_hit(mesh, origin, d);
        if (e != ElementMesh<Traits>::none && e != k) row[e] += weight;
      }
  }

 private:
  // The element a ray first meets on its front side, or none (it escapes, or meets the back of a
  // one-sided face, which absorbs it: no element there emits or reflects towards it).
  template <class Traits>
  std::uint32_t first_hit(const ElementMesh<Traits>& mesh, const glm::vec3& o,
                          const glm::vec3& d) const {
    const auto hit = vis_->nearest_hit(o, d, vis_->ray_offset());
    if (!hit) return ElementMesh<Traits>::none;
    const std::uint32_t face = soup_.face_of_triangle[hit->triangle];
    const bool back = glm::dot(faces_[face].normal, d) > 0.0f;
    const auto& forest = mesh.forest();
    const RootIndex root = forest.root_of_face(FaceIndex(face), back);
    if (forest.root(root).back != back) return ElementMesh<Traits>::none;  // a one-sided back
    const glm::vec3 p = o + hit->t * d;
    return mesh.element_of(forest.locate(root, p));
  }

  const EmbreeVisibility* vis_;
  std::span<const InputFace> faces_;
  TriangleSoup soup_;
  int side_ = 1;
};

}  // namespace hrad
