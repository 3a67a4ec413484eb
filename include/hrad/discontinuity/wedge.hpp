// The critical surfaces of an emitter and an occluder, and where they cross a receiver: the
// lines on it where the part of the emitter a point sees starts or stops changing the way it
// does, so that the irradiance has a discontinuity in its first or second derivative (D¹, D²;
// Heckbert, "Discontinuity meshing for radiosity", 1992; Lischinski, Tampieri and Greenberg,
// "Discontinuity meshing for accurate radiosity", 1992).
//
// A vertex–edge (VE) surface is swept by the lines through a vertex p of the emitter and the
// points of an edge (a, b) of the occluder, beyond the edge: the wedge {x(s) + t·(x(s) − p)},
// x(s) = a + s(b − a), s ∈ [0, 1], t ≥ 0. An edge–vertex (EV) surface by the lines through the
// points of an emitter edge (e0, e1) and an occluder vertex v, beyond v: {v + t·(v − e(s))}.
// Either is a convex region of a plane; a convex receiver's plane cuts it in a segment, or in
// nothing. Which parts of these segments are real boundaries (the grazing line not blocked by
// other surfaces) a caller's visibility says, through clear_parts; the geometry is in double.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace hrad {

/// One critical surface (see the header's comment).
struct Wedge {
  enum class Kind : std::uint8_t { vertex_edge, edge_vertex };
  Kind kind = Kind::vertex_edge;
  /// Where its two bounding rays start: the occluder edge's ends (VE), or its vertex twice (EV).
  glm::dvec3 base0{0.0}, base1{0.0};
  /// The bounding rays' directions, away from the emitter.
  glm::dvec3 dir0{0.0}, dir1{0.0};
  /// Unit normal of its plane.
  glm::dvec3 normal{0.0};
  /// The emitter's vertex (VE) or edge (EV, from that vertex to the next), and the occluder's
  /// edge (VE) or vertex (EV), as indices into the polygons it was made from.
  std::uint32_t emitter_feature = 0, occluder_feature = 0;
};

/// A wedge's trace on a receiver: the segment [a, b] where it crosses the receiver polygon.
struct WedgeTrace {
  glm::dvec3 a{0.0}, b{0.0};
};

namespace detail {
// The parameter interval [lo, hi] of the line x0 + u·along that lies in a set of half-planes
// k·(x − q) ≥ 0 (the line in their plane).
struct LineClip {
  glm::dvec3 x0, along;
  double lo = -HUGE_VAL, hi = HUGE_VAL;
  void clip(const glm::dvec3& q, const glm::dvec3& k) {
    const double c = glm::dot(k, x0 - q), d = glm::dot(k, along);
    if (d > 0.0)
      lo = std::max(lo, -c / d);
    else if (d < 0.0)
      hi = std::min(hi, -c / d);
    else if (c < 0.0)
      hi = -HUGE_VAL;  // parallel to the side and outside it
  }
  // To the convex polygon `poly` of unit normal `n`, the line lying in its plane.
  void clip_to(std::span<const glm::dvec3> poly, const glm::dvec3& n) {
    glm::dvec3 centre(0.0);
    for (const glm::dvec3& p : poly) centre += p;
    centre /= double(poly.size());
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const glm::dvec3 &p = poly[i], &q = poly[(i + 1) % poly.size()];
      glm::dvec3 k = glm::cross(n, q - p);
      if (glm::dot(k, centre - p) < 0.0) k = -k;
      clip(p, k);
    }
  }
};

// The in-plane inward normals of a wedge's boundary lines, each with a point on it: the two rays,
// and for a VE wedge the occluder edge between them (points between the emitter and the edge are
// not in it).
struct WedgeSide {
  glm::dvec3 point, inward;
};
inline std::vector<WedgeSide> wedge_sides(const Wedge& w) {
  const glm::dvec3 inside = 0.5 * (w.base0 + w.base1) + 0.5 * (w.dir0 + w.dir1);
  std::vector<WedgeSide> sides;
  auto add = [&](const glm::dvec3& q, const glm::dvec3& along) {
    glm::dvec3 m = glm::cross(w.normal, along);
    if (glm::dot(m, inside - q) < 0.0) m = -m;
    sides.push_back({q, m});
  };
  add(w.base0, w.dir0);
  add(w.base1, w.dir1);
  if (w.kind == Wedge::Kind::vertex_edge) add(w.base0, w.base1 - w.base0);
  return sides;
}
}  // namespace detail

/// The wedges of an emitter polygon and an occluder polygon (each convex and planar, counter-
/// clockwise about its normal): every emitter vertex with every occluder edge (VE), every
/// emitter edge with every occluder vertex (EV), but for those whose three points are collinear
/// (no plane) and the occluder's features behind the emitter's plane or in it (they cast no
/// shadow towards the emitter's front); an edge with one end in the plane (a wall the emitter is
/// mounted against) makes VE wedges, which reach the receivers far off. `emitter_normal`: the
/// side the emitter lights.
inline std::vector<Wedge> wedges(std::span<const glm::dvec3> emitter,
                                 const glm::dvec3& emitter_normal,
                                 std::span<const glm::dvec3> occluder) {
  std::vector<Wedge> out;
  const std::size_t ne = emitter.size(), no = occluder.size();
  if (ne < 3 || no < 2) return out;
  double size = 0.0;
  for (const glm::dvec3& p : emitter) size = std::max(size, glm::length(p - emitter[0]));
  for (const glm::dvec3& p : occluder) size = std::max(size, glm::length(p - emitter[0]));
  const double tiny = 1e-12 * size * size;
  auto in_front = [&](const glm::dvec3& x) {
    return glm::dot(emitter_normal, x - emitter[0]) > 1e-9 * size;
  };
  auto behind = [&](const glm::dvec3& x) {
    return glm::dot(emitter_normal, x - emitter[0]) < -1e-9 * size;
  };
  for (std::size_t i = 0; i < ne; ++i)
    for (std::size_t j = 0; j < no; ++j) {
      const glm::dvec3 &a = occluder[j], &b = occluder[(j + 1) % no];
      // VE: emitter vertex i, occluder edge j.
      if (!behind(a) && !behind(b) && (in_front(a) || in_front(b))) {
        const glm::dvec3 p = emitter[i];
        const glm::dvec3 n = glm::cross(a - p, b - p);
        if (glm::length(n) > tiny)
          out.push_back({Wedge::Kind::vertex_edge, a, b, a - p, b - p, glm::normalize(n),
                         std::uint32_t(i), std::uint32_t(j)});
      }
      // EV: emitter edge i, occluder vertex j.
      const glm::dvec3 &e0 = emitter[i], &e1 = emitter[(i + 1) % ne], &v = occluder[j];
      if (in_front(v)) {
        const glm::dvec3 n = glm::cross(e0 - v, e1 - v);
        if (glm::length(n) > tiny)
          out.push_back({Wedge::Kind::edge_vertex, v, v, v - e0, v - e1, glm::normalize(n),
                         std::uint32_t(i), std::uint32_t(j)});
      }
    }
  return out;
}

/// Where wedge `w` crosses the convex planar receiver polygon `receiver` (normal
/// `receiver_normal`): the segment of the line its plane and the receiver's share that lies in
/// both, or nothing when they are parallel or the segment is shorter than `min_length`.
inline std::optional<WedgeTrace> trace(const Wedge& w, std::span<const glm::dvec3> receiver,
                                       const glm::dvec3& receiver_normal,
                                       double min_length = 0.0) {
  if (receiver.size() < 3) return std::nullopt;
  const glm::dvec3 nr = glm::normalize(receiver_normal);
  glm::dvec3 along = glm::cross(w.normal, nr);
  const double len = glm::length(along);
  if (!(len > 1e-12)) return std::nullopt;  // parallel planes
  along /= len;
  // A point on both planes: the one nearest the receiver's first vertex, x0 = r0 + α·m with m
  // in the receiver's plane across the line (m = nr × along), α from the wedge's plane.
  const glm::dvec3 r0 = receiver[0];
  const glm::dvec3 m = glm::cross(nr, along);
  const double mn = glm::dot(w.normal, m);
  if (!(std::abs(mn) > 1e-15)) return std::nullopt;
  // Clip x(u) = x0 + u·along to both regions.
  detail::LineClip line{r0 + (glm::dot(w.normal, w.base0 - r0) / mn) * m, along};
  for (const detail::WedgeSide& s : detail::wedge_sides(w)) line.clip(s.point, s.inward);
  line.clip_to(receiver, nr);
  if (!(line.hi - line.lo > min_length)) return std::nullopt;
  return WedgeTrace{line.x0 + line.lo * along, line.x0 + line.hi * along};
}

/// The point where the line through a trace point `x` and its wedge's apex feature meets the
/// other feature: for a VE wedge, the point y of the occluder edge on the line from the emitter
/// vertex p to x, and p; for an EV wedge, the point e of the emitter edge on the line from x
/// through the occluder vertex v, and v. The critical line runs source point → occluder point →
/// x (`emitter_point`, `occluder_point`).
struct CriticalLine {
  glm::dvec3 emitter_point{0.0}, occluder_point{0.0};
};
inline CriticalLine critical_line(const Wedge& w, std::span<const glm::dvec3> emitter,
                                  const glm::dvec3& x) {
  if (w.kind == Wedge::Kind::vertex_edge) {
    // p = base0 − dir0 (the emitter vertex); y = a + s(b − a) with y − p parallel to x − p.
    const glm::dvec3 p = w.base0 - w.dir0;
    const glm::dvec3 ab = w.base1 - w.base0, px = x - p;
    // Solve (a − p) + s·ab = λ·px in the wedge's plane: s from the cross products' normal part.
    const double den = glm::dot(glm::cross(ab, px), w.normal);
    const double s =
        std::abs(den) > 0.0
            ? std::clamp(-glm::dot(glm::cross(w.base0 - p, px), w.normal) / den, 0.0, 1.0)
            : 0.5;
    return {p, w.base0 + s * ab};
  }
  // EV: the emitter edge e0 → e1 = emitter[f], emitter[f + 1]; e = e0 + s(e1 − e0) on the line
  // from x through v.
  const glm::dvec3 e0 = emitter[w.emitter_feature],
                   e1 = emitter[(w.emitter_feature + 1) % emitter.size()];
  const glm::dvec3 v = w.base0, e01 = e1 - e0, vx = x - v;
  const double den = glm::dot(glm::cross(e01, vx), w.normal);
  const double s =
      std::abs(den) > 0.0 ? std::clamp(-glm::dot(glm::cross(e0 - v, vx), w.normal) / den, 0.0, 1.0)
                          : 0.5;
  return {e0 + s * e01, v};
}

/// The parts of trace `t` of wedge `w` where it is a real boundary: where the critical line
/// from the emitter past the occluder's feature to the trace point is clear of every other
/// surface, `clear(a, b)` saying whether the open segment (a, b) is (the surfaces it grazes, the
/// occluder at its feature and the receiver at the point, must not count: a caller's rays are
/// offset from both ends). Sampled at `samples` points along the trace, each change between clear
/// and blocked then bisected to `tolerance` of the trace's length; returns the clear parts as
/// parameter intervals [u0, u1] ⊂ [0, 1] from t.a to t.b.
template <class Clear>
std::vector<std::pair<double, double>> clear_parts(const Wedge& w,
                                                   std::span<const glm::dvec3> emitter,
                                                   const WedgeTrace& t, Clear&& clear,
                                                   int samples = 16, double tolerance = 1e-4) {
  auto is_clear = [&](double u) {
    const glm::dvec3 x = t.a + u * (t.b - t.a);
    const CriticalLine c = critical_line(w, emitter, x);
    return clear(c.emitter_point, c.occluder_point) && clear(c.occluder_point, x);
  };
  std::vector<std::pair<double, double>> out;
  const int n = std::max(samples, 2);
  double start = 0.0;
  bool was = is_clear(0.0);
  for (int i = 1; i < n; ++i) {
    const double u = double(i) / double(n - 1);
    const bool now = is_clear(u);
    if (now == was) continue;
    double lo = double(i - 1) / double(n - 1), hi = u;  // was at lo, now at hi
    while (hi - lo > tolerance) {
      const double mid = 0.5 * (lo + hi);
      (is_clear(mid) == was ? lo : hi) = mid;
    }
    const double edge = 0.5 * (lo + hi);
    if (was) out.emplace_back(start, edge);
    start = edge;
    was = now;
  }
  if (was) out.emplace_back(start, 1.0);
  return out;
}

}  // namespace hrad
