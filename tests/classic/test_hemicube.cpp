// Tests of the hemicube (classic/hemicube.hpp) against docs/reference/view_factors.md: the sum of
// the delta form factors, the closed forms B-3 and the perpendicular element, and Lambert's
// point-to-polygon factor (form_factor/point_polygon.hpp, itself tested against Howell) for
// occlusion, straddling and a closed box.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/vec3.hpp>

#include "hrad/classic/hemicube.hpp"
#include "hrad/form_factor/point_polygon.hpp"

namespace {

hrad::HemicubeElement quad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {
  return {{a, b, c, d}, 4};
}

// The factor from x (normal n) to one element, alone in the scene.
double single(const hrad::Hemicube& h, glm::dvec3 x, glm::dvec3 n, const hrad::HemicubeElement& e) {
  std::vector<double> out(1);
  h.form_factors(x, n, std::span(&e, 1), out);
  return out[0];
}

}  // namespace

TEST_CASE("Hemicube: the delta form factors sum to 1 as the resolution grows",
          "[classic][hemicube]") {
  // docs/reference/view_factors.md: 1.00546 at 10 x 10 pixels per full face, 1.000054 at 100, 1.000003 at 400.
  const struct {
    int r;
    double sum;
  } cases[] = {{10, 1.00546}, {100, 1.000054}, {400, 1.000003}};
  for (const auto& c : cases) {
    const hrad::Hemicube h({c.r, 1.0});
    WARN("hemicube " << c.r << ": delta sum " << h.delta_sum() << " (reference " << c.sum << ")");
    CHECK(h.delta_sum() == Approx(c.sum).epsilon(2e-6));
    CHECK(h.side_rows() == c.r / 2);
  }
  // Other shapes of the box tend to 1 as well.
  for (const double aspect : {0.5, 0.7, 1.4, 2.0}) {
    const hrad::Hemicube h({400, aspect});
    CAPTURE(aspect, h.delta_sum());
    CHECK(std::abs(h.delta_sum() - 1.0) < 2e-4);
  }
}

TEST_CASE("Hemicube: closed-form factors, the error falling with the resolution",
          "[classic][hemicube]") {
  // B-3: an element below the centre of a unit square at distance 1 (0.239456) and below its
  // corner (0.138532); an element perpendicular to a unit square at distance 1 (0.0557342).
  const glm::dvec3 up(0, 0, 1);
  const auto square = quad({-0.5f, -0.5f, 1}, {0.5f, -0.5f, 1}, {0.5f, 0.5f, 1}, {-0.5f, 0.5f, 1});
  const auto corner = quad({0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1});
  const auto wall = quad({0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1});  // the plane y = 1
  double last = 1.0;
  for (const int r : {16, 32, 64, 128, 256, 512}) {
    const hrad::Hemicube h({r, 1.0});
    const double e1 = std::abs(single(h, {0, 0, 0}, up, square) / 0.239456 - 1.0);
    const double e2 = std::abs(single(h, {0, 0, 0}, up, corner) / 0.138532 - 1.0);
    const double e3 = std::abs(single(h, {0, 0, 0}, up, wall) / 0.0557342 - 1.0);
    const double worst = std::max({e1, e2, e3});
    WARN("hemicube " << r << ": relative error B-3 centre " << e1 << ", B-3 corner " << e2
                     << ", perpendicular " << e3);
    CHECK(worst < 0.6 * last + 1e-4);  // falls (about as 1/R, aliasing at the edges)
    last = worst;
  }
  CHECK(last < 2e-3);
}

TEST_CASE("Hemicube: the nearest element hides the ones behind it", "[classic][hemicube]") {
  // A small square at height 1 in front of a large one at height 2: the small one gets its own
  // factor, the large one what remains of its factor.
  const glm::dvec3 x(0.0), up(0, 0, 1);
  std::vector<hrad::HemicubeElement> e = {
      quad({-2, -2, 2}, {2, -2, 2}, {2, 2, 2}, {-2, 2, 2}),
      quad({-0.5f, -0.5f, 1}, {0.5f, -0.5f, 1}, {0.5f, 0.5f, 1}, {-0.5f, 0.5f, 1})};
  auto exact = [&](const hrad::HemicubeElement& q) {
    return hrad::point_polygon_form_factor<double>(x, up, std::span(q.corner.data(), q.count));
  };
  const hrad::Hemicube h({256, 1.0});
  std::vector<double> f(2);
  h.form_factors(x, up, e, f);
  // The small square at height 1 covers exactly the part of the large one at height 2 that lies
  // within |x|, |y| <= 1: that square's factor.
  const auto shadow = quad({-1, -1, 2}, {1, -1, 2}, {1, 1, 2}, {-1, 1, 2});
  CAPTURE(f[0], f[1], exact(e[0]) - exact(shadow), exact(e[1]));
  CHECK(f[1] == Approx(exact(e[1])).epsilon(3e-3));
  CHECK(f[0] == Approx(exact(e[0]) - exact(shadow)).epsilon(3e-3));
  // Order does not matter.
  std::swap(e[0], e[1]);
  std::vector<double> g(2);
  h.form_factors(x, up, e, g);
  CHECK(g[0] == f[1]);
  CHECK(g[1] == f[0]);
  // The skipped element is left out (and gets 0).
  h.form_factors(x, up, e, g, 0);
  CHECK(g[0] == 0.0);
  CHECK(g[1] == Approx(exact(e[1])).epsilon(3e-3));
}

TEST_CASE("Hemicube: elements straddling the base plane are clipped to it",
          "[classic][hemicube]") {
  // A wall through the point's tangent plane (half of it below) and a tilted quad: the reference
  // is Lambert's factor, which clips the polygon to the horizon itself.
  const glm::dvec3 x(0.0), up(0, 0, 1);
  const auto wall = quad({-1, 1, -1}, {1, 1, -1}, {1, 1, 1}, {-1, 1, 1});
  const auto tilted = quad({-1, -1, -0.5f}, {1, -1, -0.5f}, {1, 1, 1.5f}, {-1, 1, 1.5f});
  const hrad::Hemicube h({256, 1.0});
  for (const auto* q : {&wall, &tilted}) {
    const double ref =
        hrad::point_polygon_form_factor<double>(x, up, std::span(q->corner.data(), q->count));
    const double f = single(h, x, up, *q);
    CAPTURE(ref, f);
    CHECK(ref > 0.01);
    CHECK(f == Approx(ref).epsilon(3e-3));
  }
  // Wholly below the base plane: nothing.
  CHECK(single(h, x, up, quad({-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1})) == 0.0);
}

TEST_CASE("Hemicube: from a wall of a closed box the factors sum to 1", "[classic][hemicube]") {
  // The unit box's six faces; from points on the floor (the floor itself skipped) the other five
  // faces fill the hemisphere, so the factors sum to the hemicube's delta sum. Each face against
  // Lambert's factor.
  std::vector<hrad::HemicubeElement> box = {
      quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}), quad({0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}),
      quad({0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}), quad({1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}),
      quad({0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}), quad({0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1})};
  const hrad::Hemicube h({128, 1.0});
  for (const glm::dvec3 x : {glm::dvec3(0.5, 0.5, 0), glm::dvec3(0.1, 0.2, 0), glm::dvec3(0.02, 0.97, 0)}) {
    std::vector<double> f(6);
    h.form_factors(x, {0, 0, 1}, box, f, 0);
    double sum = 0.0, worst = 0.0;
    for (std::size_t k = 1; k < 6; ++k) {
      sum += f[k];
      const double ref = hrad::point_polygon_form_factor<double>(
          x, {0, 0, 1}, std::span(box[k].corner.data(), 4));
      worst = std::max(worst, std::abs(f[k] - ref));
    }
    CAPTURE(x.x, x.y, sum, h.delta_sum(), worst);
    CHECK(sum == Approx(h.delta_sum()).epsilon(1e-9));
    CHECK(worst < 5e-3);
  }
}

TEST_CASE("Hemi-boxes of other shapes at equal pixel counts", "[classic][hemicube]") {
  // Issue 4: does a differently proportioned box reduce the error at the same number of pixels?
  // For a resolution-R standard hemicube (3 R² pixels) each shape gets the top resolution whose
  // pixel count is nearest. The error is the RMS, over 200 random squares and wall pieces seen
  // from the origin, of the absolute error against Lambert's factor.
  const glm::dvec3 x(0.0), up(0, 0, 1);
  std::vector<hrad::HemicubeElement> cases;
  std::uint64_t s = 12345;
  auto uni = [&]() {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return float(double(s >> 11) * 0x1p-53);
  };
  for (int k = 0; k < 200; ++k) {
    const float cx = 4 * uni() - 2, cy = 4 * uni() - 2, z = 0.3f + 2 * uni(), w = 0.05f + 0.5f * uni();
    cases.push_back(quad({cx - w, cy - w, z}, {cx + w, cy - w, z}, {cx + w, cy + w, z}, {cx - w, cy + w, z}));
  }
  double standard_error = 0.0, best = 1.0;
  for (const double aspect : {0.5, 0.7, 1.0, 1.4}) {
    const int base = 64;
    const double pixels = 3.0 * base * base;
    const int r = int(std::lround(std::sqrt(pixels / (1.0 + 2.0 * aspect))));
    const hrad::Hemicube h({r, aspect});
    double sq = 0.0;
    for (const auto& q : cases) {
      const double ref = hrad::point_polygon_form_factor<double>(x, up, std::span(q.corner.data(), 4));
      const double d = single(h, x, up, q) - ref;
      sq += d * d;
    }
    const double rms = std::sqrt(sq / double(cases.size()));
    if (aspect == 1.0) standard_error = rms;
    best = std::min(best, rms);
    WARN("hemi-box aspect " << aspect << ": top " << r << " x " << r << ", sides " << r << " x "
                            << h.side_rows() << " (" << h.pixels() << " pixels): RMS error "
                            << rms);
    CHECK(rms < 2e-3);
  }
  // Measured: 1.27e-3, 9.5e-4, 8.3e-4, 9.1e-4 for aspects 0.5, 0.7, 1, 1.4: the standard cube is
  // the best of these shapes at equal pixels (the lower box's larger top does not pay for its
  // coarser sides), so hrad keeps aspect 1 as the default.
  CHECK(standard_error <= 1.05 * best);
}
