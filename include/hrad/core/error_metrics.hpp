// How far a solution is from a reference, on the same points (benchmarks/tradeoff.cpp uses it;
// a user can too): relative L2 and L∞ errors per RGB channel and for luminance, with the reference's
// own noise floor beside them, so that an error below the noise is not mistaken for one above it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/check.hpp"
#include "hrad/core/color.hpp"

namespace hrad {

/// Errors of a solution s against a reference r over n points of equal weight (area-stratified
/// points, or the pixels of an image):
/// - `l2` = √(Σ (s − r)² / Σ r²) per channel, `l2_luminance` the same on luminance;
/// - `linf` = max |s − r| / max |r| per channel (relative to the brightest reference value, so a
///   point where the reference is near 0 does not blow up), `linf_luminance` the same;
/// - `noise_l2` = √(Σ σ² / Σ r²) per channel and `noise_l2_luminance`: what the reference's own
///   standard errors σ alone would give as l2 (0 when no σ is given; for luminance, with the
///   bound Σ w σ on each point's luminance error). An l2 near it is not
///   resolved; `corrected_l2_luminance` = √(max(0, l2² − noise²)) removes the noise in quadrature
///   (the reference's errors being independent of the solution's).
struct ErrorMetrics {
  glm::dvec3 l2{0.0}, linf{0.0}, noise_l2{0.0};
  double l2_luminance = 0.0, linf_luminance = 0.0, noise_l2_luminance = 0.0;
  double corrected_l2_luminance = 0.0;
  std::size_t points = 0;
};

/// The ErrorMetrics of `solution` against `reference` (same size), with the reference's standard
/// errors `reference_std_error` (same size, or empty).
inline ErrorMetrics compare(std::span<const glm::dvec3> solution,
                            std::span<const glm::dvec3> reference,
                            std::span<const glm::dvec3> reference_std_error = {}) {
  HRAD_CHECK_EQ(solution.size(), reference.size());
  HRAD_CHECK(reference_std_error.empty() || reference_std_error.size() == reference.size());
  ErrorMetrics m;
  m.points = reference.size();
  glm::dvec3 d2(0.0), r2(0.0), s2(0.0), dmax(0.0), rmax(0.0);
  double dl2 = 0.0, rl2 = 0.0, sl2 = 0.0, dlmax = 0.0, rlmax = 0.0;
  for (std::size_t i = 0; i < reference.size(); ++i) {
    const glm::dvec3 d = solution[i] - reference[i];
    d2 += d * d;
    r2 += reference[i] * reference[i];
    dmax = glm::max(dmax, glm::abs(d));
    rmax = glm::max(rmax, glm::abs(reference[i]));
    const double dl = luminance(solution[i]) - luminance(reference[i]);
    const double rl = luminance(reference[i]);
    dl2 += dl * dl;
    rl2 += rl * rl;
    dlmax = std::max(dlmax, std::abs(dl));
    rlmax = std::max(rlmax, std::abs(rl));
    if (!reference_std_error.empty()) {
      const glm::dvec3& s = reference_std_error[i];
      s2 += s * s;
      // Luminance is linear, and the channels of one path are correlated: its standard error is
      // at most Σ w σ over the channels (Cauchy-Schwarz; equal when they are fully correlated, as
      // they nearly are for the paths of one point). The bound is used.
      const double sl = luminance(s);
      sl2 += sl * sl;
    }
  }
  auto ratio = [](double a, double b) { return b > 0.0 ? a / b : 0.0; };
  for (int c = 0; c < 3; ++c) {
    m.l2[c] = std::sqrt(ratio(d2[c], r2[c]));
    m.linf[c] = ratio(dmax[c], rmax[c]);
    m.noise_l2[c] = std::sqrt(ratio(s2[c], r2[c]));
  }
  m.l2_luminance = std::sqrt(ratio(dl2, rl2));
  m.linf_luminance = ratio(dlmax, rlmax);
  m.noise_l2_luminance = std::sqrt(ratio(sl2, rl2));
  m.corrected_l2_luminance = std::sqrt(std::max(
      0.0, m.l2_luminance * m.l2_luminance - m.noise_l2_luminance * m.noise_l2_luminance));
  return m;
}

}  // namespace hrad
