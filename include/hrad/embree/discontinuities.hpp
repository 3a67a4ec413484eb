// The discontinuity segments of a scene (Heckbert 1992; Lischinski, Tampieri and Greenberg
// 1992): for the emitters that carry enough of the power, the traces of their critical surfaces
// with every occluder on every receiver that kept where Embree finds the critical line clear
// (discontinuity/wedge.hpp), and the contact lines where a face touches or pierces another
// (discontinuity/contact.hpp); each weighed by what leaving it to the hierarchy would cost
// (discontinuity/segment.hpp), heaviest first. What the discontinuity mesher cuts its receivers
// along (openmesh/discontinuity_mesh.hpp).
//
// Cost: the shadow boundaries take every emitter kept × every other face × every receiver × 32
// wedges, each traced and its clear parts sampled by rays: scenes of hundreds of faces (the
// Cornell box's 17 in 5 ms, the furnished room's 87 in 20 ms), not 10⁵, so `max_faces` refuses
// more (the counts say so). Contacts are found among faces whose boxes touch, by a sweep, at
// any size. `max_segments` keeps the heaviest.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/check.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/material.hpp"
#include "hrad/discontinuity/contact.hpp"
#include "hrad/discontinuity/segment.hpp"
#include "hrad/discontinuity/wedge.hpp"
#include "hrad/embree/visibility.hpp"
#include "hrad/form_factor/point_polygon.hpp"

namespace hrad {

struct DiscontinuityOptions {
  /// Which segments: the emitters' critical surfaces' traces (shadow boundaries), and the
  /// contact lines.
  bool shadows = true;
  bool contacts = true;
  /// An emitter's share of the emitted power (E·A, channels' mean) below which its critical
  /// surfaces are not traced.
  double min_power_share = 0.01;
  /// Points along a trace at which its critical line is tested, and the bisection's tolerance
  /// (a share of the trace's length) at each change (clear_parts).
  int samples = 16;
  double tolerance = 1e-4;
  /// Distance, relative to the scene's size, within which a face's edge lies on another's plane.
  double contact_tolerance = 1e-6;
  /// The most segments kept, the heaviest; the rest are counted in `skipped`.
  std::size_t max_segments = 1'000'000;
  /// Scenes of more faces are not searched for shadow boundaries (that search is O(emitters ×
  /// faces²)): `skipped_faces` says so. Contacts are searched at any size (faces whose boxes
  /// touch: O(n log n) for a scene whose faces are not all piled in one place).
  std::size_t max_faces = 4096;
};

/// The discontinuity segments of `faces` (see the header's comment). The emitters are the faces
/// whose material emits, their front side only. `vis` may be null when options.shadows is off
/// (contacts need no rays), which saves a caller the BVH.
inline DiscontinuitySet find_discontinuities(std::span<const InputFace> faces,
                                             std::span<const Material> materials,
                                             const EmbreeVisibility* vis,
                                             const DiscontinuityOptions& options = {}) {
  HRAD_CHECK_MSG(vis != nullptr || !options.shadows,
                 "find_discontinuities: the shadow boundaries need a visibility");
  const auto t0 = std::chrono::steady_clock::now();
  DiscontinuitySet out;
  std::vector<std::vector<glm::dvec3>> poly(faces.size());  // each face's corners, in double
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (const glm::vec3& p : faces[f].vertices()) poly[f].emplace_back(p);
  std::vector<DiscontinuitySegment> found;
  double size = 0.0, total_power = 0.0;
  glm::dvec3 lo(HUGE_VAL), hi(-HUGE_VAL);
  auto mean = [](const glm::vec3& v) { return (double(v.x) + double(v.y) + double(v.z)) / 3.0; };
  for (const InputFace& f : faces) {
    for (const glm::vec3& p : f.vertices()) {
      lo = glm::min(lo, glm::dvec3(p));
      hi = glm::max(hi, glm::dvec3(p));
    }
    total_power += double(f.area) * mean(materials[f.material].emission());
  }
  if (!faces.empty()) size = glm::length(hi - lo);
  // The emitters that matter.
  std::vector<std::uint32_t> emitters;
  for (std::uint32_t e = 0; e < faces.size(); ++e) {
    const double power = double(faces[e].area) * mean(materials[faces[e].material].emission());
    if (power > 0.0 && power >= options.min_power_share * total_power) emitters.push_back(e);
  }
  // What the light of emitter e at the middle of s is worth (discontinuity/segment.hpp).
  auto weigh = [&](DiscontinuitySegment& s, std::span<const std::uint32_t> from) {
    const InputFace& r = faces[s.receiver];
    const glm::dvec3 m = 0.5 * (s.a + s.b);
    double light = 0.0;
    for (std::uint32_t e : from)
      light += mean(materials[faces[e].material].emission()) *
               point_polygon_form_factor<double>(m, glm::dvec3(r.normal), faces[e].vertices());
    s.weight = total_power > 0.0 ? mean(materials[r.material].reflectance) * light *
                                       glm::distance(s.a, s.b) * std::sqrt(double(r.area)) /
                                       total_power
                                 : 0.0;
  };
  // Contacts: each face against the plane of every face whose bounding box its own touches,
  // found by a sweep along x.
  if (options.contacts) {
    const double tol = options.contact_tolerance * size;
    std::vector<glm::dvec3> box_lo(faces.size()), box_hi(faces.size());
    std::vector<std::uint32_t> order(faces.size());
    for (std::uint32_t f = 0; f < faces.size(); ++f) {
      box_lo[f] = glm::dvec3(HUGE_VAL);
      box_hi[f] = glm::dvec3(-HUGE_VAL);
      for (const glm::dvec3& p : poly[f]) {
        box_lo[f] = glm::min(box_lo[f], p - tol);
        box_hi[f] = glm::max(box_hi[f], p + tol);
      }
      order[f] = f;
    }
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
      return box_lo[a].x < box_lo[b].x || (box_lo[a].x == box_lo[b].x && a < b);
    });
    auto touch = [&](std::uint32_t r, std::uint32_t o) {
      const std::optional<WedgeTrace> c =
          contact(poly[o], poly[r], glm::dvec3(faces[r].normal), tol);
      if (!c) return;
      DiscontinuitySegment s{c->a, c->b, r, o, o, DiscontinuitySegment::Kind::contact, 0, 0};
      weigh(s, emitters);
      found.push_back(s);
    };
    for (std::size_t i = 0; i < order.size(); ++i)
      for (std::size_t j = i + 1; j < order.size() && box_lo[order[j]].x <= box_hi[order[i]].x;
           ++j) {
        const std::uint32_t a = order[i], b = order[j];
        if (box_lo[a].y > box_hi[b].y || box_lo[b].y > box_hi[a].y || box_lo[a].z > box_hi[b].z ||
            box_lo[b].z > box_hi[a].z)
          continue;
        touch(a, b);
        touch(b, a);
      }
  }
  if (options.shadows && faces.size() > options.max_faces) {
    out.skipped_faces = faces.size();
    emitters.clear();
  }
  if (options.shadows) out.emitters = emitters.size();
  // Critical surfaces of the emitters that matter.
  for (const std::uint32_t e : options.shadows ? emitters : std::vector<std::uint32_t>{}) {
    const std::vector<glm::dvec3>& emitter = poly[e];
    const glm::dvec3 ne(faces[e].normal);
    for (std::uint32_t o = 0; o < faces.size(); ++o) {
      if (o == e) continue;
      const std::vector<Wedge> ws = wedges(emitter, ne, poly[o]);
      out.wedges += ws.size();
      for (std::uint32_t r = 0; r < faces.size(); ++r) {
        if (r == e || r == o) continue;
        const std::vector<glm::dvec3>& receiver = poly[r];
        const glm::dvec3 nr(faces[r].normal);
        // A receiver every point of the emitter is behind sees none of it.
        bool lit = false;
        for (const glm::dvec3& p : emitter) lit = lit || glm::dot(nr, p - receiver[0]) > 0.0;
        if (!lit) continue;
        for (const Wedge& w : ws) {
          const std::optional<WedgeTrace> t = trace(w, receiver, nr, 1e-9 * size);
          if (!t) continue;
          ++out.traces;
          const auto clear = [&](const glm::dvec3& a, const glm::dvec3& b) {
            return vis->visible(glm::vec3(a), glm::vec3(b));
          };
          const auto parts =
              clear_parts(w, emitter, *t, clear, options.samples, options.tolerance);
          if (parts.empty()) ++out.blocked;
          const auto kind = w.kind == Wedge::Kind::vertex_edge
                                ? DiscontinuitySegment::Kind::vertex_edge
                                : DiscontinuitySegment::Kind::edge_vertex;
          for (const auto& [u0, u1] : parts) {
            DiscontinuitySegment s{t->a + u0 * (t->b - t->a), t->a + u1 * (t->b - t->a), r, o, e,
                                   kind, w.emitter_feature, w.occluder_feature};
            weigh(s, std::span<const std::uint32_t>(&e, 1));
            found.push_back(s);
          }
        }
      }
    }
  }
  // The same segment twice (an edge two faces of an occluder share makes its wedges twice; two
  // faces meeting a floor along one line) is kept once, the heavier; then heaviest first.
  std::stable_sort(found.begin(), found.end(),
                   [](const DiscontinuitySegment& x, const DiscontinuitySegment& y) {
                     return x.receiver < y.receiver ||
                            (x.receiver == y.receiver && x.weight > y.weight);
                   });
  const double same = 1e-7 * size;
  auto equal = [&](const DiscontinuitySegment& x, const DiscontinuitySegment& y) {
    return (glm::distance(x.a, y.a) <= same && glm::distance(x.b, y.b) <= same) ||
           (glm::distance(x.a, y.b) <= same && glm::distance(x.b, y.a) <= same);
  };
  std::vector<DiscontinuitySegment> kept;
  for (std::size_t i = 0, first = 0; i < found.size(); ++i) {
    if (i > 0 && found[i].receiver != found[i - 1].receiver) first = kept.size();
    bool twice = false;
    for (std::size_t k = first; k < kept.size() && !twice; ++k) twice = equal(kept[k], found[i]);
    if (twice)
      ++out.duplicates;
    else
      kept.push_back(found[i]);
  }
  std::stable_sort(kept.begin(), kept.end(),
                   [](const DiscontinuitySegment& x, const DiscontinuitySegment& y) {
                     return x.weight > y.weight;
                   });
  if (kept.size() > options.max_segments) {
    out.skipped = kept.size() - options.max_segments;
    kept.resize(options.max_segments);
  }
  out.segments = std::move(kept);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

/// As above, with Embree's rays for the shadow boundaries.
inline DiscontinuitySet find_discontinuities(std::span<const InputFace> faces,
                                             std::span<const Material> materials,
                                             const EmbreeVisibility& vis,
                                             const DiscontinuityOptions& options = {}) {
  return find_discontinuities(faces, materials, &vis, options);
}

}  // namespace hrad
