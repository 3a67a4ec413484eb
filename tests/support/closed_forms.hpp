// Closed-form view factors from J. R. Howell, "A Catalog of Radiation Heat Transfer Configuration
// Factors" (case numbers are the catalog's), written from docs/reference/view_factors.md and
// independent of the library: the one copy every test compares against. Each is checked against
// the worked values of that page by the form-factor tests.
#pragma once

#include <cmath>
#include <numbers>

namespace hrad_test::closed_form {

inline constexpr double pi = std::numbers::pi;

/// B-3: a differential element parallel to an a × b rectangle at distance c, its normal through
/// one corner. Odd in a and in b, so signed extents make any rectangle four of these
/// (parallel_rectangle).
inline double b3_corner(double a, double b, double c) {
  const double A = a / c, B = b / c;
  const double sa = std::sqrt(1 + A * A), sb = std::sqrt(1 + B * B);
  return (A / sa * std::atan(B / sa) + B / sb * std::atan(A / sb)) / (2 * pi);
}

/// From the element at (x, y) of a plane to the rectangle [x0, x1] × [y0, y1] parallel to it at
/// height c (inclusion–exclusion of B-3 on the rectangle's corners).
inline double parallel_rectangle(double x, double y, double x0, double x1, double y0, double y1,
                                 double c) {
  return b3_corner(x1 - x, y1 - y, c) - b3_corner(x0 - x, y1 - y, c) -
         b3_corner(x1 - x, y0 - y, c) + b3_corner(x0 - x, y0 - y, c);
}

/// An element at the origin with normal +z to the rectangle in the plane y = d spanning x in
/// [0, w], z in [0, h].
inline double perpendicular_element(double w, double h, double d) {
  const double s = std::sqrt(h * h + d * d);
  return (std::atan(w / d) - d / s * std::atan(w / s)) / (2 * pi);
}

/// C-11: identical, parallel, directly opposed a × b rectangles at separation c.
inline double c11_parallel(double a, double b, double c) {
  const double X = a / c, Y = b / c;
  const double sx = std::sqrt(1 + X * X), sy = std::sqrt(1 + Y * Y);
  return 2 / (pi * X * Y) *
         (std::log(std::sqrt((1 + X * X) * (1 + Y * Y) / (1 + X * X + Y * Y))) +
          X * sy * std::atan(X / sy) + Y * sx * std::atan(Y / sx) - X * std::atan(X) -
          Y * std::atan(Y));
}

/// C-14: perpendicular rectangles with a common edge of length l, from the one of width w to the
/// one of height h. The logarithm of the catalogue's product is expanded into a sum of logarithms
/// (the same value; the powers W², H² would overflow for large ratios).
inline double c14_perpendicular(double w, double h, double l) {
  const double W = w / l, H = h / l, W2 = W * W, H2 = H * H;
  const double s = std::sqrt(W2 + H2);
  const double log_product = std::log((1 + W2) * (1 + H2) / (1 + W2 + H2)) +
                             W2 * std::log(W2 * (1 + W2 + H2) / ((1 + W2) * (W2 + H2))) +
                             H2 * std::log(H2 * (1 + W2 + H2) / ((1 + H2) * (W2 + H2)));
  return (W * std::atan(1 / W) + H * std::atan(1 / H) - s * std::atan(1 / s) +
          0.25 * log_product) /
         (pi * W);
}

}  // namespace hrad_test::closed_form
