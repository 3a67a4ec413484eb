// Clipping a polygon against one half-space (Sutherland & Hodgman 1974, "Reentrant polygon
// clipping", CACM 17(1)), the step that makes the point-to-polygon form factor valid for a source
// that straddles the receiver's tangent plane: only the part above the horizon is seen.
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <type_traits>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/check.hpp"

namespace hrad {

/// A polygon of at most `Capacity` vertices held in place, without heap allocation: the output of
/// clip_polygon_to_halfspace in form-factor hot paths. A convex k-gon clipped by one plane has at
/// most k + 1 vertices, so the default capacity 8 holds any clipped convex polygon of up to 7
/// sides. Adding a vertex beyond the capacity is a programmer error (HRAD_CHECK).
template <class Vec, std::size_t Capacity = 8>
class SmallPolygon {
 public:
  using value_type = Vec;
  static constexpr std::size_t capacity() { return Capacity; }

  void push_back(const Vec& v) {
    HRAD_CHECK_MSG(count_ < Capacity, "SmallPolygon of capacity " << Capacity
                                          << " is full (a non-convex or too large polygon?)");
    vertex_[count_++] = v;
  }
  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  const Vec& operator[](std::size_t i) const {
    HRAD_CHECK_LT(i, count_);
    return vertex_[i];
  }
  const Vec* begin() const { return vertex_.data(); }
  const Vec* end() const { return vertex_.data() + count_; }
  std::span<const Vec> vertices() const { return {vertex_.data(), count_}; }

 private:
  std::array<Vec, Capacity> vertex_{};
  std::size_t count_ = 0;
};

namespace detail {

/// The streaming core of Sutherland–Hodgman for one plane through the origin: calls emit(p) for
/// each vertex, in order, of the polygon vertex(0), ..., vertex(count - 1) clipped to the closed
/// half-space {p : dot(normal, p) >= 0}. A vertex on the plane is kept once; an intersection is
/// made only for an edge whose ends lie strictly on opposite sides, so no vertex is duplicated.
/// Needs no storage, so it clips polygons of any size (point_polygon_form_factor uses it).
template <class Vec, class VertexAt, class Emit>
void clip_to_halfspace_stream(std::size_t count, VertexAt&& vertex, const Vec& normal,
                              Emit&& emit) {
  using Real = typename Vec::value_type;
  if (count == 0) return;
  Vec a = vertex(count - 1);  // start on the closing edge, so the output begins near vertex 0
  Real ha = glm::dot(normal, a);
  for (std::size_t i = 0; i < count; ++i) {
    const Vec b = vertex(i);
    const Real hb = glm::dot(normal, b);
    // The edge a -> b crosses the plane strictly: emit the crossing. ha - hb cannot be zero here.
    if ((ha < Real(0) && hb > Real(0)) || (ha > Real(0) && hb < Real(0)))
      emit(a + (b - a) * (ha / (ha - hb)));
    if (hb >= Real(0)) emit(b);
    a = b;
    ha = hb;
  }
}

}  // namespace detail

/// Clips a polygon to the closed half-space {p : dot(plane_normal, p - plane_point) >= 0}.
///
/// - `polygon`: the vertices, in order (any winding; the output keeps it). Float geometry.
/// - `plane_point`, `plane_normal`: the plane; the normal need not be unit and points to the kept
///   side. The distances to the plane are computed relative to `plane_point`, in `Real`.
/// - Returns the clipped polygon in `Real` precision, in absolute coordinates: empty when the
///   polygon lies wholly on the negative side, the polygon itself when wholly on the positive side
///   (vertices on the plane count as inside), and degenerate (2 vertices or fewer) when it only
///   touches the plane.
/// - `Capacity`: a convex k-gon needs k + 1; a larger output is an HRAD_CHECK failure.
///
/// Pure function, thread-safe. Sutherland & Hodgman 1974.
template <class Real = double, std::size_t Capacity = 8>
SmallPolygon<glm::vec<3, Real>, Capacity> clip_polygon_to_halfspace(
    std::span<const glm::vec3> polygon,
    const std::type_identity_t<glm::vec<3, Real>>& plane_point,
    const std::type_identity_t<glm::vec<3, Real>>& plane_normal) {
  using V = glm::vec<3, Real>;
  SmallPolygon<V, Capacity> out;
  detail::clip_to_halfspace_stream(
      polygon.size(), [&](std::size_t i) { return V(polygon[i]) - plane_point; }, plane_normal,
      [&](const V& p) { out.push_back(p + plane_point); });
  return out;
}

}  // namespace hrad
