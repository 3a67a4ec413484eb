// Tests of hrad/pipeline/animate.hpp: frame paths, the frames of a moving block (each one the
// solver's own update, written, in the statistics), cancelling, and the options refused.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "hrad/hrad.hpp"

namespace fs = std::filesystem;

namespace {

fs::path animate_dir(const std::string& name) {
  const fs::path d = fs::path(HRAD_TEST_OUTPUT_DIR) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

hrad::AnimateOptions sliding(const fs::path& dir) {
  hrad::AnimateOptions a;
  a.node = "short_block";
  a.translate = glm::vec3(-0.01f, 0.0f, 0.0f);
  a.frames = 3;
  a.bake.eps = 1e-4;
  a.bake.discontinuity_meshing = hrad::DiscontinuityMeshing::off;
  a.bake.render.width = 32;
  a.bake.render.spp = 1;
  a.bake.escape.rays = 0;
  a.render = (dir / "f_%04d.png").string();
  a.bake.statistics = dir / "frames.json";
  return a;
}

}  // namespace

TEST_CASE("frame_path: the frame number in the pattern", "[pipeline][animate]") {
  CHECK(hrad::frame_path("out_%04d.png", 7) == fs::path("out_0007.png"));
  CHECK(hrad::frame_path("d/%d.exr", 12) == fs::path("d/12.exr"));
  CHECK(hrad::frame_path("%3d.png", 5) == fs::path("  5.png"));
  CHECK(hrad::frame_path("f%02d.png", 123) == fs::path("f123.png"));
  for (const char* bad : {"out.png", "out_%s.png", "out_%04x.png", "%d_%d.png", "out_%.png"}) {
    INFO(bad);
    CHECK_THROWS_WITH(hrad::frame_path(bad, 1), Catch::Contains("needs one %04d"));
  }
}

TEST_CASE("animate: the frames of a sliding block, each the solver's own update",
          "[pipeline][animate]") {
  const fs::path dir = animate_dir("animate_frames");
  const hrad::Scene box = hrad::cornell_box();
  const hrad::AnimateResult r = hrad::animate(box, sliding(dir));
  REQUIRE(r.solve.status == hrad::SolveStatus::converged);
  REQUIRE(r.statistics.frames.size() == 3);
  for (int k = 0; k < 3; ++k) CHECK(fs::exists(hrad::frame_path((dir / "f_%04d.png").string(), k)));
  CHECK(r.statistics.frames[0].links_reevaluated == 0);
  CHECK(r.statistics.frames[1].links_reevaluated > 0);
  CHECK(r.statistics.frames[1].links_made > 0);

  // The last frame's solution is the one the solver gives when moved by hand the same way.
  hrad::VisibilityOptions vo;
  vo.movable_surfaces = true;
  hrad::EmbreeVisibility movable(box.faces(), vo);
  hrad::BFOracle oracle;
  oracle.eps = 1e-4;
  hrad::HierarchicalOptions ho;
  ho.dynamic = true;
  hrad::EmbreeHierarchicalSolver<> solver(box.faces(), box.materials(), movable, oracle, ho);
  solver.solve();
  const std::uint32_t s = box.surface_named("short_block");
  for (int k = 1; k < 3; ++k) {
    solver.set_transform(s, glm::translate(glm::mat4(1.0f), glm::vec3(-0.01f * float(k), 0, 0)));
    solver.solve();
  }
  CHECK(solver.counts().links == r.statistics.frames[2].links);
  CHECK(solver.counts().leaves == r.statistics.frames[2].leaves);

  const nlohmann::json j = nlohmann::json::parse(std::ifstream(dir / "frames.json"));
  REQUIRE(j["frames"].size() == 3);
  CHECK(j["frames"][2]["frame"] == 2);
  CHECK(j["frames"][2]["links"] == r.statistics.frames[2].links);
  CHECK(j["options"]["animate.node"] == "short_block");
  CHECK(j["status"] == "converged");
}

TEST_CASE("animate: on_frame stops it and bad options are refused before any work",
          "[pipeline][animate][errors]") {
  const fs::path dir = animate_dir("animate_stop");
  const hrad::Scene box = hrad::cornell_box();
  hrad::AnimateOptions a = sliding(dir);
  int seen = 0;
  a.on_frame = [&](const hrad::Statistics::Frame& f) {
    ++seen;
    return f.frame < 1;
  };
  const hrad::AnimateResult r = hrad::animate(box, a);
  CHECK(r.solve.status == hrad::SolveStatus::cancelled);
  CHECK(seen == 2);
  CHECK_FALSE(fs::exists(dir / "frames.json"));  // a cancelled run writes no statistics
  CHECK_FALSE(fs::exists(dir / "f_0002.png"));

  hrad::AnimateOptions bad = sliding(dir);
  bad.node = "lamp";
  CHECK_THROWS_WITH(hrad::animate(box, bad), Catch::Contains("no node or surface is named"));
  bad = sliding(dir);
  bad.bake.method = hrad::Method::classic;
  CHECK_THROWS_WITH(hrad::animate(box, bad), Catch::Contains("only the hierarchical method"));
  bad = sliding(dir);
  bad.frames = 0;
  CHECK_THROWS_WITH(hrad::animate(box, bad), Catch::Contains("--frames must be at least 1"));
  bad = sliding(dir);
  bad.render = (dir / "f.png").string();
  CHECK_THROWS_WITH(hrad::animate(box, bad), Catch::Contains("needs one %04d"));
  bad = sliding(dir);
  bad.render = (dir / "f_%04d.bmp").string();
  CHECK_THROWS_WITH(hrad::animate(box, bad), Catch::Contains("frames are .png or .exr"));
  bad = sliding(dir);
  bad.render = (dir / "no_such_dir" / "f_%04d.png").string();
  CHECK_THROWS(hrad::animate(box, bad));
}
