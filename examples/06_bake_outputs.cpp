// 06_bake_outputs: what a lightmapper does with a solution. Solves a glTF scene (by default the
// wall-on-floor scene of the tests: a box standing on a floor under a lamp, with lightmap
// coordinates) and writes all three outputs through the API:
//   OUT/picture.png, OUT/picture.exr   the scene camera's view, smooth reconstruction
//   OUT/baked.glb                      the leaves with their radiosity per vertex (COLOR_0)
//   OUT/lightmaps/                     a float EXR of radiosity per mesh with TEXCOORD_1, and
//                                      lightmaps.json (OUT/lightmap_*.png: previews of them)
// Usage: 06_bake_outputs [SCENE.gltf] [OUT]     (OUT defaults to ./baked)
#include <cstdio>
#include <exception>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include <hrad/hrad.hpp>

int main(int argc, char** argv) {
  try {
    const std::filesystem::path scene_path = argc > 1 ? argv[1] : HRAD_EXAMPLE_SCENE;
    const std::filesystem::path out = argc > 2 ? argv[2] : "baked";
    std::filesystem::create_directories(out);
    const hrad::Scene scene = hrad::load_gltf(scene_path);
    const hrad::EmbreeVisibility visibility(scene.faces());

    hrad::BFOracle oracle;
    oracle.eps = 2e-6;  // finer than the default: the penumbra beside the box is what we bake
    hrad::HierarchicalSolver<hrad::DefaultTraits, hrad::BFOracle, hrad::PointPolygonEstimator,
                             hrad::EmbreeVisibility, hrad::TbbExecutor>
        solver(scene.faces(), scene.materials(), visibility, oracle);
    const hrad::SolveResult result = solver.solve();
    const auto& forest = solver.forest();
    std::printf("%s: %s after %d iterations, %zu leaves, %zu links\n", scene.name().c_str(),
                hrad::to_string(result.status), result.iterations, solver.counts().leaves,
                solver.counts().links);

    // Smooth reconstruction that knows which leaves lie under the box (no light or shadow leaks).
    const hrad::Enclosure enclosure(visibility, scene.faces(), scene.materials());
    const std::vector<hrad::LeafEnclosure> enclosed =
        enclosure.leaf_enclosure(forest, hrad::TbbExecutor());
    const hrad::VertexRadiosity<> smooth(forest, scene.faces(), {}, enclosed);

    // 1. A picture from the scene's camera (radiance B/π).
    if (!scene.cameras().empty()) {
      auto radiance = [&](std::uint32_t face, glm::vec3 p, bool front) {
        const bool two = scene.material_of(scene.faces()[face]).double_sided;
        if (!front && !two) return glm::vec3(0.0f);
        return smooth.at(forest.root_of_face(face, !front), p) / std::numbers::pi_v<float>;
      };
      const hrad::Image image = hrad::render(visibility, scene.faces(), scene.cameras()[0], radiance);
      hrad::write_png(image, out / "picture.png");
      hrad::write_exr(image, out / "picture.exr");
      std::printf("wrote %s and picture.exr (%d x %d)\n", (out / "picture.png").c_str(),
                  image.width(), image.height());
    }

    // 2. The solved scene as glTF, radiosity per vertex.
    const hrad::GltfExportReport g = hrad::export_gltf(
        scene, forest, [&](std::uint32_t leaf, std::uint32_t k) { return smooth.corner(leaf, k); },
        out / "baked.glb");
    std::printf("wrote %s: %zu triangles, %zu vertices (exposure %.3g)\n",
                (out / "baked.glb").c_str(), g.triangles, g.vertices, double(g.exposure));

    // 3. Lightmaps: one texel per 1 cm, 4 × 4 samples per texel, 4 texels of padding.
    hrad::LightmapsOptions lo;
    lo.texel_size = 0.01;
    const auto sample = hrad::enclosure_aware_sampler(
        enclosure, forest, enclosed,
        [&](std::uint32_t leaf, const glm::vec3& p) { return smooth.value(leaf, p); });
    const hrad::LightmapsReport maps = hrad::write_lightmaps(scene, out / "lightmaps", sample, lo);
    for (const hrad::LightmapFile& m : maps.maps) {
      std::printf("wrote %s: %d x %d, %zu texels covered, %zu padded\n",
                  (out / "lightmaps" / m.file).c_str(), m.width, m.height, m.covered, m.padded);
      // A tone-mapped preview beside it, to look at.
      const std::filesystem::path png =
          out / std::filesystem::path(m.file).replace_extension(".png");
      hrad::write_png(hrad::read_exr(out / "lightmaps" / m.file), png);
    }
    std::printf("%zu lightmaps listed in %s\n", maps.maps.size(),
                (out / "lightmaps" / "lightmaps.json").c_str());
    return result.status == hrad::SolveStatus::converged ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "06_bake_outputs: error: %s\n", e.what());
    return 1;
  }
}
