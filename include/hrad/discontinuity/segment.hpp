// A discontinuity segment and how much it matters. A segment bounds, on its receiver, the light
// of one emitter (a penumbra's outer or inner edge) or all the light (a contact line, D⁰). Its
// weight says what leaving it to the hierarchy would cost: an element that straddles it, of the
// receiver's size, gets wrong a share of the light the emitter brings there, so
//   weight = ρ_r · E_e · F(m → emitter) · L · √A_r / P,
// ρ_r the receiver's reflectance, E_e the emitter's exitance, F the unoccluded factor from the
// segment's midpoint m to the emitter, L the segment's length, A_r the receiver's area and P the
// scene's emitted power: the power the first straddling element's error reaches, as a share of
// P, the quantity the BF oracle compares with its ε (hierarchical/oracle.hpp). A contact line
// bounds every emitter's light, so its F is the sum over them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace hrad {

/// One segment on a receiver face where the irradiance has a discontinuity.
struct DiscontinuitySegment {
  enum class Kind : std::uint8_t { vertex_edge, edge_vertex, contact };
  glm::dvec3 a{0.0}, b{0.0};
  std::uint32_t receiver = 0;  ///< input face it lies on
  std::uint32_t occluder = 0;  ///< input face whose edge or vertex makes it
  std::uint32_t emitter = 0;   ///< input face whose light it bounds (the occluder for a contact)
  Kind kind = Kind::contact;
  /// The wedge's features (Wedge::emitter_feature, occluder_feature); 0 for a contact.
  std::uint32_t emitter_feature = 0, occluder_feature = 0;
  /// The share of the emitted power its neglect would cost (the header's comment).
  double weight = 0.0;
};

/// Whether segment `s` reaches inside the convex polygon `face` it lies on: its midpoint farther
/// than `tolerance` from every edge's line (a contact line along a face's own edge, where a wall
/// meets the floor, does not, and cuts nothing).
template <class Vec>
bool reaches_inside(const DiscontinuitySegment& s, std::span<const Vec> face, double tolerance) {
  const glm::dvec3 m = 0.5 * (s.a + s.b);
  for (std::size_t k = 0; k < face.size(); ++k) {
    const glm::dvec3 a(face[k]), e = glm::dvec3(face[(k + 1) % face.size()]) - a;
    if (!(glm::length(glm::cross(e, m - a)) > tolerance * glm::length(e))) return false;
  }
  return true;
}

/// A scene's discontinuity segments, and what finding them did.
struct DiscontinuitySet {
  std::vector<DiscontinuitySegment> segments;
  std::size_t emitters = 0;    ///< emitters traced
  std::size_t wedges = 0;      ///< critical surfaces made
  std::size_t traces = 0;      ///< wedge–receiver pairs that met
  std::size_t blocked = 0;     ///< traces whose critical lines were blocked all along
  std::size_t duplicates = 0;  ///< segments found twice (an edge two occluder faces share)
  std::size_t skipped = 0;     ///< segments past max_segments, the lightest
  std::size_t skipped_faces = 0;  ///< faces of a scene too large to search (0: searched)
  double seconds = 0.0;
};

}  // namespace hrad
