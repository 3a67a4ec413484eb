// The point-to-disk approximation of the form factor from a differential area to a small source
// (Wallace, Elmquist & Haines 1989, "A ray tracing algorithm for progressive radiosity",
// SIGGRAPH): the source is replaced by a disk of the same area, seen along its axis.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>
#include <type_traits>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace hrad {

/// Approximate unoccluded form factor from a differential area at `x` (unit normal `nx`) to a
/// source of area `area` centred at `y` (unit normal `ny`):
///
///     F ≈ A cosθ_x cosθ_y / (π r² + A),   r = |y - x|,
///     cosθ_x = max(0, nx·(y - x)/r),  cosθ_y = max(0, ny·(x - y)/r).
///
/// It is the exact factor to a disk of area A seen along its axis (A = πa² gives a²/(a² + r²)),
/// and tends to the point-to-point kernel A cosθ_x cosθ_y / (π r²) as r grows; unlike that kernel
/// it stays below 1 as r → 0, which is why Wallace et al. use it for each of the n samples of a
/// source (each with A/n).
///
/// - `x`, `nx`: the receiving point and its unit normal (the side it receives on).
/// - `y`, `ny`: the source's centre and its unit normal (the side it emits on); one-sided: a
///   receiver behind the source, or a source behind the receiver, gives 0.
/// - `area`: the source's area in scene units squared (>= 0).
/// - Coincident points (r = 0) give 0, since the directions are undefined.
/// - Arithmetic in `Real`; the result is dimensionless, in [0, 1).
///
/// Pure function, thread-safe. Occlusion is the caller's (Wallace et al. multiply by a ray-cast
/// visibility of 0 or 1 per sample).
template <class Real = double>
Real point_disk_form_factor(const std::type_identity_t<glm::vec<3, Real>>& x,
                            const std::type_identity_t<glm::vec<3, Real>>& nx,
                            const std::type_identity_t<glm::vec<3, Real>>& y,
                            const std::type_identity_t<glm::vec<3, Real>>& ny, Real area) {
  const glm::vec<3, Real> d = y - x;
  const Real r2 = glm::dot(d, d);
  if (!(r2 > Real(0))) return Real(0);
  // cosθ_x cosθ_y r² from the unnormalised direction: one division instead of two square roots.
  const Real cx_r = std::max(Real(0), glm::dot(nx, d));
  const Real cy_r = std::max(Real(0), -glm::dot(ny, d));
  return area * (cx_r * cy_r / r2) / (std::numbers::pi_v<Real> * r2 + area);
}

}  // namespace hrad
