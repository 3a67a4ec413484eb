// 01_scene_info: load a scene (a .gltf/.glb file, or the built-in `cornell`) and print what hrad
// made of it: surfaces, faces kept as quads or split into triangles, materials, emitted power,
// the floating origin of a scene far from its file's, cameras and any warnings. With --json OUT, the same as one JSON object, written atomically.
//
//   01_scene_info cornell
//   01_scene_info room.glb --json out/room_scene.json
#include <cstdio>
#include <exception>
#include <string>

#include <nlohmann/json.hpp>

#include <hrad/io.hpp>

namespace {

int usage(const char* argv0) {
  std::fprintf(stderr, "usage: %s SCENE [--json OUT.json]\n  SCENE: a .gltf/.glb file, or cornell\n",
               argv0);
  return 2;
}

nlohmann::json describe(const hrad::Scene& s) {
  using nlohmann::json;
  const hrad::SceneReport& r = s.report();
  const glm::dvec3 power = s.emitted_power();
  // What the hierarchical solver merges before it builds its roots (core/coplanar_merge.hpp).
  const hrad::FaceMerge merge = hrad::merge_coplanar_faces(s.faces());
  json j = {{"hrad_version", hrad::version_string},
            {"scene", s.name()},
            {"surfaces", s.surfaces().size()},
            {"input_faces", s.faces().size()},
            {"quads", r.quads},
            {"triangles", r.triangles},
            {"polygons_given", r.input_polygons},
            {"polygons_triangulated", r.triangulated},
            {"degenerate_dropped", r.degenerate_dropped},
            {"emitting_faces", r.emitting_faces},
            {"coplanar_merge",
             {{"faces_merged", merge.merged_faces},
              {"into_polygons", merge.merged_groups},
              {"roots_after", merge.groups.size()},
              {"regions_not_convex", merge.regions_not_convex}}},
            {"area_m2", s.area()},
            {"size_m", s.size()},
            {"origin", {s.origin().x, s.origin().y, s.origin().z}},
            {"emitted_power_w", {power.x, power.y, power.z}},
            {"warnings", r.warnings}};
  for (const hrad::Material& m : s.materials())
    j["materials"].push_back({{"name", m.name},
                              {"reflectance", {m.reflectance.x, m.reflectance.y, m.reflectance.z}},
                              {"emitted_radiance",
                               {m.emitted_radiance.x, m.emitted_radiance.y, m.emitted_radiance.z}},
                              {"double_sided", m.double_sided}});
  for (const hrad::Camera& c : s.cameras()) {
    const glm::dvec3 p = s.origin() + glm::dvec3(c.position);  // the file's coordinates
    j["cameras"].push_back({{"name", c.name},
                            {"position", {p.x, p.y, p.z}},
                            {"direction", {c.direction.x, c.direction.y, c.direction.z}},
                            {"yfov_deg", c.yfov * 180.0 / 3.14159265358979}});
  }
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scene_name, json_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json" && i + 1 < argc) {
      json_path = argv[++i];
    } else if (a == "-h" || a == "--help") {
      usage(argv[0]);
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "%s: unknown option '%s'\n", argv[0], a.c_str());
      return usage(argv[0]);
    } else if (scene_name.empty()) {
      scene_name = a;
    } else {
      return usage(argv[0]);
    }
  }
  if (scene_name.empty()) return usage(argv[0]);

  try {
    const hrad::Scene scene = hrad::load_scene(scene_name);
    const hrad::SceneReport& r = scene.report();
    for (const std::string& w : r.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    const glm::dvec3 p = scene.emitted_power();
    std::printf("scene '%s': %zu surfaces, %zu faces (%zu quads, %zu triangles)\n",
                scene.name().c_str(), scene.surfaces().size(), scene.faces().size(), r.quads,
                r.triangles);
    std::printf("  %zu polygons given, %zu split into triangles, %zu degenerate dropped\n",
                r.input_polygons, r.triangulated, r.degenerate_dropped);
    {
      const hrad::FaceMerge merge = hrad::merge_coplanar_faces(scene.faces());
      std::printf("  coplanar merging: %zu faces into %zu polygons, %zu roots for the hierarchical "
                  "solver (one side each)%s\n",
                  merge.merged_faces, merge.merged_groups, merge.groups.size(),
                  merge.regions_not_convex == 0
                      ? ""
                      : (", " + std::to_string(merge.regions_not_convex) +
                         " coplanar regions not convex (only triangle pairs merged)").c_str());
    }
    std::printf("  area %.6f m², size (bounding diagonal) %.6f m\n", scene.area(), scene.size());
    const glm::dvec3 o = scene.origin();
    if (o != glm::dvec3(0.0))  // the scene is far from the file's origin (Scene::origin)
      std::printf("  floating origin (%.17g, %.17g, %.17g): float coordinates are measured from it\n",
                  o.x, o.y, o.z);
    std::printf("  %zu materials, %zu emitting faces, emitted power (%.6g, %.6g, %.6g) W\n",
                scene.materials().size(), r.emitting_faces, p.x, p.y, p.z);
    for (const hrad::Surface& s : scene.surfaces())
      std::printf("  surface %-14s %4zu faces%s\n", s.name.c_str(), s.mesh.n_faces(),
                  s.has_uv1 ? ", lightmap UVs" : "");
    for (const hrad::Camera& c : scene.cameras()) {
      // In the file's coordinates; far out, with the digits the distance needs.
      const glm::dvec3 p = o + glm::dvec3(c.position);
      const int digits = o == glm::dvec3(0.0) ? 4 : 10;
      std::printf("  camera %s at (%.*g, %.*g, %.*g), vertical fov %.4f°\n", c.name.c_str(),
                  digits, p.x, digits, p.y, digits, p.z, c.yfov * 180.0 / 3.14159265358979);
    }
    if (!json_path.empty()) {
      const std::string text = describe(scene).dump(2) + "\n";
      hrad::write_output(json_path, [&](std::ostream& out) { out << text; });
      std::printf("wrote %s\n", json_path.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
