// The discontinuity segments of a scene (Heckbert 1992; Lischinski, Tampieri and Greenberg
// 1992): for the emitters that carry enough of the power, the traces of their critical surfaces
// with every occluder on every receiver that kept where Embree finds the critical line clear
// (discontinuity/wedge.hpp), and the contact lines where a face touches or pierces another
// (discontinuity/contact.hpp). What a discontinuity mesher cuts its receivers along.
//
// Cost: every emitter kept × every other face × every receiver × 32 wedges, each traced and
// its clear parts sampled by rays; contacts for every pair of faces. So it is for scenes of
// hundreds of faces, not 10⁵ (what the light needs is for the mesher to choose: issue 16 goes
// on); `max_segments` bounds the result and the counts say what it skipped.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/input_face.hpp"
#include "hrad/core/material.hpp"
#include "hrad/discontinuity/contact.hpp"
#include "hrad/discontinuity/wedge.hpp"
#include "hrad/embree/visibility.hpp"

namespace hrad {

struct DiscontinuityOptions {
  /// An emitter's share of the emitted power (E·A, channels' mean) below which its critical
  /// surfaces are not traced.
  double min_power_share = 0.01;
  /// Points along a trace at which its critical line is tested, and the bisection's tolerance
  /// (a share of the trace's length) at each change (clear_parts).
  int samples = 16;
  double tolerance = 1e-4;
  /// Distance, relative to the scene's size, within which a face's edge lies on another's plane.
  double contact_tolerance = 1e-6;
  /// The most segments kept; what would come after is counted in `skipped`.
  std::size_t max_segments = 1'000'000;
};

/// One segment on a receiver face where the irradiance has a discontinuity.
struct DiscontinuitySegment {
  enum class Kind : std::uint8_t { vertex_edge, edge_vertex, contact };
  glm::dvec3 a{0.0}, b{0.0};
  std::uint32_t receiver = 0;  ///< input face it lies on
  std::uint32_t occluder = 0;  ///< input face whose edge or vertex makes it
  std::uint32_t emitter = 0;   ///< input face whose light it bounds (the occluder for a contact)
  Kind kind = Kind::contact;
  /// The wedge's features (Wedge::emitter_feature, occluder_feature); 0 for a contact.
  std::uint32_t emitter_feature = 0, occluder_feature = 0;
};

struct DiscontinuitySet {
  std::vector<DiscontinuitySegment> segments;
  std::size_t emitters = 0;  ///< emitters traced
  std::size_t wedges = 0;    ///< critical surfaces made
  std::size_t traces = 0;    ///< wedge–receiver pairs that met
  std::size_t blocked = 0;   ///< traces whose critical lines were blocked all along
  std::size_t skipped = 0;   ///< segments past max_segments
  double seconds = 0.0;
};

/// The discontinuity segments of `faces` (see the header's comment). The emitters are the faces
/// whose material emits, their front side only.
inline DiscontinuitySet find_discontinuities(std::span<const InputFace> faces,
                                             std::span<const Material> materials,
                                             const EmbreeVisibility& vis,
                                             const DiscontinuityOptions& options = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  DiscontinuitySet out;
  std::vector<std::vector<glm::dvec3>> poly(faces.size());  // each face's corners, in double
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (const glm::vec3& p : faces[f].vertices()) poly[f].emplace_back(p);
  auto keep = [&](DiscontinuitySegment s) {
    if (out.segments.size() < options.max_segments)
      out.segments.push_back(s);
    else
      ++out.skipped;
  };
  double size = 0.0, total_power = 0.0;
  glm::dvec3 lo(HUGE_VAL), hi(-HUGE_VAL);
  for (const InputFace& f : faces) {
    for (const glm::vec3& p : f.vertices()) {
      lo = glm::min(lo, glm::dvec3(p));
      hi = glm::max(hi, glm::dvec3(p));
    }
    const glm::vec3 e = materials[f.material].emission();
    total_power += double(f.area) * (double(e.x) + double(e.y) + double(e.z)) / 3.0;
  }
  if (!faces.empty()) size = glm::length(hi - lo);
  // Contacts: every face against every other's plane.
  for (std::uint32_t r = 0; r < faces.size(); ++r) {
    for (std::uint32_t o = 0; o < faces.size(); ++o) {
      if (o == r) continue;
      const std::optional<WedgeTrace> c =
          contact(poly[o], poly[r], glm::dvec3(faces[r].normal), options.contact_tolerance * size);
      if (c) keep({c->a, c->b, r, o, o, DiscontinuitySegment::Kind::contact, 0, 0});
    }
  }
  // Critical surfaces of the emitters that matter.
  for (std::uint32_t e = 0; e < faces.size(); ++e) {
    const glm::vec3 em = materials[faces[e].material].emission();
    const double power =
        double(faces[e].area) * (double(em.x) + double(em.y) + double(em.z)) / 3.0;
    if (!(power > 0.0) || power < options.min_power_share * total_power) continue;
    ++out.emitters;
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
            return vis.visible(glm::vec3(a), glm::vec3(b));
          };
          const auto parts =
              clear_parts(w, emitter, *t, clear, options.samples, options.tolerance);
          if (parts.empty()) ++out.blocked;
          const auto kind = w.kind == Wedge::Kind::vertex_edge
                                ? DiscontinuitySegment::Kind::vertex_edge
                                : DiscontinuitySegment::Kind::edge_vertex;
          for (const auto& [u0, u1] : parts)
            keep({t->a + u0 * (t->b - t->a), t->a + u1 * (t->b - t->a), r, o, e, kind,
                  w.emitter_feature, w.occluder_feature});
        }
      }
    }
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace hrad
