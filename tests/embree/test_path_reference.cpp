// The Monte Carlo reference (embree/path_reference.hpp) against closed forms of the continuous
// radiosity problem (docs/reference/analytic_radiosity.md, docs/reference/view_factors.md), each within a few of
// its own standard errors:
// - the furnace: a closed box, uniform ρ and E, B = E / (1 − ρ) at every point;
// - direct light: a unit square emitting E over a parallel unit square of reflectance ρ at
//   distance 1, in black surroundings with the emitter black, so B(x) = ρ E F(x → square), with F
//   the closed forms 0.239456 below the centre and 0.138532 below a corner (Howell B-3);
// - the sphere with an emitting cap: B_cap = E + ρH, B_rest = ρH with H = f E / (1 − ρ), on a
//   tessellated sphere (exact only in the limit of fine tessellation: a margin for it).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/core/input_face.hpp"
#include "hrad/embree/path_reference.hpp"
#include "hrad/embree/visibility.hpp"

namespace {

std::vector<hrad::InputFace> closed_box(std::uint32_t material) {
  const glm::vec3 p[8] = {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1},
                          {0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}};
  const int q[6][4] = {{4, 7, 6, 5}, {0, 1, 2, 3}, {0, 3, 7, 4},
                       {1, 5, 6, 2}, {0, 4, 5, 1}, {3, 2, 6, 7}};  // outward
  std::vector<hrad::InputFace> f;
  for (const auto& k : q)  // wound the other way: facing into the box
    f.push_back(hrad::make_input_face({p[k[3]], p[k[2]], p[k[1]], p[k[0]]}, material));
  return f;
}

// |mean − want| in standard errors, over the channels' worst.
double sigmas(const hrad::ReferenceEstimate& e, double want) {
  double worst = 0.0;
  for (int c = 0; c < 3; ++c)
    worst = std::max(worst, std::abs(e.mean[c] - want) / std::max(e.std_error[c], 1e-12));
  return worst;
}

}  // namespace

TEST_CASE("Path reference: the furnace gives E / (1 − rho) within its error bars",
          "[reference]") {
  for (const float rho : {0.0f, 0.5f, 0.9f}) {
    const std::vector<hrad::Material> mats = {{"furnace", glm::vec3(rho), glm::vec3(1.0f / std::numbers::pi_v<float>), false}};
    const auto faces = closed_box(0);
    const hrad::EmbreeVisibility vis(faces);
    hrad::PathReferenceOptions o;
    o.paths = 4096;
    const hrad::PathReference ref(vis, faces, mats, o);
    const double want = 1.0 / (1.0 - rho);  // E = π L_e = 1
    for (const glm::vec3 p : {glm::vec3(0.5f, 0.0f, 0.5f), glm::vec3(0.01f, 0.0f, 0.99f),
                              glm::vec3(0.999f, 0.0f, 0.001f)}) {
      const hrad::ReferenceEstimate e = ref.radiosity(1, p, false, hrad::PathReference::stream_of(1, p));
      INFO("rho " << rho << " at (" << p.x << ", " << p.z << "): " << e.mean.x << " ± "
                  << e.std_error.x << " against " << want);
      if (rho == 0.0f) {
        CHECK(e.mean.x == Approx(want).epsilon(1e-12));  // B = E: nothing to estimate
      } else {
        CHECK(e.std_error.x > 0.0);
        CHECK(e.std_error.x < 0.02 * want);
        CHECK(sigmas(e, want) < 4.0);
      }
    }
  }
}

TEST_CASE("Path reference: direct light from a square matches Howell's point-to-square factors",
          "[reference]") {
  const std::vector<hrad::Material> mats = {
      {"lamp", glm::vec3(0.0f), glm::vec3(1.0f / std::numbers::pi_v<float>), false},
      {"floor", glm::vec3(0.5f), glm::vec3(0.0f), false}};
  // The lamp at y = 1 facing down, the floor at y = 0 facing up, both [0, 1]², nothing else.
  const std::vector<hrad::InputFace> faces = {
      hrad::make_input_face({{0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}}, 0),
      hrad::make_input_face({{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}}, 1)};
  REQUIRE(faces[0].normal.y < -0.99f);
  REQUIRE(faces[1].normal.y > 0.99f);
  const hrad::EmbreeVisibility vis(faces);
  hrad::PathReferenceOptions o;
  o.paths = 16384;
  const hrad::PathReference ref(vis, faces, mats, o);
  for (const auto& [p, f] : {std::pair{glm::vec3(0.5f, 0.0f, 0.5f), 0.239456},
                             std::pair{glm::vec3(0.0f, 0.0f, 0.0f), 0.138532}}) {
    const double want = 0.5 * 1.0 * f;
    const hrad::ReferenceEstimate e = ref.radiosity(1, p, false, hrad::PathReference::stream_of(1, p));
    INFO("B at (" << p.x << ", " << p.z << "): " << e.mean.x << " ± " << e.std_error.x
                  << " against 0.5 × " << f << " = " << want);
    CHECK(sigmas(e, want) < 4.0);
    CHECK(e.std_error.x < 0.01 * want);
  }
  // The lamp itself: E, exactly (it reflects nothing).
  const hrad::ReferenceEstimate lamp = ref.radiosity(0, {0.5f, 1.0f, 0.5f}, false, 7);
  CHECK(lamp.mean.x == Approx(1.0).epsilon(1e-12));
  CHECK(lamp.std_error.x == 0.0);
}

TEST_CASE("Path reference: a double-sided lamp lights both ways, and one bounce is the direct light",
          "[reference]") {
  // A double-sided unit lamp at y = 1 between a floor (y = 0, facing up) and a ceiling (y = 2,
  // facing down), all [0, 1]²: each sees one side of the lamp, and never the other (every segment
  // between them crosses the lamp), so B = ρ E F(centre) = 0.5 × 0.239456 on both, exactly. With
  // max_bounces = 1 next-event estimation alone must carry all of it.
  const std::vector<hrad::Material> mats = {
      {"lamp", glm::vec3(0.0f), glm::vec3(1.0f / std::numbers::pi_v<float>), true},
      {"grey", glm::vec3(0.5f), glm::vec3(0.0f), false}};
  const std::vector<hrad::InputFace> faces = {
      hrad::make_input_face({{0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}}, 0),
      hrad::make_input_face({{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}}, 1),
      hrad::make_input_face({{0, 2, 0}, {1, 2, 0}, {1, 2, 1}, {0, 2, 1}}, 1)};
  REQUIRE(faces[2].normal.y < -0.99f);
  const hrad::EmbreeVisibility vis(faces);
  for (const int bounces : {100000, 1}) {
    hrad::PathReferenceOptions o;
    o.paths = 16384;
    o.max_bounces = bounces;
    const hrad::PathReference ref(vis, faces, mats, o);
    const double want = 0.5 * 0.239456;
    for (const auto& [face, p] : {std::pair{1u, glm::vec3(0.5f, 0.0f, 0.5f)},
                                  std::pair{2u, glm::vec3(0.5f, 2.0f, 0.5f)}}) {
      const hrad::ReferenceEstimate e =
          ref.radiosity(face, p, false, hrad::PathReference::stream_of(face, p));
      INFO("max_bounces " << bounces << ", face " << face << ": " << e.mean.x << " ± "
                          << e.std_error.x << " against " << want);
      CHECK(sigmas(e, want) < 4.0);
      CHECK(e.std_error.x < 0.01 * want);
    }
  }
}

TEST_CASE("Path reference: the sphere with an emitting cap", "[reference]") {
  // A UV sphere of radius 1 facing inwards, 48 × 96 quads; the cap of polar angle 37° (f = 0.1)
  // emits E = 1; ρ = 0.5: B_cap = 1.1, B_rest = 0.1.
  const int rings = 48, segments = 96;
  const double theta0 = std::acos(1.0 - 2.0 * 0.1);
  std::vector<hrad::InputFace> faces;
  double cap_area = 0.0, area = 0.0;
  auto at = [](double th, double ph) {
    return glm::vec3(float(std::sin(th) * std::cos(ph)), float(std::cos(th)),
                     float(std::sin(th) * std::sin(ph)));
  };
  // Rings chosen so that the cap boundary is a ring edge: 5 rings in the cap, the rest below.
  std::vector<double> th = {0.0};
  for (int i = 1; i <= 5; ++i) th.push_back(theta0 * i / 5);
  for (int i = 1; i <= rings - 5; ++i) th.push_back(theta0 + (std::numbers::pi - theta0) * i / (rings - 5));
  for (std::size_t i = 0; i + 1 < th.size(); ++i)
    for (int j = 0; j < segments; ++j) {
      const double p0 = 2.0 * std::numbers::pi * j / segments, p1 = 2.0 * std::numbers::pi * (j + 1) / segments;
      const glm::vec3 a = at(th[i], p0), b = at(th[i], p1), c = at(th[i + 1], p1), d = at(th[i + 1], p0);
      const std::uint32_t m = i < 5 ? 0u : 1u;
      // Facing inwards: wound clockwise seen from outside.
      if (i == 0)
        faces.push_back(hrad::make_input_face({a, c, d}, m));
      else if (i + 2 == th.size())
        faces.push_back(hrad::make_input_face({a, b, d}, m));
      else
        faces.push_back(hrad::make_input_face({a, b, c, d}, m));
      if (glm::dot(faces.back().normal, faces.back().vertex[0]) > 0.0f) {
        // wound the wrong way round for this corner order: flip it
        std::reverse(faces.back().vertex.begin(), faces.back().vertex.begin() + faces.back().vertex_count);
        faces.back().normal = -faces.back().normal;
      }
      (m == 0 ? cap_area : area) += faces.back().area;
    }
  const double f = cap_area / (cap_area + area);
  const double rho = 0.5, h = f * 1.0 / (1.0 - rho);
  const std::vector<hrad::Material> mats = {
      {"cap", glm::vec3(float(rho)), glm::vec3(1.0f / std::numbers::pi_v<float>), false},
      {"rest", glm::vec3(float(rho)), glm::vec3(0.0f), false}};
  const hrad::EmbreeVisibility vis(faces);
  hrad::PathReferenceOptions o;
  o.paths = 8192;
  const hrad::PathReference ref(vis, faces, mats, o);
  // A point at the centre of a face in the cap, one at the equator, one at the far pole.
  for (const std::size_t k : {std::size_t(segments + 3), faces.size() / 2, faces.size() - 2}) {
    const hrad::InputFace& face = faces[k];
    glm::vec3 c(0.0f);
    for (const glm::vec3& v : face.vertices()) c += v / float(face.vertex_count);
    const double want = (face.material == 0 ? 1.0 : 0.0) + rho * h;
    const hrad::ReferenceEstimate e = ref.radiosity(std::uint32_t(k), c, false, hrad::PathReference::stream_of(std::uint32_t(k), c));
    INFO("face " << k << " (" << (face.material == 0 ? "cap" : "rest") << ", f = " << f
                 << "): " << e.mean.x << " ± " << e.std_error.x << " against " << want);
    // 4 standard errors, plus 1% for the tessellation (the irradiance is uniform on a sphere,
    // nearly so on 4600 facets).
    CHECK(std::abs(e.mean.x - want) < 4.0 * e.std_error.x + 0.01 * want);
  }
}
