// Points spread over a scene's surfaces, stratified by area: where solutions are compared with a
// reference (core/error_metrics.hpp, benchmarks/). Each face gets a share of the points in
// proportion to its area (largest remainder), placed one per equal-area stratum of the face
// (RegionSampler), jittered from a seed: the same seed gives the same points.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "hrad/core/check.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/random.hpp"
#include "hrad/core/region_sampler.hpp"

namespace hrad {

/// A point on the front side of a face.
struct SurfaceSample {
  std::uint32_t face = 0;
  glm::vec3 point{0.0f};
};

/// About `count` points over `faces`, stratified by area: face f gets round(count · A_f / A) of
/// them (largest remainder, so the total is exactly `count`), each in its own stratum of the face.
/// Every point has the same area weight A / count, so an unweighted mean over them estimates the
/// area mean. count > 0; faces of zero total area are a programmer error.
inline std::vector<SurfaceSample> stratified_surface_samples(std::span<const InputFace> faces,
                                                             std::size_t count,
                                                             std::uint64_t seed = 0) {
  HRAD_CHECK_GT(count, 0u);
  double total = 0.0;
  for (const InputFace& f : faces) total += f.area;
  HRAD_CHECK_MSG(total > 0.0, "stratified_surface_samples: the faces have no area");
  std::vector<std::size_t> n(faces.size());
  std::vector<std::pair<double, std::uint32_t>> remainder;
  std::size_t given = 0;
  for (std::uint32_t f = 0; f < faces.size(); ++f) {
    const double want = double(count) * faces[f].area / total;
    n[f] = std::size_t(std::floor(want));
    given += n[f];
    remainder.emplace_back(want - std::floor(want), f);
  }
  std::stable_sort(remainder.begin(), remainder.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  for (std::size_t k = 0; given < count; ++k, ++given) ++n[remainder[k % remainder.size()].second];
  std::vector<SurfaceSample> out;
  out.reserve(count);
  for (std::uint32_t f = 0; f < faces.size(); ++f) {
    if (n[f] == 0) continue;
    Pcg32 rng(mix64(seed ^ (std::uint64_t(f) << 20)), seed);
    std::vector<glm::vec3> pts(n[f]);
    RegionSampler(faces[f].vertices()).stratified(rng, pts);
    for (const glm::vec3& p : pts) out.push_back({f, p});
  }
  return out;
}

}  // namespace hrad
