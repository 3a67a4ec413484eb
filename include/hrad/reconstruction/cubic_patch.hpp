// C¹ cubic patches over a leaf from a value and a gradient at each corner: the interpolant of
// the cubic display (ReconstructionOptions::Interpolation::cubic, reconstruction/
// vertex_radiosity.hpp), against the Mach bands that Gouraud interpolation's kinks make at
// every element edge (Cohen & Wallace 1993, §9.2.3: "higher-order interpolation";
// Farin, "Curves and Surfaces for CAGD", ch. 17 and 20).
//
// A corner's data are its value f and the directional derivatives of the field along the leaf's
// two edges that leave it: `next` towards corner k+1, `previous` towards corner k−1, each per
// unit of the edge's parameter (the gradient dotted with the edge vector). Along an edge, both
// patches below are the cubic Hermite curve of the two ends' values and those derivatives, so
// two leaves that share an edge and its ends' data meet without a crack whatever their shape
// (quad or triangle), and a cubic along the edge is reproduced exactly.
// - Quad (corners c0..c3, the bilinear map x(u, v) with c0 at (0, 0), c1 at (1, 0)): the
//   bicubic Hermite patch with zero twists. Across an edge its derivative is the blend of the
//   ends' cross derivatives by the cubic Hermite weights, which depends on that edge's data
//   alone: two rectangles sharing an edge meet C¹.
// - Triangle: the reduced Clough–Tocher triangle, three cubic Bézier triangles about the
//   centroid (Farin 1985; ch. 20), whose derivative across each edge is linear between the
//   ends': two triangles sharing an edge meet C¹, any quadratic is reproduced.
#pragma once

#include <array>
#include <cstdint>

namespace hrad {

/// One corner's data: its value and the field's derivatives along the edges to the next and
/// the previous corner (per unit of the edge parameter: the gradient dotted with the edge).
template <class A>
struct CubicCorner {
  A value{};
  A next{};
  A previous{};
};

namespace detail {
// The cubic Hermite weights on [0, 1]: of the value at 0 and at 1, of the derivative at 0, at 1.
struct HermiteWeights {
  double h0, h1, d0, d1;
  explicit HermiteWeights(double t) {
    const double t2 = t * t, t3 = t2 * t;
    h0 = 2.0 * t3 - 3.0 * t2 + 1.0;
    h1 = 1.0 - h0;
    d0 = t3 - 2.0 * t2 + t;
    d1 = t3 - t2;
  }
};
}  // namespace detail

/// The bicubic Hermite patch (zero twists) of a quad at (u, v) in [0, 1]², from its corners'
/// data in the order c0 (0, 0), c1 (1, 0), c2 (1, 1), c3 (0, 1).
template <class A>
A cubic_quad(const std::array<CubicCorner<A>, 4>& c, double u, double v) {
  const detail::HermiteWeights wu(u), wv(v);
  // ∂/∂u and ∂/∂v at each corner from the edge derivatives: u runs c0→c1 and c3→c2, v runs
  // c0→c3 and c1→c2.
  const A fu[4] = {c[0].next, -c[1].previous, -c[2].next, c[3].previous};
  const A fv[4] = {c[0].previous, c[1].next, -c[2].previous, -c[3].next};
  const double hu[4] = {wu.h0, wu.h1, wu.h1, wu.h0}, du[4] = {wu.d0, wu.d1, wu.d1, wu.d0};
  const double hv[4] = {wv.h0, wv.h0, wv.h1, wv.h1}, dv[4] = {wv.d0, wv.d0, wv.d1, wv.d1};
  A s{};
  for (int k = 0; k < 4; ++k)
    s += c[k].value * (hu[k] * hv[k]) + fu[k] * (du[k] * hv[k]) + fv[k] * (hu[k] * dv[k]);
  return s;
}

/// What the Clough–Tocher triangle needs of a triangle's shape: for each edge k (corner k to
/// corner k+1), β_k = (C − M_k)·e_k / (e_k·e_k), the part along the edge of the vector from its
/// midpoint M_k to the centroid C, in units of the edge vector e_k (0 where the triangle is
/// isosceles about that edge). Any dimension: the corners are points of the triangle's plane.
template <class P>
std::array<double, 3> clough_tocher_shape(const P& p0, const P& p1, const P& p2) {
  const P p[3] = {p0, p1, p2};
  std::array<double, 3> beta{};
  for (int k = 0; k < 3; ++k) {
    double ee = 0.0, ce = 0.0;
    for (int a = 0; a < int(P::length()); ++a) {
      const double e = double(p[(k + 1) % 3][a]) - double(p[k][a]);
      // C − M_k = (p_{k+2} − M_k)/3.
      const double to_centre =
          (double(p[(k + 2) % 3][a]) - 0.5 * (double(p[k][a]) + double(p[(k + 1) % 3][a]))) / 3.0;
      ee += e * e;
      ce += to_centre * e;
    }
    beta[std::size_t(k)] = ee > 0.0 ? ce / ee : 0.0;
  }
  return beta;
}

namespace detail {
// The nineteen Bézier ordinates of the reduced Clough–Tocher triangle (Clough and Tocher 1965;
// Farin, "A modified Clough–Tocher interpolant", CAGD 2, 1985; Farin, "Curves and Surfaces
// for CAGD", ch. 20): the triangle cut at its centroid C into three cubic micro-triangles
// (V_k, V_k+1, C), C¹ across the cuts and at C, with
// - the corner values and, beside each corner, the tangent-plane points towards the other two
//   corners (along the outer edges: the edges' Hermite cubics) and towards C;
// - the derivative across each outer edge linear along it, between its ends' (the gradients'
//   parts across the edge). That is what two triangles sharing an edge and its ends' data both
//   take, so they meet C¹ (a bicubic quad's derivative across its edge is a cubic blend: a
//   quad and a triangle meet C⁰), and any quadratic is reproduced.
template <class A>
struct CloughTocher {
  A value[3];                // f_k
  A next[3], previous[3];    // on the outer edges: f_k + D_k·(V_k±1 − V_k)/3
  A inner[3];                // towards C: f_k + D_k·(C − V_k)/3
  A middle[3];               // micro-triangle k's centre, from the linear cross derivative
  A toward[3];               // on the cut V_k C at 2/3: C¹ across the cut
  A centre;                  // at C: C¹ there

  CloughTocher(const std::array<CubicCorner<A>, 3>& c, const std::array<double, 3>& beta) {
    for (int k = 0; k < 3; ++k) {
      value[k] = c[k].value;
      next[k] = c[k].value + c[k].next * (1.0 / 3.0);
      previous[k] = c[k].value + c[k].previous * (1.0 / 3.0);
      // C − V_k is the sum of the two edge vectors from V_k, over 3.
      inner[k] = c[k].value + (c[k].next + c[k].previous) * (1.0 / 9.0);
    }
    for (int k = 0; k < 3; ++k) {
      const int j = (k + 1) % 3;
      const A& b210 = next[k];      // beside V_k on edge k
      const A& b120 = previous[j];  // beside V_j on edge k
      // The derivative towards C − M_k at the edge, as a quadratic in t from V_k to V_j (its
      // Bernstein coefficients over 3), and the edge cubic's derivative along e_k (likewise);
      // the cross derivative is the first less β_k times the second, and linear when its
      // middle coefficient is the mean of its ends'.
      const A g0 = inner[k] - (value[k] + b210) * 0.5;
      const A g2 = inner[j] - (b120 + value[j]) * 0.5;
      const A h0 = b210 - value[k], h1 = b120 - b210, h2 = value[j] - b120;
      middle[k] = (b210 + b120) * 0.5 + (g0 + g2) * 0.5 +
                  (h1 - (h0 + h2) * 0.5) * beta[std::size_t(k)];
    }
    for (int k = 0; k < 3; ++k)  // micro-triangles k and k−1 meet along the cut V_k C
      toward[k] = (inner[k] + middle[k] + middle[(k + 2) % 3]) * (1.0 / 3.0);
    centre = (toward[0] + toward[1] + toward[2]) * (1.0 / 3.0);
  }

  // The ten ordinates of micro-triangle k (V_k, V_k+1, C), its cubic at barycentric (a, b, c).
  A micro(int k, double a, double b, double c) const {
    const int j = (k + 1) % 3;
    return value[k] * (a * a * a) + value[j] * (b * b * b) + centre * (c * c * c) +
           next[k] * (3.0 * a * a * b) + previous[j] * (3.0 * a * b * b) +
           inner[k] * (3.0 * a * a * c) + inner[j] * (3.0 * b * b * c) +
           toward[k] * (3.0 * a * c * c) + toward[j] * (3.0 * b * c * c) +
           middle[k] * (6.0 * a * b * c);
  }
  // The mean over the triangle: each micro-triangle is a third of it, and a Bézier triangle's
  // mean is its ordinates' mean.
  A mean() const {
    A s{};
    for (int k = 0; k < 3; ++k)
      s += value[k] * 2.0 + next[k] + previous[k] + inner[k] * 2.0 + toward[k] * 2.0 + middle[k];
    return (s + centre * 3.0) * (1.0 / 30.0);
  }
};
}  // namespace detail

/// The reduced Clough–Tocher triangle (detail::CloughTocher) at barycentric coordinates
/// (w0, w1, w2) from its corners' data and its shape (clough_tocher_shape of its corners):
/// C¹ within the triangle and across its edges with any triangle that shares an edge and that
/// edge's ends' data; any quadratic reproduced.
template <class A>
A cubic_triangle(const std::array<CubicCorner<A>, 3>& c, const std::array<double, 3>& shape,
                 double w0, double w1, double w2) {
  const detail::CloughTocher<A> ct(c, shape);
  const double w[3] = {w0, w1, w2};
  // The micro-triangle (V_k, V_k+1, C) holds the point where the third corner's weight is the
  // least; there P = (w_k − m)·V_k + (w_k+1 − m)·V_k+1 + 3m·C, m that weight.
  int far = 0;
  for (int k = 1; k < 3; ++k)
    if (w[k] < w[far]) far = k;
  const int k = (far + 1) % 3, j = (far + 2) % 3;
  const double m = w[far];
  return ct.micro(k, w[k] - m, w[j] - m, 3.0 * m);
}

/// The mean of cubic_triangle over the triangle.
template <class A>
A cubic_triangle_mean(const std::array<CubicCorner<A>, 3>& c, const std::array<double, 3>& shape) {
  return detail::CloughTocher<A>(c, shape).mean();
}

/// The cubic Hermite curve from (value a, derivative da) at t = 0 to (b, db) at t = 1, at t, and
/// its derivative there: what both patches are along an edge.
template <class A>
std::array<A, 2> cubic_edge(const A& a, const A& da, const A& b, const A& db, double t) {
  const detail::HermiteWeights w(t);
  const double t2 = t * t;
  const double g0 = 6.0 * t2 - 6.0 * t, e0 = 3.0 * t2 - 4.0 * t + 1.0, e1 = 3.0 * t2 - 2.0 * t;
  return {a * w.h0 + b * w.h1 + da * w.d0 + db * w.d1, (a - b) * g0 + da * e0 + db * e1};
}

}  // namespace hrad
