// The types a solver is built on, as a traits struct with defaults that users derive from (the
// way OpenMesh's DefaultTraits is used):
//
//   struct GreyTraits : hrad::DefaultTraits { using Color = hrad::Grey; };
//   hrad::HierarchicalSolver<GreyTraits> solver(...);
#pragma once

#include <cstdint>

#include "hrad/core/color.hpp"

namespace hrad {

struct DefaultTraits {
  /// The radiometric type of B, E and ρ (core/color.hpp): Rgb, Grey, or a type of your own.
  using Color = Rgb;
  /// Index of nodes and links: 32 bits hold 4 billion elements and keep links small.
  using Index = std::uint32_t;
  /// The precision links store their form factors and visibilities in. Sums are made in double
  /// whatever it is; float keeps a link at 28 bytes.
  using Real = float;
  /// How many samples of the factor's departure over the receiver a hierarchical link holds
  /// (hierarchical/link.hpp): 4, at the receiver's corners (28 bytes a link in float), or 8,
  /// towards its edges' midpoints too (36 bytes, four more contour integrals a link), which a
  /// quadratic receiver basis needs to see all of its curvature
  /// (HierarchicalOptions::quadratic_irradiance).
  static constexpr int link_samples = 4;
};

/// Links of eight samples, for HierarchicalOptions::quadratic_irradiance: with four, the
/// quadratic cannot tell a curvature across a receiver from one along it.
struct QuadraticTraits : DefaultTraits {
  static constexpr int link_samples = 8;
};

/// Everything in double: B, E and ρ (RgbD) and the links' factors (40 bytes a link). For the
/// solutions float rounding limits: measured on the ρ = 0.999 furnace, B within 3e-5 of
/// E / (1 − ρ) in float and within 1e-10 in double (tests/hierarchical/test_extremes.cpp).
struct DoubleTraits : DefaultTraits {
  using Color = RgbD;
  using Real = double;
};

}  // namespace hrad
