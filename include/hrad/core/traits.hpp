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
};

}  // namespace hrad
