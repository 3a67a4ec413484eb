// PNG previews of an hrad::Image: exposure, a tone curve, then sRGB encoding to 8 bits
// (docs/design.md, "Radiometry": PNG previews are tone-mapped and sRGB-encoded; EXR files are not).
#pragma once

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <ios>
#include <limits>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include <stb_image_write.h>

#include "hrad/core/color.hpp"
#include "hrad/core/error.hpp"
#include "hrad/core/image.hpp"
#include "hrad/io/output_file.hpp"

namespace hrad {

/// How a linear image becomes a displayable one. Each channel c becomes
///   x = exposure · c,  then  x' = curve(x) ∈ [0, 1],  then  the sRGB encoding of x', to 8 bits.
///
/// | field      | type                 | default | meaning                                        |
/// |------------|----------------------|---------|------------------------------------------------|
/// | exposure   | std::optional<float> | (auto)  | the multiplier; absent: auto_exposure()        |
/// | percentile | float                | 0.99    | the luminance quantile auto exposure maps to 1 |
/// | curve      | Curve                | clip    | clip: min(x, 1); reinhard: x / (1 + x)         |
///
/// With the default (automatic exposure, clip) the brightest 1% of the lit pixels are white and
/// the rest keep their linear ratios up to sRGB: a radiosity image's walls are not darkened by a
/// small, very bright light source, which just clips. Reinhard (Reinhard et al. 2002, the global
/// operator, here per channel) rolls highlights off instead of clipping them: with the same
/// automatic exposure the percentile maps to 0.5 (sRGB 188), and only values about 220 times
/// brighter round to white (255).
/// Negative values and NaN display as 0, +∞ as 1.
struct ToneMap {
  enum class Curve { clip, reinhard };
  std::optional<float> exposure;
  float percentile = 0.99f;
  Curve curve = Curve::clip;
};


/// The automatic exposure: 1 / (the `percentile` quantile of the luminance of the pixels whose
/// luminance is finite and positive). Only lit pixels count, so a black background (rays that
/// miss) does not brighten the image. Nearest rank: the ⌈p·n⌉-th smallest of the n values (p·n
/// to float precision, so 0.99f of 1000 values is the 990th). 1 when no pixel is lit.
/// percentile ∈ (0, 1] (HRAD_CHECK). Deterministic; O(n) time and memory.
inline float auto_exposure(const Image& image, float percentile = 0.99f) {
  HRAD_CHECK_MSG(percentile > 0.0f && percentile <= 1.0f,
                 "the auto-exposure percentile is in (0, 1], not " << percentile);
  std::vector<float> lum;
  lum.reserve(image.pixel_count());
  for (const glm::vec3& c : image.pixels()) {
    const float y = luminance(c);
    if (y > 0.0f && std::isfinite(y)) lum.push_back(y);
  }
  if (lum.empty()) return 1.0f;
  // p·n less n float ulps: 0.99f is 0.9900000095 in double, and 990 of 1000 must stay 990.
  const double n = double(lum.size());
  const auto rank = static_cast<std::size_t>(
      std::max(1.0, std::ceil(double(percentile) * n - n * double(FLT_EPSILON))));
  const std::size_t k = std::clamp<std::size_t>(rank, 1, lum.size()) - 1;
  std::nth_element(lum.begin(), lum.begin() + std::ptrdiff_t(k), lum.end());
  const float e = 1.0f / lum[k];
  return std::isfinite(e) ? e : 1.0f;  // a quantile so small that 1/q overflows
}

/// The sRGB encoding (IEC 61966-2-1) of a display-linear value v ∈ [0, 1] (clamped; NaN → 0):
/// 12.92 v below 0.0031308, else 1.055 v^(1/2.4) − 0.055; then rounded to the nearest of 0..255.
/// E.g. 0.5 → 0.7354 → 188, 0.2140 → 128, 1 → 255.
inline std::uint8_t srgb_encode8(float v) noexcept {
  if (!(v > 0.0f)) return 0;
  if (v >= 1.0f) return 255;
  const double d = v;
  const double s = v <= 0.0031308f ? 12.92 * d : 1.055 * std::pow(d, 1.0 / 2.4) - 0.055;
  return static_cast<std::uint8_t>(std::clamp(std::lround(s * 255.0), 0L, 255L));
}

/// The tone curve of ToneMap applied to an exposed value x: into [0, 1], NaN and x ≤ 0 → 0.
inline float tone_curve(float x, ToneMap::Curve curve) noexcept {
  if (!(x > 0.0f)) return 0.0f;
  switch (curve) {
    case ToneMap::Curve::clip: return std::min(x, 1.0f);
    case ToneMap::Curve::reinhard: return std::isinf(x) ? 1.0f : x / (1.0f + x);
  }
  return 0.0f;
}

/// The exposure `tone` uses for `image`: tone.exposure, or auto_exposure(image, tone.percentile).
inline float exposure_for(const Image& image, const ToneMap& tone) {
  return tone.exposure ? *tone.exposure : auto_exposure(image, tone.percentile);
}

/// The 8-bit sRGB pixels (R, G, B interleaved, rows from the top) of `image` under `tone`.
inline std::vector<std::uint8_t> tone_map_srgb8(const Image& image, const ToneMap& tone = {}) {
  const float e = exposure_for(image, tone);
  HRAD_CHECK_MSG(e >= 0.0f && std::isfinite(e),
                 "exposure must be finite and non-negative, not " << e);
  std::vector<std::uint8_t> out;
  out.reserve(3 * image.pixel_count());
  for (const glm::vec3& c : image.pixels())
    for (int i = 0; i < 3; ++i) out.push_back(srgb_encode8(tone_curve(e * c[i], tone.curve)));
  return out;
}

/// The PNG file (8-bit RGB, no alpha) of `image` under `tone`, in memory, encoded by
/// stb_image_write. Throws hrad::Error when the image is empty or too large for stb (3·width
/// bytes per row must fit an int) or stb fails.
inline std::vector<unsigned char> encode_png(const Image& image, const ToneMap& tone = {}) {
  if (image.empty())
    throw Error("cannot encode an empty (" + std::to_string(image.width()) + " x " +
                std::to_string(image.height()) + ") image as PNG");
  if (image.width() > std::numeric_limits<int>::max() / 3)
    throw Error("cannot encode a PNG " + std::to_string(image.width()) + " pixels wide");
  const std::vector<std::uint8_t> rgb = tone_map_srgb8(image, tone);
  std::vector<unsigned char> png;
  auto append = [](void* context, void* data, int size) {
    auto* buf = static_cast<std::vector<unsigned char>*>(context);
    const auto* bytes = static_cast<const unsigned char*>(data);
    buf->insert(buf->end(), bytes, bytes + size);
  };
  if (stbi_write_png_to_func(append, &png, image.width(), image.height(), 3, rgb.data(),
                             3 * image.width()) == 0)
    throw Error("stb_image_write could not encode a " + std::to_string(image.width()) + " x " +
                std::to_string(image.height()) + " PNG");
  return png;
}

/// Writes `image` to `path` as an 8-bit sRGB PNG preview under `tone` (see ToneMap: by default
/// automatic exposure and clipping). Written like write_exr (write_output): a failed write leaves
/// a file as it was and no temporary behind; a pipe or device is written through. Throws hrad::Error naming `path`.
inline void write_png(const Image& image, const std::filesystem::path& path,
                      const ToneMap& tone = {}) {
  std::vector<unsigned char> png;
  try {
    png = encode_png(image, tone);
  } catch (const Error& e) {
    throw Error(path.string() + ": " + e.what());
  }
  write_output(
      path,
      [&](std::ostream& out) {
        out.write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
      },
      std::ios::binary);
}

}  // namespace hrad
