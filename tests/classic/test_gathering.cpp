// Tests of the classic solvers (classic/gathering.hpp, classic/progressive.hpp) against
// docs/reference/analytic_radiosity.md: the furnace (case 1), the two opposed squares (case 4) and
// the 6-patch cube (case 5), progressive refinement against gathering, a lighting change that
// keeps the form factors, and the memory limit. The scenes are built from InputFaces (core only).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/vec3.hpp>

#include "classic_test.hpp"
#include "hrad/classic.hpp"

using classic_test::box;
using classic_test::grey;

TEST_CASE("Uniform meshing: about N elements of about the same size", "[classic][mesh]") {
  const auto faces = box({0, 0, 0, 0, 0, 0});
  const std::vector<hrad::Material> m = {grey(0.5f, 1.0f)};
  for (const std::size_t n : {6u, 24u, 96u, 384u}) {
    const hrad::ElementMesh<> mesh(faces, m, n);
    CAPTURE(n, mesh.size());
    CHECK(mesh.size() == n);  // 6 · 4^d
    for (std::size_t k = 0; k < mesh.size(); ++k) CHECK(mesh.area(k) == Approx(6.0 / double(n)));
  }
  // A target between two levels: every face to depth 2 (96), then faces one level deeper (+48
  // each) while that brings the count nearer 200: 192.
  const hrad::ElementMesh<> mesh(faces, m, 200);
  CHECK(mesh.size() == 192);
}

TEST_CASE("Classic furnace: B = E / (1 - rho sum F), the hemicube's row sums its delta sum",
          "[classic][gathering][furnace]") {
  // In a closed box every hemicube pixel sees an element, so each row of F sums to the
  // hemicube's delta sum s exactly (docs/reference/view_factors.md: 1.000054 at 100 pixels per face) and the
  // furnace gives B = E / (1 - ρ s) on every element, by Gauss-Seidel and by Jacobi.
  const auto faces = box({0, 0, 0, 0, 0, 0});
  for (const float rho : {0.5f, 0.9f}) {
    const std::vector<hrad::Material> m = {grey(rho, 1.0f)};
    for (const bool gs : {true, false}) {
      hrad::GatheringOptions o;
      o.elements = 96;
      o.hemicube.resolution = 100;
      o.gauss_seidel = gs;
      o.tolerance = 1e-6;
      hrad::GatheringSolver<> s(faces, m, o);
      const hrad::SolveResult r = s.solve();
      REQUIRE(r.status == hrad::SolveStatus::converged);
      const double sum = hrad::Hemicube({100, 1.0}).delta_sum();
      const std::size_t n = s.size();
      double worst_row = 0.0, worst_b = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        double row = 0.0;
        for (std::size_t j = 0; j < n; ++j) row += s.matrix()[i * n + j];
        worst_row = std::max(worst_row, std::abs(row - sum));
        const double b = s.forest().radiosity()[s.mesh().leaves()[i]].x;
        worst_b = std::max(worst_b, std::abs(b * (1.0 - rho * sum) - 1.0));
      }
      WARN("classic furnace rho " << rho << (gs ? " Gauss-Seidel" : " Jacobi") << ": "
                                  << r.iterations << " iterations; worst |row sum - s| "
                                  << worst_row << ", worst |B (1 - rho s) / E - 1| " << worst_b);
      CHECK(worst_row < 1e-5);
      CHECK(worst_b < 2e-5);
    }
  }
}

TEST_CASE("Classic gathering matches the patch systems' closed forms (cases 4 and 5)",
          "[classic][gathering][closed_form]") {
  // The closed forms are those of the patch systems with exact area-to-area factors: the
  // quadrature factors reproduce them; the hemicube's are taken at element centres, and for one
  // element per face differ by the point-sampling error (the centre of a square sees 0.239456 of
  // the opposite one against the area factor 0.199825).
  hrad::GatheringOptions o;
  o.elements = 6;
  o.factors = hrad::ClassicFactors::quadrature;
  o.tolerance = 1e-9;
  {
    const auto faces = box({1, 0, 0, 0, 0, 0});
    const std::vector<hrad::Material> m = {grey(0.5f), grey(0.5f, 1.0f)};
    hrad::GatheringSolver<> s(faces, m, o);
    REQUIRE(s.solve().status == hrad::SolveStatus::converged);
    const double expected[6] = {1.090909, 0.181746, 0.181836, 0.181836, 0.181836, 0.181836};
    double worst = 0.0;
    for (std::uint32_t f = 0; f < 6; ++f)
      worst = std::max(worst, std::abs(double(s.forest()
                                                  .mean_radiosity(s.forest().root_of_face(
                                                      hrad::FaceIndex(f), false))
                                                  .x) -
                                       expected[f]));
    WARN("6-patch cube by quadrature factors: worst |B - closed form| " << worst);
    CHECK(worst < 2e-6);
  }
  {
    // Case 4: two opposed unit squares, one emitting: B1 = 1.010083, B2 = 0.100920.
    std::vector<hrad::InputFace> faces = {
        hrad::make_input_face({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, 1),
        hrad::make_input_face({{0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}}, 0)};
    const std::vector<hrad::Material> m = {grey(0.5f), grey(0.5f, 1.0f)};
    o.elements = 2;
    hrad::GatheringSolver<> s(faces, m, o);
    REQUIRE(s.solve().status == hrad::SolveStatus::converged);
    const double b1 = s.forest().radiosity()[0].x, b2 = s.forest().radiosity()[1].x;
    WARN("opposed squares by quadrature factors: B1 " << b1 << " (1.010083), B2 " << b2
                                                      << " (0.100920)");
    CHECK(b1 == Approx(1.010083).epsilon(2e-6));
    CHECK(b2 == Approx(0.100920).epsilon(2e-5));
    // With hemicubes at a fine mesh, the mean B of each square tends to the continuous solution,
    // whose mean is close to the one-patch system's (the factor's variation over the squares is
    // what the one-patch value lacks): within 0.5 % at 256 elements per square.
    hrad::GatheringOptions h;
    h.elements = 512;
    h.hemicube.resolution = 128;
    h.tolerance = 1e-7;
    hrad::GatheringSolver<> fine(faces, m, h);
    REQUIRE(fine.solve().status == hrad::SolveStatus::converged);
    const double m1 = fine.forest().radiosity()[0].x, m2 = fine.forest().radiosity()[1].x;
    WARN("opposed squares, 2 x 256 hemicube elements: mean B1 " << m1 << ", mean B2 " << m2);
    CHECK(m1 == Approx(1.010083).epsilon(5e-3));
    CHECK(m2 == Approx(0.100920).epsilon(2e-2));
  }
}

TEST_CASE("Progressive refinement converges to the solution of its system",
          "[classic][progressive]") {
  // The unit box with an emitting floor, ρ = 0.5 and 0.8. Shooting from element i uses i's
  // hemicube and reciprocity, F_ji = F_ij A_i / A_j, so it solves the system of the transposed
  // factors; hemicube factors taken at element centres are not exactly reciprocal, so that system
  // differs from gathering's by the factors' point-sampling error. The reference: that system
  // solved by Gauss-Seidel here, from the gathering solver's matrix (the same hemicubes).
  const auto faces = box({1, 0, 0, 0, 0, 0});
  std::vector<double> against_gathering;  // for rho 0.5 at 96 and 384 elements
  const struct {
    float rho;
    std::size_t elements;
  } configs[] = {{0.5f, 96}, {0.8f, 96}, {0.5f, 384}};
  for (const auto [rho, elements] : configs) {
    const std::vector<hrad::Material> m = {grey(rho), grey(rho, 1.0f)};
    hrad::GatheringOptions g;
    g.elements = elements;
    g.hemicube.resolution = 64;
    g.tolerance = 1e-9;
    hrad::GatheringSolver<> gather(faces, m, g);
    REQUIRE(gather.solve().status == hrad::SolveStatus::converged);
    const std::size_t n = gather.size();
    std::vector<double> ref(n), e(n), r(n), a(n);
    for (std::size_t k = 0; k < n; ++k) {
      e[k] = ref[k] = gather.mesh().root(k).emission.x;
      r[k] = gather.mesh().root(k).reflectance.x;
      a[k] = gather.mesh().area(k);
    }
    for (int it = 0; it < 400; ++it)
      for (std::size_t j = 0; j < n; ++j) {
        double h = 0.0;
        for (std::size_t i = 0; i < n; ++i)
          h += double(gather.matrix()[i * n + j]) * a[i] / a[j] * ref[i];
        ref[j] = e[j] + r[j] * h;
      }
    hrad::ProgressiveOptions p;
    p.elements = elements;
    p.hemicube.resolution = 64;
    p.tolerance = 1e-7;
    hrad::ProgressiveSolver<> shoot(faces, m, p);
    int calls = 0;
    double first_ambient = -1.0, last_unshot = 1.0;
    bool monotone = true;
    const hrad::SolveResult res = shoot.solve([&](const auto& s, const hrad::ShotProgress& sp) {
      ++calls;
      if (first_ambient < 0.0) first_ambient = s.ambient().x;
      monotone = monotone && sp.unshot <= last_unshot + 1e-12;
      last_unshot = sp.unshot;
      return true;
    });
    REQUIRE(res.status == hrad::SolveStatus::converged);
    double worst = 0.0, worst_gather = 0.0, mean_gather = 0.0, area = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      worst = std::max(worst, std::abs(double(shoot.radiosity(k).x) - ref[k]));
      const double d = std::abs(double(shoot.radiosity(k).x) -
                                double(gather.forest().radiosity()[gather.mesh().leaves()[k]].x));
      worst_gather = std::max(worst_gather, d);
      mean_gather += a[k] * d;
      area += a[k];
    }
    mean_gather /= area;
    if (rho == 0.5f) against_gathering.push_back(mean_gather);
    WARN("progressive, rho " << rho << ", " << n << " elements: " << res.iterations << " shots, unshot "
                             << res.residual << "; worst |B - B_reciprocal system| " << worst
                             << ", against gathering " << worst_gather << " (area mean "
                             << mean_gather << ")"
                             << "; ambient after the first shot " << first_ambient
                             << ", at the end " << shoot.ambient().x);
    CHECK(calls == res.iterations);
    CHECK(monotone);  // a shot never adds unshot power: ρ·F sums below 1
    CHECK(worst < 3e-5);
    CHECK(worst_gather < 0.06);  // the hemicube's non-reciprocity
    CHECK(first_ambient > 0.1);
    CHECK(shoot.ambient().x < 1e-6);
    // Shooting conserves power up to the hemicube's delta sum (1.0001 at 64 pixels across): in
    // the closed box what is absorbed is what was emitted.
    const auto en = shoot.energy();
    CHECK(std::abs(en.emitted.x - en.absorbed.x) / en.emitted.x < 1e-3);
    // Cancelling after 10 shots stops there.
    hrad::ProgressiveSolver<> again(faces, m, p);
    const hrad::SolveResult c =
        again.solve([](const auto&, const hrad::ShotProgress& sp) { return sp.shot < 10; });
    CHECK(c.status == hrad::SolveStatus::cancelled);
    CHECK(c.iterations == 10);
  }
  // The two systems tend to one as the elements shrink, in the mean: the factors of the elements
  // along the box's edges stay non-reciprocal at every size (the geometry there is the same at
  // every scale), so the worst difference does not shrink, but those elements are fewer.
  REQUIRE(against_gathering.size() == 2);
  CHECK(against_gathering[1] < 0.8 * against_gathering[0]);  // measured 0.0054 -> 0.0038
}

TEST_CASE("A lighting change reuses the classic form factors", "[classic][gathering]") {
  const auto faces = box({1, 0, 0, 0, 0, 0});
  const std::vector<hrad::Material> m = {grey(0.5f), grey(0.5f, 1.0f)};
  hrad::GatheringOptions o;
  o.elements = 96;
  o.hemicube.resolution = 64;
  o.tolerance = 1e-8;
  hrad::GatheringSolver<> s(faces, m, o);
  REQUIRE(s.solve().status == hrad::SolveStatus::converged);
  std::vector<float> b1;
  for (std::uint32_t i : s.mesh().leaves()) b1.push_back(s.forest().radiosity()[i].x);
  const double t_ff = s.counts().time_form_factors;
  const std::vector<hrad::Material> brighter = {grey(0.5f), grey(0.5f, 3.0f)};
  s.set_emission(brighter);
  REQUIRE(s.solve().status == hrad::SolveStatus::converged);
  CHECK(s.counts().hemicubes == s.size());  // computed once
  CHECK(s.counts().time_form_factors == t_ff);
  double worst = 0.0;
  for (std::size_t k = 0; k < b1.size(); ++k)
    worst = std::max(worst, std::abs(double(s.forest().radiosity()[s.mesh().leaves()[k]].x) /
                                         (3.0 * double(b1[k])) - 1.0));
  WARN("relit classic box: worst |B_new / 3 B_old - 1| " << worst << "; form factors took "
                                                        << t_ff << " s, kept");
  CHECK(worst < 1e-5);
}

TEST_CASE("The classic solvers refuse an N larger than their memory limits",
          "[classic][gathering]") {
  const auto faces = box({0, 0, 0, 0, 0, 0});
  const std::vector<hrad::Material> m = {grey(0.5f, 1.0f)};
  hrad::GatheringOptions o;
  o.elements = 24576;  // 2.4 GB of floats
  o.max_matrix_bytes = std::size_t(1) << 30;
  try {
    hrad::GatheringSolver<> s(faces, m, o);
    FAIL("no error");
  } catch (const hrad::Error& e) {
    const std::string what = e.what();
    CAPTURE(what);
    CHECK(what.find("24576 elements") != std::string::npos);
    CHECK(what.find("2415.9") != std::string::npos);
    CHECK(what.find("1073.7") != std::string::npos);
  }
  CHECK(hrad::form_factor_matrix_bytes(1000) == 4000000u);
  CHECK(hrad::form_factor_matrix_bytes(std::size_t(1) << 37) ==
        std::numeric_limits<std::size_t>::max());  // 2^76 bytes: saturates, does not wrap
  // An absurd N is refused from the plan, before the mesh is made (it would need 10^11 nodes).
  o.elements = std::size_t(1) << 37;
  CHECK_THROWS_WITH(hrad::GatheringSolver<>(faces, m, o),
                    Catch::Contains("need a form-factor matrix of"));
  hrad::ProgressiveOptions p;
  p.elements = std::size_t(1) << 37;
  CHECK_THROWS_WITH(hrad::ProgressiveSolver<>(faces, m, p),
                    Catch::Contains("progressive solver: ") && Catch::Contains("elements need about"));
  // The plan is the mesh: its count is what meshing gives.
  const hrad::PatchForest<> f(faces, m);
  CHECK(hrad::plan_uniform_mesh(f, 200).elements == hrad::ElementMesh<>(faces, m, 200).size());
}
