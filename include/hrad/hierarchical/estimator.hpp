// Form-factor estimators, the policies that say how much of a source node a receiver node sees
// before occlusion (DESIGN.md: point-to-disk, the exact point-to-polygon factor, quadrature).
//
// Requirements on an estimator E (checked by the FormFactorEstimator concept):
//   double e(const PatchNode& receiver, const glm::vec3& receiver_normal,
//            const PatchNode& source, const glm::vec3& source_normal) const;
// returns F_rs in [0, 1], the unoccluded factor from the receiver to the source, and 0 when the
// receiver is behind the (one-sided) source. It is also the oracle's error estimate: the error of a
// constant-element link is of the order of the factor it carries (Hanrahan et al. 1991, §4).
#pragma once

#include <algorithm>
#include <concepts>
#include <cstddef>
#include <cstdint>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/form_factor/area_quadrature.hpp"
#include "hrad/form_factor/clip_polygon_to_halfspace.hpp"
#include "hrad/form_factor/point_disk.hpp"
#include "hrad/form_factor/point_polygon.hpp"
#include "hrad/hierarchical/patch_forest.hpp"

namespace hrad {

namespace detail {
/// The part of receiver `r` in front of the plane of the one-sided source `s` (normal `ns`): its
/// share of r's area and its area centroid, where the point estimates below are taken. The whole
/// receiver (1, its centre) when no corner is behind the plane, 0 when none is in front; a
/// receiver that straddles the plane is clipped to it. (Taking the centre alone would give a zero
/// factor whenever the centre is behind: the back wall behind a block's face, the floor in front of
/// it; the link would then never be made nor refined, and its light lost.)
struct FrontPart {
  double fraction = 1.0;
  glm::dvec3 centre{0.0};
};
inline FrontPart front_part(const PatchNode& r, const PatchNode& s, const glm::vec3& ns) {
  const glm::dvec3 n(ns), o(s.centre);
  bool any_front = false, any_behind = false;
  for (std::uint32_t k = 0; k < r.count; ++k) {
    const double h = glm::dot(n, glm::dvec3(r.corner[k]) - o);
    any_front = any_front || h > 0.0;
    any_behind = any_behind || h < 0.0;
  }
  if (!any_front) return {0.0, glm::dvec3(r.centre)};
  if (!any_behind) return {1.0, glm::dvec3(r.centre)};
  const auto clip = clip_polygon_to_halfspace<double>(r.polygon(), o, n);
  // Area and centroid of the clipped convex polygon, as a fan of triangles from its first vertex.
  double area = 0.0;
  glm::dvec3 centroid(0.0);
  for (std::size_t k = 1; k + 1 < clip.size(); ++k) {
    const double a = 0.5 * glm::length(glm::cross(clip[k] - clip[0], clip[k + 1] - clip[0]));
    area += a;
    centroid += a * (clip[0] + clip[k] + clip[k + 1]) / 3.0;
  }
  if (!(area > 0.0) || !(r.area > 0.0f)) return {0.0, glm::dvec3(r.centre)};
  return {std::min(1.0, area / double(r.area)), centroid / area};
}
}  // namespace detail

/// The exact unoccluded factor from the receiver's centre to the source polygon, by Lambert's
/// contour integral with the polygon clipped to the receiver's horizon (form_factor/point_polygon.hpp;
/// Baum, Rushmeier, Winget 1989). The default: exact for the centre, so its only error is that of
/// taking one point for the whole receiver, which refinement shrinks. A receiver that straddles the
/// source's plane gets the factor at the centre of its part in front, times that part's share.
struct PointPolygonEstimator {
  double operator()(const PatchNode& r, const glm::vec3& nr, const PatchNode& s,
                    const glm::vec3& ns) const {
    const detail::FrontPart front = detail::front_part(r, s, ns);
    if (!(front.fraction > 0.0)) return 0.0;
    return front.fraction * point_polygon_form_factor<double>(front.centre, nr, s.polygon());
  }
};

/// The point-to-disk approximation between the two centres (Wallace, Elmquist, Haines 1989):
/// cheaper than the contour integral, and poor when the source is large seen from the receiver.
/// A straddling receiver is handled as by PointPolygonEstimator.
struct PointDiskEstimator {
  double operator()(const PatchNode& r, const glm::vec3& nr, const PatchNode& s,
                    const glm::vec3& ns) const {
    const detail::FrontPart front = detail::front_part(r, s, ns);
    if (!(front.fraction > 0.0)) return 0.0;
    return front.fraction * std::clamp(point_disk_form_factor<double>(front.centre, nr, s.centre,
                                                                      ns, double(s.area)),
                                       0.0, 1.0);
  }
};

/// The area-to-area factor by Gauss-Legendre quadrature of the point-to-polygon factor over the
/// receiver (form_factor/area_quadrature.hpp), of the given order: the accurate, costly one, for
/// tests against closed forms and for coarse solutions without refinement.
struct AreaQuadratureEstimator {
  int order = 8;
  double operator()(const PatchNode& r, const glm::vec3& /*nr*/, const PatchNode& s,
                    const glm::vec3& /*ns*/) const {
    return std::clamp(area_form_factor<double>(r.polygon(), s.polygon(), order), 0.0, 1.0);
  }
};

template <class E>
concept FormFactorEstimator = requires(const E e, const PatchNode& n, const glm::vec3& v) {
  { e(n, v, n, v) } -> std::convertible_to<double>;
};

}  // namespace hrad
