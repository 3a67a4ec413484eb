// A plain float RGB image: what hrad::render produces and the EXR and PNG writers of hrad/io take.
#pragma once

#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "hrad/core/check.hpp"

namespace hrad {

/// A width × height grid of linear RGB pixels (glm::vec3, three tightly packed floats), stored row
/// by row from the TOP row: pixel (x, y) has x growing to the right and y downwards, as in EXR and
/// PNG files. What the values mean is the producer's business; hrad's renders store radiance B/π
/// (docs/design.md, "Radiometry"), linear and scene-referred.
///
/// A value type (copyable, movable, comparable with ==); const access is thread-safe, and
/// different pixels may be written from different threads at once.
class Image {
 public:
  /// An empty image (0 × 0).
  Image() = default;

  /// A width × height image, every pixel `fill`. width, height ≥ 0 and width·height pixels must be
  /// addressable (HRAD_CHECK).
  Image(int width, int height, glm::vec3 fill = glm::vec3(0.0f)) : width_(width), height_(height) {
    HRAD_CHECK_GE(width, 0);
    HRAD_CHECK_GE(height, 0);
    HRAD_CHECK_MSG(height == 0 || std::size_t(width) <= std::numeric_limits<std::size_t>::max() /
                                                            sizeof(glm::vec3) / std::size_t(height),
                   width << " x " << height << " pixels do not fit in memory");
    pixels_.assign(std::size_t(width) * std::size_t(height), fill);
  }

  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }
  std::size_t pixel_count() const noexcept { return pixels_.size(); }
  bool empty() const noexcept { return pixels_.empty(); }

  /// Pixel (x, y), 0 ≤ x < width, 0 ≤ y < height (row y counted from the top). Unchecked.
  glm::vec3& operator()(int x, int y) noexcept { return pixels_[index(x, y)]; }
  const glm::vec3& operator()(int x, int y) const noexcept { return pixels_[index(x, y)]; }

  /// Pixel (x, y), with the bounds checked (HRAD_CHECK).
  glm::vec3& at(int x, int y) {
    check(x, y);
    return pixels_[index(x, y)];
  }
  const glm::vec3& at(int x, int y) const {
    check(x, y);
    return pixels_[index(x, y)];
  }

  /// Row y (from the top), `width` pixels.
  std::span<glm::vec3> row(int y) {
    HRAD_CHECK(y >= 0 && y < height_);
    return {pixels_.data() + index(0, y), std::size_t(width_)};
  }
  std::span<const glm::vec3> row(int y) const {
    HRAD_CHECK(y >= 0 && y < height_);
    return {pixels_.data() + index(0, y), std::size_t(width_)};
  }

  /// Every pixel, row-major from the top row.
  std::span<glm::vec3> pixels() noexcept { return pixels_; }
  std::span<const glm::vec3> pixels() const noexcept { return pixels_; }

  /// The pixels as interleaved floats R, G, B, R, ... (3·width·height of them), for file writers.
  float* data() noexcept { return pixels_.empty() ? nullptr : &pixels_[0].x; }
  const float* data() const noexcept { return pixels_.empty() ? nullptr : &pixels_[0].x; }

  /// Same size and every pixel equal (so an image holding a NaN is not equal to itself).
  friend bool operator==(const Image& a, const Image& b) {
    return a.width_ == b.width_ && a.height_ == b.height_ && a.pixels_ == b.pixels_;
  }

 private:
  static_assert(sizeof(glm::vec3) == 3 * sizeof(float), "glm::vec3 must be three packed floats");

  std::size_t index(int x, int y) const noexcept {
    return std::size_t(y) * std::size_t(width_) + std::size_t(x);
  }
  void check(int x, int y) const {
    HRAD_CHECK_MSG(x >= 0 && x < width_ && y >= 0 && y < height_,
                   "pixel (" << x << ", " << y << ") of a " << width_ << " x " << height_
                             << " image");
  }

  int width_ = 0;
  int height_ = 0;
  std::vector<glm::vec3> pixels_;
};

}  // namespace hrad
