// The hemicube (Cohen & Greenberg, "The hemi-cube: a radiosity solution for complex environments",
// SIGGRAPH 1985): the form factors from a point to every element of a scene, visibility included,
// by projecting the elements onto the five faces of a half cube over the point and summing, per
// element, the precomputed delta form factors of the pixels it covers nearest (a z-buffer).
//
// The hemi-box generalises the cube: a top face of half-width 1 at height `aspect`, and four side
// faces of height `aspect` (the standard hemicube is aspect 1). Only the ratio matters (scaling
// the box changes no projection). A lower box (aspect < 1) spends more of its pixels on the top,
// where the cosine-weighted delta factors are largest; tests/classic measure the error of several
// shapes at equal pixel counts. The top face has `resolution` × `resolution` square pixels; each
// side has `resolution` columns of the same width and ceil(resolution · aspect / 2) rows that
// divide its height exactly.
//
// Delta form factors (the differential factor from the point to a pixel of area ΔA at p, Cohen &
// Wallace 1993, §4.9): cos θ_x cos θ_p ΔA / (π r²), which is h² ΔA / (π r⁴) on the top face at
// height h and a·z ΔA / (π r⁴) on a side face at distance a, with r = |p|.
//
// Elements straddling the base plane are clipped to it (a small margin above it, so that elements
// sharing the point's plane, its own root's, project to nothing), and each face's view is the
// polygon clipped to that face's frustum. The depth of a pixel is exact for the element's plane.
// Known limits of the method, measured in tests/classic: aliasing (an element smaller than a
// pixel may be missed or counted whole) and the near field (elements close to the point, whose
// projection is large and whose factor varies over the receiver, which one point cannot see).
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

#include "hrad/core/check.hpp"

namespace hrad {

/// One element as the hemicube sees it: a planar convex polygon of 3 or 4 corners. A one-sided
/// element (a patch: it emits and reflects on the side its corners wind counter-clockwise about)
/// seen from behind still hides what lies beyond it but gets no factor, and it loses a depth tie
/// to a coplanar element seen from the front (the two sides of a double-sided face).
struct HemicubeElement {
  std::array<glm::vec3, 4> corner{};
  std::uint32_t count = 3;
  bool one_sided = false;
};

struct HemicubeOptions {
  int resolution = 128;  ///< pixels across the top face
  double aspect = 1.0;   ///< side height over the top's half-width (1: the standard hemicube)
};

/// A hemicube of one resolution and shape; its delta form factors are computed once. Const
/// methods are thread-safe (each call uses its own z-buffer).
class Hemicube {
 public:
  explicit Hemicube(HemicubeOptions o = {}) : options_(o) {
    HRAD_CHECK_GE(o.resolution, 2);
    HRAD_CHECK_LE(o.resolution, 4096);
    HRAD_CHECK_MSG(o.aspect > 0.05 && o.aspect <= 20.0,
                   "hemicube aspect " << o.aspect << " outside (0.05, 20]");
    n_ = o.resolution;
    side_rows_ = std::max(1, int(std::ceil(double(n_) * o.aspect / 2.0 - 1e-9)));
    h_ = o.aspect;
    pixel_ = 2.0 / double(n_);
    row_ = h_ / double(side_rows_);
    const double pi = std::numbers::pi;
    top_.resize(std::size_t(n_) * n_);
    for (int j = 0; j < n_; ++j)
      for (int i = 0; i < n_; ++i) {
        const double x = -1.0 + (i + 0.5) * pixel_, y = -1.0 + (j + 0.5) * pixel_;
        const double r2 = x * x + y * y + h_ * h_;
        top_[std::size_t(j) * n_ + i] = h_ * h_ * pixel_ * pixel_ / (pi * r2 * r2);
      }
    side_.assign(std::size_t(side_rows_) * n_, 0.0);
    for (int j = 0; j < side_rows_; ++j)
      for (int i = 0; i < n_; ++i) {
        const double t = -1.0 + (i + 0.5) * pixel_;  // along the face
        const double z = (j + 0.5) * row_;            // height
        const double r2 = 1.0 + t * t + z * z;
        side_[std::size_t(j) * n_ + i] = z * pixel_ * row_ / (pi * r2 * r2);
      }
  }

  const HemicubeOptions& options() const { return options_; }
  int resolution() const { return n_; }
  int side_rows() const { return side_rows_; }
  /// Pixels in all five faces.
  std::size_t pixels() const { return top_.size() + 4 * side_.size(); }

  /// The sum of every pixel's delta form factor: 1 in the limit of fine pixels.
  double delta_sum() const {
    double s = 0.0;
    for (double d : top_) s += d;
    for (double d : side_) s += 4.0 * d;
    return s;
  }

  /// The form factors from the point `x` with unit normal `n` to each of `elements`, visibility
  /// among them included: `out[e]` receives (is set to) the sum of the delta form factors of the
  /// pixels where element e is nearest. `skip` (an index, or none) is left out: the element the
  /// point lies on. `out.size() == elements.size()`.
  void form_factors(const glm::dvec3& x, const glm::dvec3& n,
                    std::span<const HemicubeElement> elements, std::span<double> out,
                    std::uint32_t skip = std::numeric_limits<std::uint32_t>::max()) const {
    HRAD_CHECK_EQ(out.size(), elements.size());
    HRAD_CHECK_LT(elements.size(), std::size_t(behind));
    std::fill(out.begin(), out.end(), 0.0);
    const Frame f = frame(n);
    // Five faces, each a z-buffer of element ids, drawn element by element (each element's
    // corners relative to the point and its plane made once for all five faces), in element
    // order on every face.
    std::array<Face, 5> faces;
    std::array<std::size_t, 6> start{};
    for (int face = 0; face < 5; ++face) {
      faces[face] = face_axes(f, face);
      start[face + 1] = start[face] + std::size_t(face == 0 ? n_ : side_rows_) * n_;
    }
    std::vector<float> depth(start[5], std::numeric_limits<float>::infinity());
    std::vector<std::uint32_t> id(start[5], none);
    for (std::uint32_t e = 0; e < elements.size(); ++e) {
      if (e == skip) continue;
      Prepared pe;
      if (!prepare(x, elements[e], e, pe)) continue;
      for (int face = 0; face < 5; ++face)
        rasterise(pe, faces[face], face == 0 ? n_ : side_rows_, depth.data() + start[face],
                  id.data() + start[face]);
    }
    for (int face = 0; face < 5; ++face) {
      const std::vector<double>& delta = face == 0 ? top_ : side_;
      for (std::size_t p = 0; p < delta.size(); ++p) {
        const std::uint32_t k = id[start[face] + p];
        if (k < behind) out[k] += delta[p];
      }
    }
  }

 private:
  static constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
  static constexpr std::uint32_t behind = 0x80000000u;  // id flag: a one-sided element's back
  struct Frame {
    glm::dvec3 u, v, n;
  };
  // A face: image coordinates s = (p·e1)/(p·w)·d, t = (p·e2)/(p·w)·d on the plane at distance d
  // along w; its pixels span s ∈ [−1, 1] (columns) and t ∈ [t0, t_max] (rows of height `row`).
  struct Face {
    glm::dvec3 e1, e2, w;
    double d = 1.0, t0 = -1.0, t_max = 1.0, row = 1.0;
  };

  static Frame frame(const glm::dvec3& n) {
    const glm::dvec3 a = std::abs(n.x) > 0.5 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
    const glm::dvec3 u = glm::normalize(glm::cross(a, n));
    return {u, glm::cross(n, u), n};
  }

  Face face_axes(const Frame& f, int face) const {
    // 0: top (w = n at height h, s along u, t along v); 1-4: sides at distance 1 (the top's
    // half-width), w = ±u, ±v, t = height along n from 0 to h.
    switch (face) {
      case 0: return {f.u, f.v, f.n, h_, -1.0, 1.0, pixel_};
      case 1: return {f.v, f.n, f.u, 1.0, 0.0, h_, row_};
      case 2: return {-f.v, f.n, -f.u, 1.0, 0.0, h_, row_};
      case 3: return {-f.u, f.n, f.v, 1.0, 0.0, h_, row_};
      default: return {f.u, f.n, -f.v, 1.0, 0.0, h_, row_};
    }
  }

  // Sutherland-Hodgman against the half-space dot(plane, p) >= offset (p relative to the point).
  static int clip(const glm::dvec3* in, int count, glm::dvec3* out, const glm::dvec3& plane,
                  double offset) {
    int m = 0;
    for (int k = 0; k < count; ++k) {
      const glm::dvec3& a = in[k];
      const glm::dvec3& b = in[(k + 1) % count];
      const double da = glm::dot(plane, a) - offset, db = glm::dot(plane, b) - offset;
      if (da >= 0.0) out[m++] = a;
      if ((da >= 0.0) != (db >= 0.0)) out[m++] = a + (b - a) * (da / (da - db));
    }
    return m;
  }

  // An element as every face of one point's hemicube sees it: its corners relative to the point,
  // its plane (pn·p = pc), and how it is drawn (its id, flagged when seen from behind, and the
  // depth bias that makes it lose a tie then).
  struct Prepared {
    std::array<glm::dvec3, 4> a;
    int count = 0;
    double margin = 0.0;
    glm::dvec3 pn{0.0};
    double pc = 0.0;
    std::uint32_t tag = 0;
    float bias = 1.0f;
  };
  static bool prepare(const glm::dvec3& x, const HemicubeElement& el, std::uint32_t e,
                      Prepared& pe) {
    pe.count = int(el.count);
    double scale = 0.0;
    for (int k = 0; k < pe.count; ++k) {
      pe.a[k] = glm::dvec3(el.corner[k]) - x;
      scale = std::max(scale, glm::length(pe.a[k]));
    }
    // The element's plane, for the depth of each pixel.
    pe.pn = glm::cross(pe.a[1] - pe.a[0], pe.a[2] - pe.a[0]);
    pe.pc = glm::dot(pe.pn, pe.a[0]);
    if (!(std::abs(pe.pc) > 0.0)) return false;  // edge-on through the point
    // Seen from behind (the point on the side its normal points away from): pc > 0.
    const bool back = el.one_sided && pe.pc > 0.0;
    pe.tag = back ? (e | behind) : e;
    pe.bias = back ? 1.0f + 1e-5f : 1.0f;
    pe.margin = 1e-6 * scale;
    return true;
  }

  void rasterise(const Prepared& pe, const Face& fc, int rows, float* depth,
                 std::uint32_t* id) const {
    // The base plane, with a margin (elements in the point's own plane see nothing of it), then
    // the face's frustum: d·(p·e1) ≤ s·(p·w) for s = ±1, and t0·(p·w) ≤ d·(p·e2) ≤ t_max·(p·w).
    const std::array<glm::dvec3, 5> plane = {fc.w, fc.w - fc.d * fc.e1, fc.w + fc.d * fc.e1,
                                             fc.d * fc.e2 - fc.t0 * fc.w,
                                             fc.t_max * fc.w - fc.d * fc.e2};
    const std::array<double, 5> offset = {pe.margin, 0.0, 0.0, 0.0, 0.0};
    // Most elements lie wholly outside one of the planes (behind the point, or beside this
    // face): rejected before any clipping, as clipping would reject them.
    for (int q = 0; q < 5; ++q) {
      bool out = true;
      for (int k = 0; k < pe.count && out; ++k) out = glm::dot(plane[q], pe.a[k]) - offset[q] < 0.0;
      if (out) return;
    }
    // Up to 4 + 5 clip planes add a vertex each.
    std::array<glm::dvec3, 12> a, b;
    std::copy(pe.a.begin(), pe.a.begin() + pe.count, a.begin());
    int m = pe.count;
    m = clip(a.data(), m, b.data(), plane[0], offset[0]);
    if (m < 3) return;
    m = clip(b.data(), m, a.data(), plane[1], 0.0);
    if (m < 3) return;
    m = clip(a.data(), m, b.data(), plane[2], 0.0);
    if (m < 3) return;
    m = clip(b.data(), m, a.data(), plane[3], 0.0);
    if (m < 3) return;
    m = clip(a.data(), m, b.data(), plane[4], 0.0);
    if (m < 3) return;
    const glm::dvec3& pn = pe.pn;
    const double pc = pe.pc;
    const std::uint32_t tag = pe.tag;
    const float bias = pe.bias;
    // Project to pixel coordinates.
    std::array<double, 12> px{}, py{};
    double x0 = 1e30, x1 = -1e30, y0 = 1e30, y1 = -1e30;
    for (int k = 0; k < m; ++k) {
      const double pw = glm::dot(b[k], fc.w);
      const double s = fc.d * glm::dot(b[k], fc.e1) / pw, t = fc.d * glm::dot(b[k], fc.e2) / pw;
      px[k] = (s + 1.0) / pixel_;
      py[k] = (t - fc.t0) / fc.row;
      x0 = std::min(x0, px[k]);
      x1 = std::max(x1, px[k]);
      y0 = std::min(y0, py[k]);
      y1 = std::max(y1, py[k]);
    }
    // Pixel centres (i + 0.5, j + 0.5) inside the convex projected polygon (either winding).
    const int i0 = std::max(0, int(std::ceil(x0 - 0.5))), i1 = std::min(n_ - 1, int(std::floor(x1 - 0.5)));
    const int j0 = std::max(0, int(std::ceil(y0 - 0.5))), j1 = std::min(rows - 1, int(std::floor(y1 - 0.5)));
    if (i0 > i1 || j0 > j1) return;
    double area2 = 0.0;
    for (int k = 0; k < m; ++k) {
      const int k1 = (k + 1) % m;
      area2 += px[k] * py[k1] - px[k1] * py[k];
    }
    if (area2 == 0.0) return;
    const double sign = area2 > 0.0 ? 1.0 : -1.0;
    // A pixel centre is inside when it is on the inner side of every edge (either winding).
    auto inside = [&](double cx, double cy) {
      for (int k = 0; k < m; ++k) {
        const int k1 = (k + 1) % m;
        const double edge = (px[k1] - px[k]) * (cy - py[k]) - (py[k1] - py[k]) * (cx - px[k]);
        if (!(sign * edge >= 0.0)) return false;
      }
      return true;
    };
    // The ray through a pixel centre, r = s e1 + t e2 + d w, meets the element's plane at λ r,
    // with pn·r linear in s and t. Along one pixel's ray the nearest element has the smallest λ
    // (|r| is the same for all), so λ is the depth.
    const double ds = glm::dot(pn, fc.e1), dt = glm::dot(pn, fc.e2), dw = fc.d * glm::dot(pn, fc.w);
    for (int j = j0; j <= j1; ++j) {
      const double cy = j + 0.5;
      // The row's span, each edge bounding the centre's cx on one side (the polygon is convex);
      // its ends settled by the per-pixel test, so rounding in the span does not decide a pixel.
      double lo = i0 + 0.5, hi = i1 + 0.5;
      bool empty = false;
      for (int k = 0; k < m && !empty; ++k) {
        const int k1 = (k + 1) % m;
        const double alpha = sign * (px[k1] - px[k]) * (cy - py[k]), beta = sign * (py[k1] - py[k]);
        // inside this edge: beta·(cx − px[k]) ≤ alpha
        if (beta > 0.0)
          hi = std::min(hi, px[k] + alpha / beta);
        else if (beta < 0.0)
          lo = std::max(lo, px[k] + alpha / beta);
        else
          empty = alpha < 0.0;
      }
      if (empty || !(lo <= hi + 1.0)) continue;
      int first = std::clamp(int(std::ceil(lo - 0.5)), i0, i1);
      int last = std::max(first, std::clamp(int(std::floor(hi - 0.5)), i0, i1));
      while (first > i0 && inside(first - 0.5, cy)) --first;
      while (first <= last && !inside(first + 0.5, cy)) ++first;
      while (last < i1 && inside(last + 1.5, cy)) ++last;
      while (last >= first && !inside(last + 0.5, cy)) --last;
      const double t = cy * fc.row + fc.t0;
      const std::size_t row = std::size_t(j) * n_;
      for (int i = first; i <= last; ++i) {
        const double s = (i + 0.5) * pixel_ - 1.0;
        const double lambda = pc / (s * ds + t * dt + dw);
        if (!(lambda > 0.0)) continue;
        const std::size_t p = row + std::size_t(i);
        const float z = float(lambda) * bias;
        if (z < depth[p]) {
          depth[p] = z;
          id[p] = tag;
        }
      }
    }
  }

  HemicubeOptions options_;
  int n_ = 0, side_rows_ = 0;
  double h_ = 1.0, pixel_ = 0.0, row_ = 0.0;
  std::vector<double> top_, side_;
};

}  // namespace hrad
