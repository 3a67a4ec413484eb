// The area-to-area form factor by Gauss–Legendre quadrature over the receiver of the exact
// point-to-polygon factor (the hybrid of Baum, Rushmeier & Winget 1989, "Improving radiosity
// solutions through the use of analytically determined form-factors", SIGGRAPH: the inner
// integral over the source analytic, the outer one over the receiver numerical).
#pragma once

#include <cmath>
#include <cstddef>
#include <span>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/check.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/polygon.hpp"
#include "hrad/form_factor/gauss_legendre.hpp"
#include "hrad/form_factor/point_polygon.hpp"

namespace hrad {

/// The unoccluded form factor between two one-sided planar faces,
///
///     F_{A→B} = (1/|A|) ∫_A F_{dA(x)→B} dA(x),
///
/// with the inner factor exact (point_polygon_form_factor: Lambert's contour integral, B clipped
/// to the tangent plane of x) and the outer integral by an order × order Gauss–Legendre product
/// rule over the receiver A: a triangle through the collapsed square (Duffy 1982, "Quadrature
/// over a pyramid or cube of integrands with a singularity at a vertex", SIAM J. Numer. Anal.),
/// p(s, t) = (1 - s) v0 + s ((1 - t) v1 + t v2), dA = 2|A| s ds dt, or a planar quad through its
/// bilinear map, dA = |∂p/∂s × ∂p/∂t| ds dt.
///
/// - `receiver`: 3 or 4 vertices (a triangle or a convex planar quad, InputFace's faces), wound
///   counter-clockwise about the side it receives on (Newell's normal gives that side).
/// - `source`: a planar convex polygon of any number of vertices, wound counter-clockwise about
///   the side it emits on. One-sided like the receiver: points of A behind the plane of B (or on
///   it) receive nothing from it. This makes the kernel cos⁺θ_x cos⁺θ_y / (π r²) symmetric, so
///   reciprocity |A| F_{A→B} = |B| F_{B→A} holds up to the quadrature error, even for faces that
///   straddle each other's planes. A two-sided source is the sum of the factors to B and to B
///   reversed.
/// - `order`: Gauss–Legendre points per direction, 1..kMaxGaussLegendreOrder (order² evaluations
///   of the point-to-polygon factor). Measured against Howell's closed forms (C-11, C-14):
///   separated faces converge geometrically (unit squares at distance 1: 1.4e-3, 1.5e-6, 8e-12
///   at orders 2, 4, 8); faces meeting at a common edge have an integrand singular at the edge's
///   ends and converge algebraically (w = h = 1, l = 0.5: 4.9e-4, 3.9e-5, 2.7e-6 at orders 4, 8,
///   16, about order^-3.7). Where the receiver is cut by the source's plane or the source by the
///   receiver's tangent planes, the integrand has kinks and order 16 may leave a few percent of
///   relative error on small factors: subdivide the receiver rather than raise the order.
/// - Occlusion is not considered.
/// - The points of A are computed in `Real`, the integrand is evaluated in `Real` and the sum is
///   accumulated in double. Degenerate faces (zero area) give 0.
///
/// Pure function, thread-safe, no allocation (beyond the Gauss–Legendre table, built once).
template <class Real = double>
Real area_form_factor(std::span<const glm::vec3> receiver, std::span<const glm::vec3> source,
                      int order) {
  using V = glm::vec<3, Real>;
  HRAD_CHECK_MSG(receiver.size() == 3 || receiver.size() == 4,
                 "the receiver has " << receiver.size() << " vertices, not 3 or 4");
  HRAD_CHECK_GE(source.size(), std::size_t(3));
  const GaussLegendreRule<double>& rule = gauss_legendre_rule<double>(order);

  const glm::dvec3 receiver_newell = newell_normal(receiver);
  const glm::dvec3 source_newell = newell_normal(source);
  const double receiver_length = glm::length(receiver_newell);
  const double source_length = glm::length(source_newell);
  if (!(receiver_length > 0.0) || !(source_length > 0.0)) return Real(0);
  const V n(receiver_newell / receiver_length);
  const V source_normal(source_newell / source_length);
  glm::dvec3 centroid(0.0);
  for (const glm::vec3& v : source) centroid += glm::dvec3(v);
  const V source_point(centroid / double(source.size()));

  V r[4];
  for (std::size_t i = 0; i < receiver.size(); ++i) r[i] = V(receiver[i]);
  const bool triangle = receiver.size() == 3;

  double integral = 0.0, area = 0.0;  // both in units of the parameter square
  for (std::size_t i = 0; i < rule.nodes().size(); ++i) {
    const Real s = Real(0.5 * (1.0 + rule.node[i]));
    for (std::size_t j = 0; j < rule.nodes().size(); ++j) {
      const Real t = Real(0.5 * (1.0 + rule.node[j]));
      V p;
      double jacobian;
      if (triangle) {
        p = (Real(1) - s) * r[0] + s * ((Real(1) - t) * r[1] + t * r[2]);
        jacobian = double(s);  // times 2|A|, which cancels in integral / area
      } else {
        p = (Real(1) - s) * (Real(1) - t) * r[0] + s * (Real(1) - t) * r[1] + s * t * r[2] +
            (Real(1) - s) * t * r[3];
        const V dp_ds = (Real(1) - t) * (r[1] - r[0]) + t * (r[2] - r[3]);
        const V dp_dt = (Real(1) - s) * (r[3] - r[0]) + s * (r[2] - r[1]);
        jacobian = double(glm::length(glm::cross(dp_ds, dp_dt)));
      }
      const double w = 0.25 * rule.weight[i] * rule.weight[j] * jacobian;
      area += w;
      // The one-sided source: only points strictly in front of its plane receive.
      if (glm::dot(source_normal, p - source_point) > Real(0))
        integral += w * double(point_polygon_form_factor<Real>(p, n, source));
    }
  }
  return area > 0.0 ? Real(integral / area) : Real(0);
}

/// area_form_factor between two InputFaces (their vertices and windings); see above.
template <class Real = double>
Real area_form_factor(const InputFace& receiver, const InputFace& source, int order) {
  return area_form_factor<Real>(receiver.vertices(), source.vertices(), order);
}

}  // namespace hrad
