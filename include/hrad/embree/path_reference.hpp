// An independent reference for the radiosity B(x) at any surface point: a Monte Carlo random walk
// that knows nothing of the patch hierarchy, unbiased for the continuous diffuse problem
//   B(x) = E(x) + ρ(x) ∫ B(y)/π · cos θx cos θy / r² · V(x, y) dA(y)
// (the rendering equation restricted to Lambertian surfaces; Kajiya 1986). Each path starts at x
// and estimates the irradiance there from the emitters twice: by next-event estimation (one shadow
// ray to a point on an emitter chosen by power, then by area) and by a cosine-weighted bounce that
// hits an emitter, the two weighted by the power heuristic of multiple importance sampling (Veach
// & Guibas 1995), so that neither the corner singularity of area sampling (cos cos / r² as the
// point nears an emitting wall: unbounded variance) nor small bright emitters (which bounces
// rarely hit) spoil it. The bounce's hit point repeats the same with the path's throughput
// multiplied by its reflectance; Russian roulette ends paths without bias (Arvo & Kirk 1990). Per
// point it reports the mean over its paths and the standard error of that mean.
//
// It lets a user check their own solution (benchmarks/ measures every solver's error with it), and
// it is tested against closed forms: the furnace E/(1 − ρ), direct light from a square.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <vector>

#include <glm/common.hpp>
#include <glm/exponential.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/check.hpp"
#include "hrad/core/hemisphere.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/material.hpp"
#include "hrad/core/random.hpp"
#include "hrad/core/region_sampler.hpp"
#include "hrad/embree/visibility.hpp"

namespace hrad {

/// How PathReference samples.
///
/// | field         | type     | default | meaning                                                 |
/// |---------------|----------|---------|---------------------------------------------------------|
/// | paths         | int      | 1024    | random walks per point                                  |
/// | roulette_from | int      | 3       | bounces before Russian roulette may end a path          |
/// | max_bounces   | int      | 100000  | a hard stop (ρ = 1 in a closed room has no end); a path |
/// |               |          |         | that reaches it is cut: the light of more bounces than  |
/// |               |          |         | that is missing (max_bounces = 1: direct light only)    |
/// | seed          | uint64   | 0       | the stream of every point's generator                   |
struct PathReferenceOptions {
  int paths = 1024;
  int roulette_from = 3;
  int max_bounces = 100000;
  std::uint64_t seed = 0;
};

/// One point's estimate: the mean of its paths and the standard error of the mean, per channel,
/// in W/m².
struct ReferenceEstimate {
  glm::dvec3 mean{0.0};
  glm::dvec3 std_error{0.0};
  int paths = 0;
};

/// The reference estimator over a scene's faces and materials (InputFace::material indexes
/// `materials`), traced on `visibility` (built from the same faces). The faces, materials and
/// visibility must outlive it. Thread-safe: every query is const and seeds its own generator.
class PathReference {
 public:
  PathReference(const EmbreeVisibility& visibility, std::span<const InputFace> faces,
                std::span<const Material> materials, PathReferenceOptions options = {})
      : vis_(&visibility),
        faces_(faces),
        materials_(materials),
        options_(options),
        face_of_triangle_(triangulate(faces).face_of_triangle) {
    HRAD_CHECK_GT(options.paths, 0);
    HRAD_CHECK_GE(options.roulette_from, 0);
    HRAD_CHECK_GT(options.max_bounces, 0);
    HRAD_CHECK_MSG(face_of_triangle_.size() == visibility.triangle_count(),
                   "PathReference: the faces make " << face_of_triangle_.size()
                                                    << " triangles, the EmbreeVisibility holds "
                                                    << visibility.triangle_count());
    // The emitting sides, chosen in proportion to their power A·(mean of E).
    emitter_of_.assign(faces.size() * 2, -1);
    for (std::uint32_t f = 0; f < faces.size(); ++f) {
      HRAD_CHECK_LT(faces[f].material, materials.size());
      const Material& m = materials[faces[f].material];
      if (!m.emits()) continue;
      const glm::dvec3 e(m.emission());
      const double w = double(faces[f].area) * (e.x + e.y + e.z);
      for (int side = 0; side < (m.double_sided ? 2 : 1); ++side) {
        emitter_of_[2 * f + std::size_t(side)] = int(emitters_.size());
        emitters_.push_back({f, side == 1, RegionSampler(faces[f].vertices())});
        total_ += w;
        cdf_.push_back(total_);
      }
    }
  }

  /// B at point p of face `face` (its back side when `back`, for a double-sided face; the back of
  /// a one-sided face is black), from options.paths walks seeded by (stream, options.seed).
  ReferenceEstimate radiosity(std::uint32_t face, const glm::vec3& p, bool back,
                              std::uint64_t stream) const {
    HRAD_CHECK_LT(face, faces_.size());
    ReferenceEstimate r;
    r.paths = options_.paths;
    const Material& m = materials_[faces_[face].material];
    if (back && !m.double_sided) return r;
    const glm::dvec3 e(m.emission()), rho(m.reflectance);
    const glm::vec3 n = back ? -faces_[face].normal : faces_[face].normal;
    Pcg32 rng(mix64(stream), options_.seed);
    glm::dvec3 sum(0.0), sum_sq(0.0);
    for (int k = 0; k < options_.paths; ++k) {
      const glm::dvec3 b = e + rho * irradiance(face, p, n, rng);
      sum += b;
      sum_sq += b * b;
    }
    const double count = double(options_.paths);
    r.mean = sum / count;
    if (options_.paths > 1) {
      const glm::dvec3 var = glm::max(sum_sq / count - r.mean * r.mean, glm::dvec3(0.0)) *
                             (count / (count - 1.0));
      r.std_error = glm::sqrt(var / count);
    }
    return r;
  }

  /// A stream for a point: its coordinates' bits mixed, so a point gets the same estimate in any
  /// order and on any thread.
  static std::uint64_t stream_of(std::uint32_t face, const glm::vec3& p) {
    auto bits = [](float f) { return std::uint64_t(std::bit_cast<std::uint32_t>(f)); };
    return mix64(mix64(mix64(bits(p.x) ^ (std::uint64_t(face) << 32)) ^ bits(p.y)) ^ bits(p.z));
  }

  const PathReferenceOptions& options() const { return options_; }

 private:
  struct Emitter {
    std::uint32_t face;
    bool back;
    RegionSampler region;  ///< uniform points on the face, made once (every path vertex uses it)
  };

  // The probability density, per unit solid angle seen from p, that next-event estimation picks
  // point y of emitting side `e` at distance² r2, its cosine there cos_y.
  double light_pdf(int e, double r2, double cos_y) const {
    const std::size_t i = std::size_t(e);
    return pick_probability(i) / double(faces_[emitters_[i].face].area) * r2 / cos_y;
  }
  // The probability that next-event estimation picks emitting side i.
  double pick_probability(std::size_t i) const {
    return (cdf_[i] - (i > 0 ? cdf_[i - 1] : 0.0)) / total_;
  }

  // One sample of the irradiance at p (on `face`, receiving on the side of n).
  glm::dvec3 irradiance(std::uint32_t face, glm::vec3 p, glm::vec3 n, Pcg32& rng) const {
    glm::dvec3 h(0.0), throughput(1.0);
    for (int bounce = 0;; ++bounce) {
      // At the last vertex no bounce follows to take the other share of the emitters' light:
      // next-event estimation takes it all.
      const bool last = bounce + 1 >= options_.max_bounces;
      h += throughput * direct(p, n, rng, !last);
      if (last) break;
      // The bounce: a cosine-weighted direction (Malley), its first hit.
      const glm::vec3 d = cosine_direction(n, rng);
      std::uint32_t hit_face = 0;
      glm::vec3 q;
      if (!trace(face, p, d, hit_face, q)) break;  // escaped
      const bool back = glm::dot(d, faces_[hit_face].normal) > 0.0f;
      const Material& m = materials_[faces_[hit_face].material];
      if (back && !m.double_sided) break;  // the back of a one-sided face absorbs
      if (const int e = emitter_of_[2 * std::size_t(hit_face) + (back ? 1 : 0)]; e >= 0) {
        // The bounce found an emitter: π L_e, weighted against next-event estimation's density.
        const glm::dvec3 dq = glm::dvec3(q) - glm::dvec3(p);
        const double r2 = glm::dot(dq, dq);
        const double cos_p = std::max(0.0, double(glm::dot(d, n)));
        const double cos_y = std::abs(double(glm::dot(d, faces_[hit_face].normal)));
        if (r2 > 0.0 && cos_y > 0.0 && cos_p > 0.0) {
          const double pb = cos_p / std::numbers::pi, pl = light_pdf(e, r2, cos_y);
          h += throughput * glm::dvec3(m.emission()) * (pb * pb / (pb * pb + pl * pl));
        }
      }
      throughput *= glm::dvec3(m.reflectance);
      if (bounce + 1 >= options_.roulette_from) {
        const double survive = std::min(1.0, std::max({throughput.x, throughput.y, throughput.z}));
        if (!(survive > 0.0) || double(rng.uniform_float()) >= survive) break;
        throughput /= survive;
      }
      face = hit_face;
      p = q;
      n = back ? -faces_[hit_face].normal : faces_[hit_face].normal;
    }
    return h;
  }

  // Next-event estimation: one point on one emitter, with its shadow ray. The estimate of
  // ∫ L_e cos θp cos θy / r² V dA over all emitters, weighted against the bounce's density.
  glm::dvec3 direct(const glm::vec3& p, const glm::vec3& n, Pcg32& rng, bool weighted) const {
    if (emitters_.empty()) return glm::dvec3(0.0);
    const double u = double(rng.uniform_float()) * total_;
    const std::size_t i =
        std::min(std::size_t(std::upper_bound(cdf_.begin(), cdf_.end(), u) - cdf_.begin()),
                 emitters_.size() - 1);
    const Emitter& em = emitters_[i];
    const InputFace& f = faces_[em.face];
    const double pdf_pick = pick_probability(i);
    const glm::vec3 y = em.region.map({rng.uniform_float(), rng.uniform_float()});
    const glm::vec3 ny = em.back ? -f.normal : f.normal;
    const glm::dvec3 d = glm::dvec3(y) - glm::dvec3(p);
    const double r2 = glm::dot(d, d);
    if (!(r2 > 0.0)) return glm::dvec3(0.0);
    const double r = std::sqrt(r2);
    const double cos_p = glm::dot(glm::dvec3(n), d) / r, cos_y = -glm::dot(glm::dvec3(ny), d) / r;
    if (cos_p <= 0.0 || cos_y <= 0.0) return glm::dvec3(0.0);
    if (!vis_->visible(p, y)) return glm::dvec3(0.0);
    const glm::dvec3 le = glm::dvec3(materials_[f.material].emission()) / std::numbers::pi;
    const double pl = light_pdf(int(i), r2, cos_y), pb = cos_p / std::numbers::pi;
    const double weight = weighted ? pl * pl / (pl * pl + pb * pb) : 1.0;
    return le * (cos_p * cos_y / r2 * double(f.area) / pdf_pick) * weight;
  }

  // The first face a ray from p (on `face`) meets; a hit on `face` itself (rounding, for a ray
  // that leaves a plane at a grazing angle) is stepped over.
  bool trace(std::uint32_t face, const glm::vec3& p, const glm::vec3& d, std::uint32_t& hit_face,
             glm::vec3& q) const {
    float tnear = vis_->ray_offset();
    for (int tries = 0; tries < 4; ++tries) {
      const auto hit = vis_->nearest_hit(p, d, tnear);
      if (!hit) return false;
      hit_face = face_of_triangle_[hit->triangle];
      if (hit_face != face) {
        q = p + hit->t * d;
        return true;
      }
      tnear = hit->t + vis_->ray_offset();
    }
    return false;
  }

  static glm::vec3 cosine_direction(const glm::vec3& n, Pcg32& rng) {
    const float u1 = rng.uniform_float(), u2 = rng.uniform_float();
    return glm::normalize(hrad::cosine_direction(n, tangent_frame(n), u1, u2));
  }

  const EmbreeVisibility* vis_;
  std::span<const InputFace> faces_;
  std::span<const Material> materials_;
  PathReferenceOptions options_;
  std::vector<std::uint32_t> face_of_triangle_;
  std::vector<Emitter> emitters_;
  std::vector<int> emitter_of_;  ///< per face side (2f, 2f + 1): its index in emitters_, or −1
  std::vector<double> cdf_;
  double total_ = 0.0;
};

}  // namespace hrad
