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
// - Triangle: the cubic Bézier triangle whose edge control points are f + D/3 and whose centre
//   point is the one that reproduces quadratics (E + (E − V)/2, E the edge points' mean, V the
//   corners'; Farin ch. 17). C¹ at the corners, C⁰ along the edges.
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

/// The cubic Bézier triangle at barycentric coordinates (w0, w1, w2) from its corners' data.
template <class A>
A cubic_triangle(const std::array<CubicCorner<A>, 3>& c, double w0, double w1, double w2) {
  const double w[3] = {w0, w1, w2};
  A s{}, edges{}, corners{};
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    // The control points beside corner i: towards j (next) and towards k (previous).
    const A towards_next = c[i].value + c[i].next * (1.0 / 3.0);
    const A towards_previous = c[i].value + c[i].previous * (1.0 / 3.0);
    s += c[i].value * (w[i] * w[i] * w[i]) + towards_next * (3.0 * w[i] * w[i] * w[j]) +
         towards_previous * (3.0 * w[i] * w[i] * w[k]);
    edges += towards_next + towards_previous;
    corners += c[i].value;
  }
  const A e = edges * (1.0 / 6.0), v = corners * (1.0 / 3.0);
  return s + (e + (e - v) * 0.5) * (6.0 * w0 * w1 * w2);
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
