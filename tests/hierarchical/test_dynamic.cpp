// Tests of dynamic radiosity (HierarchicalSolver::set_transform, set_materials): a small block
// moved across the floor of the Cornell box, against full solves of the moved scene (an
// independent solution: a new solver, BVH and hierarchy), against itself moved back, across
// thread counts, and with transforms it must refuse. The block is a 10 cm cube standing on the
// floor in front of the tall block, right of the short one, and moves towards the red wall over
// open floor.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat4x4.hpp>

#include "hierarchical_test.hpp"
#include "hrad/core/random.hpp"
#include "hrad/core/shaft.hpp"

namespace {

using namespace hrad_test;
using Solver = hrad::HierarchicalSolver<hrad::DefaultTraits, hrad::BFOracle,
                                        hrad::PointPolygonEstimator, hrad::EmbreeVisibility,
                                        hrad::TbbExecutor>;

constexpr float kCube = 0.1f;                   // the block's side, m
const glm::vec3 kCorner(0.32f, 0.0f, 0.04f);   // its corner at rest: x 0.32–0.42, z 0.04–0.14
const glm::vec3 kFootprint = kCorner + glm::vec3(0.5f * kCube, 0.0f, 0.5f * kCube);

// The Cornell box's faces with the cube's five (no bottom: it stands on the floor) as one more
// surface, placed by `m`.
struct CubeScene {
  std::vector<hrad::InputFace> faces;
  std::uint32_t cube = 0;  // its surface
};
CubeScene cube_scene(const glm::mat4& m = glm::mat4(1.0f), bool with_cube = true) {
  static const hrad::Scene box = hrad::cornell_box();
  CubeScene s;
  s.faces.assign(box.faces().begin(), box.faces().end());
  s.cube = std::uint32_t(box.surfaces().size());
  auto p = [&](float x, float y, float z) {
    return glm::vec3(m * glm::vec4(kCorner + kCube * glm::vec3(x, y, z), 1.0f));
  };
  const std::vector<hrad::InputFace> cube = {
      hrad::make_input_face({p(0, 1, 0), p(0, 1, 1), p(1, 1, 1), p(1, 1, 0)}),  // top
      hrad::make_input_face({p(0, 0, 0), p(0, 1, 0), p(1, 1, 0), p(1, 0, 0)}),  // −z
      hrad::make_input_face({p(1, 0, 1), p(1, 1, 1), p(0, 1, 1), p(0, 0, 1)}),  // +z
      hrad::make_input_face({p(0, 0, 1), p(0, 1, 1), p(0, 1, 0), p(0, 0, 0)}),  // −x
      hrad::make_input_face({p(1, 0, 0), p(1, 1, 0), p(1, 1, 1), p(1, 0, 1)})};  // +x
  for (hrad::InputFace f : cube) {
    if (!with_cube) break;
    f.surface = s.cube;
    f.material = 0;  // white
    s.faces.push_back(f);
  }
  return s;
}
std::span<const hrad::Material> materials() {
  static const hrad::Scene box = hrad::cornell_box();
  return box.materials();
}

hrad::VisibilityOptions movable() {
  hrad::VisibilityOptions o;
  o.movable_surfaces = true;
  return o;
}
hrad::HierarchicalOptions dynamic_options() {
  hrad::HierarchicalOptions o;
  o.dynamic = true;
  o.tolerance = 1e-6;  // converged well below the differences the tests look at
  return o;
}
hrad::BFOracle oracle() {
  hrad::BFOracle o;
  o.eps = 3e-5;  // coarser than the default, for time
  return o;
}
glm::mat4 shift(float dx, float dz = 0.0f) {
  return glm::translate(glm::mat4(1.0f), glm::vec3(dx, 0.0f, dz));
}

// A solver with the BVH it moves surfaces in.
struct Dynamic {
  CubeScene scene = cube_scene();
  hrad::EmbreeVisibility vis{scene.faces, movable()};
  Solver solver;
  explicit Dynamic(int threads = 0)
      : solver(scene.faces, materials(), vis, oracle(), dynamic_options(), {},
               hrad::TbbExecutor(threads)) {}
};

// B at the points of a fixed grid on every input face (its own leaf's constant B there), the
// scene's faces at rest: what the tests compare solutions by, whatever their hierarchies.
struct Probe {
  std::uint32_t face;
  glm::vec3 point;  // at rest
};
std::vector<Probe> probes(const std::vector<hrad::InputFace>& faces, std::uint32_t skip) {
  std::vector<Probe> out;
  for (std::uint32_t f = 0; f < faces.size(); ++f) {
    if (faces[f].surface == skip) continue;  // the moving block's own points move
    const auto v = faces[f].vertices();
    for (int i = 1; i < 8; ++i)
      for (int j = 1; j < 8; ++j) {
        const float u = float(i) / 8.0f, w = float(j) / 8.0f;
        const glm::vec3 p = v.size() == 4 ? (1 - u) * (1 - w) * v[0] + u * (1 - w) * v[1] +
                                                u * w * v[2] + (1 - u) * w * v[3]
                                          : v[0] + u * (1 - w) * (v[1] - v[0]) +
                                                u * w * (v[2] - v[0]);
        out.push_back({f, p});
      }
  }
  return out;
}
std::vector<float> sample(const Solver& s, const std::vector<Probe>& at) {
  std::vector<float> b;
  for (const Probe& p : at) {
    const hrad::RootIndex r = s.forest().root_of_face(hrad::FaceIndex(p.face), false);
    b.push_back(s.forest().radiosity_at(r, p.point).x + s.forest().radiosity_at(r, p.point).y +
                s.forest().radiosity_at(r, p.point).z);
  }
  return b;
}
// Σ|a − b| / Σ b over the probes, and the largest |a − b| / mean b.
std::pair<double, double> difference(const std::vector<float>& a, const std::vector<float>& b) {
  double d = 0.0, sum = 0.0, most = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    d += std::abs(double(a[i]) - b[i]);
    sum += b[i];
    most = std::max(most, std::abs(double(a[i]) - b[i]));
  }
  return {d / sum, most / (sum / double(b.size()))};
}

// A full solve of the scene with the cube placed by m (or without it), at the tests' ε or another.
std::vector<float> full_solve(const glm::mat4& m, const std::vector<Probe>& at,
                              bool with_cube = true, double eps = oracle().eps) {
  const CubeScene scene = cube_scene(m, with_cube);
  const hrad::EmbreeVisibility vis(scene.faces);
  hrad::BFOracle o = oracle();
  o.eps = eps;
  Solver s(scene.faces, materials(), vis, o, dynamic_options());
  REQUIRE(s.solve().status == hrad::SolveStatus::converged);
  return sample(s, at);
}

}  // namespace

TEST_CASE("Dynamic radiosity: a moved block against a full solve of the moved scene",
          "[hierarchical][dynamic]") {
  Dynamic d;
  REQUIRE(d.solver.solve().status == hrad::SolveStatus::converged);
  const std::vector<Probe> at = probes(d.scene.faces, d.scene.cube);
  const std::vector<float> before = sample(d.solver, at);
  const std::size_t links_before = d.solver.links().size();
  const hrad::MotionUpdate up = d.solver.set_transform(d.scene.cube, shift(0.1f));
  REQUIRE(d.solver.solve().status == hrad::SolveStatus::converged);
  const std::vector<float> moved = sample(d.solver, at);
  const std::vector<float> full = full_solve(shift(0.1f), at);
  // The oracle's error: each solve's from one ten times finer.
  const std::vector<float> fine = full_solve(shift(0.1f), at, true, 0.1 * oracle().eps);
  const auto [mean, most] = difference(moved, full);
  const auto [err_moved, most_err_moved] = difference(moved, fine);
  const auto [err_full, most_err_full] = difference(full, fine);
  const auto [change, most_change] = difference(before, full);
  WARN("moved 10 cm: " << up.links_removed << " links made again, " << up.links_reevaluated
                       << " traced again, " << up.links_kept << " kept of " << links_before
                       << "; against the full solve: mean " << mean * 100 << " %, largest "
                       << most * 100 << " % of the mean; from a solve ten times finer: moved "
                       << err_moved * 100 << " %, full " << err_full * 100
                       << " %; the move changed " << change * 100 << " %");
  CHECK(up.links_kept + up.links_reevaluated + up.links_removed == links_before);
  CHECK(up.links_kept > links_before / 2);  // most of the box never sees the block move
  // The two hierarchies differ, so they agree to the oracle's error, not to the bit: the moved
  // solution is as far from a finer one as the full solve is.
  CHECK(mean < err_full);
  CHECK(err_moved < 1.25 * err_full);
  CHECK(mean < 0.3 * change);
}

TEST_CASE("Dynamic radiosity: the shadow moves with the block", "[hierarchical][dynamic]") {
  Dynamic d;
  REQUIRE(d.solver.solve().status == hrad::SolveStatus::converged);
  const std::uint32_t floor = 0;
  const glm::vec3 old_place = kFootprint, new_place = kFootprint + glm::vec3(0.1f, 0, 0);
  const std::vector<Probe> at = {{floor, old_place}, {floor, new_place}};
  const std::vector<float> b0 = sample(d.solver, at);
  d.solver.set_transform(d.scene.cube, shift(0.1f));
  REQUIRE(d.solver.solve().status == hrad::SolveStatus::converged);
  const std::vector<float> b1 = sample(d.solver, at);
  const std::vector<float> full = full_solve(shift(0.1f), at);
  const std::vector<float> open = full_solve(glm::mat4(1.0f), {{floor, old_place}}, false);
  WARN("floor where the block was: " << b0[0] << " → " << b1[0] << " (full solve " << full[0]
                                     << "); where it went: " << b0[1] << " → " << b1[1]
                                     << " (full solve " << full[1] << "); the floor there "
                                     << "without the block " << open[0]);
  // Under the block the floor sees nothing; where it left, it is lit as the open floor is.
  CHECK(b0[0] < 0.05f * b0[1]);
  // Where it left, lit as in the full solve, and as the floor of the box without the block but
  // for the light the block now sends it from beside (a few per cent).
  CHECK(b1[0] == Approx(full[0]).epsilon(0.03));
  CHECK(b1[0] == Approx(open[0]).epsilon(0.08));
  CHECK(b1[1] < 0.05f * b1[0]);
}

TEST_CASE("Dynamic radiosity: moving a block and moving it back", "[hierarchical][dynamic]") {
  Dynamic d;
  REQUIRE(d.solver.solve().status == hrad::SolveStatus::converged);
  const std::vector<Probe> at = probes(d.scene.faces, d.scene.cube);
  const std::vector<float> before = sample(d.solver, at);
  const std::size_t links_before = d.solver.links().size();
  std::vector<glm::vec3> corners;
  for (const hrad::PatchNode& n : d.solver.forest().nodes())
    corners.insert(corners.end(), n.corner.begin(), n.corner.end());
  d.solver.set_transform(d.scene.cube, shift(0.1f));
  REQUIRE(d.solver.solve().status == hrad::SolveStatus::converged);
  const std::vector<float> away = sample(d.solver, at);
  d.solver.set_transform(d.scene.cube, glm::mat4(1.0f));
  REQUIRE(d.solver.solve().status == hrad::SolveStatus::converged);
  const std::vector<float> back = sample(d.solver, at);
  // Every node made before the move is where it was, to the bit.
  std::size_t moved_corners = 0;
  for (std::size_t i = 0; i < corners.size() / 4; ++i)
    for (int k = 0; k < 4; ++k)
      moved_corners += corners[4 * i + k] != d.solver.forest().nodes()[i].corner[k];
  CHECK(moved_corners == 0);
  const auto [mean, most] = difference(back, before);
  const auto [mean_away, most_away] = difference(away, before);
  WARN("moved away and back: " << d.solver.links().size() << " links (" << links_before
                               << " before); the solution differs from the first by " << mean * 100
                               << " % (largest " << most * 100 << " %), away by "
                               << mean_away * 100 << " %");
  CHECK(mean < 0.1 * mean_away);
  CHECK(mean < 0.002);
  CHECK(double(d.solver.links().size()) < 1.1 * double(links_before));
}

TEST_CASE("Dynamic radiosity: links whose shaft misses both places are kept as they were",
          "[hierarchical][dynamic]") {
  Dynamic d;
  REQUIRE(d.solver.solve().status == hrad::SolveStatus::converged);
  std::map<std::pair<std::uint32_t, std::uint32_t>, hrad::Link> old;
  for (const hrad::Link& l : d.solver.links()) old[{l.receiver, l.source}] = l;
  const hrad::MotionUpdate up = d.solver.set_transform(d.scene.cube, shift(0.1f));
  const CubeScene at_rest = cube_scene(), moved = cube_scene(shift(0.1f));
  std::vector<hrad::InputFace> block;
  hrad::Bounds old_box, new_box;
  for (const auto* s : {&at_rest, &moved})
    for (const hrad::InputFace& f : s->faces)
      if (f.surface == s->cube) {
        block.push_back(f);
        for (const glm::vec3& p : f.vertices()) (s == &at_rest ? old_box : new_box).extend(p);
      }
  auto bounds = [&](std::uint32_t id) {
    if (hrad::is_cluster_id(id)) return d.solver.clusters().cluster(hrad::cluster_of_id(id)).bounds;
    hrad::Bounds b;
    for (const glm::vec3& p : d.solver.forest().node(id).polygon()) b.extend(p);
    return b;
  };
  auto on_block = [&](std::uint32_t id) {
    if (hrad::is_cluster_id(id)) return false;  // (no cluster here holds the block alone)
    return at_rest.faces[d.solver.forest().root_of(id).face].surface == at_rest.cube;
  };
  // The links of the moved solver whose shaft misses the block in both places, neither end on
  // it, are the ones it kept, each as it was, to the bit.
  std::vector<const hrad::Link*> clear;
  std::size_t changed = 0;
  for (const hrad::Link& l : d.solver.links()) {
    if (on_block(l.receiver) || on_block(l.source)) continue;
    const hrad::Shaft shaft(bounds(l.receiver), bounds(l.source));
    if (!shaft.misses(old_box, 0.0) || !shaft.misses(new_box, 0.0)) continue;
    const auto it = old.find({l.receiver, l.source});
    changed += it == old.end() || std::memcmp(&it->second, &l, sizeof(hrad::Link)) != 0;
    clear.push_back(&l);
  }
  // An independent look at those: segments between random points of their two ends never meet
  // the block, at rest or moved (a BVH of the block alone, in both places).
  const hrad::EmbreeVisibility block_vis(block);
  std::size_t checked = 0, crossing = 0;
  hrad::Pcg32 rng(17);
  for (const hrad::Link* l : clear) {
    if (hrad::is_cluster_id(l->receiver) || hrad::is_cluster_id(l->source)) continue;
    if (++checked > 4000) break;
    const hrad::PatchNode& r = d.solver.forest().node(l->receiver);
    const hrad::PatchNode& s = d.solver.forest().node(l->source);
    auto point = [&](const hrad::PatchNode& n) {  // inside the node's polygon
      float u = rng.uniform_float(), v = rng.uniform_float();
      if (n.count == 3) {
        if (u + v > 1.0f) u = 1.0f - u, v = 1.0f - v;
        return n.corner[0] + u * (n.corner[1] - n.corner[0]) + v * (n.corner[2] - n.corner[0]);
      }
      return (1 - u) * (1 - v) * n.corner[0] + u * (1 - v) * n.corner[1] + u * v * n.corner[2] +
             (1 - u) * v * n.corner[3];
    };
    for (int k = 0; k < 8; ++k) crossing += !block_vis.visible(point(r), point(s));
  }
  WARN(up.links_kept << " links kept, " << up.links_reevaluated << " traced again, "
                     << up.links_removed << " made again; " << clear.size()
                     << " with shafts clear of the block, " << checked - 1
                     << " of them sampled, " << crossing << " segments met the block");
  CHECK(clear.size() == up.links_kept);
  CHECK(changed == 0);
  CHECK(checked > 1000);
  CHECK(crossing == 0);
}

TEST_CASE("Dynamic radiosity: the same frames for any thread count", "[hierarchical][dynamic]") {
  Dynamic one(1), two(2);
  for (Dynamic* d : {&one, &two}) {
    d->solver.solve();
    d->solver.set_transform(d->scene.cube, shift(0.05f));
    d->solver.solve();
    d->solver.set_transform(d->scene.cube, shift(0.10f, 0.02f));
    d->solver.solve();
  }
  REQUIRE(one.solver.links().size() == two.solver.links().size());
  std::size_t differing = 0;
  for (std::size_t k = 0; k < one.solver.links().size(); ++k)
    differing +=
        std::memcmp(&one.solver.links()[k], &two.solver.links()[k], sizeof(hrad::Link)) != 0;
  CHECK(differing == 0);
  const auto b1 = one.solver.forest().radiosity(), b2 = two.solver.forest().radiosity();
  REQUIRE(b1.size() == b2.size());
  CHECK(std::memcmp(b1.data(), b2.data(), b1.size_bytes()) == 0);
}

TEST_CASE("Dynamic radiosity: bad transforms are refused and change nothing",
          "[hierarchical][dynamic][errors]") {
  Dynamic d;
  d.solver.solve();
  const std::vector<hrad::Link> links(d.solver.links().begin(), d.solver.links().end());
  const auto b = d.solver.forest().radiosity();
  const std::vector<hrad::Rgb> radiosity(b.begin(), b.end());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  glm::mat4 singular = glm::scale(glm::mat4(1.0f), glm::vec3(1.0f, 0.0f, 1.0f));
  glm::mat4 with_nan = shift(0.1f);
  with_nan[3][0] = nan;
  glm::mat4 projective = shift(0.1f);
  projective[0][3] = 0.5f;
  glm::mat4 mirror = glm::scale(glm::mat4(1.0f), glm::vec3(-1.0f, 1.0f, 1.0f));
  glm::mat4 huge = glm::scale(glm::mat4(1.0f), glm::vec3(1e38f));
  huge[3][0] = 3e38f;  // finite itself, but the corners land past FLT_MAX
  const std::vector<std::pair<glm::mat4, const char*>> bad = {
      {singular, "not invertible"}, {with_nan, "non-finite entry"},
      {projective, "not affine"},   {mirror, "mirrors"},
      {huge, "non-finite place"}};
  for (const auto& [m, says] : bad) {
    INFO(says);
    CHECK_THROWS_WITH(d.solver.set_transform(d.scene.cube, m), Catch::Contains(says));
  }
  CHECK_THROWS_WITH(d.solver.set_transform(99, shift(0.1f)), Catch::Contains("surface 99"));
  REQUIRE(d.solver.links().size() == links.size());
  CHECK(std::memcmp(d.solver.links().data(), links.data(), links.size() * sizeof(hrad::Link)) ==
        0);
  CHECK(std::memcmp(d.solver.forest().radiosity().data(), radiosity.data(),
                    radiosity.size() * sizeof(hrad::Rgb)) == 0);
  CHECK(d.solver.transform_of(d.scene.cube) == glm::mat4(1.0f));
  // Still usable: a good move after the bad ones.
  d.solver.set_transform(d.scene.cube, shift(0.1f));
  CHECK(d.solver.solve().status == hrad::SolveStatus::converged);
}

TEST_CASE("Dynamic radiosity: twenty frames of 5 mm do not drift from a full solve",
          "[hierarchical][dynamic]") {
  Dynamic d;
  d.solver.solve();
  const std::vector<Probe> at = probes(d.scene.faces, d.scene.cube);
  const std::size_t links0 = d.solver.links().size();
  for (int k = 1; k <= 20; ++k) {
    d.solver.set_transform(d.scene.cube, shift(0.005f * float(k)));
    REQUIRE(d.solver.solve().status == hrad::SolveStatus::converged);
  }
  const auto [mean, most] = difference(sample(d.solver, at), full_solve(shift(0.1f), at));
  WARN("after 20 frames: " << d.solver.links().size() << " links (" << links0
                           << " at frame 0); against the full solve: mean " << mean * 100
                           << " %, largest " << most * 100 << " %");
  CHECK(mean < 0.004);
  CHECK(double(d.solver.links().size()) < 1.25 * double(links0));
}

TEST_CASE("Dynamic radiosity: a material change keeps the links and matches a full solve",
          "[hierarchical][dynamic]") {
  Dynamic d;
  d.solver.solve();
  const double link_time = d.solver.counts().time_link;
  std::vector<hrad::Material> m(materials().begin(), materials().end());
  m[0].reflectance = glm::vec3(0.3f, 0.5f, 0.7f);  // the white walls turn blue-grey
  d.solver.set_materials(m);
  REQUIRE(d.solver.solve().status == hrad::SolveStatus::converged);
  const std::vector<Probe> at = probes(d.scene.faces, d.scene.cube);
  const hrad::EmbreeVisibility vis(d.scene.faces);
  Solver full(d.scene.faces, m, vis, oracle(), dynamic_options());
  full.solve();
  const auto [mean, most] = difference(sample(d.solver, at), sample(full, at));
  WARN("reflectance changed: against a full solve, mean " << mean * 100 << " %, largest "
                                                          << most * 100 << " %");
  CHECK(d.solver.counts().time_link == link_time);  // linked once
  CHECK(mean < 0.004);
  std::vector<hrad::Material> two_sided = m;
  two_sided[0].double_sided = true;
  CHECK_THROWS_WITH(d.solver.set_materials(two_sided), Catch::Contains("double_sided"));
}

TEST_CASE("Dynamic radiosity: with the quadratic basis, the F oracle and without clusters",
          "[hierarchical][dynamic]") {
  const CubeScene rest = cube_scene(), moved = cube_scene(shift(0.1f));
  const std::vector<Probe> at = probes(rest.faces, rest.cube);
  auto frames = [&]<class Traits, class Oracle>(Oracle o, hrad::HierarchicalOptions ho,
                                                std::type_identity<Traits>, const char* name) {
    using S = hrad::HierarchicalSolver<Traits, Oracle, hrad::PointPolygonEstimator,
                                       hrad::EmbreeVisibility, hrad::TbbExecutor>;
    ho.dynamic = true;
    hrad::EmbreeVisibility vis(rest.faces, movable());
    S inc(rest.faces, materials(), vis, o, ho);
    inc.solve();
    inc.set_transform(rest.cube, shift(0.1f));
    REQUIRE(inc.solve().status == hrad::SolveStatus::converged);
    const hrad::EmbreeVisibility full_vis(moved.faces);
    S full(moved.faces, materials(), full_vis, o, ho);
    full.solve();
    auto values = [&](const S& s) {
      std::vector<float> b;
      for (const Probe& p : at) {
        const auto c =
            s.forest().radiosity_at(s.forest().root_of_face(hrad::FaceIndex(p.face), false),
                                    p.point);
        b.push_back(float(c[0] + c[1] + c[2]));
      }
      return b;
    };
    const auto [mean, most] = difference(values(inc), values(full));
    WARN(name << ": against the full solve, mean " << mean * 100 << " %, largest " << most * 100
              << " %");
    CHECK(mean < 0.006);
  };
  hrad::HierarchicalOptions quadratic = dynamic_options();
  quadratic.quadratic_irradiance = true;
  frames(oracle(), quadratic, std::type_identity<hrad::QuadraticTraits>{}, "quadratic basis");
  hrad::FOracle f;
  f.eps = 1e-4;
  frames(f, dynamic_options(), std::type_identity<hrad::DefaultTraits>{}, "F oracle");
  hrad::HierarchicalOptions roots = dynamic_options();
  roots.clusters = false;
  frames(oracle(), roots, std::type_identity<hrad::DefaultTraits>{}, "no clusters");
}
