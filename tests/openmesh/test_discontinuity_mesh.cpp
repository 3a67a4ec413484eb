// Tests of hrad/openmesh/discontinuity_mesh.hpp: a floor under a square lamp and a square plate,
// whose penumbra and umbra boundaries are the lamp's corners projected through the plate's edges
// (x and y = 0, 0.2, 0.4, 0.6 on the floor), cut along them; a box standing on a floor, whose
// contact line no element of the solved hierarchy straddles and across which the irradiance
// jumps from the open floor's to nothing.
#include <algorithm>
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hrad/embree/discontinuities.hpp"
#include "hrad/embree/solvers.hpp"
#include "hrad/openmesh/cornell_box.hpp"
#include "hrad/openmesh/discontinuity_mesh.hpp"
#include "hrad/openmesh/scene_builder.hpp"

namespace {

using glm::vec3;

void add_quad(hrad::SceneBuilder& b, const char* name, std::vector<vec3> p, std::uint32_t m,
              std::vector<glm::vec2> uv = {}) {
  const std::uint32_t idx[] = {0, 1, 2, 3}, sizes[] = {4};
  b.add_mesh({name, p, idx, sizes, std::span<const std::uint32_t>(&m, 1), uv});
}

// The floor [0, 1]² at z = 0 facing up (lightmap coordinates (x, y)), the lamp [0.4, 0.6]² at
// z = 1 facing down, the plate [0.3, 0.5]² at z = 0.5 facing down.
hrad::Scene lamp_plate_floor() {
  hrad::SceneBuilder b("lamp, plate, floor");
  const auto grey = b.add_material({"grey", vec3(0.5f), vec3(0.0f), false});
  const auto lamp = b.add_material({"lamp", vec3(0.0f), vec3(1.0f), false});
  add_quad(b, "floor", {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, grey,
           {{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  add_quad(b, "lamp", {{0.4f, 0.4f, 1}, {0.4f, 0.6f, 1}, {0.6f, 0.6f, 1}, {0.6f, 0.4f, 1}}, lamp);
  add_quad(b, "plate",
           {{0.3f, 0.3f, 0.5f}, {0.3f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}, {0.5f, 0.3f, 0.5f}}, grey);
  return std::move(b).build("lamp, plate, floor");
}

// The distance from x to the nearest edge of the faces of `scene` cut from input face `from`.
double to_piece_edges(const hrad::DiscontinuityMesh& dm, std::uint32_t from, const glm::dvec3& x) {
  double best = HUGE_VAL;
  for (std::uint32_t g = 0; g < dm.input_face.size(); ++g) {
    if (dm.input_face[g] != from) continue;
    const hrad::InputFace& f = dm.scene.faces()[g];
    for (std::uint32_t i = 0; i < f.vertex_count; ++i) {
      const glm::dvec3 a(f.vertex[i]), d = glm::dvec3(f.vertex[(i + 1) % f.vertex_count]) - a;
      const double t = std::clamp(glm::dot(x - a, d) / glm::dot(d, d), 0.0, 1.0);
      best = std::min(best, glm::distance(x, a + t * d));
    }
  }
  return best;
}

// Every piece of `dm` lies in the plane of the input face it names, of its surface and material,
// and each input face's pieces cover it: their areas sum to its own.
void check_pieces_cover(const hrad::Scene& scene, const hrad::DiscontinuityMesh& dm) {
  REQUIRE(dm.input_face.size() == dm.scene.faces().size());
  std::vector<double> area(scene.faces().size(), 0.0);
  for (std::uint32_t g = 0; g < dm.input_face.size(); ++g) {
    const hrad::InputFace& p = dm.scene.faces()[g];
    const hrad::InputFace& f = scene.faces()[dm.input_face[g]];
    CAPTURE(g, dm.input_face[g]);
    CHECK(glm::dot(p.normal, f.normal) == Approx(1.0).epsilon(1e-5));
    CHECK(p.surface == f.surface);
    CHECK(p.material == f.material);
    area[dm.input_face[g]] += p.area;
  }
  for (std::uint32_t f = 0; f < scene.faces().size(); ++f) {
    CAPTURE(f);
    CHECK(area[f] == Approx(scene.faces()[f].area).epsilon(1e-5));
  }
}

}  // namespace

TEST_CASE("Discontinuity mesh: the floor cut along the closed-form penumbra and umbra edges",
          "[openmesh][discontinuity]") {
  const hrad::Scene scene = lamp_plate_floor();
  const hrad::EmbreeVisibility vis(scene.faces());
  const hrad::DiscontinuitySet set =
      hrad::find_discontinuities(scene.faces(), scene.materials(), vis);
  hrad::DiscontinuityMeshOptions o;
  o.eps = 0.0;  // every segment
  const hrad::DiscontinuityMesh dm = hrad::discontinuity_mesh(scene, set, o);
  INFO(set.segments.size() << " segments, " << dm.report.used << " used, " << dm.report.pieces
                           << " pieces");
  CHECK(dm.report.faces_cut == 1);  // the floor alone: nothing else is shadowed
  CHECK(dm.report.light == 0);
  CHECK(dm.report.limited == 0);
  REQUIRE(dm.input_face.size() == dm.scene.faces().size());
  // The lines x = c and y = c on the floor, c = 0.2, 0.4, 0.6 (0 is its edge), are element
  // edges wherever the plate's shadow has them: x = 0.2 and 0.4 for y in the umbra's and
  // penumbra's overlap [0.2, 0.4], x = 0.6 for y in [0.2, 0.4], and the same across.
  for (const double c : {0.2, 0.4, 0.6})
    for (int k = 0; k <= 20; ++k) {
      const double t = 0.2 + 0.2 * double(k) / 20.0;
      CAPTURE(c, t);
      CHECK(to_piece_edges(dm, 0, {c, t, 0.0}) < 1e-5);
      CHECK(to_piece_edges(dm, 0, {t, c, 0.0}) < 1e-5);
    }
  // A point well inside a penumbra's piece is on no edge: the check above can fail.
  CHECK(to_piece_edges(dm, 0, {0.3, 0.9, 0.0}) > 1e-2);
  check_pieces_cover(scene, dm);
  for (std::uint32_t g = 0; g < dm.input_face.size(); ++g)
    CHECK(dm.scene.faces()[g].keep_apart == (dm.input_face[g] == 0));  // the floor's pieces
  // The new vertices' lightmap coordinates are the floor's affine map: (x, y).
  const hrad::Surface& floor = dm.scene.surfaces()[0];
  REQUIRE(floor.has_uv1);
  for (hrad::Mesh::VertexHandle v : floor.mesh.vertices()) {
    const auto& p = floor.mesh.point(v);
    const auto& t = floor.mesh.property(floor.uv1, v);
    CHECK(t[0] == Approx(p[0]).margin(1e-6));
    CHECK(t[1] == Approx(p[1]).margin(1e-6));
  }
  // The solver keeps the pieces apart (InputFace::keep_apart), though their union is the floor.
  const hrad::EmbreeVisibility cut_vis(dm.scene.faces());
  hrad::EmbreeHierarchicalSolver<> solver(dm.scene.faces(), dm.scene.materials(), cut_vis);
  CHECK(solver.counts().merged_faces == 0);
  CHECK(solver.forest().roots().size() == dm.scene.faces().size());
}

TEST_CASE("Discontinuity mesh: each piece of the Cornell box leads back to its face",
          "[openmesh][discontinuity]") {
  // The blocks are one mesh each, five faces meeting at right angles: a piece's face must be
  // found in its plane, not only within its edges' half-planes.
  const hrad::Scene scene = hrad::cornell_box();
  hrad::DiscontinuityOptions contacts;
  contacts.shadows = false;
  const hrad::DiscontinuitySet set =
      hrad::find_discontinuities(scene.faces(), scene.materials(), nullptr, contacts);
  hrad::DiscontinuityMeshOptions o;
  o.eps = 0.0;
  const hrad::DiscontinuityMesh dm = hrad::discontinuity_mesh(scene, set, o);
  CHECK(dm.report.faces_cut >= 1);
  check_pieces_cover(scene, dm);
}

TEST_CASE("Discontinuity mesh: the lightest segments and the smallest pieces are not cut",
          "[openmesh][discontinuity]") {
  const hrad::Scene scene = lamp_plate_floor();
  const hrad::EmbreeVisibility vis(scene.faces());
  const hrad::DiscontinuitySet set =
      hrad::find_discontinuities(scene.faces(), scene.materials(), vis);
  REQUIRE(!set.segments.empty());
  for (std::size_t i = 1; i < set.segments.size(); ++i)
    CHECK(set.segments[i - 1].weight >= set.segments[i].weight);  // heaviest first
  hrad::DiscontinuityMeshOptions o;
  o.eps = set.segments.front().weight * 1.0001;
  const hrad::DiscontinuityMesh none = hrad::discontinuity_mesh(scene, set, o);
  CHECK(none.report.light == set.segments.size());
  CHECK(none.report.faces_cut == 0);
  CHECK(none.scene.faces().size() == scene.faces().size());
  o.eps = 0.0;
  o.min_area = 0.5;  // half the scene: no cut leaves two such pieces
  const hrad::DiscontinuityMesh big = hrad::discontinuity_mesh(scene, set, o);
  CHECK(big.report.faces_cut == 0);
  CHECK(big.report.limited > 0);
}

TEST_CASE("Discontinuity mesh: no element straddles a box's contact line, the light jumps there",
          "[openmesh][discontinuity]") {
  // A box [0.1, 0.3]² × [0, 0.1] without a bottom standing on the floor [0, 1]², a lamp
  // [0.4, 0.6]² at z = 1. Its footprint's edges are at no quadtree's split of the floor.
  hrad::SceneBuilder b("box on a floor");
  const auto grey = b.add_material({"grey", vec3(0.5f), vec3(0.0f), false});
  const auto lamp = b.add_material({"lamp", vec3(0.0f), vec3(1.0f), false});
  add_quad(b, "floor", {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, grey);
  add_quad(b, "lamp", {{0.4f, 0.4f, 1}, {0.4f, 0.6f, 1}, {0.6f, 0.6f, 1}, {0.6f, 0.4f, 1}}, lamp);
  const float x0 = 0.1f, x1 = 0.3f, h = 0.1f;
  add_quad(b, "top", {{x0, x0, h}, {x1, x0, h}, {x1, x1, h}, {x0, x1, h}}, grey);
  add_quad(b, "south", {{x0, x0, 0}, {x1, x0, 0}, {x1, x0, h}, {x0, x0, h}}, grey);
  add_quad(b, "east", {{x1, x0, 0}, {x1, x1, 0}, {x1, x1, h}, {x1, x0, h}}, grey);
  add_quad(b, "north", {{x1, x1, 0}, {x0, x1, 0}, {x0, x1, h}, {x1, x1, h}}, grey);
  add_quad(b, "west", {{x0, x1, 0}, {x0, x0, 0}, {x0, x0, h}, {x0, x1, h}}, grey);
  const hrad::Scene scene = std::move(b).build("box on a floor");
  const hrad::EmbreeVisibility vis(scene.faces());
  const hrad::DiscontinuitySet set =
      hrad::find_discontinuities(scene.faces(), scene.materials(), vis);
  const hrad::DiscontinuityMesh dm = hrad::discontinuity_mesh(scene, set);
  CHECK(dm.report.faces_cut >= 1);
  // Contacts alone need no rays: the same contact segments without a visibility.
  hrad::DiscontinuityOptions contacts;
  contacts.shadows = false;
  const hrad::DiscontinuitySet alone =
      hrad::find_discontinuities(scene.faces(), scene.materials(), nullptr, contacts);
  CHECK(alone.emitters == 0);
  CHECK(alone.wedges == 0);
  std::size_t on_floor = 0;
  for (const hrad::DiscontinuitySegment& s : alone.segments) {
    CHECK(s.kind == hrad::DiscontinuitySegment::Kind::contact);
    on_floor += s.receiver == 0;
    // Each is one of the full set's, where a shadow's trace along the same line may stand for it.
    bool found = false;
    for (const hrad::DiscontinuitySegment& t : set.segments)
      found = found || (t.receiver == s.receiver && glm::distance(t.a, s.a) < 1e-9 &&
                        glm::distance(t.b, s.b) < 1e-9) ||
              (t.receiver == s.receiver && glm::distance(t.a, s.b) < 1e-9 &&
               glm::distance(t.b, s.a) < 1e-9);
    CHECK(found);
  }
  CHECK(on_floor == 4);  // the box's four sides on the floor
  // How many floor leaves of a solution straddle the footprint's boundary, and the mean B of
  // the leaves inside it and of those just outside its east side.
  struct Floor {
    std::size_t straddling = 0, inside = 0, outside = 0;
    double b_inside = 0.0, b_outside = 0.0;
  };
  auto solve = [&](const hrad::Scene& s, std::span<const std::uint32_t> input_face) {
    const hrad::EmbreeVisibility v(s.faces());
    hrad::BFOracle oracle;
    oracle.eps = 1e-6;
    hrad::EmbreeHierarchicalSolver<> solver(s.faces(), s.materials(), v, oracle);
    REQUIRE(solver.solve().status == hrad::SolveStatus::converged);
    const auto& forest = solver.forest();
    Floor out;
    const float e = 1e-5f;
    for (std::uint32_t i = 0; i < forest.nodes().size(); ++i) {
      const hrad::PatchNode& n = forest.node(i);
      const std::uint32_t face = forest.roots()[n.root].face;
      if (!n.is_leaf() || (input_face.empty() ? face : input_face[face]) != 0) continue;
      bool in = false, out_ = false;
      for (const vec3& c : n.polygon()) {
        const bool strictly_in = c.x > x0 + e && c.x < x1 - e && c.y > x0 + e && c.y < x1 - e;
        const bool strictly_out = c.x < x0 - e || c.x > x1 + e || c.y < x0 - e || c.y > x1 + e;
        in = in || strictly_in;
        out_ = out_ || strictly_out;
      }
      if (in && out_) ++out.straddling;
      const double B = double(forest.radiosity()[i].x);
      const vec3 m = n.centre;
      if (m.x > x0 && m.x < x1 && m.y > x0 && m.y < x1) {
        ++out.inside;
        out.b_inside += B;
      } else if (m.x > x1 && m.x < x1 + 0.02f && m.y > 0.15f && m.y < 0.25f) {
        ++out.outside;
        out.b_outside += B;
      }
    }
    out.b_inside /= double(std::max<std::size_t>(out.inside, 1));
    out.b_outside /= double(std::max<std::size_t>(out.outside, 1));
    return out;
  };
  const Floor whole = solve(scene, {});
  const Floor cut = solve(dm.scene, dm.input_face);
  INFO("uncut: " << whole.straddling << " straddling, inside " << whole.b_inside << ", outside "
                 << whole.b_outside << "; cut: " << cut.straddling << ", " << cut.b_inside
                 << ", " << cut.b_outside);
  CHECK(whole.straddling > 0);  // without the cut the quadtree does cross it
  CHECK(cut.straddling == 0);
  REQUIRE(cut.inside > 0);
  REQUIRE(cut.outside > 0);
  // No light under the box; just outside its sunlit side, nearly the open floor's: the point
  // (0.31, 0.2) sees the whole lamp over the box's top (0.1 high), at the floor's value there,
  // ρ·E·F = 0.5·π·F(point → lamp) directly.
  CHECK(cut.b_inside == 0.0);
  const double f = hrad::point_polygon_form_factor<double>(
      glm::dvec3(0.31, 0.2, 0.0), glm::dvec3(0, 0, 1), scene.faces()[1].vertices());
  const double open = 0.5 * scene.materials()[1].emission().x * f;
  // What the box's sides and the floor reflect adds a little: at most 30 % here.
  CHECK(cut.b_outside > 0.9 * open);
  CHECK(cut.b_outside < 1.3 * open);
}
