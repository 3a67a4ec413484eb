// Images from a camera: primary rays on an EmbreeVisibility's Embree scene, each hit shaded by a function
// of the face, the point and the side hit (docs/design.md, "outputs: images from a camera").
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <functional>
#include <limits>
#include <mutex>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "hrad/core/camera.hpp"
#include "hrad/core/check.hpp"
#include "hrad/core/error.hpp"
#include "hrad/core/image.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/random.hpp"
#include "hrad/core/region_sampler.hpp"
#include "hrad/embree/visibility.hpp"

namespace hrad {

/// What render() does.
///
/// | field      | type      | default | meaning                                                 |
/// |------------|-----------|---------|---------------------------------------------------------|
/// | width      | int       | 512     | image width in pixels, > 0                              |
/// | height     | int       | 0       | image height; 0: width / camera.aspect, rounded, ≥ 1    |
/// | spp        | int       | 16      | samples per pixel, > 0, one in each of spp equal strata |
/// | jitter     | bool      | true    | uniform in the stratum; false: its centre               |
/// | seed       | uint64    | 0       | the jitter's stream (with the pixel's index)            |
/// | background | glm::vec3 | 0       | the value of a ray that hits nothing                    |
/// | sample_limit | float   | +∞      | each sample clamped to it per channel before averaging  |
/// | progress   | function  | none    | (rows_done, rows_total) per row; false cancels          |
///
/// sample_limit is for previews: a display's white point there makes each pixel the mean of
/// what its samples show, so a pixel that an emitter only grazes shows that share of white
/// rather than white (clipping the pixel's mean instead made every emitter's outline a
/// staircase of white pixels one pixel wide).
struct RenderOptions {
  int width = 512;
  int height = 0;
  int spp = 16;
  bool jitter = true;
  std::uint64_t seed = 0;
  glm::vec3 background{0.0f};
  float sample_limit = std::numeric_limits<float>::infinity();
  /// Called once per finished row, with rows_done = 1, 2, ..., rows_total in that order, from
  /// whichever thread finished the row but never from two threads at once (a lock is held).
  /// Returning false cancels: rows not yet started are skipped and render() returns an empty
  /// Image.
  std::function<bool(int rows_done, int rows_total)> progress;
};

/// The shading function render() calls for each ray that hits:
/// `glm::vec3 radiance(std::uint32_t face, glm::vec3 point, bool front) const`, where `face` is
/// the index of the hit face in the faces given to render(), `point` the hit point (scene units)
/// and `front` whether the ray hit the face's front side (the side its normal points to:
/// dot(ray direction, face normal) < 0). It is called concurrently from many threads, so it must
/// be safe to call so (a const function of solved data is). hrad's images store radiance B/π.
template <class F>
concept RadianceFunction = std::invocable<const F&, std::uint32_t, glm::vec3, bool> &&
                           std::convertible_to<std::invoke_result_t<const F&, std::uint32_t,
                                                                    glm::vec3, bool>,
                                               glm::vec3>;

namespace detail {

/// The pinhole's frame: ray direction for a point (u, v) of the image, u ∈ [0, 1] from the left
/// edge, v ∈ [0, 1] from the top edge.
struct PinholeFrame {
  glm::vec3 position, forward, right, up;
  float tan_half_y = 0.0f, tan_half_x = 0.0f;

  glm::vec3 direction(float u, float v) const {
    const float sx = (2.0f * u - 1.0f) * tan_half_x;
    const float sy = (1.0f - 2.0f * v) * tan_half_y;
    return glm::normalize(forward + sx * right + sy * up);
  }
};

inline PinholeFrame pinhole_frame(const Camera& camera, int width, int height) {
  const std::string source = "camera '" + camera.name + "'";
  auto finite = [](const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
  };
  if (!finite(camera.position) || !finite(camera.direction) || !finite(camera.up))
    HRAD_THROW(InputError(source, "position, direction or up is not finite"));
  if (!(camera.yfov > 0.0f && camera.yfov < 3.14159f))
    HRAD_THROW(InputError(source, "yfov " + std::to_string(camera.yfov) +
                                 " is not a field of view in (0, pi) radians"));
  PinholeFrame f;
  f.position = camera.position;
  const float dlen = glm::length(camera.direction);
  if (!(dlen > 0.0f)) HRAD_THROW(InputError(source, "the direction is zero"));
  f.forward = camera.direction / dlen;
  // right = direction × up (so +x is the left of a camera looking along +z with +y up), and up
  // made orthogonal to the direction again, in case it was not quite.
  const glm::vec3 r = glm::cross(f.forward, camera.up);
  const float rlen = glm::length(r);
  if (!(rlen > 1e-6f * glm::length(camera.up)))
    HRAD_THROW(InputError(source, "up is zero or parallel to the direction"));
  f.right = r / rlen;
  f.up = glm::cross(f.right, f.forward);
  f.tan_half_y = std::tan(0.5f * camera.yfov);
  f.tan_half_x = f.tan_half_y * float(width) / float(height);
  return f;
}

}  // namespace detail

/// Renders the faces that `visibility` holds as seen by `camera`: for each pixel, options.spp
/// primary rays (EmbreeVisibility::nearest_hit: rtcIntersect1, the nearest hit, either side of a
/// face), each shaded by `radiance(face, point, front)` or options.background on a miss, averaged
/// in double.
///
/// The camera is a pinhole at camera.position looking along camera.direction with camera.up up:
/// right = direction × up, image row 0 at the top and column 0 at the left, camera.yfov the full
/// vertical field of view; the horizontal one follows from width / height (square pixels), so
/// camera.aspect only chooses the default height. The built-in Cornell box's camera (+z forward,
/// +y up) thus sees +x on the image's left: the red wall.
///
/// Sampling: the pixel is cut into spp equal-area strata (RegionSampler::stratum: a √spp × √spp
/// grid for a square spp), one ray through each, jittered uniformly within it by a Pcg32 seeded
/// from the pixel's index (row-major) and streamed by options.seed; so every pixel's value depends
/// only on the inputs, not on the thread that computed it or the thread count. Rows are rendered
/// in parallel with TBB (use tbb::global_control or a task_arena to limit the threads).
///
/// `faces` must be the faces `visibility` was built from (EmbreeVisibility(faces) or
/// EmbreeVisibility(device, faces)): they give each Embree triangle its face (hrad::triangulate's
/// order) and the face normals for `front`; a different triangle count is a programmer error
/// (HRAD_CHECK). A EmbreeVisibility built from a TriangleSoup of one's own is not supported.
///
/// Returns the width × height Image, or an empty Image when options.progress cancelled. Throws
/// hrad::InputError for a camera that is not a valid pinhole (non-finite, yfov outside (0, π),
/// up parallel to direction); width, spp > 0 and height ≥ 0 are HRAD_CHECKs. An exception thrown
/// by `radiance` or `progress` stops the render and reaches the caller.
///
/// Cost: width · height · spp rays and calls of `radiance`; memory: the image and a copy of the
/// triangle-to-face map.
template <RadianceFunction Radiance>
Image render(const EmbreeVisibility& visibility, std::span<const InputFace> faces, const Camera& camera,
             const Radiance& radiance, const RenderOptions& options = {}) {
  HRAD_CHECK_GT(options.width, 0);
  HRAD_CHECK_GE(options.height, 0);
  HRAD_CHECK_GT(options.spp, 0);
  const int width = options.width;
  int height = options.height;
  if (height == 0) {
    if (!(camera.aspect > 0.0f) || !std::isfinite(camera.aspect))
      HRAD_THROW(InputError("camera '" + camera.name + "'",
                       "aspect " + std::to_string(camera.aspect) + " is not positive"));
    const double h = std::round(double(width) / double(camera.aspect));
    height = int(std::clamp(h, 1.0, double(std::numeric_limits<int>::max())));
  }
  const detail::PinholeFrame frame = detail::pinhole_frame(camera, width, height);

  const std::vector<std::uint32_t> face_of_triangle = triangulate(faces).face_of_triangle;
  HRAD_CHECK_MSG(face_of_triangle.size() == visibility.triangle_count(),
                 "render: the " << faces.size() << " faces make " << face_of_triangle.size()
                                << " triangles, the EmbreeVisibility holds "
                                << visibility.triangle_count()
                                << " (pass the faces it was built from)");
  const auto spp = static_cast<std::uint32_t>(options.spp);

  Image image(width, height);
  std::atomic<bool> cancelled{false};
  std::mutex progress_mutex;
  int rows_done = 0;

  tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y != rows.end(); ++y) {
      if (cancelled.load(std::memory_order_relaxed)) return;
      for (int x = 0; x < width; ++x) {
        Pcg32 rng(mix64(std::uint64_t(y) * std::uint64_t(width) + std::uint64_t(x)), options.seed);
        glm::dvec3 sum(0.0);
        for (std::uint32_t i = 0; i < spp; ++i) {
          glm::vec2 jitter(0.5f);
          if (options.jitter) {
            jitter.x = rng.uniform_float();
            jitter.y = rng.uniform_float();
          }
          const glm::vec2 s = RegionSampler::stratum(i, spp, jitter);
          const glm::vec3 dir =
              frame.direction((float(x) + s.x) / float(width), (float(y) + s.y) / float(height));
          glm::vec3 value = options.background;
          if (const auto hit = visibility.nearest_hit(frame.position, dir)) {
            const std::uint32_t face = face_of_triangle[hit->triangle];
            const glm::vec3 point = frame.position + hit->t * dir;
            const bool front = glm::dot(dir, faces[face].normal) < 0.0f;
            value = radiance(face, point, front);
          }
          sum += glm::dvec3(glm::min(value, glm::vec3(options.sample_limit)));
        }
        image(x, y) = glm::vec3(sum / double(spp));
      }
      if (options.progress) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        if (!cancelled.load(std::memory_order_relaxed) && !options.progress(++rows_done, height))
          cancelled.store(true, std::memory_order_relaxed);
      }
    }
  });
  if (cancelled.load()) return Image();
  return image;
}

}  // namespace hrad
