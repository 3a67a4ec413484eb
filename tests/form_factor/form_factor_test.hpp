// What the form-factor tests share. Included first by each of them: failed HRAD_CHECKs throw in
// this test program, so that the tests can watch them fire (every file of the program must see
// the same definition, before any hrad header, or the inline functions would differ).
#pragma once

#include <stdexcept>
#define HRAD_CHECK_FAIL(file, line, message) throw std::logic_error(message)

#include <numbers>
#include <random>

#include <glm/vec3.hpp>

namespace hrad_test {

constexpr double kPi = std::numbers::pi;

// Three draws in a fixed order (the order of evaluation of function arguments is unspecified).
template <class Distribution>
glm::dvec3 draw3(Distribution& d, std::mt19937& rng) {
  const double a = d(rng);
  const double b = d(rng);
  const double c = d(rng);
  return {a, b, c};
}

}  // namespace hrad_test
