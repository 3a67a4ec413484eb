// The radiometric colour type is a template parameter (docs/design.md, "Colour"): RGB by default, one
// channel where a scene is grey. ColorTraits<C> says how to make one from the scene's linear-RGB
// materials and how to read one back; users add a specialisation for a spectral type of their own.
#pragma once

#include <algorithm>

#include <glm/ext/vector_double1.hpp>
#include <glm/ext/vector_double3.hpp>
#include <glm/ext/vector_float1.hpp>
#include <glm/vec3.hpp>

namespace hrad {

/// Rec. 709 / sRGB relative luminance of linear RGB: 0.2126 R + 0.7152 G + 0.0722 B (in float
/// for pixels, in double for sums of errors and exposures).
inline float luminance(const glm::vec3& c) noexcept {
  return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b;
}
inline double luminance(const glm::dvec3& c) noexcept {
  return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
}

/// Linear RGB, the default colour.
using Rgb = glm::vec3;
/// One channel: a grey scene solved in a third of the memory.
using Grey = glm::vec1;

/// Linear RGB in double (DoubleTraits). A glm::dvec3 that also scales by a float, as the colour
/// concept asks (GLM's own operators take a double only).
struct RgbD : glm::dvec3 {
  using glm::dvec3::dvec3;
  RgbD() : glm::dvec3(0.0) {}
  RgbD(const glm::dvec3& v) : glm::dvec3(v) {}  // NOLINT: the results of GLM's operators
  friend RgbD operator*(const RgbD& a, float s) { return glm::dvec3(a) * double(s); }
  friend RgbD operator*(float s, const RgbD& a) { return glm::dvec3(a) * double(s); }
};

/// Requirements on a colour type C (checked by the ColorType concept below):
/// - C supports +, - and * with C and with float (component-wise), and default-constructs to 0;
/// - ColorTraits<C>::Accum is the double-precision type sums are kept in, convertible to and
///   from C by its constructor;
/// - ColorTraits<C>::channels, from_rgb(glm::vec3), to_rgb(C) and max_channel(C).
template <class C>
struct ColorTraits;

template <>
struct ColorTraits<Rgb> {
  using Accum = glm::dvec3;
  static constexpr int channels = 3;
  static Rgb from_rgb(const glm::vec3& c) { return c; }
  static glm::vec3 to_rgb(const Rgb& c) { return c; }
  static float max_channel(const Rgb& c) { return std::max({c.x, c.y, c.z}); }
};

template <>
struct ColorTraits<RgbD> {
  using Accum = glm::dvec3;
  static constexpr int channels = 3;
  static RgbD from_rgb(const glm::vec3& c) { return glm::dvec3(c); }
  static glm::vec3 to_rgb(const RgbD& c) { return glm::vec3(c); }
  static double max_channel(const RgbD& c) { return std::max({c.x, c.y, c.z}); }
};

/// Grey from RGB: the Rec. 709 luminance, so a grey scene (equal channels) keeps its value.
template <>
struct ColorTraits<Grey> {
  using Accum = glm::dvec1;
  static constexpr int channels = 1;
  static Grey from_rgb(const glm::vec3& c) {
    return Grey(luminance(c));
  }
  static glm::vec3 to_rgb(const Grey& c) { return glm::vec3(c.x); }
  static float max_channel(const Grey& c) { return c.x; }
};

template <class C>
concept ColorType = requires(C a, C b, float s, glm::vec3 rgb) {
  { a + b } -> std::convertible_to<C>;
  { a * b } -> std::convertible_to<C>;
  { a * s } -> std::convertible_to<C>;
  { ColorTraits<C>::from_rgb(rgb) } -> std::convertible_to<C>;
  { ColorTraits<C>::to_rgb(a) } -> std::convertible_to<glm::vec3>;
  { ColorTraits<C>::max_channel(a) } -> std::convertible_to<float>;
  typename ColorTraits<C>::Accum;
};

}  // namespace hrad
