// coplanar_overlaps: faces in one plane, facing the same way, that share area. Against areas
// worked by hand, on a tessellated floor (the grid must find the one duplicate among 20 000
// faces), and the near misses that are not overlaps: neighbours sharing an edge, faces back to
// back, planes 1e-3 apart, normals turned by 0.01 rad; and against a test of every pair, with
// faces of sizes over six orders of magnitude.
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "hrad/core/bounds.hpp"
#include "hrad/core/coplanar_overlap.hpp"
#include "hrad/core/random.hpp"

namespace {

using glm::vec3;

// The rectangle [x0, x1] × [y0, y1] at height z, facing +z (or -z), tilted about the x axis by
// `tilt` radians and moved by `t`.
hrad::InputFace rect(float x0, float x1, float y0, float y1, float z = 0.0f, bool up = true,
                     float tilt = 0.0f, vec3 t = vec3(0.0f)) {
  auto at = [&](float x, float y) {
    const float c = std::cos(tilt), s = std::sin(tilt);
    return vec3(x, c * y - s * z, s * y + c * z) + t;
  };
  return up ? hrad::make_input_face({at(x0, y0), at(x1, y0), at(x1, y1), at(x0, y1)})
            : hrad::make_input_face({at(x0, y0), at(x0, y1), at(x1, y1), at(x1, y0)});
}

}  // namespace

TEST_CASE("coplanar_overlaps: overlaps worked by hand", "[coplanar]") {
  SECTION("two unit squares sharing half") {
    const std::vector<hrad::InputFace> f = {rect(0, 1, 0, 1), rect(0.5f, 1.5f, 0, 1)};
    const auto o = hrad::coplanar_overlaps(f);
    REQUIRE(o.size() == 1);
    CHECK(o[0].a == 0);
    CHECK(o[0].b == 1);
    CHECK(o[0].area == Approx(0.5).epsilon(1e-6));
  }
  SECTION("a triangle over a square, on a tilted plane far from the origin") {
    const float tilt = 0.7f;
    const vec3 t(1e3f, -2e3f, 5e2f);
    auto at = [&](float x, float y) {
      return vec3(x, std::cos(tilt) * y, std::sin(tilt) * y) + t;
    };
    const std::vector<hrad::InputFace> f = {
        rect(0, 2, 0, 2, 0, true, tilt, t),
        hrad::make_input_face({at(1, 1), at(3, 1), at(1, 3)})};  // [1, 2]² of it inside: 1
    const auto o = hrad::coplanar_overlaps(f);
    REQUIRE(o.size() == 1);
    CHECK(o[0].area == Approx(1.0).epsilon(1e-3));
  }
  SECTION("a copy of one face of a tessellated floor, among 20 000, and two ceilings") {
    std::vector<hrad::InputFace> f;
    for (int i = 0; i < 100; ++i)
      for (int j = 0; j < 100; ++j) {
        const float x = float(i) * 0.01f, y = float(j) * 0.01f;
        f.push_back(hrad::make_input_face({{x, y, 0}, {x + 0.01f, y, 0}, {x + 0.01f, y + 0.01f, 0}}));
        f.push_back(hrad::make_input_face({{x, y, 0}, {x + 0.01f, y + 0.01f, 0}, {x, y + 0.01f, 0}}));
      }
    const std::size_t dup = 2 * (37 * 100 + 58);
    f.push_back(f[dup]);
    // And a ceiling over all of it twice: faces that span many cells are tested against all.
    f.push_back(rect(0, 1, 0, 1, 0.5f, false));
    f.push_back(rect(0.25f, 1, 0, 1, 0.5f, false));
    const auto o = hrad::coplanar_overlaps(f);
    INFO(o.size() << " overlaps among " << f.size() << " faces");
    REQUIRE(o.size() == 2);
    CHECK(o[0].a == dup);
    CHECK(o[0].b == f.size() - 3);
    CHECK(o[0].area == Approx(0.5e-4).epsilon(1e-3));
    CHECK(o[1].a == f.size() - 2);
    CHECK(o[1].b == f.size() - 1);
    CHECK(o[1].area == Approx(0.75).epsilon(1e-5));
  }
}

TEST_CASE("coplanar_overlaps: near misses are not overlaps", "[coplanar]") {
  const std::vector<std::pair<const char*, std::vector<hrad::InputFace>>> cases = {
      {"neighbours sharing an edge", {rect(0, 1, 0, 1), rect(1, 2, 0, 1)}},
      {"the two triangles of a quad",
       {hrad::make_input_face({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}}),
        hrad::make_input_face({{0, 0, 0}, {1, 1, 0}, {0, 1, 0}})}},
      {"back to back (a box's bottom on a floor)", {rect(0, 1, 0, 1), rect(0, 1, 0, 1, 0, false)}},
      {"planes 1e-3 apart", {rect(0, 1, 0, 1), rect(0, 1, 0, 1, 1e-3f)}},
      {"normals 0.01 rad apart", {rect(0, 1, 0, 1), rect(0, 1, 0, 1, 0, true, 0.01f)}},
      {"one face", {rect(0, 1, 0, 1)}},
  };
  for (const auto& [name, faces] : cases) {
    INFO(name);
    CHECK(hrad::coplanar_overlaps(faces).empty());
  }
}

TEST_CASE("coplanar_overlaps: the grids find exactly the pairs a test of every pair finds",
          "[coplanar]") {
  // Faces of sizes over six orders of magnitude (each in the grid of its size) in three planes,
  // two tilted, and a few facing the other way, with overlaps at random: the pairs found must be
  // those of the same predicate tried on all n(n − 1)/2 pairs.
  hrad::Pcg32 rng(2024);
  auto u = [&] { return rng.uniform_float(); };
  std::vector<hrad::InputFace> faces;
  const float tilts[3] = {0.0f, 0.3f, -1.1f};
  for (int k = 0; k < 600; ++k) {
    const float w = std::pow(10.0f, -4.0f + 5.0f * u());  // 1e-4 to 10
    const float x = 20.0f * u() - 10.0f, y = 20.0f * u() - 10.0f;
    const float aspect = 0.2f + 2.0f * u();
    faces.push_back(rect(x, x + w, y, y + aspect * w, 0.0f, u() > 0.1f, tilts[k % 3]));
  }
  // Copies of some, moved by a fraction of their size (overlapping) or more (not).
  for (int k = 0; k < 200; ++k) {
    const hrad::InputFace& f = faces[std::size_t(rng.next_u32() % 600)];
    const vec3 d = (u() * 1.5f) * (f.vertex[2] - f.vertex[0]);
    hrad::InputFace g = f;
    for (std::uint32_t c = 0; c < g.vertex_count; ++c) g.vertex[c] += d;
    faces.push_back(g);
  }
  const auto found = hrad::coplanar_overlaps(faces);

  hrad::Bounds all;
  for (const hrad::InputFace& f : faces)
    for (const vec3& p : f.vertices()) all.extend(p);
  const double tol = 1e-6 * all.diagonal() + 4.0 * double(FLT_EPSILON) * all.max_abs_coordinate();
  std::vector<hrad::CoplanarOverlap> expected;
  for (std::uint32_t i = 0; i < faces.size(); ++i)
    for (std::uint32_t j = i + 1; j < faces.size(); ++j) {
      const hrad::InputFace &a = faces[i], &b = faces[j];
      if (glm::dot(glm::dvec3(a.normal), glm::dvec3(b.normal)) < std::cos(1e-3)) continue;
      bool in_plane = true;
      for (const vec3& p : b.vertices())
        in_plane = in_plane && std::abs(glm::dot(glm::dvec3(a.normal),
                                                 glm::dvec3(p) - glm::dvec3(a.vertex[0]))) <= tol;
      if (!in_plane) continue;
      const double shared =
          hrad::detail::convex_overlap_area(a.vertices(), b.vertices(), glm::dvec3(a.normal));
      if (shared > 1e-4 * std::min(double(a.area), double(b.area))) expected.push_back({i, j, shared});
    }
  INFO(faces.size() << " faces: " << expected.size() << " overlapping pairs by brute force, "
                    << found.size() << " found");
  CHECK(expected.size() > 150);  // the copies overlap their originals, and some squares each other
  REQUIRE(found.size() == expected.size());
  std::size_t differ = 0;
  for (std::size_t k = 0; k < found.size(); ++k)
    differ += found[k].a != expected[k].a || found[k].b != expected[k].b ||
              found[k].area != expected[k].area;
  CHECK(differ == 0);
}
