// Clusters (core/cluster_tree.hpp; the solver's "Cluster links"): a cluster's transfer against the
// brute-force sum over its members, a cluster of mixed orientations lit from one side, a closed box
// of 9 600 faces against its analytic solution and its energy balance, a wall as one quad and as
// 2 048 triangles against the closed-form field, determinism across thread counts, and a closed
// sphere, whose near clusters the sampled model links, against its exact solution.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "hierarchical_test.hpp"
#include "hrad/core/cluster_tree.hpp"
#include "hrad/form_factor/point_polygon.hpp"

namespace {

using hrad_test::grey_material;
using glm::vec3;

// A small triangle of size `size` about `centre`, facing `normal`.
hrad::InputFace triangle_facing(const vec3& centre, vec3 normal, float size, std::uint32_t m) {
  normal = glm::normalize(normal);
  const vec3 a = glm::normalize(glm::cross(normal, std::abs(normal.x) < 0.9f ? vec3(1, 0, 0)
                                                                             : vec3(0, 1, 0)));
  const vec3 b = glm::cross(normal, a);
  return hrad::make_input_face({centre + size * a, centre + size * (-0.5f * a + 0.866f * b),
                                centre + size * (-0.5f * a - 0.866f * b)},
                               m);
}

// `n` triangles within `radius` of `centre`, facing random directions (a seeded Pcg32).
std::vector<hrad::InputFace> random_cluster(const vec3& centre, float radius, int n,
                                            std::uint32_t m, std::uint64_t seed) {
  hrad::Pcg32 rng(seed);
  std::vector<hrad::InputFace> out;
  auto uniform = [&] { return 2.0f * rng.uniform_float() - 1.0f; };
  while (int(out.size()) < n) {
    const vec3 p(uniform(), uniform(), uniform()), d(uniform(), uniform(), uniform());
    if (glm::length(p) > 1.0f || glm::length(d) > 1.0f || glm::length(d) < 0.1f) continue;
    out.push_back(triangle_facing(centre + 0.8f * radius * p, d, 0.2f * radius, m));
  }
  return out;
}

// The brute-force irradiance factor at point x (normal n) from a set of one-sided faces: the sum
// of the exact point-to-polygon factors of the faces x is in front of.
double brute_force_factor(const glm::dvec3& x, const glm::dvec3& n,
                          const std::vector<hrad::InputFace>& faces, std::size_t first,
                          std::size_t count) {
  double f = 0.0;
  for (std::size_t i = first; i < first + count; ++i) {
    const hrad::InputFace& s = faces[i];
    if (glm::dot(glm::dvec3(s.normal), x - glm::dvec3(s.vertex[0])) <= 0.0) continue;
    f += hrad::point_polygon_form_factor<double>(x, n, s.vertices());
  }
  return f;
}

// How many links and node radiosities of two solves of one scene differ, bit for bit (after the
// counts are REQUIREd equal).
template <class A, class B>
std::size_t differences(const A& a, const B& b) {
  REQUIRE(a.links().size() == b.links().size());
  REQUIRE(a.forest().nodes().size() == b.forest().nodes().size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.links().size(); ++i) {
    const hrad::Link &x = a.links()[i], &y = b.links()[i];
    differ += x.receiver != y.receiver || x.source != y.source ||
              x.form_factor != y.form_factor || x.visibility != y.visibility;
  }
  for (std::size_t i = 0; i < a.forest().nodes().size(); ++i)
    differ += a.forest().radiosity()[i] != b.forest().radiosity()[i];
  return differ;
}

// Clusters on (not yet the default, HierarchicalOptions::clusters).
// Clusters over every face as given: coplanar merging (core/coplanar_merge.hpp) would make the
// tessellated walls of these tests the quads they were, and leave the clusters nothing to do.
hrad::HierarchicalOptions clustered() {
  hrad::HierarchicalOptions o;
  o.clusters = true;
  o.merge_coplanar = false;
  return o;
}

template <class Solver>
std::size_t links_from_clusters(const Solver& s) {
  std::size_t n = 0;
  for (const auto& l : s.links()) n += hrad::is_cluster_id(l.source) || hrad::is_cluster_id(l.receiver);
  return n;
}

}  // namespace

TEST_CASE("Cluster tree: every root once, boxes that hold their members, areas that add up",
          "[clusters]") {
  const std::vector<hrad::Material> mats = {grey_material("m", 0.5f)};
  const auto faces = random_cluster(vec3(0.0f), 1.0f, 257, 0, 7);
  const hrad::PatchForest<> forest(faces, mats);
  const hrad::ClusterTree tree(forest);
  REQUIRE(tree.clusters().size() == faces.size() - 1);
  std::vector<int> seen(faces.size(), 0);
  for (std::uint32_t m : tree.members()) ++seen[m];
  CHECK(std::count(seen.begin(), seen.end(), 1) == std::ptrdiff_t(faces.size()));
  std::size_t bad = 0;
  double total = 0.0;
  for (const hrad::InputFace& f : faces) total += f.area;
  CHECK(tree.cluster(0).area == Approx(total).epsilon(1e-5));
  for (std::uint32_t c = 0; c < tree.clusters().size(); ++c) {
    const hrad::ClusterNode& k = tree.cluster(c);
    for (std::uint32_t i = k.first; i < k.first + k.count; ++i)
      for (const vec3& p : faces[tree.members()[i]].vertices())
        bad += glm::any(glm::lessThan(p, k.bounds.lo)) || glm::any(glm::greaterThan(p, k.bounds.hi));
    for (std::uint32_t child : k.child)
      if (hrad::is_cluster_id(child)) bad += tree.cluster(hrad::cluster_of_id(child)).parent != c;
  }
  CHECK(bad == 0);
  // The projected-area estimate: exact for a flat cluster, A/4 for a closed one.
  hrad::ClusterNode flat;
  flat.area = 2.0f;
  flat.vector_area = vec3(0, 0, 2);
  CHECK(hrad::estimated_projected_area(flat, glm::normalize(vec3(0, 1, 1))) ==
        Approx(2.0 / std::sqrt(2.0)));
  CHECK(hrad::estimated_projected_area(flat, vec3(0, 0, -1)) == 0.0f);
  hrad::ClusterNode closed;
  closed.area = 6.0f;
  CHECK(hrad::estimated_projected_area(closed, vec3(1, 0, 0)) == Approx(1.5));
}

TEST_CASE("Cluster tree: each normal cone holds its members' normals, and cone_side never "
          "misjudges a member", "[clusters]") {
  // Three groups far apart, so that clusters form over each: triangles facing every way (the
  // top clusters' cones bound nothing), 64 facing within 30° of +z (a dome's), and 32 of one
  // flat wall facing −x. For every cluster and 300 directions, against the members themselves.
  const std::vector<hrad::Material> mats = {grey_material("m", 0.5f)};
  auto faces = random_cluster(vec3(0.0f), 1.0f, 64, 0, 5);
  hrad::Pcg32 rng(17);
  auto uniform = [&] { return 2.0f * rng.uniform_float() - 1.0f; };
  while (faces.size() < 128) {
    const vec3 d(0.5f * uniform(), 0.5f * uniform(), 1.0f);
    if (std::acos(glm::normalize(d).z) > 0.5236f) continue;
    faces.push_back(triangle_facing(vec3(10.0f + uniform(), uniform(), 0.1f * uniform()), d, 0.1f, 0));
  }
  for (int i = 0; i < 32; ++i)
    faces.push_back(triangle_facing(vec3(-10.0f, 0.2f * float(i % 8), 0.2f * float(i / 8)),
                                    vec3(-1, 0, 0), 0.08f, 0));
  const hrad::PatchForest<> forest(faces, mats);
  const hrad::ClusterTree tree(forest);
  std::size_t outside = 0, wrong = 0, front = 0, back = 0, bounded = 0;
  for (std::uint32_t c = 0; c < tree.clusters().size(); ++c) {
    const hrad::ClusterNode& k = tree.cluster(c);
    bounded += k.cone_cos > 0.0f;
    for (std::uint32_t i = k.first; i < k.first + k.count; ++i)
      outside += k.cone_cos > 0.0f &&
                 glm::dot(k.cone_axis, forest.roots()[tree.members()[i]].normal) < k.cone_cos;
    for (int j = 0; j < 300; ++j) {
      vec3 w(uniform(), uniform(), uniform());
      if (glm::length(w) < 0.1f) continue;
      w = glm::normalize(w);
      const hrad::ConeSide side = hrad::cone_side(k, w);
      if (side == hrad::ConeSide::mixed) continue;
      (side == hrad::ConeSide::front ? front : back) += 1;
      for (std::uint32_t i = k.first; i < k.first + k.count; ++i) {
        const float d = glm::dot(forest.roots()[tree.members()[i]].normal, w);
        wrong += side == hrad::ConeSide::front ? !(d > 0.0f) : !(d < 0.0f);
      }
    }
  }
  INFO(bounded << " of " << tree.clusters().size() << " clusters bounded; " << front
               << " front and " << back << " back decisions");
  CHECK(outside == 0);
  CHECK(wrong == 0);
  // Not vacuous: the dome's and the wall's clusters are bounded and decided both ways, and the
  // root (facing every way) is not bounded.
  CHECK(tree.cluster(0).cone_cos <= 0.0f);
  CHECK(bounded >= 90);  // the dome's 63 and the wall's 31 clusters, at least
  CHECK(front > 10000);
  CHECK(back > 10000);
  // The wall's cone is its normal: seen from a direction 1° off its plane, every cluster of it is
  // in front.
  for (std::uint32_t c = 0; c < tree.clusters().size(); ++c) {
    const hrad::ClusterNode& k = tree.cluster(c);
    if (k.bounds.hi.x > -9.0f) continue;
    CHECK(hrad::cone_side(k, glm::normalize(vec3(-0.0175f, 1.0f, 0.0f))) == hrad::ConeSide::front);
  }
}

TEST_CASE("A cluster's transfer agrees with the brute-force sum over its members", "[clusters]") {
  // 24 small emitting triangles facing every way, 2 m above a small receiving square.
  const std::vector<hrad::Material> mats = {grey_material("receiver", 0.0f),
                                            grey_material("lamp", 0.0f, 1.0f)};
  std::vector<hrad::InputFace> faces = {hrad::make_input_face(
      {{-0.05f, -0.05f, 0}, {0.05f, -0.05f, 0}, {0.05f, 0.05f, 0}, {-0.05f, 0.05f, 0}}, 0)};
  const auto lamps = random_cluster(vec3(0, 0, 2), 0.15f, 24, 1, 11);
  faces.insert(faces.end(), lamps.begin(), lamps.end());
  const double expected = brute_force_factor(glm::dvec3(0.0), glm::dvec3(0, 0, 1), faces, 1, 24);
  REQUIRE(expected > 0.0);

  SECTION("a patch receiving from a cluster") {
    hrad_test::FreeSolver<hrad::NoRefinementOracle> solver(faces, mats, hrad::Unoccluded{}, {},
                                                           clustered());
    REQUIRE(solver.solve().status == hrad::SolveStatus::converged);
    CHECK(links_from_clusters(solver) > 0);
    const double h = solver.forest().irradiance()[0].r;  // E = 1: H is the factor
    CAPTURE(h, expected, solver.links().size());
    WARN("patch from a cluster of 24: " << h << " against the brute force " << expected);
    CHECK(h == Approx(expected).epsilon(0.02));
  }

  SECTION("a cluster receiving from a patch: each member by its own orientation") {
    // The lamp is now the square, the 24 triangles receive. Each member's mean H against the
    // brute force at its centre, the error relative to the members' mean (a member turned almost
    // edge-on to the lamp has a tiny H, whose relative error says nothing).
    std::vector<hrad::Material> swapped = {grey_material("lamp", 0.0f, 1.0f),
                                           grey_material("receiver", 0.0f)};
    auto run = [&](auto oracle, double& worst, double& power_error) {
      hrad_test::FreeSolver<decltype(oracle)> solver(faces, swapped, hrad::Unoccluded{}, oracle,
                                                     clustered());
      REQUIRE(solver.solve().status == hrad::SolveStatus::converged);
      std::vector<double> got(faces.size(), 0.0), area(faces.size(), 0.0), want(faces.size(), 0.0);
      solver.forest().for_each_leaf([&](std::uint32_t i) {
        const std::uint32_t r = solver.forest().node(i).root;
        got[r] += double(solver.forest().node(i).area) * solver.forest().irradiance()[i].r;
        area[r] += double(solver.forest().node(i).area);
      });
      double power = 0.0, power_expected = 0.0, mean = 0.0;
      for (std::uint32_t r = 1; r < faces.size(); ++r) {
        got[r] /= area[r];
        want[r] = brute_force_factor(glm::dvec3(solver.forest().node(r).centre),
                                     glm::dvec3(faces[r].normal), faces, 0, 1);
        power += area[r] * got[r];
        power_expected += area[r] * want[r];
        mean += want[r] / double(faces.size() - 1);
        if (want[r] == 0.0) CHECK(got[r] == 0.0);  // turned away: nothing at all
      }
      worst = 0.0;
      for (std::uint32_t r = 1; r < faces.size(); ++r)
        worst = std::max(worst, std::abs(got[r] - want[r]) / mean);
      power_error = std::abs(power - power_expected) / power_expected;
      return links_from_clusters(solver);
    };
    double worst_coarse = 0.0, power_coarse = 0.0, worst_fine = 0.0, power_fine = 0.0;
    CHECK(run(hrad::NoRefinementOracle{}, worst_coarse, power_coarse) > 0);
    hrad::FOracle fine;
    fine.eps = 1e-7;
    run(fine, worst_fine, power_fine);
    WARN("cluster of 24 receiving: coarse, members within "
         << 100 * worst_coarse << " % of the mean (power " << 100 * power_coarse
         << " %); refined (F-oracle, eps 1e-7), within " << 100 * worst_fine << " % (power "
         << 100 * power_fine << " %)");
    // The centre's distance and direction stand for every member's: a member 0.12 m off the
    // centre, 2 m away, is off by about 2·0.12/2; the power, where those cancel, by far less.
    CHECK(worst_coarse < 0.3);
    CHECK(power_coarse < 0.03);
    // What the oracle is told of that error makes it open the cluster.
    CHECK(worst_fine < 0.02);
    CHECK(power_fine < 0.01);
  }
}

TEST_CASE("A cluster of mixed orientations lit from one side: faces turned away get nothing",
          "[clusters]") {
  // Ten small squares across x, alternately facing +x and -x; the lamp at x = 3, ten tiles facing
  // -x (so that the cluster tree's first cut parts the squares from the lamp).
  const std::vector<hrad::Material> mats = {grey_material("m", 0.0f),
                                            grey_material("lamp", 0.0f, 1.0f)};
  std::vector<hrad::InputFace> faces;
  const float s = 0.08f;
  for (int k = 0; k < 10; ++k) {
    const float x = 0.03f * float(k);
    const vec3 a(x, -s, -s), b(x, s, -s), c(x, s, s), d(x, -s, s);
    faces.push_back(k % 2 == 0 ? hrad::make_input_face({a, b, c, d}, 0)    // normal +x
                               : hrad::make_input_face({a, d, c, b}, 0));  // normal -x
  }
  for (int k = 0; k < 10; ++k) {
    const float y0 = -0.25f + 0.05f * float(k), y1 = y0 + 0.05f;
    faces.push_back(hrad::make_input_face({{3, y0, -0.2f}, {3, y0, 0.2f}, {3, y1, 0.2f},
                                           {3, y1, -0.2f}},
                                          1));
  }
  REQUIRE(faces[10].normal.x < -0.99f);
  auto run = [&](hrad::ClusterTransfer transfer, auto oracle, std::vector<double>& h) {
    hrad::HierarchicalOptions o = clustered();
    o.cluster_transfer = transfer;
    hrad_test::FreeSolver<decltype(oracle)> solver(faces, mats, hrad::Unoccluded{}, oracle, o);
    REQUIRE(solver.solve().status == hrad::SolveStatus::converged);
    h.assign(10, 0.0);
    std::vector<double> area(10, 0.0);
    solver.forest().for_each_leaf([&](std::uint32_t i) {
      const std::uint32_t r = solver.forest().node(i).root;
      if (r >= 10) return;
      h[r] += double(solver.forest().node(i).area) * solver.forest().irradiance()[i].r;
      area[r] += double(solver.forest().node(i).area);
    });
    for (int r = 0; r < 10; ++r) h[r] /= area[r];
    return links_from_clusters(solver);
  };
  std::vector<double> coarse, fine, isotropic;
  CHECK(run(hrad::ClusterTransfer::oriented, hrad::NoRefinementOracle{}, coarse) > 0);
  hrad::FOracle f;
  f.eps = 1e-6;
  run(hrad::ClusterTransfer::oriented, f, fine);
  CHECK(run(hrad::ClusterTransfer::isotropic, hrad::NoRefinementOracle{}, isotropic) > 0);
  double coarse_error = 0.0, fine_error = 0.0, iso_dark = 0.0, iso_lit_error = 0.0;
  for (std::uint32_t r = 0; r < 10; ++r) {
    const glm::dvec3 centre(0.03 * r, 0, 0);
    const double want = brute_force_factor(centre, glm::dvec3(faces[r].normal), faces, 10, 10);
    if (r % 2 == 1) {
      CHECK(want == 0.0);
      CHECK(coarse[r] == 0.0);  // turned away: nothing, exactly
      CHECK(fine[r] == 0.0);
      iso_dark = std::max(iso_dark, isotropic[r] / brute_force_factor(centre, glm::dvec3(1, 0, 0),
                                                                      faces, 10, 10));
    } else {
      coarse_error = std::max(coarse_error, std::abs(coarse[r] - want) / want);
      fine_error = std::max(fine_error, std::abs(fine[r] - want) / want);
      iso_lit_error = std::max(iso_lit_error, std::abs(isotropic[r] - want) / want);
    }
  }
  WARN("oriented: lit faces within " << 100 * coarse_error << " % with one cluster link, "
                                     << 100 * fine_error << " % refined, dark ones 0; isotropic: "
                                     << "lit " << 100 * iso_lit_error << " % off, dark ones get "
                                     << 100 * iso_dark << " % of a lit one's");
  // One link: the cluster's centre stands for squares up to 0.135 m nearer or farther, 3 m away.
  CHECK(coarse_error < 0.12);
  CHECK(fine_error < 0.02);
  // The isotropic model, measured: it lights the far side as much as the near one.
  CHECK(iso_dark > 0.03);
  CHECK(iso_lit_error > 0.3);
}

namespace {
// The box [0, 1]³ with each wall cut into n × n quads, normals inward; material 0.
std::vector<hrad::InputFace> tessellated_box(int n) {
  std::vector<hrad::InputFace> faces;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side)
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          auto point = [&](float u, float v) {
            vec3 p(0.0f);
            p[axis] = float(side);
            p[(axis + 1) % 3] = u / float(n);
            p[(axis + 2) % 3] = v / float(n);
            return p;
          };
          const vec3 a = point(float(i), float(j)), b = point(float(i + 1), float(j)),
                     c = point(float(i + 1), float(j + 1)), d = point(float(i), float(j + 1));
          // Inward: +axis on side 0, -axis on side 1.
          faces.push_back(side == 0 ? hrad::make_input_face({a, b, c, d})
                                    : hrad::make_input_face({a, d, c, b}));
        }
  return faces;
}
}  // namespace

TEST_CASE("A closed box of 9 600 faces: the furnace's analytic B and the energy balance",
          "[clusters]") {
  // Every face emits E = 1 with ρ = 0.5: B = E / (1 − ρ) = 2 everywhere (docs/reference/
  // analytic_radiosity.md, the furnace), however the light is discretised, if the factors of
  // every point add up to 1. Emitted = absorbed + escaped, and nothing escapes a closed box
  // (counted by rays, apart from the solution). The energy error is what the oracle bounds: it
  // must shrink as eps does.
  const auto faces = tessellated_box(40);
  REQUIRE(faces.size() == 9600);
  const std::vector<hrad::Material> mats = {grey_material("furnace", 0.5f, 1.0f)};
  const hrad::EmbreeVisibility vis(faces);
  std::vector<double> balances, means;
  for (double eps : {1e-5, 1e-6}) {
    hrad::BFOracle oracle;
    oracle.eps = eps;
    hrad_test::FreeSolver<hrad::BFOracle> solver(faces, mats, hrad::Unoccluded{}, oracle,
                                                 clustered());
    REQUIRE(solver.solve().status == hrad::SolveStatus::converged);
    double worst = 0.0, mean = 0.0, area = 0.0;
    solver.forest().for_each_leaf([&](std::uint32_t i) {
      const double b = solver.forest().radiosity()[i].r, a = solver.forest().node(i).area;
      worst = std::max(worst, std::abs(b - 2.0) / 2.0);
      mean += a * b;
      area += a;
    });
    mean /= area;
    const auto e = solver.energy();
    const hrad::EscapeEstimate escape = hrad::measure_escape(vis, faces, mats, solver.forest());
    const double balance = (e.emitted.r - e.absorbed.r - escape.out.r) / e.emitted.r;
    const auto& c = solver.counts();
    WARN("furnace of 9600 faces, eps " << eps << ": " << c.clusters << " clusters, " << c.links
                                       << " links (" << c.cluster_links << " with a cluster), "
                                       << c.leaves << " leaves; mean B " << mean
                                       << ", worst leaf " << 100 * worst << " % off 2; escaped "
                                       << escape.out.r << " W, balance " << 100 * balance << " %");
    CHECK(c.cluster_links > 0);
    CHECK(c.links < 100 * faces.size());  // the root pairs would be 92 M
    CHECK(escape.out.r == 0.0);
    CHECK(std::abs(mean - 2.0) / 2.0 < 0.015);
    // The worst leaves are small ones at the box's edges, whose error carries little power.
    CHECK(worst < 0.2);
    CHECK(std::abs(balance) < 0.03);
    balances.push_back(std::abs(balance));
    means.push_back(std::abs(mean - 2.0));
  }
  CHECK(balances[1] < 0.75 * balances[0]);
  CHECK(means[1] < 0.75 * means[0]);
}

TEST_CASE("A wall as one quad and as 2 048 triangles gives the same field", "[clusters]") {
  // A unit square lamp 1 m above a unit square wall of ρ = 0.5, lamp ρ = 0: B(x) = ρ·E·F(x → lamp)
  // exactly, the closed-form point-to-polygon factor (form_factor/point_polygon.hpp).
  const std::vector<hrad::Material> mats = {grey_material("wall", 0.5f),
                                            grey_material("lamp", 0.0f, 1.0f)};
  const hrad::InputFace lamp =
      hrad::make_input_face({{0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}}, 1);
  std::vector<hrad::InputFace> quad = {
      hrad::make_input_face({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, 0), lamp};
  std::vector<hrad::InputFace> soup;
  const int n = 32;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const float u0 = float(i) / n, u1 = float(i + 1) / n, v0 = float(j) / n, v1 = float(j + 1) / n;
      soup.push_back(hrad::make_input_face({{u0, v0, 0}, {u1, v0, 0}, {u1, v1, 0}}, 0));
      soup.push_back(hrad::make_input_face({{u0, v0, 0}, {u1, v1, 0}, {u0, v1, 0}}, 0));
    }
  soup.push_back(lamp);
  REQUIRE(soup.size() == 2049);
  // The field's mean over each of 4 × 4 regions, from 8 × 8 points in each.
  auto regions = [&](const auto& solver, bool triangles) {
    std::vector<double> out;
    for (int ri = 0; ri < 4; ++ri)
      for (int rj = 0; rj < 4; ++rj) {
        double sum = 0.0;
        for (int a = 0; a < 8; ++a)
          for (int b = 0; b < 8; ++b) {
            const float u = (float(ri) + (float(a) + 0.5f) / 8.0f) / 4.0f,
                        v = (float(rj) + (float(b) + 0.5f) / 8.0f) / 4.0f;
            std::uint32_t face = 0;
            if (triangles) {
              const int i = std::min(n - 1, int(u * n)), j = std::min(n - 1, int(v * n));
              const float fu = u * n - float(i), fv = v * n - float(j);
              face = std::uint32_t(2 * (i * n + j) + (fv > fu ? 1 : 0));
            }
            const hrad::RootIndex root = solver.forest().root_of_face(hrad::FaceIndex(face), false);
            sum += solver.forest().radiosity_at(root, vec3(u, v, 0)).r;
          }
        out.push_back(sum / 64.0);
      }
    return out;
  };
  std::vector<double> exact;
  for (int ri = 0; ri < 4; ++ri)
    for (int rj = 0; rj < 4; ++rj) {
      double sum = 0.0;
      for (int a = 0; a < 8; ++a)
        for (int b = 0; b < 8; ++b) {
          const double u = (ri + (a + 0.5) / 8.0) / 4.0, v = (rj + (b + 0.5) / 8.0) / 4.0;
          sum += 0.5 * hrad::point_polygon_form_factor<double>(glm::dvec3(u, v, 0),
                                                               glm::dvec3(0, 0, 1), lamp.vertices());
        }
      exact.push_back(sum / 64.0);
    }
  hrad_test::FreeSolver<hrad::BFOracle> one(quad, mats, hrad::Unoccluded{});
  hrad_test::FreeSolver<hrad::BFOracle> many(soup, mats, hrad::Unoccluded{}, {}, clustered());
  REQUIRE(one.solve().status == hrad::SolveStatus::converged);
  REQUIRE(many.solve().status == hrad::SolveStatus::converged);
  const auto a = regions(one, false), b = regions(many, true);
  double worst_one = 0.0, worst_many = 0.0, between = 0.0;
  for (std::size_t k = 0; k < exact.size(); ++k) {
    worst_one = std::max(worst_one, std::abs(a[k] - exact[k]) / exact[k]);
    worst_many = std::max(worst_many, std::abs(b[k] - exact[k]) / exact[k]);
    between = std::max(between, std::abs(a[k] - b[k]) / exact[k]);
  }
  WARN("one quad: " << one.counts().leaves << " leaves, " << one.counts().links
                    << " links, regions within " << 100 * worst_one << " %; 2048 triangles: "
                    << many.counts().leaves << " leaves, " << many.counts().links << " links ("
                    << many.counts().cluster_links << " with a cluster), within "
                    << 100 * worst_many << " %; apart by " << 100 * between << " %");
  CHECK(worst_one < 0.01);
  CHECK(worst_many < 0.01);
  CHECK(between < 0.015);

  // Merged (the default), the 2 048 triangles are the one quad again: one root for them, the
  // quad's hierarchy and its field.
  hrad::HierarchicalOptions clusters_merged = clustered();
  clusters_merged.merge_coplanar = true;
  hrad_test::FreeSolver<hrad::BFOracle> merged(soup, mats, hrad::Unoccluded{}, {}, clusters_merged);
  REQUIRE(merged.solve().status == hrad::SolveStatus::converged);
  const auto m = regions(merged, true);
  double merged_between = 0.0;
  for (std::size_t k = 0; k < exact.size(); ++k)
    merged_between = std::max(merged_between, std::abs(m[k] - a[k]) / exact[k]);
  WARN("2048 triangles merged: " << merged.counts().roots << " roots, " << merged.counts().leaves
                                 << " leaves, " << merged.counts().links << " links; apart from "
                                 << "the quad's by " << 100 * merged_between << " %");
  CHECK(merged.counts().roots == 2);
  CHECK(merged.counts().merged_faces == 2048);
  CHECK(merged.counts().merged_roots == 1);
  CHECK(merged.counts().leaves == one.counts().leaves);
  CHECK(merged_between < 1e-4);
}

TEST_CASE("Linking a large scene reports its progress in slices and can be cancelled there",
          "[clusters][cancel]") {
  // A closed box of 2 400 faces: its clusters open into more candidate links than one slice
  // holds, so the link phase reports the share done as it goes (SolveProgress::done), and a
  // cancel there leaves nothing half linked: solved again, it links from the start and ends as
  // an uncancelled solve does.
  const auto faces = tessellated_box(20);
  const std::vector<hrad::Material> mats = {grey_material("furnace", 0.5f, 1.0f)};
  using Solver = hrad_test::FreeSolver<hrad::NoRefinementOracle>;
  Solver full(faces, mats, hrad::Unoccluded{}, {}, clustered());
  std::vector<double> done;
  std::vector<std::size_t> links;
  REQUIRE(full.solve([&](const hrad::SolveProgress& p) {
    if (std::string(p.phase) == "link") {
      done.push_back(p.done);
      links.push_back(p.links);
    }
    return true;
  }).status == hrad::SolveStatus::converged);
  WARN("linking 2400 faces: " << done.size() << " link reports for " << full.counts().links
                              << " links");
  REQUIRE(done.size() >= 3);
  CHECK(done.back() == 1.0);
  CHECK(links.back() == full.counts().links);
  for (std::size_t k = 0; k + 1 < done.size(); ++k) {
    CHECK(done[k] > 0.0);
    CHECK(done[k] < done[k + 1]);
    CHECK(links[k] < links[k + 1]);
  }

  Solver cut(faces, mats, hrad::Unoccluded{}, {}, clustered());
  std::size_t calls = 0;
  const hrad::SolveResult r = cut.solve([&](const hrad::SolveProgress& p) {
    ++calls;
    return !(std::string(p.phase) == "link" && p.done < 1.0);  // cancel at the first slice
  });
  CHECK(r.status == hrad::SolveStatus::cancelled);
  CHECK(calls == 1);
  CHECK(cut.solve().status == hrad::SolveStatus::converged);
  CHECK(cut.counts().links == full.counts().links);
  const auto bf = full.forest().radiosity(), bc = cut.forest().radiosity();
  REQUIRE(bf.size() == bc.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < bf.size(); ++i) worst = std::max(worst, double(std::abs(bf[i].r - bc[i].r)));
  CHECK(worst == 0.0);
}

TEST_CASE("Clusters: the same hierarchy and B for any thread count", "[clusters]") {
  const std::vector<hrad::Material> mats = {grey_material("m", 0.6f),
                                            grey_material("lamp", 0.0f, 1.0f)};
  auto faces = random_cluster(vec3(0.0f), 1.0f, 300, 0, 5);
  faces.push_back(hrad::make_input_face({{-0.3f, 1.5f, -0.3f}, {0.3f, 1.5f, -0.3f},
                                         {0.3f, 1.5f, 0.3f}, {-0.3f, 1.5f, 0.3f}},
                                        1));
  const hrad::EmbreeVisibility vis(faces);
  using Serial = hrad::HierarchicalSolver<hrad::DefaultTraits, hrad::BFOracle,
                                          hrad::PointPolygonEstimator, hrad::EmbreeVisibility>;
  using Tbb = hrad::HierarchicalSolver<hrad::DefaultTraits, hrad::BFOracle,
                                       hrad::PointPolygonEstimator, hrad::EmbreeVisibility,
                                       hrad::TbbExecutor>;
  Serial serial(faces, mats, vis, {}, clustered());
  Tbb two(faces, mats, vis, {}, clustered(), {}, hrad::TbbExecutor(2));
  REQUIRE(serial.solve().status == hrad::SolveStatus::converged);
  REQUIRE(two.solve().status == hrad::SolveStatus::converged);
  CHECK(links_from_clusters(serial) > 0);
  CHECK(differences(serial, two) == 0);
}

namespace {
// A sphere of radius 1 about the origin from an octahedron whose triangles are cut in four
// `levels` times, the new corners pushed out to the sphere (8·4^levels triangles), facing in.
std::vector<hrad::InputFace> inward_sphere(int levels) {
  std::vector<std::array<vec3, 3>> tris;
  const vec3 axis[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int octant = 0; octant < 8; ++octant) {
    vec3 c[3];
    for (int k = 0; k < 3; ++k) c[k] = axis[k] * ((octant >> k) & 1 ? -1.0f : 1.0f);
    // Counter-clockwise seen from outside: flip the order in the octants of odd sign parity.
    const bool odd = (((octant >> 0) ^ (octant >> 1) ^ (octant >> 2)) & 1) != 0;
    tris.push_back(odd ? std::array<vec3, 3>{c[0], c[2], c[1]} : std::array<vec3, 3>{c[0], c[1], c[2]});
  }
  for (int l = 0; l < levels; ++l) {
    std::vector<std::array<vec3, 3>> next;
    for (const auto& t : tris) {
      const vec3 a = glm::normalize(t[0] + t[1]), b = glm::normalize(t[1] + t[2]),
                 c = glm::normalize(t[2] + t[0]);
      next.push_back({t[0], a, c});
      next.push_back({a, t[1], b});
      next.push_back({c, b, t[2]});
      next.push_back({a, b, c});
    }
    tris = std::move(next);
  }
  std::vector<hrad::InputFace> faces;
  for (const auto& t : tris) faces.push_back(hrad::make_input_face({t[0], t[2], t[1]}));  // inward
  return faces;
}
}  // namespace

TEST_CASE("A closed sphere: near clusters linked by their sampled kernel give its exact B",
          "[clusters]") {
  // Inside a sphere every point sees every area alike (the kernel is 1/(4πR²) for any two of its
  // points), so B_i = E_i + ρ·Ē/(1 − ρ), Ē the area mean of E (docs/reference/
  // analytic_radiosity.md; flat triangles are a little off the sphere). Two near clusters of it
  // have an even kernel however close they are: linked by its samples (the solver's "Sampled
  // cluster links") instead of opened to their patches. Embree's rays between points on the inside
  // must all get through.
  auto faces = inward_sphere(4);
  REQUIRE(faces.size() == 2048);
  // Every face faces the centre.
  auto centroid = [](const hrad::InputFace& f) {
    return (f.vertex[0] + f.vertex[1] + f.vertex[2]) / 3.0f;
  };
  for (const hrad::InputFace& f : faces) REQUIRE(glm::dot(f.normal, -centroid(f)) > 0.0f);
  const std::vector<hrad::Material> mats = {grey_material("wall", 0.5f),
                                            grey_material("cap", 0.5f, 1.0f)};
  double emitted_area = 0.0, area = 0.0;
  for (hrad::InputFace& f : faces) {
    if (centroid(f).y > 0.8f) f.material = 1;
    area += f.area;
    emitted_area += f.material == 1 ? f.area : 0.0;
  }
  // The cap's B is E = 1 (grey_material's emitted radiance is 1/π), the rest's what it reflects.
  const double reflected = 0.5 * (emitted_area / area) / (1.0 - 0.5);
  const hrad::EmbreeVisibility vis(faces);
  auto error_of = [&](const auto& solver) {
    double se = 0.0, sb = 0.0;
    solver.forest().for_each_leaf([&](std::uint32_t i) {
      const double want = double(solver.forest().root_of(i).emission.r) + reflected;
      const double a = solver.forest().node(i).area, b = solver.forest().radiosity()[i].r;
      se += a * (b - want) * (b - want);
      sb += a * want * want;
    });
    return std::sqrt(se / sb);
  };
  hrad::EmbreeHierarchicalSolver<> sampled(faces, mats, vis);
  REQUIRE(sampled.solve().status == hrad::SolveStatus::converged);
  hrad::HierarchicalOptions opened_options;
  opened_options.sampled_cluster_links = false;
  hrad::EmbreeHierarchicalSolver<> opened(faces, mats, vis, {}, opened_options);
  REQUIRE(opened.solve().status == hrad::SolveStatus::converged);
  const auto& c = sampled.counts();
  const double error = error_of(sampled), error_opened = error_of(opened);
  WARN("sphere of 2048 faces: sampled " << c.links << " links (" << c.sampled_links
                                        << " sampled), error " << 100 * error << " %; opened "
                                        << opened.counts().links << " links, error "
                                        << 100 * error_opened << " %");
  CHECK(opened.counts().sampled_links == 0);
  CHECK(c.sampled_links > 0);
  CHECK(c.links * 3 < opened.counts().links);
  CHECK(error < 0.006);
  CHECK(error <= error_opened);
  // Every sampled link between two points inside the sphere sees all of its source.
  std::size_t hidden = 0;
  for (const hrad::Link& l : sampled.links()) hidden += l.sampled() && l.visibility < 1.0f;
  CHECK(hidden == 0);
}

TEST_CASE("Shaft culling skips only rays that would all get through: the same solution bit for bit",
          "[clusters][shaft]") {
  // A link whose shaft no other surface enters traces no ray (HierarchicalOptions::shaft_culling),
  // and one whose shaft one surface cuts through is dropped unrayed (shaft_blocking). Had any
  // culled link a ray that a surface stops, or any blocked link a ray that gets through, its
  // visibility, and so the hierarchy or some B, would differ from the solve that traces them all.
  // (A blocked link's rays would all be stopped: traced, it is made with V = 0 and dropped or
  // split; here none was split.) Two scenes: the Cornell box (its blocks
  // stand in many shafts) and 60 random triangles under a lamp, each one an occluder.
  const hrad::Scene box = hrad::cornell_box();
  const std::vector<hrad::Material> mats = {grey_material("m", 0.6f),
                                            grey_material("lamp", 0.0f, 1.0f)};
  auto soup = random_cluster(vec3(0.0f), 1.0f, 60, 0, 11);
  soup.push_back(hrad::make_input_face({{-0.3f, 1.5f, -0.3f}, {0.3f, 1.5f, -0.3f},
                                        {0.3f, 1.5f, 0.3f}, {-0.3f, 1.5f, 0.3f}},
                                       1));
  struct Case {
    const char* name;
    std::span<const hrad::InputFace> faces;
    std::span<const hrad::Material> materials;
    std::uint64_t least_culled;   // 54 466 and 343 culled when written
    std::uint64_t least_blocked;  // 2 671 and 26 blocked when written
  };
  for (const Case& c : {Case{"Cornell box", box.faces(), box.materials(), 10000, 1000},
                        Case{"random triangles", soup, mats, 100, 10}}) {
    const hrad::EmbreeVisibility vis(c.faces);
    hrad::HierarchicalOptions off;
    off.shaft_culling = false;
    hrad::EmbreeHierarchicalSolver<> culled(c.faces, c.materials, vis);
    hrad::EmbreeHierarchicalSolver<> traced(c.faces, c.materials, vis, {}, off);
    REQUIRE(culled.solve().status == hrad::SolveStatus::converged);
    REQUIRE(traced.solve().status == hrad::SolveStatus::converged);
    WARN(c.name << ": " << culled.counts().shaft_culled << " links culled, "
                << culled.counts().shaft_blocked << " blocked, " << culled.counts().shadow_rays
                << " rays against " << traced.counts().shadow_rays);
    CHECK(traced.counts().shaft_culled == 0);
    CHECK(traced.counts().shaft_blocked == 0);
    CHECK(culled.counts().shaft_blocked > c.least_blocked);
    CHECK(culled.counts().shaft_culled > c.least_culled);
    CHECK(culled.counts().shadow_rays < traced.counts().shadow_rays);
    CAPTURE(c.name);
    CHECK(differences(culled, traced) == 0);
  }
}
