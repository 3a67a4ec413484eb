// core/error_metrics.hpp and core/surface_samples.hpp on numbers worked by hand: the relative L2
// and L∞ errors, the noise floor and its removal in quadrature; area-stratified points, their
// counts per face and the area mean they estimate.
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/error_metrics.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/surface_samples.hpp"

TEST_CASE("Error metrics: relative L2, L-infinity, noise floor", "[metrics]") {
  // Reference (1, 2, 3) per channel at two points; solution off by +0.1 and −0.2 in red only.
  const std::vector<glm::dvec3> ref = {{1, 2, 3}, {1, 2, 3}};
  const std::vector<glm::dvec3> sol = {{1.1, 2, 3}, {0.8, 2, 3}};
  const std::vector<glm::dvec3> sigma = {{0.03, 0.0, 0.0}, {0.04, 0.0, 0.0}};
  const hrad::ErrorMetrics m = hrad::compare(sol, ref, sigma);
  CHECK(m.points == 2);
  CHECK(m.l2.x == Approx(std::sqrt((0.01 + 0.04) / 2.0)));  // √(Σd² / Σr²)
  CHECK(m.l2.y == 0.0);
  CHECK(m.linf.x == Approx(0.2));
  CHECK(m.noise_l2.x == Approx(std::sqrt((0.0009 + 0.0016) / 2.0)));
  // Luminance: the reference's is 0.2126 + 1.4304 + 0.2166 = 1.8596 at both points.
  const double lum = 0.2126 * 1 + 0.7152 * 2 + 0.0722 * 3;
  CHECK(m.l2_luminance == Approx(0.2126 * std::sqrt((0.01 + 0.04) / 2.0) / lum));
  CHECK(m.linf_luminance == Approx(0.2126 * 0.2 / lum));
  const double noise = 0.2126 * std::sqrt((0.0009 + 0.0016) / 2.0) / lum;
  CHECK(m.noise_l2_luminance == Approx(noise));
  CHECK(m.corrected_l2_luminance ==
        Approx(std::sqrt(m.l2_luminance * m.l2_luminance - noise * noise)));
  // Without standard errors there is no noise floor; an exact solution has no error.
  const hrad::ErrorMetrics exact = hrad::compare(ref, ref);
  CHECK(exact.l2_luminance == 0.0);
  CHECK(exact.noise_l2_luminance == 0.0);
}

TEST_CASE("Surface samples: stratified by area, exact counts, unbiased shares and area mean",
          "[metrics]") {
  // A 2 × 1 quad and a triangle of area 0.5: shares 4/5 and 1/5 of the points.
  const std::vector<hrad::InputFace> faces = {
      hrad::make_input_face({{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}}),
      hrad::make_input_face({{0, 0, 1}, {1, 0, 1}, {0, 1, 1}})};
  const auto s = hrad::stratified_surface_samples(faces, 1000, 42);
  REQUIRE(s.size() == 1000);
  std::size_t on_quad = 0;
  double mean_x = 0.0;
  for (const hrad::SurfaceSample& p : s) {
    if (p.face == 0) {
      ++on_quad;
      CHECK(p.point.z == 0.0f);
    } else {
      CHECK(p.point.x + p.point.y <= 1.0f + 1e-6f);
    }
    mean_x += p.point.x / 1000.0;
  }
  CHECK(on_quad == 800);  // 800 exactly: the shares are whole
  // The area mean of x: (2 · 1 + 0.5 · 1/3) / 2.5 = 0.866667; stratification makes it close.
  INFO("mean of x over the points: " << mean_x);
  CHECK(mean_x == Approx((2.0 * 1.0 + 0.5 / 3.0) / 2.5).epsilon(2e-3));
  // The same seed gives the same points; another seed others.
  const auto again = hrad::stratified_surface_samples(faces, 1000, 42);
  const auto other = hrad::stratified_surface_samples(faces, 1000, 43);
  CHECK(again[17].point == s[17].point);
  CHECK(other[17].point != s[17].point);
  // 7 points over two faces of shares 5.6 and 1.4: 5 or 6, and 2 or 1, by the offset; over many
  // seeds the quad's mean count is its share (systematic sampling is unbiased).
  double mean_quad = 0.0;
  for (std::uint64_t seed = 0; seed < 2000; ++seed) {
    const auto few = hrad::stratified_surface_samples(faces, 7, seed);
    REQUIRE(few.size() == 7);
    std::size_t few_quad = 0;
    for (const auto& p : few) few_quad += p.face == 0;
    CHECK((few_quad == 5 || few_quad == 6));
    mean_quad += double(few_quad) / 2000.0;
  }
  INFO("mean points on the quad over 2000 seeds: " << mean_quad << " (share 5.6)");
  CHECK(mean_quad == Approx(5.6).epsilon(0.01));
}
