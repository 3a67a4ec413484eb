// 07_sliding_block: dynamic radiosity. The Cornell box's short block slides 1 cm a frame towards
// the green wall; frame 0 is a full solve, each later frame an incremental update of it
// (HierarchicalSolver::set_transform through hrad::animate), and every frame is written as a
// picture. At the end the last frame is solved again from scratch, to compare the times.
// Usage: 07_sliding_block [OUT] [FRAMES] [WIDTH]     (OUT defaults to ./sliding_block, 8 frames)
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>

#include <glm/gtc/matrix_transform.hpp>
#include <hrad/hrad.hpp>

int main(int argc, char** argv) {
  try {
    const std::filesystem::path out = argc > 1 ? argv[1] : "sliding_block";
    const int frames = argc > 2 ? std::atoi(argv[2]) : 8;
    std::filesystem::create_directories(out);
    const hrad::Scene box = hrad::cornell_box();

    hrad::AnimateOptions a;
    a.node = "short_block";
    a.translate = glm::vec3(-0.01f, 0.0f, 0.0f);  // 1 cm a frame towards the green wall
    a.frames = frames;
    a.render = (out / "frame_%04d.png").string();
    a.bake.render.width = argc > 3 ? std::atoi(argv[3]) : 256;
    a.bake.discontinuity_meshing = hrad::DiscontinuityMeshing::off;  // the contacts move
    a.bake.statistics = out / "frames.json";
    const hrad::AnimateResult r = hrad::animate(box, a);

    double later = 0.0;
    for (const hrad::Statistics::Frame& f : r.statistics.frames) {
      std::printf("frame %d: %.3f s, %zu links traced again, %zu made again, %zu links, %s\n",
                  f.frame, f.time_s, f.links_reevaluated, f.links_made, f.links, f.status.c_str());
      if (f.frame > 0) later += f.time_s;
    }
    // The last frame from scratch: the moved scene, a new solver.
    const glm::mat4 last =
        glm::translate(glm::mat4(1.0f), float(frames - 1) * a.translate);
    hrad::BakeOptions full;
    full.discontinuity_meshing = hrad::DiscontinuityMeshing::off;
    const hrad::BakeResult f =
        hrad::bake(box.with_transform(box.surface_named("short_block"), last), full);
    const double full_s = f.statistics.time_s.link + f.statistics.time_s.refine +
                          f.statistics.time_s.solve;
    if (frames > 1)
      std::printf("a frame's update: %.3f s on average; the last frame solved from scratch: "
                  "%.3f s (%.0f %%)\n",
                  later / (frames - 1), full_s, 100.0 * later / (frames - 1) / full_s);
    std::printf("wrote %d frames to %s\n", frames, out.c_str());
    return r.solve.status == hrad::SolveStatus::converged ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "07_sliding_block: error: %s\n", e.what());
    return 1;
  }
}
