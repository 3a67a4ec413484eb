// hrad/hierarchical/estimator.hpp: the default estimator takes the factor from the receiver's
// centre, and from the source's side where that centre is grossly wrong, against Howell's closed
// forms (docs/reference/view_factors.md).
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/patch_forest.hpp"
#include "hrad/form_factor/point_polygon.hpp"
#include "hrad/hierarchical/estimator.hpp"

using glm::vec3;

namespace {

// A root-level node over a planar convex quad (centre: the mean of the corners, which is the area
// centroid of a rectangle).
hrad::PatchNode node(const std::array<vec3, 4>& c) {
  hrad::PatchNode n;
  n.count = 4;
  for (int k = 0; k < 4; ++k) n.corner[std::size_t(k)] = c[std::size_t(k)];
  n.centre = 0.25f * (c[0] + c[1] + c[2] + c[3]);
  n.area = glm::length(glm::cross(c[1] - c[0], c[3] - c[0]));
  return n;
}

// Howell B-3: a differential element parallel to an a × b rectangle at distance c, its normal
// through one of the rectangle's corners.
double b3(double a, double b, double c) {
  const double x = a / c, y = b / c;
  return (x / std::sqrt(1 + x * x) * std::atan(y / std::sqrt(1 + x * x)) +
          y / std::sqrt(1 + y * y) * std::atan(x / std::sqrt(1 + y * y))) /
         (2.0 * std::numbers::pi);
}

}  // namespace

TEST_CASE("PointPolygonEstimator: a small source near a large receiver is integrated from the "
          "source's side (Howell B-3, by reciprocity)", "[hierarchical][estimator]") {
  // A 10 m × 10 m floor facing up and a 0.4 m square 0.42 m above it facing down, over the point
  // (2.5, 2.5) of the floor: a chair seat's underside in a hall. Seen from the floor's centre
  // (3.5 m away on each axis) the seat is a speck; the light it sends lands around its foot.
  const hrad::PatchNode floor = node({{{0, 0, 0}, {0, 0, 10}, {10, 0, 10}, {10, 0, 0}}});
  const hrad::PatchNode seat =
      node({{{2.3f, 0.42f, 2.3f}, {2.7f, 0.42f, 2.3f}, {2.7f, 0.42f, 2.7f}, {2.3f, 0.42f, 2.7f}}});
  const vec3 up(0, 1, 0), down(0, -1, 0);
  const hrad::FormFactorEstimate e = hrad::PointPolygonEstimator{}(floor, up, seat, down);
  // What the seat sends to the floor, A_s·F_sr, from its centre: four B-3 rectangles about the
  // point below it. Over the seat's own 0.4 m the factor to so large a floor hardly varies (it
  // is 0.98660 below the centre, 0.98444 below a corner, by the same closed form).
  const double c = 0.42;
  const double f_sr = b3(2.5, 2.5, c) + b3(7.5, 2.5, c) + b3(2.5, 7.5, c) + b3(7.5, 7.5, c);
  const double corner = b3(2.3, 2.3, c) + b3(7.7, 2.3, c) + b3(2.3, 7.7, c) + b3(7.7, 7.7, c);
  REQUIRE(std::abs(corner - f_sr) < 3e-3);
  const double want = double(seat.area) * f_sr;  // = A_r·F_rs by reciprocity
  const double got = double(floor.area) * e.value;
  CAPTURE(f_sr, want, got);
  CHECK(got == Approx(want).epsilon(1e-3));
  // From the floor's centre alone the link carried about 4 % of it.
  const double centre_only =
      double(floor.area) * hrad::point_polygon_form_factor<double>(glm::dvec3(floor.centre),
                                                                   glm::dvec3(up), seat.polygon());
  CAPTURE(centre_only);
  CHECK(centre_only < 0.05 * want);
  // The receiver's own samples disagree with that value, so the oracle sees the link's error.
  CHECK(e.variation > e.value);
}

TEST_CASE("PointPolygonEstimator: a symmetric pair is taken from the receiver's centre, either way "
          "round", "[hierarchical][estimator]") {
  // Two unit squares at distance 1, directly opposed (Howell C-11: 0.19982490 area to area; the
  // point below the centre sees 0.239456, B-3).
  const hrad::PatchNode a = node({{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}});
  const hrad::PatchNode b = node({{{0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}}});
  const vec3 na(0, 0, 1), nb(0, 0, -1);
  const hrad::FormFactorEstimate ab = hrad::PointPolygonEstimator{}(a, na, b, nb);
  const hrad::FormFactorEstimate ba = hrad::PointPolygonEstimator{}(b, nb, a, na);
  CHECK(ab.value == Approx(0.239456).epsilon(1e-5));
  CHECK(ba.value == Approx(0.239456).epsilon(1e-5));
  CHECK(ab.value == hrad::point_polygon_form_factor<double>(glm::dvec3(a.centre), glm::dvec3(na),
                                                            b.polygon()));
}
