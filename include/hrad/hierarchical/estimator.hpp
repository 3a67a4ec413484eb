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

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/form_factor/area_quadrature.hpp"
#include "hrad/form_factor/point_disk.hpp"
#include "hrad/form_factor/point_polygon.hpp"
#include "hrad/hierarchical/patch_forest.hpp"

namespace hrad {

namespace detail {
/// True when point p lies strictly in front of the plane of `node` with normal n.
inline bool in_front(const glm::vec3& p, const PatchNode& node, const glm::vec3& n) {
  return glm::dot(glm::dvec3(n), glm::dvec3(p) - glm::dvec3(node.centre)) > 0.0;
}
}  // namespace detail

/// The exact unoccluded factor from the receiver's centre to the source polygon, by Lambert's
/// contour integral with the polygon clipped to the receiver's horizon (form_factor/point_polygon.hpp;
/// Baum, Rushmeier, Winget 1989). The default: exact for the centre, so its only error is that of
/// taking one point for the whole receiver, which refinement shrinks.
struct PointPolygonEstimator {
  double operator()(const PatchNode& r, const glm::vec3& nr, const PatchNode& s,
                    const glm::vec3& ns) const {
    if (!detail::in_front(r.centre, s, ns)) return 0.0;
    return point_polygon_form_factor<double>(r.centre, nr, s.polygon());
  }
};

/// The point-to-disk approximation between the two centres (Wallace, Elmquist, Haines 1989):
/// cheaper than the contour integral, and poor when the source is large seen from the receiver.
struct PointDiskEstimator {
  double operator()(const PatchNode& r, const glm::vec3& nr, const PatchNode& s,
                    const glm::vec3& ns) const {
    return std::clamp(point_disk_form_factor<double>(r.centre, nr, s.centre, ns, double(s.area)),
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
