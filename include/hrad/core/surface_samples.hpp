// Points spread over a scene's surfaces, stratified by area: where solutions are compared with a
// reference (core/error_metrics.hpp, benchmarks/). The number of points of each face comes from
// systematic sampling along the faces' cumulative area (one random offset, then every A / count),
// so a face gets the floor or the ceiling of its share and every point stands for the same area
// in expectation, small faces included; within a face the points are one per equal-area stratum
// (RegionSampler), jittered. The same seed gives the same points.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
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

/// Exactly `count` points over `faces`, stratified by area (see above): face f gets
/// ⌊(C_f + A_f)·count/A + u⌋ − ⌊C_f·count/A + u⌋ of them, C_f the area of the faces before it and
/// u one uniform offset, so that an unweighted mean over the points is an unbiased estimate of
/// the area mean. count > 0; faces of zero total area are a programmer error.
inline std::vector<SurfaceSample> stratified_surface_samples(std::span<const InputFace> faces,
                                                             std::size_t count,
                                                             std::uint64_t seed = 0) {
  HRAD_CHECK_GT(count, 0u);
  double total = 0.0;
  for (const InputFace& f : faces) total += f.area;
  HRAD_CHECK_MSG(total > 0.0, "stratified_surface_samples: the faces have no area");
  Pcg32 offset_rng(mix64(seed ^ 0x73797374656d6174ull), seed);
  const double u = double(offset_rng.uniform_float());
  std::vector<std::size_t> n(faces.size());
  double before = 0.0;
  for (std::uint32_t f = 0; f < faces.size(); ++f) {
    const double a = before * double(count) / total, b = (before + faces[f].area) * double(count) / total;
    n[f] = std::size_t(std::floor(b + u) - std::floor(a + u));
    before += faces[f].area;
  }
  // Rounding of the cumulative sum can leave the last face one point off: the total is exact.
  std::size_t given = 0;
  for (const std::size_t k : n) given += k;
  for (std::uint32_t f = std::uint32_t(faces.size()); given != count && f-- > 0;) {
    if (given < count) {
      ++n[f];
      ++given;
    } else if (n[f] > 0) {
      --n[f];
      --given;
    }
  }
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
