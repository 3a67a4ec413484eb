// What escapes a solution, counted by rays and not by its links: the honest half of the energy
// balance (docs/design.md, "Energy balance").
//
// A solution's own bookkeeping cannot tell its energy error. With B = E + ρH at every leaf, the
// power that leaves the surfaces minus the power that arrives on them equals emitted − absorbed
// by algebra, so "escaped = leaving − arriving" balances to rounding whatever the factors are.
// Here the light leaving each leaf (a Lambertian radiosity B over area A) is followed by
// cosine-distributed rays, and what meets no face, or meets the back of a one-sided face (which
// neither reflects nor absorbs in the model), is counted as escaped. That count never looks at a
// link, so emitted − absorbed − escaped is the solution's real energy error: it is 0 within the
// count's noise for exact factors, and a factor sum that is too large or too small shows.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/check.hpp"
#include "hrad/core/color.hpp"
#include "hrad/core/executor.hpp"
#include "hrad/core/hemisphere.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/material.hpp"
#include "hrad/core/patch_forest.hpp"
#include "hrad/core/random.hpp"
#include "hrad/core/region_sampler.hpp"
#include "hrad/embree/visibility.hpp"

namespace hrad {

/// What measure_escape() does.
///
/// | field    | type     | default  | meaning                                                   |
/// |----------|----------|----------|-----------------------------------------------------------|
/// | rays     | uint64   | 2^19     | rays in all, shared among the leaves by their power A·B   |
/// | replicas | int      | 8        | independent replicas (≥ 2) whose spread is the std. error |
/// | seed     | uint64   | 0        | the stream of every ray (with the leaf's key and replica) |
struct EscapeOptions {
  std::uint64_t rays = std::uint64_t(1) << 19;
  int replicas = 8;
  std::uint64_t seed = 0;
};

/// Power per channel (W) that leaves the surfaces and reaches no face's front: `out` meets no face
/// at all (leaves the scene), `backs` meets the back of a one-sided face first. `standard_error`
/// is that of out + backs, from the replicas. In a closed scene of faces that all face inwards
/// both are exactly 0: no ray can miss.
struct EscapeEstimate {
  glm::dvec3 out{0.0}, backs{0.0};
  glm::dvec3 standard_error{0.0};
  std::uint64_t rays = 0;
  glm::dvec3 escaped() const { return out + backs; }
};

/// Counts what escapes the solution held by `forest` (each leaf's B, constant over the leaf).
///
/// Each replica shoots about options.rays / options.replicas rays. Leaf k's share is
/// r_k = N·w_k / Σw with w_k = A_k·Σ_c B_k,c (its power, channels added), made a whole number
/// n_k = ⌊r_k + u⌋ with u uniform, so the leaves of little power get a ray now and then and none
/// is left out; each ray starts at a point uniform on the leaf (RegionSampler) in a cosine
/// direction about the leaf's side (Malley's method, stratified) and carries A_k·B_k / n_k
/// (A_k·B_k / r_k for a leaf with r_k < 1, which gets its one ray by chance), which keeps the
/// estimate unbiased. Deterministic for given options, whatever the executor's thread count: every
/// leaf's rays are seeded from its key, the replica and options.seed.
///
/// `visibility` must hold `faces` (EmbreeVisibility(faces)), `forest` be built on `faces` and
/// `materials` (one-sided faces' backs are where light is lost). Cost: options.rays nearest-hit
/// queries plus one pass over the leaves per replica.
template <class Traits, class Exec = SerialExecutor>
EscapeEstimate measure_escape(const EmbreeVisibility& visibility, std::span<const InputFace> faces,
                              std::span<const Material> materials,
                              const PatchForest<Traits>& forest, const EscapeOptions& options = {},
                              const Exec& exec = {}) {
  using Color = typename Traits::Color;
  using CT = ColorTraits<Color>;
  HRAD_CHECK_GE(options.replicas, 2);
  HRAD_CHECK_EQ(visibility.triangle_count(), triangulate(faces).indices.size() / 3);
  const std::vector<std::uint32_t> face_of_triangle = triangulate(faces).face_of_triangle;

  std::vector<std::uint32_t> leaves;
  forest.for_each_leaf([&](std::uint32_t i) { leaves.push_back(i); });
  std::vector<double> weight(leaves.size());
  double total = 0.0;
  for (std::size_t k = 0; k < leaves.size(); ++k) {
    const glm::vec3 b = CT::to_rgb(forest.radiosity()[leaves[k]]);
    weight[k] = double(forest.node(leaves[k]).area) *
                std::max(0.0, double(b.x) + double(b.y) + double(b.z));
    total += weight[k];
  }
  EscapeEstimate e;
  if (!(total > 0.0) || options.rays == 0) return e;  // nothing leaves any surface

  const double per_replica = double(options.rays) / double(options.replicas);
  const float offset = visibility.ray_offset();
  struct Tally {
    glm::dvec3 out{0.0}, backs{0.0};
    std::uint64_t rays = 0;
  };
  std::vector<glm::dvec3> replica_sum(std::size_t(options.replicas), glm::dvec3(0.0));
  std::vector<Tally> tally(leaves.size());
  for (int rep = 0; rep < options.replicas; ++rep) {
    exec.for_each(leaves.size(), [&](std::size_t k) {
      Tally t;
      const double share = per_replica * weight[k] / total;  // r_k
      const PatchNode& n = forest.node(leaves[k]);
      Pcg32 rng(pair_seed(n.key, std::uint64_t(rep) + 1, options.seed ^ 0x6573636170652121ull));
      const auto rays = std::uint64_t(std::floor(share + double(rng.uniform_float())));
      if (rays > 0) {
        const glm::vec3 normal = forest.root_of(leaves[k]).normal;
        const auto frame = tangent_frame(normal);
        const RegionSampler region(n.polygon());
        std::uint64_t lost_out = 0, lost_back = 0;
        // The first m² directions jittered on an m × m grid of the (u1, u2) square, the rest
        // uniform: each is still cosine-distributed, and the strata cut the count's variance.
        const auto m = std::uint64_t(std::sqrt(double(rays)));
        for (std::uint64_t i = 0; i < rays; ++i) {
          const glm::vec3 p = region.map({rng.uniform_float(), rng.uniform_float()});
          float u1 = rng.uniform_float(), u2 = rng.uniform_float();
          if (i < m * m) {
            u1 = std::min((float(i / m) + u1) / float(m), 0x1.fffffep-1f);
            u2 = std::min((float(i % m) + u2) / float(m), 0x1.fffffep-1f);
          }
          const glm::vec3 d = cosine_direction(normal, frame, u1, u2);
          // Lifted off the leaf's plane rather than started `offset` along the ray: a point
          // within `offset` of a wall it meets at a corner would otherwise start past the wall,
          // and a closed box would leak at its edges (measured: 1e-4 of the power).
          const auto hit = visibility.nearest_hit(p + offset * normal, d);
          if (!hit) {
            ++lost_out;
          } else {
            const InputFace& f = faces[face_of_triangle[hit->triangle]];
            if (glm::dot(f.normal, d) > 0.0f && !materials[f.material].double_sided) ++lost_back;
          }
        }
        // Each ray's share of the leaf's power: 1/n_k where the leaf gets a ray or more for sure
        // (r_k ≥ 1: the count's mean given n_k is then exact), 1/r_k where it gets one by chance.
        const double per_ray = share >= 1.0 ? 1.0 / double(rays) : 1.0 / share;
        const glm::dvec3 power =
            double(n.area) * glm::dvec3(CT::to_rgb(forest.radiosity()[leaves[k]])) * per_ray;
        t.out = power * double(lost_out);
        t.backs = power * double(lost_back);
        t.rays = rays;
      }
      tally[k] = t;
    });
    // Summed in leaf order, so the result does not depend on the threads.
    for (const Tally& t : tally) {
      e.out += t.out;
      e.backs += t.backs;
      e.rays += t.rays;
      replica_sum[std::size_t(rep)] += t.out + t.backs;
    }
  }
  const double m = double(options.replicas);
  e.out /= m;
  e.backs /= m;
  glm::dvec3 var(0.0);
  for (const glm::dvec3& s : replica_sum) {
    const glm::dvec3 d = s - e.escaped();
    var += d * d / (m - 1.0);
  }
  e.standard_error = glm::sqrt(var / m);
  return e;
}

}  // namespace hrad
