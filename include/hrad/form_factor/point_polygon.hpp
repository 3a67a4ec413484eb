// The exact unoccluded form factor from a differential area to a planar polygon, by Lambert's
// contour integral (Lambert 1760; in graphics Nishita & Nakamae 1985, "Continuous tone
// representation of three-dimensional objects taking account of shadows and interreflection",
// SIGGRAPH; Baum, Rushmeier & Winget 1989, "Improving radiosity solutions through the use of
// analytically determined form-factors", SIGGRAPH).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <span>
#include <type_traits>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/clip_polygon_to_halfspace.hpp"

namespace hrad {

namespace detail {

/// Sums β·(n·u) over the edges of a polygon as seen from the receiving point, for an edge from a to
/// b (relative to that point) given with c = a × b: u = c/|c| and β = atan2(|c|, a·b), the angle
/// the edge subtends (atan2 stays accurate for small and near-π angles, where acos does not). The
/// caller chooses how to form c accurately. The sum is kept in double (docs/design.md, "Precision").
template <class Real>
struct ContourIntegral {
  using V = glm::vec<3, Real>;
  V n;
  double sum = 0.0;

  void edge(const V& a, const V& b, const V& c) {
    const Real s = glm::length(c);
    // A vertex at the receiving point (a or b zero), or an edge through it (a, b opposite): the
    // plane through x and the edge is undefined, and since the limits from either side differ we
    // let the edge contribute nothing rather than NaN.
    if (!(s > Real(0))) return;
    sum += double(std::atan2(s, glm::dot(a, b)) * (glm::dot(n, c) / s));
  }
};

/// Feeds ContourIntegral the consecutive vertices of a clipped polygon, closing it at the end.
/// Here c = a × b: a × (b - a) would add the rounding of b - a (measured: closure in a box lost
/// four digits in double for points 1e-6 from a wall).
template <class Real>
struct ContourOfPoints {
  using V = glm::vec<3, Real>;
  ContourIntegral<Real>& contour;
  V first{}, previous{};
  std::size_t count = 0;

  void operator()(const V& p) {
    if (count == 0)
      first = p;
    else
      contour.edge(previous, p, glm::cross(previous, p));
    previous = p;
    ++count;
  }
  void close() {
    if (count >= 2) contour.edge(previous, first, glm::cross(previous, first));
  }
};

}  // namespace detail

/// The unoccluded form factor F_{dA_x → P} from a differential area at `x` with unit normal `n`
/// to the planar polygon P: the fraction of the energy leaving dA_x diffusely that arrives at P,
/// i.e. 1/π times the projected solid angle of P,
///
///     F = 1/(2π) · | Σ_i β_i (n · u_i) |,   R_i = v_i - x,  u_i = R_i × R_{i+1} / |R_i × R_{i+1}|,
///
/// where β_i is the angle between R_i and R_{i+1} (Lambert's contour integral; Nishita & Nakamae
/// 1985; Baum, Rushmeier & Winget 1989). The polygon is first clipped to the receiver's tangent
/// half-space n·(v - x) >= 0 (Sutherland–Hodgman), so that a source straddling the horizon
/// counts only its part above, and one wholly behind gives 0.
///
/// - `x`: the receiving point, `n`: its unit normal (the side it receives on), in `Real`
///   precision (a glm::vec3 converts); scene units, the result is dimensionless and
///   scale-invariant.
/// - `polygon`: the source's vertices, planar, in order; any number of them (the clipping streams,
///   with no storage). Its winding does not matter: this is the geometric factor, the absolute
///   value of the contour integral. The facing test of a one-sided source (is x in front of it?)
///   is the caller's, as is occlusion.
/// - Returns a value in [0, 1] (only rounding overshoot above 1 is clamped). Degenerate cases
///   give finite values: a vertex at x or an edge through x contributes 0; x in the polygon's
///   plane sees it edge-on.
/// - Accuracy: the edge terms are computed in `Real`, their sum in double. In double the result
///   agrees with the closed forms to ~1e-16. In float, expect ~1e-7 absolute, but
///   - a relative error growing roughly as 10 ε/θ for a source subtending a small angle θ,
///     because Σ β_i n·u_i cancels from O(θ) terms to an O(θ²) sum (measured worst over random
///     orientations: 1e-5 at θ = 0.03, 6e-5 at θ = 3e-3, 1.3e-3 at θ = 3e-4);
///   - an error growing as ε L/δ for x at a distance δ from the line of an edge of length L,
///     where R_i × R_{i+1} cancels (closure in a box: 3e-7 at δ = 1e-4 L, 3e-5 at 1e-5 L,
///     3e-3 at 1e-6 L; double stays at 4e-16).
///   Use double (the default) there.
///
/// Pure function, thread-safe, no allocation.
template <class Real = double>
Real point_polygon_form_factor(const std::type_identity_t<glm::vec<3, Real>>& x,
                               const std::type_identity_t<glm::vec<3, Real>>& n,
                               std::span<const glm::vec3> polygon) {
  using V = glm::vec<3, Real>;
  const std::size_t k = polygon.size();
  auto relative = [&](std::size_t i) { return V(polygon[i]) - x; };
  bool any_above = false, any_below = false;
  for (std::size_t i = 0; i < k; ++i) {
    const Real h = glm::dot(n, relative(i));
    any_above = any_above || h > Real(0);
    any_below = any_below || h < Real(0);
  }
  if (!any_above) return Real(0);  // wholly behind, or in the tangent plane (seen edge-on)

  detail::ContourIntegral<Real> contour{n};
  if (!any_below) {
    // The usual case, no clipping: c = R_i × (v_{i+1} - v_i), the edge vector taken from the input
    // vertices (exact in float for nearby ones, by Sterbenz's lemma). R_i × R_{i+1} would carry
    // the rounding of |R| in each factor and, for a small or distant source subtending an angle θ,
    // cost a factor 1/θ in accuracy: measured in float, 6e-2 → 1.5e-4 relative error at
    // θ = 3.5e-4.
    for (std::size_t i = 0; i < k; ++i) {
      const std::size_t j = i + 1 == k ? 0 : i + 1;
      const V a = relative(i);
      contour.edge(a, relative(j), glm::cross(a, V(polygon[j]) - V(polygon[i])));
    }
  } else {
    detail::ContourOfPoints<Real> points{contour};
    detail::clip_to_halfspace_stream(k, relative, n, points);
    points.close();
  }
  const double f = std::abs(contour.sum) / (2.0 * std::numbers::pi);
  return Real(std::min(f, 1.0));
}

}  // namespace hrad
