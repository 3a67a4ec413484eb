// 06_bake_outputs: what a lightmapper does with hrad, in one call. Solves a glTF scene (by default
// the wall-on-floor scene of the tests: a box standing on a floor under a lamp, with lightmap
// coordinates) and writes every output through hrad::bake:
//   OUT/picture.png, OUT/picture.exr   the scene camera's view, smooth reconstruction
//   OUT/baked.glb                      the leaves with their radiosity per vertex (COLOR_0)
//   OUT/lightmaps/                     a float EXR of radiosity per mesh with TEXCOORD_1, and
//                                      lightmaps.json
//   OUT/statistics.json                counts, times, memory and the energy balance
// Usage: 06_bake_outputs [SCENE.gltf] [OUT]     (OUT defaults to ./baked)
#include <cstdio>
#include <exception>
#include <filesystem>

#include <hrad/hrad.hpp>

int main(int argc, char** argv) {
  try {
    const std::filesystem::path out = argc > 2 ? argv[2] : "baked";
    std::filesystem::create_directories(out);
    hrad::BakeOptions o;
    o.eps = 2e-6;  // finer than the default: the penumbra beside the box is what we bake
    o.images = {out / "picture.png", out / "picture.exr"};
    o.gltf = out / "baked.glb";
    o.lightmaps = out / "lightmaps";
    o.lightmap_options.texel_size = 0.01;  // 1 cm texels
    o.statistics = out / "statistics.json";
    const hrad::BakeResult r = hrad::bake(hrad::load_gltf(argc > 1 ? argv[1] : HRAD_EXAMPLE_SCENE), o);

    const hrad::Statistics& st = r.statistics;
    std::printf("%s: %s, %zu leaves, %zu links, balance error %.2g (+- %.1g)\n", st.scene.c_str(),
                st.status.c_str(), st.leaves, st.links, st.energy.balance_error,
                st.energy.balance_standard_error);
    std::printf("wrote %s: %zu triangles\n", o.gltf.c_str(), r.gltf->triangles);
    std::printf("%zu lightmaps listed in %s\n", r.lightmaps->maps.size(),
                (o.lightmaps / "lightmaps.json").c_str());
    return r.solve.status == hrad::SolveStatus::converged ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "06_bake_outputs: error: %s\n", e.what());
    return 1;
  }
}
