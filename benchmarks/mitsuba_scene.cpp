// bench_mitsuba_scene: writes a study scene (tests/support/scenes.hpp: cornell, furnished_room,
// open_yard) for benchmarks/mitsuba_reference.py, which renders it with Mitsuba 3, a path tracer
// written by others, and compares the picture with hrad::PathReference's (bench_tradeoff's
// reference cache): a second, independent reference. Per scene, into DIR:
//  - SCENE_mM.ply: the triangles of material M (hrad::triangulate, counter-clockwise about the
//    face's normal, so Mitsuba's front side is hrad's), in the scene's own coordinates;
//  - SCENE.json: the materials (reflectance, emitted radiance, double-sided), the first camera
//    (position, direction, up, yfov, aspect), the image size, and per pixel whether it compares:
//    its centre sees the front of a face that does not emit, and so do its eight neighbours' (a
//    pixel across an edge mixes two faces in Mitsuba's pixel filter, while the reference takes
//    the pixel centre alone).
//
//   bench_mitsuba_scene DIR WIDTH SCENE...
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <hrad/core.hpp>
#include <hrad/embree.hpp>
#include <hrad/openmesh.hpp>

#include "../tests/support/scenes.hpp"

namespace fs = std::filesystem;

namespace {

void write_scene(const fs::path& dir, const std::string& name, int width) {
  const hrad::Scene scene = bench::scene_by_name(name);
  const hrad::Camera& camera = scene.cameras()[0];
  const int height = std::max(1, int(std::lround(width / camera.aspect)));
  const hrad::TriangleSoup soup = hrad::triangulate(scene.faces());
  const auto materials = scene.materials();
  std::vector<std::string> meshes(materials.size());
  for (std::uint32_t m = 0; m < materials.size(); ++m) {
    std::vector<std::uint32_t> tris;
    for (std::uint32_t t = 0; t < soup.triangle_count(); ++t)
      if (scene.faces()[soup.face_of_triangle[t]].material == m) tris.push_back(t);
    if (tris.empty()) continue;
    meshes[m] = name + "_m" + std::to_string(m) + ".ply";
    std::ofstream ply(dir / meshes[m]);
    ply.precision(9);
    ply << "ply\nformat ascii 1.0\nelement vertex " << 3 * tris.size()
        << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << tris.size()
        << "\nproperty list uchar int vertex_indices\nend_header\n";
    for (std::uint32_t t : tris)
      for (int k = 0; k < 3; ++k) {
        const glm::vec3& p = soup.positions[soup.indices[3 * t + k]];
        ply << p.x << ' ' << p.y << ' ' << p.z << '\n';
      }
    for (std::size_t i = 0; i < tris.size(); ++i)
      ply << "3 " << 3 * i << ' ' << 3 * i + 1 << ' ' << 3 * i + 2 << '\n';
    if (!ply) throw hrad::Error((dir / meshes[m]).string() + ": cannot write");
  }
  // Which face each pixel centre sees, and from which side (the reference's pixel centres).
  const hrad::EmbreeVisibility vis(scene.faces());
  hrad::RenderOptions ro;
  ro.width = width;
  ro.height = height;
  ro.spp = 1;
  ro.jitter = false;
  const hrad::Image ids = hrad::render(
      vis, scene.faces(), camera,
      [](std::uint32_t face, glm::vec3, bool front) {
        return glm::vec3(float(face) + 1.0f, front ? 1.0f : 0.0f, 0.0f);
      },
      ro);
  auto id_at = [&](int x, int y) {
    x = std::clamp(x, 0, width - 1);
    y = std::clamp(y, 0, height - 1);
    return ids.pixels()[std::size_t(y) * width + x];
  };
  std::ofstream js(dir / (name + ".json"));
  js.precision(9);
  js << "{\n  \"scene\": \"" << name << "\",\n  \"width\": " << width << ",\n  \"height\": " << height
     << ",\n  \"camera\": {\"position\": [" << camera.position.x << ", " << camera.position.y
     << ", " << camera.position.z << "], \"direction\": [" << camera.direction.x << ", "
     << camera.direction.y << ", " << camera.direction.z << "], \"up\": [" << camera.up.x << ", "
     << camera.up.y << ", " << camera.up.z << "], \"yfov\": " << camera.yfov
     << ", \"aspect\": " << camera.aspect << "},\n  \"materials\": [\n";
  for (std::uint32_t m = 0; m < materials.size(); ++m) {
    const hrad::Material& mat = materials[m];
    js << "    {\"name\": \"" << mat.name << "\", \"mesh\": \"" << meshes[m] << "\", \"reflectance\": ["
       << mat.reflectance.x << ", " << mat.reflectance.y << ", " << mat.reflectance.z
       << "], \"emitted_radiance\": [" << mat.emitted_radiance.x << ", " << mat.emitted_radiance.y
       << ", " << mat.emitted_radiance.z << "], \"double_sided\": "
       << (mat.double_sided ? "true" : "false") << "}" << (m + 1 < materials.size() ? "," : "")
       << "\n";
  }
  js << "  ],\n  \"compare\": [";
  std::size_t compared = 0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const glm::vec3 c = id_at(x, y);
      bool ok = c.x > 0.0f && c.y > 0.0f &&
                !scene.material_of(scene.faces()[std::uint32_t(c.x) - 1]).emits();
      for (int dy = -1; dy <= 1 && ok; ++dy)
        for (int dx = -1; dx <= 1 && ok; ++dx) ok = id_at(x + dx, y + dy) == c;
      compared += ok;
      js << (x + y > 0 ? "," : "") << (ok ? 1 : 0);
    }
  js << "]\n}\n";
  if (!js) throw hrad::Error((dir / (name + ".json")).string() + ": cannot write");
  std::printf("%s: %zu faces, %d x %d pixels, %zu compared -> %s\n", name.c_str(),
              scene.faces().size(), width, height, compared, (dir / (name + ".json")).c_str());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s DIR WIDTH SCENE...\n", argv[0]);
    return 2;
  }
  try {
    const fs::path dir = argv[1];
    fs::create_directories(dir);
    const int width = std::atoi(argv[2]);
    if (width < 1 || width > 4096) throw hrad::Error(std::string("width ") + argv[2] + " is not in [1, 4096]");
    for (int i = 3; i < argc; ++i) write_scene(dir, argv[i], width);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_mitsuba_scene: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
