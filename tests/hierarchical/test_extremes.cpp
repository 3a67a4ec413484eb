// Numerical extremes (issue 7, the reflectance and dynamic-range part): ρ = 0 gives B = E exactly;
// ρ = 0.999 in a closed furnace converges to E / (1 − ρ) given the iterations, and says
// iteration_limit (never hangs) without them; ρ = 1 in a closed box has no finite solution, and
// the solver stops at its limit with that status and finite values; ρ = 1 in an open scene
// converges; emission scaled from 1e-6 to 1e9 scales B linearly, with the same hierarchy.
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <tuple>
#include <vector>

#include <catch2/catch.hpp>

#include "hierarchical_test.hpp"
#include "hrad/reconstruction/vertex_radiosity.hpp"

using namespace hrad_test;

namespace {

template <class Solver>
bool all_finite(const Solver& s) {
  for (const std::uint32_t i : leaves_of(s)) {
    const glm::vec3 b = s.forest().radiosity()[i];
    if (!std::isfinite(b.x) || !std::isfinite(b.y) || !std::isfinite(b.z) || b.x < 0.0f)
      return false;
  }
  return true;
}

}  // namespace

TEST_CASE("Extremes: rho = 0 everywhere gives B = E exactly", "[hierarchical][extremes]") {
  const hrad::Scene scene = box_scene({grey_material("emitter", 0.0f, 3.0f),
                                       grey_material("black", 0.0f)},
                                      {0, 1, 1, 1, 1, 1});
  const hrad::Unoccluded vis;
  FreeSolver<hrad::BFOracle> s(scene.faces(), scene.materials(), vis);
  const hrad::SolveResult r = s.solve();
  CHECK(r.status == hrad::SolveStatus::converged);
  double worst = 0.0;
  for (const std::uint32_t i : leaves_of(s)) {
    const double want = s.forest().root_of(i).emission.x;
    worst = std::max(worst, std::abs(double(s.forest().radiosity()[i].x) - want));
  }
  INFO(s.counts().leaves << " leaves, " << r.iterations << " iterations; worst |B - E| " << worst);
  CHECK(worst == 0.0);
}

TEST_CASE("Extremes: the rho = 0.999 furnace converges with the iterations it needs, and says "
          "iteration_limit without them", "[hierarchical][extremes]") {
  const hrad::Scene scene = box_scene({grey_material("white", 0.999f, kE)}, {0, 0, 0, 0, 0, 0});
  const hrad::Unoccluded vis;
  const double exact = double(scene.materials()[0].emission().x) / (1.0 - 0.999);
  {
    hrad::HierarchicalOptions o;  // the default 2000 iterations are too few for ρ^k to fall
    FreeSolver<hrad::BFOracle> s(scene.faces(), scene.materials(), vis, {}, o);
    const hrad::SolveResult r = s.solve();
    INFO("default limit: " << hrad::to_string(r.status) << " after " << r.iterations
                           << " iterations, residual " << r.residual);
    CHECK(r.status == hrad::SolveStatus::iteration_limit);
    CHECK(r.iterations == o.max_iterations);
    CHECK(all_finite(s));
  }
  hrad::HierarchicalOptions o;
  o.max_iterations = 40000;
  o.tolerance = 1e-6;
  FreeSolver<hrad::BFOracle> s(scene.faces(), scene.materials(), vis, {}, o);
  const hrad::SolveResult r = s.solve();
  double worst = 0.0;
  for (const std::uint32_t i : leaves_of(s))
    worst = std::max(worst, std::abs(double(s.forest().radiosity()[i].x) / exact - 1.0));
  INFO(hrad::to_string(r.status) << " after " << r.iterations << " iterations; " << s.counts().leaves
                                 << " leaves; worst relative error " << worst);
  CHECK(r.status == hrad::SolveStatus::converged);
  // Two limits: the stop at a change below 1e-6 of E leaves about 1e-6 ρ / (1 − ρ) ≈ 1e-3 of E
  // to go, 1e-6 of B = 1000 E; and B = E / (1 − ρ ΣF) amplifies an error δ in the factor sums by
  // ρ / (1 − ρ) ≈ 1000, so float factors (δ ≈ 6e-8) give up to 6e-5. Measured 1.8e-5.
  CHECK(worst < 1e-4);
}

TEST_CASE("Extremes: rho = 1 in a closed box has no finite solution: the iteration limit, finite "
          "values, no hang", "[hierarchical][extremes]") {
  const hrad::Scene scene = box_scene({grey_material("mirror-white", 1.0f, kE)}, {0, 0, 0, 0, 0, 0});
  const hrad::Unoccluded vis;
  hrad::HierarchicalOptions o;
  o.max_iterations = 500;
  FreeSolver<hrad::BFOracle> s(scene.faces(), scene.materials(), vis, {}, o);
  const hrad::SolveResult r = s.solve();
  const double b = s.forest().radiosity()[leaves_of(s).front()].x;
  INFO(hrad::to_string(r.status) << " after " << r.iterations << " iterations; B grew to " << b
                                 << " E (it grows by E each iteration)");
  CHECK(r.status == hrad::SolveStatus::iteration_limit);
  CHECK(all_finite(s));
  // Each iteration adds the emission once more: B = (k + 1) E after k iterations, within the
  // estimator's factor-sum error.
  CHECK(b == Approx((r.iterations + 1) * double(scene.materials()[0].emission().x)).epsilon(0.01));
}

TEST_CASE("Extremes: rho = 1 in an open scene converges", "[hierarchical][extremes]") {
  // Two opposed squares, both white (ρ = 1), one emitting: light escapes through the open sides.
  const hrad::Scene scene =
      opposed_squares(grey_material("lamp", 1.0f, kE), grey_material("white", 1.0f));
  const hrad::Unoccluded vis;
  FreeSolver<hrad::BFOracle> s(scene.faces(), scene.materials(), vis);
  const hrad::SolveResult r = s.solve();
  const auto e = s.energy();
  // Everything escapes, counted by rays apart from the links.
  const hrad::EmbreeVisibility rays(scene.faces());
  const hrad::EscapeEstimate esc = hrad::measure_escape(rays, scene.faces(), scene.materials(),
                                                        s.forest(), {}, hrad::TbbExecutor(2));
  const double balance = std::abs(e.emitted.x - e.absorbed.x - esc.escaped().x) / e.emitted.x;
  INFO(hrad::to_string(r.status) << " after " << r.iterations << " iterations; absorbed "
                                 << e.absorbed.x << " W of " << e.emitted.x << " emitted; escaped "
                                 << esc.escaped().x << " +- " << esc.standard_error.x
                                 << "; balance " << balance);
  CHECK(r.status == hrad::SolveStatus::converged);
  CHECK(all_finite(s));
  CHECK(e.absorbed.x == Approx(0.0).margin(1e-12));  // ρ = 1 absorbs nothing: everything escapes
  CHECK(balance < 1e-2 + 5.0 * esc.standard_error.x / e.emitted.x);
}

TEST_CASE("Extremes: emission from 1e-6 to 1e9 scales B linearly, with the same hierarchy",
          "[hierarchical][extremes]") {
  auto solve = [](float e) {
    const hrad::Scene scene = hrad::cornell_box();
    std::vector<hrad::Material> m(scene.materials().begin(), scene.materials().end());
    for (hrad::Material& x : m) x.emitted_radiance *= e;
    const hrad::EmbreeVisibility vis(scene.faces());
    hrad::EmbreeHierarchicalSolver<> s(scene.faces(), m, vis);
    const hrad::SolveResult r = s.solve();
    std::vector<glm::vec3> b;
    for (const std::uint32_t i : leaves_of(s)) b.push_back(s.forest().radiosity()[i] / e);
    struct Out {
      hrad::SolveResult r;
      std::size_t leaves, links;
      std::vector<glm::vec3> b;
      bool finite;
    };
    return Out{r, s.counts().leaves, s.counts().links, b, all_finite(s)};
  };
  const auto base = solve(1.0f);
  for (const float k : {1e-6f, 1e9f}) {
    const auto scaled = solve(k);
    double worst = 0.0;
    for (std::size_t i = 0; i < std::min(base.b.size(), scaled.b.size()); ++i)
      worst = std::max(worst, double(glm::length(scaled.b[i] - base.b[i]) /
                                     std::max(glm::length(base.b[i]), 1e-30f)));
    INFO("emission × " << k << ": " << scaled.leaves << " leaves, " << scaled.links
                       << " links (base " << base.leaves << ", " << base.links
                       << "); worst relative difference of B / k " << worst);
    CHECK(scaled.r.status == hrad::SolveStatus::converged);
    CHECK(scaled.finite);
    CHECK(scaled.leaves == base.leaves);
    CHECK(scaled.links == base.links);
    // Float rounding of the scaled values (B/k differs by a few 1e-6 after the iterations), and
    // of an oracle decision that rounding can flip at its threshold: with linear irradiance one
    // did, a link of the lamp from the tall block's top kept one level higher, which moves the
    // lamp's leaves by 1.8e-5 (the same leaf and link counts).
    CHECK(worst < 5e-5);
  }
}

namespace {

/// The faces scaled by `s` about the origin and moved by `t`: areas and normals recomputed from
/// the moved corners in double, as a loader would give them.
std::vector<hrad::InputFace> moved(std::span<const hrad::InputFace> faces, double s,
                                   const glm::dvec3& t) {
  std::vector<hrad::InputFace> out(faces.begin(), faces.end());
  for (hrad::InputFace& f : out) {
    for (std::uint32_t k = 0; k < f.vertex_count; ++k)
      f.vertex[k] = glm::vec3(glm::dvec3(f.vertex[k]) * s + t);
    const glm::dvec3 n = hrad::newell_normal(f.vertices());
    f.area = float(0.5 * glm::length(n));
    f.normal = glm::vec3(glm::normalize(n));
  }
  return out;
}

/// Area-weighted mean B per input surface (mesh) of a solve, as RGB.
template <class Solver>
std::vector<glm::dvec3> surface_means(const Solver& s, const hrad::Scene& scene) {
  std::vector<glm::dvec3> sum(scene.surfaces().size(), glm::dvec3(0.0));
  std::vector<double> area(scene.surfaces().size(), 0.0);
  s.forest().for_each_leaf([&](std::uint32_t i) {
    const std::uint32_t k = scene.faces()[s.forest().root_of(i).face].surface;
    const double a = s.forest().node(i).area;
    sum[k] += a * glm::dvec3(s.forest().radiosity()[i]);
    area[k] += a;
  });
  for (std::size_t k = 0; k < sum.size(); ++k) sum[k] /= area[k];
  return sum;
}

}  // namespace

TEST_CASE("Extremes: the Cornell box scaled by 1e-4 and 1e4 and moved far from the origin gives "
          "the same hierarchy and radiosities", "[hierarchical][extremes][scale]") {
  static const hrad::Scene scene = hrad::cornell_box();
  struct Out {
    hrad::SolveResult r;
    hrad::HierarchicalCounts c;
    float ray_offset;
    std::vector<glm::vec3> b;  // per leaf, for_each_leaf order
    std::vector<glm::dvec3> means;
    bool consistent;
  };
  auto solve = [&](std::span<const hrad::InputFace> base_faces, double s, const glm::dvec3& t,
                   bool merge = true) {
    const std::vector<hrad::InputFace> faces = moved(base_faces, s, t);
    const hrad::EmbreeVisibility vis(faces);
    hrad::HierarchicalOptions options;
    options.merge_coplanar = merge;
    hrad::EmbreeHierarchicalSolver<> solver(faces, scene.materials(), vis, {}, options);
    const hrad::SolveResult r = solver.solve();
    std::vector<glm::vec3> b;
    for (const std::uint32_t i : leaves_of(solver)) b.push_back(solver.forest().radiosity()[i]);
    return Out{r,          solver.counts(), vis.ray_offset() / float(s), b,
               surface_means(solver, scene), all_finite(solver)};
  };
  auto compare = [&](const Out& base, const Out& o, const std::string& name) {
    double worst_leaf = 0.0, worst_mean = 0.0;
    std::size_t leaves_over = 0;  // leaves whose B changed by more than 1e-3
    if (o.b.size() == base.b.size())
      for (std::size_t i = 0; i < o.b.size(); ++i) {
        const double d = double(hrad::luminance(glm::abs(o.b[i] - base.b[i])) /
                                std::max(hrad::luminance(base.b[i]), 1e-6f));
        worst_leaf = std::max(worst_leaf, d);
        leaves_over += d > 1e-3;
      }
    std::string worst_surface;
    for (std::size_t k = 0; k < base.means.size(); ++k) {
      const double d = glm::length(o.means[k] - base.means[k]) / glm::length(base.means[k]);
      if (d > worst_mean) worst_surface = scene.surfaces()[k].name;
      worst_mean = std::max(worst_mean, d);
    }
    WARN(name << ": " << o.c.leaves << " leaves, " << o.c.links << " links (at the origin "
              << base.c.leaves << ", " << base.c.links << "), " << hrad::to_string(o.r.status)
              << ", ray offset " << o.ray_offset << " (unscaled units); worst relative change of a "
              << "surface's mean B " << worst_mean << " (" << worst_surface << "), of a leaf's B "
              << worst_leaf << " (" << leaves_over << " leaves changed by more than 1e-3)");
    CHECK(o.r.status == hrad::SolveStatus::converged);
    CHECK(o.consistent);
    return std::tuple(worst_leaf, worst_mean, leaves_over);
  };
  const double size = scene.size();
  const Out base = solve(scene.faces(), 1.0, glm::dvec3(0.0));
  SECTION("scaled by 1e-4 and 1e4: the same decisions, B to rounding") {
    for (const double s : {1e-4, 1e4}) {
      const Out o = solve(scene.faces(), s, glm::dvec3(0.0));
      const auto [leaf, mean, over] = compare(base, o, "scaled " + std::to_string(s));
      // The same decisions but for those within rounding of their threshold: the corners round
      // differently at each scale, and so do the factors and deviations computed from them (by a
      // few 1e-5 of a link's deviation, the same with the visibility's gradient and without).
      // Measured: the same leaves, 9 links more of 128 016 at both scales (decisions within
      // rounding of their threshold: three links with the children's spread of B standing for
      // the source's, none with the gradients of the kernel alone).
      CHECK(o.c.leaves == base.c.leaves);
      CHECK(std::abs(double(o.c.links) - double(base.c.links)) <= 24.0);
      // Measured 8.8e-4 at worst with the kernel's gradients alone (a dim leaf: its B is a sum
      // of float factors); now 9.4e-3 on the leaves those links reach, 16 leaves over 1e-3, and
      // the ceiling's mean B 1.7e-5 off (2.3e-3, 5 leaves and under 1e-5 with the children's
      // spread).
      CHECK(leaf < 2e-2);
      CHECK(over <= 32);
      CHECK(mean < 4e-5);
    }
  }
  SECTION("moved 100 sizes away") {
    // A float resolves 100 · size · 2^-24 ≈ 6e-6 of the size there; the ray offset grows to
    // 0.03 mm (coordinate_ulps), still below the light's 0.5 mm gap to the ceiling. The rounded
    // corners and rays' ends flip a few oracle decisions that were near their threshold.
    const Out o = solve(scene.faces(), 1.0, glm::dvec3(100.0 * size, -60.0 * size, 30.0 * size));
    const auto [leaf, mean, over] = compare(base, o, "moved 100 sizes");
    CHECK(std::abs(double(o.c.leaves) - double(base.c.leaves)) <= 0.02 * double(base.c.leaves));
    CHECK(std::abs(double(o.c.links) - double(base.c.links)) <= 0.02 * double(base.c.links));
    CHECK(mean < 5e-3);  // measured 8e-4 (floor)
  }
  SECTION("moved 1e4 sizes away, with the light 2 cm below the ceiling") {
    // 1e4 sizes out (9.6 km) a float coordinate is known to 0.5 mm: the Cornell light's 0.5 mm
    // gap to the ceiling is no longer in the input at all, and the ray offset (2 ulps, 2.3 mm)
    // counts the two as touching: the ceiling above the light then sees the room through it
    // (measured: the ceiling's mean B 8.7 % off). That is the float input's limit, not a
    // threshold's: with the light 2 cm down the scene is resolved there too. What remains (the
    // floor's mean, measured 0.6 %) is the strip of floor inside each block's footprint that lies
    // within the offset of the block's sides, and so sees past them (coordinate_ulps).
    // These faces are float where they lie, as the core takes them. A Scene is not limited so:
    // SceneBuilder (double positions, as load_gltf gives) measures its float coordinates from a
    // floating origin near the scene, and the same box 1e3 to 1e7 sizes out then solves as it does
    // at the origin, light 0.5 mm below the ceiling and all (tests/io/test_far_from_origin.cpp).
    std::vector<hrad::InputFace> lowered(scene.faces().begin(), scene.faces().end());
    const std::uint32_t light = [&] {
      for (std::uint32_t k = 0; k < scene.surfaces().size(); ++k)
        if (scene.surfaces()[k].name == "light") return k;
      FAIL("no light");
      return 0u;
    }();
    for (hrad::InputFace& f : lowered)
      if (f.surface == light)
        for (glm::vec3& v : f.vertex) v.y -= 0.02f;
    // There too the red wall's two triangles, 0.8 mm out of one plane, are one plane to within the
    // float corners' millimetre: coplanar merging (core/coplanar_merge.hpp) makes them one quad
    // there and not at the origin. That is the same float limit; the hierarchies compared here
    // are of the faces as given.
    const glm::dvec3 far(1e4 * size, -0.6e4 * size, 0.3e4 * size);
    CHECK(hrad::merge_coplanar_faces(moved(lowered, 1.0, far)).merged_faces == 2);
    CHECK(hrad::merge_coplanar_faces(lowered).merged_faces == 0);
    // The leaves differ more than the links: a link's visibility is weighted by the kernel at
    // its sample pairs (EmbreeVisibility::fraction), whose distances and cosines come from
    // points rounded to 0.5 mm here, a tenth of a fine leaf (measured 2.6 % more or fewer
    // leaves, 1.6 % with the area-averaged visibility; the means are as close as before).
    const Out low = solve(lowered, 1.0, glm::dvec3(0.0), false);
    const Out o = solve(lowered, 1.0, far, false);
    const auto [leaf, mean, over] = compare(low, o, "light 2 cm down, moved 1e4 sizes");
    CHECK(std::abs(double(o.c.leaves) - double(low.c.leaves)) <= 0.035 * double(low.c.leaves));
    CHECK(std::abs(double(o.c.links) - double(low.c.links)) <= 0.02 * double(low.c.links));
    CHECK(mean < 1.5e-2);
  }
}

TEST_CASE("Precision: float and double builds of one solve agree, and double removes the float "
          "limit of the rho = 0.999 furnace", "[hierarchical][extremes][precision]") {
  SECTION("the Cornell box") {
    static const hrad::Scene scene = hrad::cornell_box();
    const hrad::EmbreeVisibility vis(scene.faces());
    hrad::EmbreeHierarchicalSolver<> f(scene.faces(), scene.materials(), vis);
    hrad::EmbreeHierarchicalSolver<hrad::BFOracle, hrad::DoubleTraits> d(scene.faces(),
                                                                         scene.materials(), vis);
    const hrad::SolveResult rf = f.solve(), rd = d.solve();
    const std::vector<glm::dvec3> mf = surface_means(f, scene), md = surface_means(d, scene);
    double worst = 0.0, worst_leaf = 0.0;
    for (std::size_t k = 0; k < mf.size(); ++k)
      worst = std::max(worst, glm::length(md[k] - mf[k]) / glm::length(md[k]));
    const std::vector<std::uint32_t> lf = leaves_of(f), ld = leaves_of(d);
    if (lf.size() == ld.size())
      for (std::size_t k = 0; k < lf.size(); ++k) {
        const glm::dvec3 bd = d.forest().radiosity()[ld[k]];
        const glm::dvec3 bf(f.forest().radiosity()[lf[k]]);
        worst_leaf = std::max(worst_leaf, hrad::luminance(glm::abs(bd - bf)) /
                                              std::max(hrad::luminance(bd), 1e-6));
      }
    WARN("Cornell box, float: " << f.counts().leaves << " leaves, " << f.counts().links
                                << " links, " << f.counts().memory_bytes / 1e6 << " MB; double: "
                                << d.counts().leaves << " leaves, " << d.counts().links << " links, "
                                << d.counts().memory_bytes / 1e6 << " MB; worst relative "
                                << "difference of a surface's mean B " << worst << ", of a leaf's "
                                << worst_leaf);
    CHECK(rf.status == hrad::SolveStatus::converged);
    CHECK(rd.status == hrad::SolveStatus::converged);
    CHECK(sizeof(decltype(d)::Link) == 40);
    // The stored factors round differently, which can flip an oracle decision at its threshold:
    // one did (the lamp's link from the tall block's top, kept one level higher in double; the
    // same leaf and link counts), which moves the lamp's leaves by 1.8e-5 and its mean by 3e-6.
    CHECK(std::abs(double(d.counts().leaves) - double(f.counts().leaves)) <= 0.01 * f.counts().leaves);
    CHECK(std::abs(double(d.counts().links) - double(f.counts().links)) <= 0.01 * f.counts().links);
    // Sums are double in both, so what differs is the rounding of each stored factor and B
    // (about 6e-8 relative), amplified by the interreflection 1 / (1 − ρ ΣF) ≈ 2 here, and the
    // flipped decision above.
    CHECK(worst < 1e-5);
    CHECK(worst_leaf < 5e-5);
    // The outputs take a double solve as they take a float one: smooth values agree too.
    const hrad::VertexRadiosity<> vf(f.forest(), scene.faces());
    const hrad::VertexRadiosity<hrad::DoubleTraits> vd(d.forest(), scene.faces());
    double worst_corner = 0.0;
    if (lf.size() == ld.size())
      for (std::size_t k = 0; k < lf.size(); ++k) {
        const glm::dvec3 cd = vd.corner(ld[k], 0), cf(vf.corner(lf[k], 0));
        worst_corner = std::max(worst_corner, hrad::luminance(glm::abs(cd - cf)) /
                                                  std::max(hrad::luminance(cd), 1e-6));
      }
    INFO("worst relative difference of a smooth corner value " << worst_corner);
    CHECK(worst_corner < 5e-5);
  }
  SECTION("the rho = 0.999 furnace") {
    const hrad::Scene scene = box_scene({grey_material("white", 0.999f, kE)}, {0, 0, 0, 0, 0, 0});
    const hrad::Unoccluded vis;
    const double exact = double(scene.materials()[0].emission().x) / (1.0 - double(0.999f));
    hrad::HierarchicalOptions o;
    o.max_iterations = 100000;
    o.tolerance = 1e-10;
    FreeSolver<hrad::BFOracle> f(scene.faces(), scene.materials(), vis, {}, o);
    hrad::HierarchicalSolver<hrad::DoubleTraits, hrad::BFOracle, hrad::PointPolygonEstimator,
                             hrad::Unoccluded>
        d(scene.faces(), scene.materials(), vis, {}, o);
    const hrad::SolveResult rf = f.solve(), rd = d.solve();
    double worst_f = 0.0, worst_d = 0.0;
    for (const std::uint32_t i : leaves_of(f))
      worst_f = std::max(worst_f, std::abs(double(f.forest().radiosity()[i].x) / exact - 1.0));
    for (const std::uint32_t i : leaves_of(d))
      worst_d = std::max(worst_d, std::abs(d.forest().radiosity()[i].x / exact - 1.0));
    WARN("rho = 0.999 furnace to a change of 1e-10: float " << worst_f << " (" << rf.iterations
                                                            << " iterations), double " << worst_d
                                                            << " (" << rd.iterations << ")");
    CHECK(rf.status == hrad::SolveStatus::converged);
    CHECK(rd.status == hrad::SolveStatus::converged);
    // Float: the factors' rounding (≈ 6e-8 of each sum), amplified by ρ / (1 − ρ) ≈ 1000, and B
    // itself stored in float (6e-8). Double: the stop at a change of 1e-10 of E leaves
    // 1e-10 · ρ / (1 − ρ) of E, 1e-10 of B.
    CHECK(worst_f > 1e-6);  // the limit is real: double must remove it
    CHECK(worst_f < 1e-4);
    CHECK(worst_d < 1e-8);
  }
}
