// Tests of hrad/pipeline/bake.hpp: the one call gives what the parts give when composed by hand
// (the same solve, the same picture to the bit, the same export), writes every output asked for
// and nothing else, measures the energy balance, refuses bad options before any work, and stops
// when cancelled.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "hrad/hrad.hpp"

namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(HRAD_TEST_OUTPUT_DIR) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

const hrad::Scene& cornell() {
  static const hrad::Scene s = hrad::cornell_box();
  return s;
}

// The Cornell box as bake() solves it at quick()'s ε: cut along its contact lines first
// (BakeOptions::discontinuity_meshing's default, contacts).
const hrad::Scene& cornell_cut() {
  static const hrad::Scene s = [] {
    const hrad::EmbreeVisibility vis(cornell().faces());
    hrad::DiscontinuityOptions d;
    d.shadows = false;
    const hrad::DiscontinuitySet set =
        hrad::find_discontinuities(cornell().faces(), cornell().materials(), vis, d);
    hrad::DiscontinuityMeshOptions mo;
    mo.eps = 1e-4;
    return hrad::discontinuity_mesh(cornell(), set, mo).scene;
  }();
  return s;
}

hrad::BakeOptions quick() {
  hrad::BakeOptions o;
  o.eps = 1e-4;  // a coarse solve: the tests look at the plumbing, tests/hierarchical at B
  o.render.width = 48;
  o.render.spp = 2;
  o.threads = 2;
  return o;
}

// The solve quick() asks the bake for, made by hand on the Cornell box cut along its contacts
// with `options` and Traits, and checked to be the bake's `r`: the same iterations, leaves and
// links.
template <class Traits = hrad::DefaultTraits>
std::unique_ptr<hrad::EmbreeHierarchicalSolver<hrad::BFOracle, Traits>> solve_by_hand(
    const hrad::EmbreeVisibility& vis, const hrad::BakeResult& r,
    const hrad::HierarchicalOptions& options = {}) {
  hrad::BFOracle oracle;
  oracle.eps = 1e-4;
  auto solver = std::make_unique<hrad::EmbreeHierarchicalSolver<hrad::BFOracle, Traits>>(
      cornell_cut().faces(), cornell_cut().materials(), vis, oracle, options,
      hrad::PointPolygonEstimator{}, hrad::TbbExecutor(2));
  const hrad::SolveResult sr = solver->solve();
  CHECK(sr.iterations == r.solve.iterations);
  CHECK(solver->counts().leaves == r.statistics.leaves);
  CHECK(solver->counts().links == r.statistics.links);
  return solver;
}

}  // namespace

TEST_CASE("bake: the one call equals the parts composed by hand", "[pipeline][bake]") {
  const fs::path dir = fresh_dir("bake_equals_parts");
  hrad::BakeOptions o = quick();
  o.images = {dir / "view.exr", dir / "view.png"};
  o.gltf = dir / "baked.glb";
  o.statistics = dir / "stats.json";
  const hrad::BakeResult r = hrad::bake(cornell(), o);
  REQUIRE(r.solve.status == hrad::SolveStatus::converged);

  // By hand: the scene cut along its contacts, the same solver, the enclosure-aware smooth
  // reconstruction (serial, where bake fits the corners on its TbbExecutor: the picture must not
  // differ by a bit), the render.
  CHECK(r.statistics.discontinuities.on);
  CHECK(r.statistics.discontinuities.faces_cut == 1);  // the floor, along the blocks' feet
  CHECK(r.statistics.roots == cornell_cut().faces().size());
  const hrad::EmbreeVisibility vis(cornell_cut().faces());
  const auto made = solve_by_hand(vis, r);
  const auto& solver = *made;
  const hrad::Enclosure enclosure(vis, cornell_cut().faces(), cornell_cut().materials());
  const auto enclosed = enclosure.leaf_enclosure(solver.forest(), hrad::TbbExecutor(2));
  const hrad::VertexRadiosity<> smooth(solver.forest(), cornell_cut().faces(), {}, enclosed);
  const hrad::Image image = hrad::render(
      vis, cornell_cut().faces(), cornell_cut().cameras()[0],
      hrad::surface_radiance(solver.forest(), cornell_cut().faces(), cornell_cut().materials(),
                             smooth),
      o.render);
  REQUIRE(image.width() == r.image.width());
  REQUIRE(image.height() == r.image.height());
  std::size_t differ = 0;
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) differ += image.at(x, y) != r.image.at(x, y);
  CHECK(differ == 0);
  // The EXR on disk is the picture, in linear radiance.
  const hrad::Image back = hrad::read_exr(dir / "view.exr");
  CHECK(back.at(24, 24) == r.image.at(24, 24));
  // The PNG's preview: each sample clipped at the picture's white point before the pixel's mean,
  // so it is never above the picture nor above white, equal to it where nothing clips, and the
  // pixels the lamp only grazes (white in the picture, whose mean is clipped after) are grey.
  // With quick()'s 2 samples a pixel, a mean below half the white point has no clipped sample.
  const float white = 1.0f / hrad::auto_exposure(r.image);
  REQUIRE(r.preview.width() == r.image.width());
  REQUIRE(r.preview.height() == r.image.height());
  int above = 0, grey_outline = 0, white_in_both = 0, unclipped_differ = 0;
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) {
      const glm::vec3 a = r.image.at(x, y), p = r.preview.at(x, y);
      for (int c = 0; c < 3; ++c) above += p[c] > a[c] * (1.0f + 1e-6f) || p[c] > white * (1.0f + 1e-6f);
      const float la = hrad::luminance(a), lp = hrad::luminance(p);
      if (la >= white && lp < 0.9f * white) ++grey_outline;
      if (la >= white && lp >= 0.9f * white) ++white_in_both;
      if (a.x < 0.5f * white && a.y < 0.5f * white && a.z < 0.5f * white && a != p) ++unclipped_differ;
    }
  INFO(white_in_both << " pixels white in both, " << grey_outline
                     << " white in the picture and grey in the preview");
  CHECK(above == 0);
  CHECK(grey_outline > 0);
  CHECK(white_in_both > 0);
  CHECK(unclipped_differ == 0);

  // Every output asked for, and only those.
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path().filename());
  std::sort(files.begin(), files.end());
  CHECK(files == std::vector<fs::path>{"baked.glb", "stats.json", "view.exr", "view.png"});
  CHECK(r.written.size() == 4);
  REQUIRE(r.gltf);
  CHECK(r.gltf->triangles >= r.statistics.leaves);
  CHECK(fs::file_size(dir / "baked.glb") == r.gltf->bytes);

  // The statistics on disk: counts, the options used, and a measured energy balance.
  const nlohmann::json j = read_json(dir / "stats.json");
  CHECK(j["leaves"] == r.statistics.leaves);
  CHECK(j["options"]["eps"] == "0.0001");
  CHECK(j["options"]["method"] == "hierarchical");
  CHECK(j["options"]["discontinuity_meshing"] == "contacts");
  CHECK(j["discontinuities"]["pieces"] == r.statistics.discontinuities.pieces);
  const auto& e = j["energy"];
  CAPTURE(e.dump());
  REQUIRE(e["escaped_w"].is_number());
  CHECK(e["escape_rays"].get<std::uint64_t>() > 400'000);
  CHECK(e["escaped_w"].get<double>() > 0.2 * e["emitted_w"].get<double>());  // the open front
  CHECK(e["balance_error"].get<double>() < 2e-2);
  CHECK(e["balance_standard_error"].get<double>() < 2e-3);
}

TEST_CASE("bake: the quadratic basis solves on links of eight samples", "[pipeline][bake]") {
  const fs::path dir = fresh_dir("bake_quadratic");
  hrad::BakeOptions o = quick();
  o.hierarchical.quadratic_irradiance = true;
  o.images = {dir / "view.exr"};
  o.statistics = dir / "stats.json";
  const hrad::BakeResult r = hrad::bake(cornell(), o);
  REQUIRE(r.solve.status == hrad::SolveStatus::converged);
  // The same as the solver of QuadraticTraits by hand; its links are 36 bytes.
  const hrad::EmbreeVisibility vis(cornell_cut().faces());
  hrad::HierarchicalOptions ho;
  ho.quadratic_irradiance = true;
  const auto solver = solve_by_hand<hrad::QuadraticTraits>(vis, r, ho);
  CHECK(r.statistics.bytes_per_link == 36);
  REQUIRE(solver->forest().has_curvatures());
  const nlohmann::json j = read_json(dir / "stats.json");
  CHECK(j["options"]["quadratic_irradiance"] == "on");
  CHECK(j["bytes_per_link"] == 36);
  // The picture is the default's within the two bases' difference: the mean over it within 2 %.
  hrad::BakeOptions d = quick();
  d.images = {dir / "default.exr"};
  const hrad::BakeResult rd = hrad::bake(cornell(), d);
  CHECK(rd.statistics.bytes_per_link == 28);
  double sum = 0.0, sum_d = 0.0;
  for (int y = 0; y < r.image.height(); ++y)
    for (int x = 0; x < r.image.width(); ++x) {
      sum += hrad::luminance(glm::dvec3(r.image.at(x, y)));
      sum_d += hrad::luminance(glm::dvec3(rd.image.at(x, y)));
    }
  CAPTURE(sum / sum_d);
  CHECK(std::abs(sum / sum_d - 1.0) < 0.02);
}

TEST_CASE("bake: discontinuity meshing off, contacts or all, and the segments drawn over it",
          "[pipeline][bake]") {
  const fs::path dir = fresh_dir("bake_discontinuities");
  hrad::BakeOptions o = quick();
  o.images = {dir / "view.exr"};
  // Off: the scene as it is, its 17 faces each a root, nothing in the statistics.
  o.discontinuity_meshing = hrad::DiscontinuityMeshing::off;
  const hrad::BakeResult off = hrad::bake(cornell(), o);
  CHECK_FALSE(off.statistics.discontinuities.on);
  CHECK(off.statistics.roots == cornell().faces().size());
  // Contacts (the default): the floor cut along the blocks' feet, and nothing else.
  o.discontinuity_meshing = hrad::DiscontinuityMeshing::contacts;
  const hrad::BakeResult contacts = hrad::bake(cornell(), o);
  const auto& dc = contacts.statistics.discontinuities;
  CHECK(dc.on);
  CHECK(dc.faces_cut == 1);
  CHECK(dc.pieces >= 9);  // the floor, around two footprints of four sides each
  CHECK(contacts.statistics.roots == cornell().faces().size() - 1 + dc.pieces);
  // All: the lamp's shadow boundaries too, on more faces.
  o.discontinuity_meshing = hrad::DiscontinuityMeshing::all;
  const hrad::BakeResult all = hrad::bake(cornell(), o);
  const auto& da = all.statistics.discontinuities;
  CHECK(da.segments > dc.segments);
  CHECK(da.faces_cut > dc.faces_cut);
  CHECK(da.used + da.light + da.limited <= da.segments);
  // Drawn over the picture: the segments cut along in pure red at the white point, the
  // elements' edges in grey; every other pixel as it was.
  o.discontinuity_meshing = hrad::DiscontinuityMeshing::contacts;
  o.render_discontinuities = true;
  const hrad::BakeResult drawn = hrad::bake(cornell(), o);
  REQUIRE(drawn.image.width() == contacts.image.width());
  std::size_t red = 0, grey = 0, other = 0;
  for (int y = 0; y < drawn.image.height(); ++y)
    for (int x = 0; x < drawn.image.width(); ++x) {
      const glm::vec3 a = contacts.image.at(x, y), b = drawn.image.at(x, y);
      if (a == b) continue;
      if (b.x > 0.0f && b.y == 0.0f && b.z == 0.0f)
        ++red;
      else if (b.x == b.y && b.y == b.z)
        ++grey;
      else
        ++other;
    }
  CAPTURE(red, grey, other);
  CHECK(red > 0);
  CHECK(grey > red);
  CHECK(other == 0);
  std::size_t red_before = 0;
  for (const glm::vec3& p : contacts.image.pixels())
    red_before += p.x > 0.0f && p.y == 0.0f && p.z == 0.0f;
  CHECK(red_before == 0);
}

TEST_CASE("bake: classic and progressive, and lightmaps from a glTF scene", "[pipeline][bake]") {
  SECTION("classic gathering: its statistics and balance") {
    hrad::BakeOptions o = quick();
    o.method = hrad::Method::classic;
    o.classic.elements = 300;
    o.classic.hemicube.resolution = 64;
    const hrad::BakeResult r = hrad::bake(cornell(), o);
    CHECK(r.solve.status == hrad::SolveStatus::converged);
    CHECK(r.statistics.method == "classic");
    CHECK(r.statistics.links == r.statistics.elements * r.statistics.elements);
    CAPTURE(r.statistics.energy.balance_error, r.statistics.energy.balance_standard_error);
    // Hemicube factors of 300 elements: a few per cent of the power is lost to aliasing.
    CHECK(r.statistics.energy.balance_error < 5e-2);
    CHECK(r.written.empty());
  }
  SECTION("progressive shooting") {
    hrad::BakeOptions o = quick();
    o.method = hrad::Method::progressive;
    o.progressive.elements = 100;
    o.progressive.hemicube.resolution = 32;
    o.progressive.tolerance = 1e-3;
    o.escape.rays = 0;  // not counted
    const hrad::BakeResult r = hrad::bake(cornell(), o);
    CHECK(r.solve.status == hrad::SolveStatus::converged);
    CHECK(r.statistics.method == "progressive");
    CHECK(std::isnan(r.statistics.energy.balance_error));
    CHECK(r.statistics.energy.escape_rays == 0);
  }
  SECTION("lightmaps of the wall-on-floor scene") {
    const fs::path dir = fresh_dir("bake_lightmaps");
    const hrad::Scene scene =
        hrad::load_gltf(fs::path(HRAD_TEST_DATA_DIR) / "gltf" / "wall_on_floor.gltf");
    hrad::BakeOptions o = quick();
    o.lightmaps = dir / "maps";
    o.lightmap_options.texel_size = 0.05;
    const hrad::BakeResult r = hrad::bake(scene, o);
    REQUIRE(r.lightmaps);
    CHECK(r.lightmaps->maps.size() == 2);
    for (const hrad::LightmapFile& m : r.lightmaps->maps) CHECK(fs::exists(dir / "maps" / m.file));
    CHECK(fs::exists(dir / "maps" / "lightmaps.json"));
  }
}

TEST_CASE("bake: bad options are refused before any work, naming what is wrong",
          "[pipeline][bake][errors]") {
  const fs::path dir = fresh_dir("bake_refusals");
  const fs::path input = dir / "scene.gltf";
  { std::ofstream(input) << "{}"; }
  struct Case {
    std::string name;
    hrad::BakeOptions options;
    std::string expect;
  };
  std::vector<Case> cases;
  auto add = [&](std::string name, auto set, std::string expect) {
    hrad::BakeOptions o = quick();
    set(o);
    cases.push_back({std::move(name), std::move(o), std::move(expect)});
  };
  add("an image that is neither EXR nor PNG", [&](auto& o) { o.images = {dir / "x.jpg"}; },
      "x.jpg: images are .exr or .png files");
  add("an image in a missing directory", [&](auto& o) { o.images = {dir / "no" / "x.png"}; },
      "cannot write the image: directory");
  add("one file twice", [&](auto& o) { o.images = {dir / "a.png"}; o.statistics = dir / "./a.png"; },
      "given twice as an output (image and statistics)");
  add("an output onto an input",
      [&](auto& o) { o.gltf = input; o.read_only = {input}; },
      "the glTF export would overwrite");
  add("a glTF export of another kind", [&](auto& o) { o.gltf = dir / "x.obj"; },
      "the glTF export writes .gltf or .glb");
  add("lightmaps onto a file", [&](auto& o) { o.lightmaps = input; },
      "it needs a directory, and this is a file");
  add("a camera the scene lacks", [&](auto& o) { o.images = {dir / "x.png"}; o.camera = 3; },
      "cornell: camera 3, but the scene has 1 cameras");
  add("a negative eps", [&](auto& o) { o.eps = -1.0; }, "eps must be a positive number");
  add("a NaN tolerance", [&](auto& o) { o.hierarchical.tolerance = std::nan(""); },
      "the tolerance must be a positive number");
  add("an image too wide", [&](auto& o) { o.images = {dir / "x.png"}; o.render.width = 20000; },
      "at most 16384 pixels");
  add("one escape replica", [&](auto& o) { o.escape.replicas = 1; }, "at least 2 replicas");
  add("a quadratic field without the linear one", [&](auto& o) {
        o.hierarchical.linear_irradiance = false;
        o.hierarchical.quadratic_irradiance = true;
      }, "quadratic_irradiance needs linear_irradiance");
  for (const Case& c : cases) {
    CAPTURE(c.name);
    bool called = false;
    hrad::BakeOptions o = c.options;
    o.progress = [&](const hrad::SolveProgress&) { return called = true; };
    try {
      hrad::bake(cornell(), o);
      FAIL_CHECK("accepted");
    } catch (const hrad::Error& e) {
      CAPTURE(e.what());
      CHECK(std::string(e.what()).find(c.expect) != std::string::npos);
    }
    CHECK_FALSE(called);  // refused before the solve began
  }
  // Nothing was written, and the input is as it was.
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) entries += e.path() != input;
  CHECK(entries == 0);
  CHECK(fs::file_size(input) == 2);
}

TEST_CASE("bake: a cancelled solve writes nothing", "[pipeline][bake]") {
  const fs::path dir = fresh_dir("bake_cancelled");
  hrad::BakeOptions o = quick();
  o.images = {dir / "x.png"};
  o.statistics = dir / "s.json";
  std::vector<std::string> phases;
  o.progress = [&](const hrad::SolveProgress& p) {
    phases.emplace_back(p.phase);
    // discontinuities, link, refine (each pass), then cancel at an iteration
    return phases.back() != "solve";
  };
  const hrad::BakeResult r = hrad::bake(cornell(), o);
  CHECK(r.solve.status == hrad::SolveStatus::cancelled);
  CHECK(r.statistics.status == "cancelled");
  REQUIRE(phases.size() >= 4);
  CHECK(phases[0] == "discontinuities");
  CHECK(phases[1] == "link");
  CHECK(std::count(phases.begin(), phases.end(), "refine") == std::ptrdiff_t(phases.size() - 3));
  CHECK(phases.back() == "solve");
  CHECK(r.written.empty());
  CHECK(fs::is_empty(dir));
  // Cancelled after the discontinuity mesh: nothing solved, nothing written.
  phases.clear();
  o.progress = [&](const hrad::SolveProgress& p) {
    phases.emplace_back(p.phase);
    return false;
  };
  const hrad::BakeResult first = hrad::bake(cornell(), o);
  CHECK(first.solve.status == hrad::SolveStatus::cancelled);
  CHECK(phases == std::vector<std::string>{"discontinuities"});
  CHECK(fs::is_empty(dir));

  // Cancelled at an output: what was written stays whole, the rest is not written.
  phases.clear();
  o.progress = [&](const hrad::SolveProgress& p) {
    phases.emplace_back(p.phase);
    return phases.back() != "render";
  };
  o.gltf = dir / "x.glb";
  const hrad::BakeResult c = hrad::bake(cornell(), o);
  CHECK(c.solve.status == hrad::SolveStatus::cancelled);
  CHECK(c.written == std::vector<fs::path>{dir / "x.png"});
  CHECK(fs::exists(dir / "x.png"));
  CHECK_FALSE(fs::exists(dir / "x.glb"));
  CHECK_FALSE(fs::exists(dir / "s.json"));
  // After the solve: the escape count, the enclosure test (its share done rising to 1), the
  // reconstruction, then the outputs.
  auto at = [&](const char* name) {
    return std::find(phases.begin(), phases.end(), std::string(name)) - phases.begin();
  };
  auto last = [&](const char* name) {
    return phases.rend() - std::find(phases.rbegin(), phases.rend(), std::string(name)) - 1;
  };
  std::string order;
  for (const std::string& ph : phases) order += ph + " ";
  INFO("phases reported: " << order);
  CHECK(at("escape") < at("enclosure"));
  CHECK(last("enclosure") < at("reconstruction"));
  // The reconstruction's shares: its corners' index, its fits, its first T-vertex walk's end,
  // and each of the two mean sweeps and the walk after it.
  CHECK(last("reconstruction") - at("reconstruction") == 6);
  CHECK(last("reconstruction") + 1 == at("render"));
  CHECK(at("render") + 1 == std::ptrdiff_t(phases.size()));

  // Cancelled in the enclosure test: nothing more is written.
  const fs::path again = fresh_dir("bake_cancelled_enclosure");
  o.images = {again / "x.png"};
  o.gltf = again / "x.glb";
  o.statistics = again / "s.json";
  std::vector<double> shares;
  o.progress = [&](const hrad::SolveProgress& p) {
    if (std::string(p.phase) != "enclosure") return true;
    shares.push_back(p.done);
    return false;
  };
  const hrad::BakeResult e = hrad::bake(cornell(), o);
  CHECK(e.solve.status == hrad::SolveStatus::cancelled);
  CHECK(shares == std::vector<double>{1.0});  // the Cornell box's leaves are one slice
  CHECK(e.written.empty());
  CHECK(fs::is_empty(again));

  // Cancelled in the reconstruction, at its first mean sweep: nothing is written either.
  shares.clear();
  o.progress = [&](const hrad::SolveProgress& p) {
    if (std::string(p.phase) != "reconstruction") return true;
    shares.push_back(p.done);
    return shares.size() < 4;  // the index, the one slice of fits, the first walk, the sweep
  };
  const hrad::BakeResult rec = hrad::bake(cornell(), o);
  CHECK(rec.solve.status == hrad::SolveStatus::cancelled);
  REQUIRE(shares.size() == 4);
  CHECK(std::is_sorted(shares.begin(), shares.end()));
  CHECK(shares.front() > 0.0);
  CHECK(shares.back() < 1.0);
  CHECK(rec.written.empty());
  CHECK(fs::is_empty(again));

  // Cancelled in the export, once its bytes are made: the picture stays, the export is not
  // written.
  o.images = {again / "x.png"};
  o.gltf = again / "x.glb";
  shares.clear();
  o.progress = [&](const hrad::SolveProgress& p) {
    if (std::string(p.phase) != "export") return true;
    shares.push_back(p.done);
    return false;
  };
  const hrad::BakeResult exp = hrad::bake(cornell(), o);
  CHECK(exp.solve.status == hrad::SolveStatus::cancelled);
  CHECK(shares == std::vector<double>{0.9});
  CHECK(exp.written == std::vector<fs::path>{again / "x.png"});
  CHECK_FALSE(fs::exists(again / "x.glb"));
  CHECK_FALSE(fs::exists(again / "s.json"));
}
