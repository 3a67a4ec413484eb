// Lightmaps of a solved scene (io/lightmaps.hpp, bake/lightmap.hpp, embree/enclosure.hpp): the
// wall-on-floor scene, a closed black box standing on a floor under a black lamp, so that the
// floor's exact radiosity is its direct light alone, B(x) = ρ·E·F(x → lamp)·V, which a brute-force
// sum over the lamp with shadow rays gives without the patch hierarchy. The texels under the box
// must be dark (no light leak), the texels beside it as bright as the exact answer says (no
// shadow leak), every covered texel finite and equal to the solution sampled in it, and the
// border padded.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <system_error>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "hrad/bake/lightmap.hpp"
#include "hrad/embree/enclosure.hpp"
#include "hrad/embree/visibility.hpp"
#include "hrad/hierarchical/estimator.hpp"
#include "hrad/hierarchical/oracle.hpp"
#include "hrad/hierarchical/solver.hpp"
#include "hrad/io/exr.hpp"
#include "hrad/io/lightmaps.hpp"
#include "hrad/openmesh/scene_builder.hpp"
#include "hrad/reconstruction/vertex_radiosity.hpp"

namespace fs = std::filesystem;

namespace {

constexpr float kRho = 0.5f, kLe = 10.0f;  // the floor's reflectance; the lamp's radiance
constexpr float kX0 = 0.9f, kX1 = 1.1f, kZ0 = 0.2f, kZ1 = 1.8f, kH = 0.5f;  // the box
constexpr int kSize = 128;  // the floor's lightmap

// Lightmap coordinates of the floor: (0.1 + 0.4 x, 0.1 + 0.4 z), a chart with a border.
glm::vec2 floor_uv(float x, float z) { return {0.1f + 0.4f * x, 0.1f + 0.4f * z}; }

hrad::Scene wall_on_floor() {
  hrad::SceneBuilder b("wall_on_floor");
  const std::uint32_t floor = b.add_material({"floor", glm::vec3(kRho), glm::vec3(0.0f), false});
  const std::uint32_t black = b.add_material({"box", glm::vec3(0.0f), glm::vec3(0.0f), false});
  const std::uint32_t lamp = b.add_material({"lamp", glm::vec3(0.0f), glm::vec3(kLe), false});
  const std::vector<glm::vec3> fp = {{0, 0, 0}, {0, 0, 2}, {2, 0, 2}, {2, 0, 0}};
  std::vector<glm::vec2> uv;
  for (const glm::vec3& p : fp) uv.push_back(floor_uv(p.x, p.z));
  const std::vector<std::uint32_t> quad = {0, 1, 2, 3}, four = {4}, fm = {floor};
  b.add_mesh({"floor", fp, quad, four, fm, uv});
  // The box: 8 corners, 6 outward quads, the bottom coplanar with the floor.
  const std::vector<glm::vec3> bp = {{kX0, 0, kZ0}, {kX1, 0, kZ0}, {kX1, 0, kZ1}, {kX0, 0, kZ1},
                                     {kX0, kH, kZ0}, {kX1, kH, kZ0}, {kX1, kH, kZ1}, {kX0, kH, kZ1}};
  const std::vector<std::uint32_t> bi = {4, 7, 6, 5, 0, 1, 2, 3, 0, 3, 7, 4,
                                         1, 5, 6, 2, 0, 4, 5, 1, 3, 2, 6, 7};
  const std::vector<std::uint32_t> six(6, 4), bm = {black};
  b.add_mesh({"box", bp, bi, six, bm, {}});
  const std::vector<glm::vec3> lp = {{0.8f, 1.5f, 0.8f}, {1.2f, 1.5f, 0.8f}, {1.2f, 1.5f, 1.2f},
                                     {0.8f, 1.5f, 1.2f}};
  const std::vector<std::uint32_t> lm = {lamp};
  b.add_mesh({"lamp", lp, quad, four, lm, {}});
  return std::move(b).build("wall_on_floor");
}

// The floor's exact radiosity at p: ρ·E·F(p → lamp)·V by a 24 × 24 midpoint sum over the lamp with
// a shadow ray to each point.
double exact_floor(const hrad::EmbreeVisibility& vis, const glm::vec3& p) {
  const int n = 24;
  double f = 0.0;
  const double da = 0.16 / (n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const glm::vec3 q(0.8f + 0.4f * (float(i) + 0.5f) / n, 1.5f, 0.8f + 0.4f * (float(j) + 0.5f) / n);
      if (!vis.visible(p, q)) continue;
      const glm::dvec3 d = glm::dvec3(q) - glm::dvec3(p);
      const double r2 = glm::dot(d, d);
      const double cos_floor = d.y / std::sqrt(r2), cos_lamp = d.y / std::sqrt(r2);
      f += cos_floor * cos_lamp / (std::numbers::pi * r2) * da;
    }
  return double(kRho) * std::numbers::pi * double(kLe) * f;
}

// The floor point at the centre of texel (x, y).
glm::vec3 texel_point(int x, int y) {
  const float u = (float(x) + 0.5f) / kSize, v = (float(y) + 0.5f) / kSize;
  return {(u - 0.1f) / 0.4f, 0.0f, (v - 0.1f) / 0.4f};
}

// Texel (x, y)'s footprint on the floor, as [x0, x1] × [z0, z1].
struct Footprint {
  float x0, x1, z0, z1;
};
Footprint footprint(int x, int y) {
  const float s = 1.0f / (0.4f * kSize);
  const glm::vec3 c = texel_point(x, y);
  return {c.x - 0.5f * s, c.x + 0.5f * s, c.z - 0.5f * s, c.z + 0.5f * s};
}

}  // namespace

TEST_CASE("Lightmaps on a wall standing on a floor: no light or shadow leaks, padded borders",
          "[bake][leak]") {
  const hrad::Scene scene = wall_on_floor();
  const hrad::EmbreeVisibility vis(scene.faces());
  hrad::HierarchicalSolver<hrad::DefaultTraits, hrad::BFOracle, hrad::PointPolygonEstimator,
                           hrad::EmbreeVisibility>
      solver(scene.faces(), scene.materials(), vis, hrad::BFOracle{2e-6});
  REQUIRE(solver.solve().status == hrad::SolveStatus::converged);
  const auto& forest = solver.forest();
  const std::vector<hrad::LeafEnclosure> enclosed =
      hrad::Enclosure(vis, scene.faces(), scene.materials()).leaf_enclosure(forest);
  std::size_t n_enclosed = 0, n_mixed = 0;
  for (const hrad::LeafEnclosure& e : enclosed) {
    n_enclosed += e.enclosed();
    n_mixed += e.mixed;
  }
  const hrad::VertexRadiosity<> smooth(forest, scene.faces(), {}, enclosed);
  const hrad::VertexRadiosity<> leaky(forest, scene.faces());  // without the enclosure test
  INFO(forest.leaf_count() << " leaves, " << n_enclosed << " enclosed, " << n_mixed << " mixed");
  CHECK(n_enclosed > 0);

  const std::vector<hrad::LightmapTriangle> tris = hrad::lightmap_triangles(scene, 0);
  REQUIRE(tris.size() == 2);
  const hrad::Enclosure enclosure(vis, scene.faces(), scene.materials());
  const auto sample = hrad::enclosure_aware_sampler(
      enclosure, forest, enclosed,
      [&](std::uint32_t leaf, const glm::vec3& p) { return smooth.value(leaf, p); });
  auto leaky_sample = [&](std::uint32_t face, glm::vec3 p) {
    return leaky.at(forest.root_of_face(hrad::FaceIndex(face), false), p);
  };
  const hrad::Lightmap map = hrad::bake_lightmap(tris, kSize, kSize, sample);
  const hrad::Lightmap leaky_map = hrad::bake_lightmap(tris, kSize, kSize, leaky_sample);

  // Classify the covered texels by their footprint: under the box, beside it (within 3 texels of
  // its footprint, outside it), or in the open.
  const float texel = 1.0f / (0.4f * kSize);
  double under_max = 0.0, leaky_under_max = 0.0, lit_max = 0.0, consistency = 0.0;
  double beside_worst = 0.0, beside_leaky_worst = 0.0, beside_bias = 0.0, beside_leaky_bias = 0.0;
  double beside_exact_mean = 0.0, open_sq = 0.0, open_ref_sq = 0.0;
  int n_under = 0, n_beside = 0, n_open = 0, not_finite = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const glm::vec3 v = map.image(x, y);
      if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) ++not_finite;
      if (map.at(x, y) != hrad::TexelState::covered) continue;
      const Footprint f = footprint(x, y);
      if (f.x0 < 0.0f || f.x1 > 2.0f || f.z0 < 0.0f || f.z1 > 2.0f) continue;  // the chart's edge
      const glm::vec3 c = texel_point(x, y);
      // The texel equals the solution sampled at its centre (bilinear over a leaf: the mean of
      // its samples is the value at their centroid, up to the leaf edges crossing the texel).
      const double at_centre = smooth.at(forest.root_of_face(hrad::FaceIndex(0), false), c).x;
      lit_max = std::max(lit_max, double(v.x));
      const bool inside = f.x0 >= kX0 && f.x1 <= kX1 && f.z0 >= kZ0 && f.z1 <= kZ1;
      const bool outside = f.x1 <= kX0 || f.x0 >= kX1 || f.z1 <= kZ0 || f.z0 >= kZ1;
      if (inside) {
        under_max = std::max(under_max, double(v.x));
        leaky_under_max = std::max(leaky_under_max, double(leaky_map.image(x, y).x));
        ++n_under;
        continue;
      }
      if (!outside) continue;  // a texel the box's edge crosses
      consistency = std::max(consistency, std::abs(double(v.x) - at_centre));
      const float gap = std::max({kX0 - f.x1, f.x0 - kX1, kZ0 - f.z1, f.z0 - kZ1});
      const bool near_z = f.z1 > kZ0 && f.z0 < kZ1;  // beside a long side of the box
      if (gap < 3.0f * texel && near_z) {
        const double exact = exact_floor(vis, c);
        const double e = (double(v.x) - exact) / exact;
        const double leaky_e = (double(leaky_map.image(x, y).x) - exact) / exact;
        beside_worst = std::max(beside_worst, std::abs(e));
        beside_leaky_worst = std::max(beside_leaky_worst, std::abs(leaky_e));
        beside_bias += e;
        beside_leaky_bias += leaky_e;
        beside_exact_mean += exact;
        ++n_beside;
      } else if ((x + y) % 7 == 0) {  // the open floor, thinned: brute force costs 576 rays a point
        const double exact = exact_floor(vis, c);
        open_sq += (double(v.x) - exact) * (double(v.x) - exact);
        open_ref_sq += exact * exact;
        ++n_open;
      }
    }
  beside_exact_mean /= std::max(n_beside, 1);
  beside_bias /= std::max(n_beside, 1);
  beside_leaky_bias /= std::max(n_beside, 1);
  const double open_rms = std::sqrt(open_sq / open_ref_sq);
  INFO(n_under << " texels under the box (brightest " << under_max << " W/m², without the "
               << "enclosure test " << leaky_under_max << ", against " << lit_max
               << " on the lit floor); " << n_beside << " beside it (exact mean "
               << beside_exact_mean << " W/m²): relative error mean " << beside_bias
               << ", worst " << beside_worst << "; without the enclosure test mean "
               << beside_leaky_bias << ", worst " << beside_leaky_worst << "; " << n_open
               << " in the open: relative RMS error " << open_rms
               << "; texel against the solution at its centre: " << consistency << " W/m²");
  CHECK(not_finite == 0);
  REQUIRE(n_under > 100);
  REQUIRE(n_beside > 100);
  // No light under the box: the floor there is inside a closed solid. Without the enclosure test
  // the smooth fits and the leaves the box's edge crosses bring light in (measured 0.015 W/m²,
  // a twentieth of the lit floor), which this check would catch.
  CHECK(under_max < 1e-3 * lit_max);
  CHECK(leaky_under_max > 1e-3 * lit_max);
  // No shadow beside it: the texels within 3 texels of the box are as bright as the exact
  // radiosity there on average (measured +0.89%, +0.74% with Gouraud's interpolation; +2.7%
  // without the enclosure test, the leaves under the box, which hold no light, smoothed into
  // their neighbours), and each within 12% (measured 9.3%: the reconstruction over leaves 1.6
  // texels wide in the box's penumbra).
  CHECK(std::abs(beside_bias) < 0.02);
  CHECK(std::abs(beside_bias) < std::abs(beside_leaky_bias));
  CHECK(beside_worst < 0.12);
  // The open floor: relative RMS error 0.74% at ε 2e-6 (0.69% with Gouraud's interpolation;
  // 2.8% with one irradiance value per element, HierarchicalOptions::linear_irradiance off, when
  // that was measured).
  CHECK(open_rms < 0.02);
  CHECK(consistency < 0.05 * lit_max);

  // The border: every texel within 4 texels of the chart is padded, with the values beside it.
  int unpadded = 0;
  const int c0 = int(std::floor(0.1f * kSize)), c1 = int(std::ceil(0.9f * kSize)) - 1;
  for (int y = c0 - 4; y <= c1 + 4; ++y)
    for (int x = c0 - 4; x <= c1 + 4; ++x)
      if (map.at(x, y) == hrad::TexelState::empty) ++unpadded;
  CHECK(unpadded == 0);
  CHECK(map.at(c0 - 6, 64) == hrad::TexelState::empty);
  CHECK(map.image(c0 - 4, 64).x > 0.5f * map.image(c0, 64).x);
}

TEST_CASE("write_lightmaps writes an EXR per mapped surface and lightmaps.json", "[bake][io]") {
  const hrad::Scene scene = wall_on_floor();
  const fs::path dir = fs::path(HRAD_TEST_OUTPUT_DIR) / "lightmaps";
  std::error_code ec;
  fs::remove_all(dir, ec);
  hrad::LightmapsOptions lo;
  lo.texel_size = 0.0199;  // the chart is 0.8 of the map for 2 m: 2 / 0.8 / 0.0199 = 125.6 → 126
  auto sample = [](std::uint32_t, glm::vec3 p) { return glm::vec3(p.x, p.z, 1.0f); };
  const hrad::LightmapsReport r = hrad::write_lightmaps(scene, dir, sample, lo);
  REQUIRE(r.maps.size() == 1);  // only the floor has lightmap coordinates
  CHECK(r.maps[0].width == 126);
  CHECK(r.maps[0].texel_size == Approx(2.0 / 0.8 / 126).epsilon(1e-5));
  const hrad::Image back = hrad::read_exr(dir / r.maps[0].file);
  CHECK(back.width() == 126);
  // Texels 62 and 63 meet at u = v = 0.5, the floor's centre (1, 0, 1): their mean is there.
  const glm::vec3 centre = 0.25f * (back(62, 62) + back(63, 62) + back(62, 63) + back(63, 63));
  CHECK(centre.x == Approx(1.0).margin(0.01));
  CHECK(centre.y == Approx(1.0).margin(0.01));
  std::ifstream in(dir / "lightmaps.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  CHECK(j["maps"].size() == 1);
  CHECK(j["maps"][0]["file"] == r.maps[0].file);
  CHECK(j["maps"][0]["width"] == 126);
  CHECK(j["maps"][0]["texels_covered"].get<std::size_t>() == r.maps[0].covered);
  for (const auto& e : fs::directory_iterator(dir))
    CHECK(e.path().string().find(".tmp") == std::string::npos);
}

TEST_CASE("write_lightmaps with progress: shares to 1, and a cancel writes no map nor index",
          "[bake][io][progress]") {
  const hrad::Scene scene = wall_on_floor();
  const fs::path dir = fs::path(HRAD_TEST_OUTPUT_DIR) / "lightmaps_progress";
  std::error_code ec;
  fs::remove_all(dir, ec);
  auto sample = [](std::uint32_t, glm::vec3 p) { return glm::vec3(p.x, p.z, 1.0f); };
  hrad::LightmapsOptions lo;
  lo.texel_size = 0.0199;  // one 126 × 126 map, the floor's
  std::vector<double> shares;
  lo.bake.progress = [&](double s) {
    shares.push_back(s);
    return false;
  };
  const hrad::LightmapsReport stopped = hrad::write_lightmaps(scene, dir, sample, lo);
  CHECK(stopped.cancelled);
  CHECK(stopped.maps.empty());
  CHECK(shares.size() == 1);
  CHECK(fs::is_empty(dir));  // neither the map nor lightmaps.json
  shares.clear();
  lo.bake.progress = [&](double s) {
    shares.push_back(s);
    return true;
  };
  const hrad::LightmapsReport r = hrad::write_lightmaps(scene, dir, sample, lo);
  CHECK_FALSE(r.cancelled);
  REQUIRE(r.maps.size() == 1);
  CHECK(fs::exists(dir / "lightmaps.json"));
  REQUIRE_FALSE(shares.empty());
  CHECK(std::is_sorted(shares.begin(), shares.end()));
  CHECK(shares.back() == 1.0);
}

TEST_CASE("write_lightmaps refuses lightmap coordinates of no area, writing nothing",
          "[bake][io]") {
  hrad::SceneBuilder b("flat uv");
  const std::uint32_t m = b.add_material({"floor", glm::vec3(0.5f), glm::vec3(0.0f), false});
  const std::vector<glm::vec3> p = {{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}};
  const std::vector<glm::vec2> uv(4, glm::vec2(0.5f));  // every corner at one point
  const std::vector<std::uint32_t> quad = {0, 1, 2, 3}, four = {4}, mat = {m};
  b.add_mesh({"floor", p, quad, four, mat, uv});
  const hrad::Scene scene = std::move(b).build("flat uv");
  const fs::path dir = fs::path(HRAD_TEST_OUTPUT_DIR) / "lightmaps_flat";
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir);
  {
    std::ofstream(dir / "lightmaps.json") << "old";
  }
  auto sample = [](std::uint32_t, glm::vec3) { return glm::vec3(1.0f); };
  CHECK_THROWS_WITH(hrad::write_lightmaps(scene, dir, sample),
                    Catch::Contains("lightmap_000_floor.exr") &&
                        Catch::Contains("cover no area"));
  std::ifstream in(dir / "lightmaps.json");
  std::string kept;
  in >> kept;
  CHECK(kept == "old");  // the index is not replaced
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  CHECK(files == 1);  // and no lightmap was written
}
