// Form-factor estimators, the policies that say how much of a source node a receiver node sees
// before occlusion (docs/design.md: point-to-disk, the exact point-to-polygon factor, quadrature).
//
// Requirements on an estimator E (checked by the FormFactorEstimator concept):
//   FormFactorEstimate e(const PatchNode& receiver, const glm::vec3& receiver_normal,
//                        const PatchNode& source, const glm::vec3& source_normal) const;
// gives F_rs in [0, 1], the unoccluded factor from the receiver to the source (0 when the receiver
// is behind the one-sided source), and, optionally, how the point factor departs from it at sample
// points of the receiver. The departures are the oracle's error estimate: a point estimate is
// exact where it is taken, and a constant-element link errs by what it misses of the factor's
// variation over the receiver (Lischinski, Smits, Greenberg, "Bounds and error estimates for
// radiosity", SIGGRAPH 1994, estimate a link's error the same way, from samples of the kernel
// over the receiver). An estimator may return a plain double (no variation: the oracle then sees
// no error but partial visibility).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/form_factor/area_quadrature.hpp"
#include "hrad/core/clip_polygon_to_halfspace.hpp"
#include "hrad/form_factor/point_disk.hpp"
#include "hrad/form_factor/point_polygon.hpp"
#include "hrad/core/patch_forest.hpp"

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

/// The receiver points at which an estimate samples the factor's variation: one per corner (a
/// triangle leaves the fourth unused).
inline constexpr int kVariationSamples = 4;
/// With edge samples (the estimators' `edge_samples`, for links of eight samples,
/// Traits::link_samples): one more per edge, towards its midpoint. A quadratic over the
/// receiver has six coefficients; the centre and four corner samples fix five of them at most.
inline constexpr int kMaxVariationSamples = 8;

/// What an estimator says of a link: the factor, and how the point factor departs from it over
/// the receiver, the oracle's estimate of the error of carrying the link with one constant value
/// (a point estimate is exact where it is taken; what it misses is the variation around it).
/// The departures are signed, one per sample point, so that the solver can add them over all the
/// links of one receiver: in a closed scene under even light the factors of a receiver's links
/// rise and fall together (what one source loses towards a corner, another gains), and their sum
/// does not vary at all (Lischinski, Tampieri, Greenberg 1994 bound a receiver's error the same
/// way, over all its links rather than link by link).
struct FormFactorEstimate {
  double value = 0.0;      ///< F_rs, unoccluded
  double variation = 0.0;  ///< the norm of the deviations, √Σ deviation²
  /// F(sample k) − value: k below the receiver's corner count at its corners' sample points,
  /// then (with edge samples) at its edges' (detail::sample_point).
  std::array<double, kMaxVariationSamples> deviation{};
  FormFactorEstimate() = default;
  FormFactorEstimate(double v) : value(v) {}  // NOLINT: a double is an estimate without variation
};

namespace detail {
/// What sample point k of node r heads for: corner k, or for k ≥ r.count the midpoint of edge
/// (k − count, k − count + 1).
inline glm::dvec3 sample_target(const PatchNode& r, std::uint32_t k) {
  return k < r.count ? glm::dvec3(r.corner[k])
                     : 0.5 * (glm::dvec3(r.corner[k - r.count]) +
                              glm::dvec3(r.corner[(k - r.count + 1) % r.count]));
}
/// Sample point k of node r: three quarters of the way from its centroid to sample_target.
inline glm::dvec3 sample_point(const PatchNode& r, std::uint32_t k) {
  const glm::dvec3 c(r.centre);
  return c + 0.75 * (sample_target(r, k) - c);
}

/// The estimate from a point kernel `kernel(point) -> F`: its value at the centroid of the part of
/// the receiver in front of the source, times that part's share (front_part); and its departures
/// from that value at the points q_k = c + (3/4)(corner_k − c) three quarters of the way from the
/// receiver's centroid c to each corner (points behind the source's plane see nothing of it: 0).
/// The points keep off the receiver's edges, where the kernel of a source sharing that edge is
/// singular, but come close enough to the corners to see how a source next to the receiver fills
/// more of their view. (Averaging the five values as a quadrature was tried, a rule exact for
/// factors quadratic over the receiver: it moved the Cornell box's energy balance from 0.45 % to
/// 1.2 %, since near a shared edge the quadratic model is poor.)
/// With `edges`, also at the edges' sample points (sample_point), and the variation the norm
/// over all of them scaled to the corners' count (√(Σ d² · count / samples)), so that a
/// threshold on it means what it does with four.
template <class Kernel>
FormFactorEstimate point_estimate(const PatchNode& r, const PatchNode& s, const glm::vec3& ns,
                                  Kernel&& kernel, bool edges = false) {
  const FrontPart front = front_part(r, s, ns);
  if (!(front.fraction > 0.0)) return {};
  FormFactorEstimate e(front.fraction * kernel(front.centre));
  const glm::dvec3 n(ns), o(s.centre);
  const std::uint32_t samples = edges ? 2 * r.count : r.count;
  for (std::uint32_t k = 0; k < samples; ++k) {
    const glm::dvec3 q = sample_point(r, k);
    e.deviation[k] = (glm::dot(n, q - o) > 0.0 ? kernel(q) : 0.0) - e.value;
    e.variation += e.deviation[k] * e.deviation[k];
  }
  e.variation = std::sqrt(e.variation * double(r.count) / double(samples));
  return e;
}
}  // namespace detail

/// The exact unoccluded factor from the receiver's centre to the source polygon, by Lambert's
/// contour integral with the polygon clipped to the receiver's horizon (form_factor/point_polygon.hpp;
/// Baum, Rushmeier, Winget 1989): the default. Exact for the centre, so its only error is that of
/// taking one point for the whole receiver, which its variation measures and refinement shrinks.
/// A receiver that straddles the source's plane gets the factor at the centre of its part in
/// front, times that part's share.
///
/// Where that one point is grossly wrong, the source's side is used. From the centre of a large
/// receiver, a small source near it (a table's underside above a 120 m² floor) is a narrow peak
/// of the kernel that neither the centre nor the sample points see: the floor's link carried 1 %
/// to 2 % of the light the underside sends it, and the oracle, seeing no variation, kept it. So
/// where the receiver's samples vary by more than a tenth of its value, the factor is also taken
/// from the source (the same estimate from its side, made a factor of the receiver by
/// reciprocity, F_rs = F_sr·A_s/A_r), and used when the two differ by more than four times and
/// the source's samples vary less, relative to its value, than half the receiver's. Otherwise the
/// receiver's stays: factors from a receiver's centre over a partition of a closed box sum to 1
/// exactly, which makes B = E/(1 − ρ) exact on any mesh under even light, and taking the source's
/// wherever it was the flatter put that off by 0.13 % to 0.75 % (docs/decisions.md, "The point on
/// the source's side"). The departures stay those of the receiver's samples from the value used,
/// so a link whose receiver-side samples disagree with it shows that as variation.
/// Cost: five contour integrals a link; one more where the receiver's kernel varies (the source's
/// centre), and five more where the two also differ grossly (the source's samples).
struct PointPolygonEstimator {
  /// Also the departures at the edges' sample points (four more contour integrals a link): set
  /// by a solver whose links hold eight samples (Traits::link_samples).
  bool edge_samples = false;
  FormFactorEstimate operator()(const PatchNode& r, const glm::vec3& nr, const PatchNode& s,
                                const glm::vec3& ns) const {
    FormFactorEstimate e = detail::point_estimate(r, s, ns, [&](const glm::dvec3& x) {
      return point_polygon_form_factor<double>(x, glm::dvec3(nr), s.polygon());
    }, edge_samples);
    if (!(e.value > 0.0) || e.variation <= 0.1 * e.value) return e;
    auto from_source = [&](const glm::dvec3& x) {
      return point_polygon_form_factor<double>(x, glm::dvec3(ns), r.polygon());
    };
    // The source's value first (point_estimate's, from the centre of its front part): its
    // samples are needed only where the two differ grossly.
    const detail::FrontPart front = detail::front_part(s, r, nr);
    if (!(front.fraction > 0.0)) return e;
    const double other =
        front.fraction * from_source(front.centre) * double(s.area) / double(r.area);
    if (!(other > 4.0 * e.value || 4.0 * other < e.value)) return e;
    const FormFactorEstimate back = detail::point_estimate(s, r, nr, from_source);
    if (!(back.variation * e.value < 0.5 * e.variation * back.value)) return e;
    const double value = std::min(1.0, other);
    e.variation = 0.0;
    const std::uint32_t samples = edge_samples ? 2 * r.count : r.count;
    for (std::uint32_t k = 0; k < samples; ++k) {
      e.deviation[k] += e.value - value;
      e.variation += e.deviation[k] * e.deviation[k];
    }
    e.variation = std::sqrt(e.variation * double(r.count) / double(samples));
    e.value = value;
    return e;
  }
};

/// The point-to-disk approximation between the two centres (Wallace, Elmquist, Haines 1989):
/// cheaper than the contour integral, and poor when the source is large seen from the receiver.
/// A straddling receiver is handled as by PointPolygonEstimator.
struct PointDiskEstimator {
  bool edge_samples = false;  ///< as PointPolygonEstimator's
  FormFactorEstimate operator()(const PatchNode& r, const glm::vec3& nr, const PatchNode& s,
                                const glm::vec3& ns) const {
    return detail::point_estimate(r, s, ns, [&](const glm::dvec3& x) {
      return std::clamp(point_disk_form_factor<double>(x, glm::dvec3(nr), glm::dvec3(s.centre),
                                                       glm::dvec3(ns), double(s.area)),
                        0.0, 1.0);
    }, edge_samples);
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
  { e(n, v, n, v) } -> std::convertible_to<FormFactorEstimate>;
};

}  // namespace hrad
