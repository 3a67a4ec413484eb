// What the tests of hrad/discontinuity share: comparing a computed segment with the expected one,
// the values printed with the next assertion when they differ.
#pragma once

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/discontinuity/wedge.hpp"

namespace hrad_test {

// Whether segment [t.a, t.b] is [p, q], either way round, within `tol`; when not, both
// segments are reported with the next assertion.
inline bool same_segment(const hrad::WedgeTrace& t, const glm::dvec3& p, const glm::dvec3& q,
                         double tol) {
  const bool same = (glm::distance(t.a, p) < tol && glm::distance(t.b, q) < tol) ||
                    (glm::distance(t.a, q) < tol && glm::distance(t.b, p) < tol);
  if (!same)
    UNSCOPED_INFO("segment (" << t.a.x << ", " << t.a.y << ", " << t.a.z << ") – (" << t.b.x
                              << ", " << t.b.y << ", " << t.b.z << "), expected (" << p.x << ", "
                              << p.y << ", " << p.z << ") – (" << q.x << ", " << q.y << ", "
                              << q.z << ") within " << tol);
  return same;
}

}  // namespace hrad_test
