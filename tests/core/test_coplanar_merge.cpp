// merge_coplanar_faces: tessellated squares come back as one quad (cut into quads, into
// triangles, tilted far from the origin), and what must not merge does not: an L, a ring, a
// hexagon, two materials, two surfaces, faces back to back, a fold of 1e-3 rad, a step of 1e-3.
// Every result is checked against the faces it came from: the groups' areas sum to the faces',
// each face's centroid lies in its group's polygon, and every group is convex.
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "hrad/core/coplanar_merge.hpp"

namespace {

using glm::vec3;

// The unit square [x0, x0 + s] × [y0, y0 + s] in the plane through `o` spanned by u and v, cut
// into k × k cells, each a quad or (when `triangles`) two triangles along alternating diagonals.
std::vector<hrad::InputFace> cut_square(int k, bool triangles, vec3 o = vec3(0.0f),
                                        vec3 u = vec3(1, 0, 0), vec3 v = vec3(0, 1, 0),
                                        float x0 = 0.0f, float y0 = 0.0f, float s = 1.0f,
                                        std::uint32_t material = 0) {
  std::vector<hrad::InputFace> f;
  auto at = [&](int i, int j) {
    return o + (x0 + s * float(i) / float(k)) * u + (y0 + s * float(j) / float(k)) * v;
  };
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) {
      const vec3 a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      if (!triangles) {
        f.push_back(hrad::make_input_face({a, b, c, d}, material));
      } else if ((i + j) % 2 == 0) {
        f.push_back(hrad::make_input_face({a, b, c}, material));
        f.push_back(hrad::make_input_face({a, c, d}, material));
      } else {
        f.push_back(hrad::make_input_face({a, b, d}, material));
        f.push_back(hrad::make_input_face({b, c, d}, material));
      }
    }
  return f;
}

// What every merge must keep, whatever it merged.
void check_consistent(const std::vector<hrad::InputFace>& faces, const hrad::FaceMerge& m) {
  REQUIRE(m.group_of_face.size() == faces.size());
  REQUIRE(m.first_face.size() == m.groups.size());
  std::vector<double> area(m.groups.size(), 0.0);
  for (std::uint32_t f = 0; f < faces.size(); ++f) {
    const std::uint32_t g = m.group_of_face[f];
    REQUIRE(g < m.groups.size());
    CHECK(m.first_face[g] <= f);
    CHECK(faces[f].material == m.groups[g].material);
    area[g] += double(faces[f].area);
    // The face's centroid is inside its group's polygon (convex, wound about its normal).
    vec3 c(0.0f);
    for (const vec3& p : faces[f].vertices()) c += p;
    c /= float(faces[f].vertex_count);
    const hrad::InputFace& poly = m.groups[g];
    for (std::uint32_t i = 0; i < poly.vertex_count; ++i) {
      const vec3 a = poly.vertex[i], b = poly.vertex[(i + 1) % poly.vertex_count];
      CHECK(glm::dot(glm::cross(b - a, c - a), poly.normal) >= -1e-6f);
    }
  }
  for (std::uint32_t g = 0; g < m.groups.size(); ++g) {
    CHECK(m.group_of_face[m.first_face[g]] == g);
    CHECK(double(m.groups[g].area) == Approx(area[g]).epsilon(1e-5));
    CHECK(hrad::polygon_area(m.groups[g].vertices()) == Approx(area[g]).epsilon(1e-5));
    if (g > 0) CHECK(m.first_face[g - 1] < m.first_face[g]);
  }
}

}  // namespace

TEST_CASE("merge_coplanar_faces: a tessellated square becomes the one quad it was", "[merge]") {
  for (const bool triangles : {false, true})
    for (const int k : {2, 7, 32}) {
      CAPTURE(triangles, k);
      const auto faces = cut_square(k, triangles);
      const hrad::FaceMerge m = hrad::merge_coplanar_faces(faces);
      check_consistent(faces, m);
      REQUIRE(m.groups.size() == 1);
      CHECK(m.groups[0].vertex_count == 4);
      CHECK(m.groups[0].area == Approx(1.0).epsilon(1e-6));
      CHECK(m.merged_faces == faces.size());
      CHECK(m.merged_groups == 1);
      CHECK(m.regions_not_convex == 0);
      CHECK(glm::dot(m.groups[0].normal, vec3(0, 0, 1)) == Approx(1.0f));
      // The quad starts where the first face does (so a face cut up and merged back has its own
      // corner order, and its own hierarchy), and its corners are the square's.
      CHECK(m.groups[0].vertex[0] == faces[0].vertex[0]);
      for (const vec3 corner : {vec3(0, 0, 0), vec3(1, 0, 0), vec3(1, 1, 0), vec3(0, 1, 0)}) {
        float nearest = 1.0f;
        for (std::uint32_t i = 0; i < 4; ++i)
          nearest = std::min(nearest, glm::distance(corner, m.groups[0].vertex[i]));
        CHECK(nearest < 1e-6f);
      }
    }
}

TEST_CASE("merge_coplanar_faces: tilted, far from the origin, a wall of 2 000 triangles",
          "[merge]") {
  const vec3 o(1.2e3f, -0.8e3f, 0.5e3f);  // a level a kilometre across, after the floating origin
  const vec3 u = glm::normalize(vec3(1, 2, 0)), v = glm::normalize(glm::cross(vec3(0.3f, 0.1f, 1), u));
  const auto faces = cut_square(32, true, o, u, glm::normalize(glm::cross(u, v)), 0, 0, 3.0f);
  REQUIRE(faces.size() == 2048);
  const hrad::FaceMerge m = hrad::merge_coplanar_faces(faces);
  check_consistent(faces, m);
  REQUIRE(m.groups.size() == 1);
  CHECK(m.groups[0].vertex_count == 4);
  CHECK(m.groups[0].area == Approx(9.0).epsilon(1e-4));
}

TEST_CASE("merge_coplanar_faces: what is not one convex polygon stays apart", "[merge]") {
  SECTION("an L of three squares, each two triangles: the squares come back, not the L") {
    std::vector<hrad::InputFace> f;
    for (auto [x, y] : {std::pair{0.0f, 0.0f}, {1.0f, 0.0f}, {0.0f, 1.0f}}) {
      auto part = cut_square(1, true, vec3(0.0f), vec3(1, 0, 0), vec3(0, 1, 0), x, y);
      f.insert(f.end(), part.begin(), part.end());
    }
    const hrad::FaceMerge m = hrad::merge_coplanar_faces(f);
    check_consistent(f, m);
    CHECK(m.regions_not_convex == 1);
    REQUIRE(m.groups.size() == 3);
    for (const auto& g : m.groups) CHECK(g.vertex_count == 4);
    CHECK(m.merged_faces == 6);
  }
  SECTION("a ring of eight squares round a hole") {
    std::vector<hrad::InputFace> f;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (i != 1 || j != 1) {
          auto part = cut_square(1, false, vec3(0.0f), vec3(1, 0, 0), vec3(0, 1, 0), float(i), float(j));
          f.insert(f.end(), part.begin(), part.end());
        }
    const hrad::FaceMerge m = hrad::merge_coplanar_faces(f);
    check_consistent(f, m);
    CHECK(m.groups.size() == 8);
    CHECK(m.regions_not_convex == 1);
  }
  SECTION("a hexagon of six triangles: six corners are more than a root has") {
    std::vector<hrad::InputFace> f;
    for (int i = 0; i < 6; ++i) {
      const float a = float(i) * 1.0471976f, b = float(i + 1) * 1.0471976f;
      f.push_back(hrad::make_input_face({vec3(0.0f), vec3(std::cos(a), std::sin(a), 0),
                                         vec3(std::cos(b), std::sin(b), 0)}));
    }
    const hrad::FaceMerge m = hrad::merge_coplanar_faces(f);
    check_consistent(f, m);
    CHECK(m.regions_not_convex == 1);
    CHECK(m.groups.size() >= 3);
  }
  SECTION("two materials, two surfaces") {
    auto a = cut_square(1, true, vec3(0.0f), vec3(1, 0, 0), vec3(0, 1, 0), 0, 0, 1, 0);
    auto b = cut_square(1, true, vec3(0.0f), vec3(1, 0, 0), vec3(0, 1, 0), 0, 0, 1, 1);
    std::vector<hrad::InputFace> f = {a[0], b[1]};  // one square's halves, two materials
    hrad::FaceMerge m = hrad::merge_coplanar_faces(f);
    check_consistent(f, m);
    CHECK(m.groups.size() == 2);
    f = {a[0], a[1]};
    f[1].surface = 1;
    m = hrad::merge_coplanar_faces(f);
    CHECK(m.groups.size() == 2);
    f[1].surface = 0;
    m = hrad::merge_coplanar_faces(f);
    CHECK(m.groups.size() == 1);  // the control: the same two halves of one surface merge
  }
  SECTION("back to back, folded by 1e-3 rad, stepped by 1e-3") {
    const auto up = cut_square(1, true);
    hrad::InputFace down = hrad::make_input_face({up[1].vertex[0], up[1].vertex[2], up[1].vertex[1]});
    std::vector<hrad::InputFace> f = {up[0], down};
    CHECK(hrad::merge_coplanar_faces(f).groups.size() == 2);
    // a = (0,0), c = (1,1) shared; the second triangle's far corner (0,1) lifted.
    for (const float lift : {1e-3f, -1e-3f}) {
      hrad::InputFace t = up[1];
      t.vertex[2].z = lift;
      t = hrad::make_input_face({t.vertex[0], t.vertex[1], t.vertex[2]});
      f = {up[0], t};
      CHECK(hrad::merge_coplanar_faces(f).groups.size() == 2);
    }
    hrad::InputFace s = up[1];
    for (auto& p : s.vertex) p.z += 1e-3f;  // no longer shares the edge
    f = {up[0], s};
    CHECK(hrad::merge_coplanar_faces(f).groups.size() == 2);
    f = {up[0], up[1]};
    CHECK(hrad::merge_coplanar_faces(f).groups.size() == 1);  // the control
  }
}

TEST_CASE("merge_coplanar_faces: a box's faces stay six, its cut faces become six", "[merge]") {
  // A unit cube, each face cut 4 × 4 into triangles: six quads, none across an edge of the box.
  std::vector<hrad::InputFace> f;
  const vec3 axes[3] = {vec3(1, 0, 0), vec3(0, 1, 0), vec3(0, 0, 1)};
  for (int a = 0; a < 3; ++a) {
    const vec3 n = axes[a], u = axes[(a + 1) % 3], v = axes[(a + 2) % 3];
    auto hi = cut_square(4, true, n, u, v);        // the face at +n, facing +n
    auto lo = cut_square(4, true, vec3(0.0f), v, u);  // the face at 0, facing −n
    f.insert(f.end(), hi.begin(), hi.end());
    f.insert(f.end(), lo.begin(), lo.end());
  }
  const hrad::FaceMerge m = hrad::merge_coplanar_faces(f);
  check_consistent(f, m);
  CHECK(m.groups.size() == 6);
  CHECK(m.merged_faces == f.size());
  CHECK(hrad::unmerged_faces(f).groups.size() == f.size());
}
