// 02_scene_from_arrays: what a lightmapper does instead of loading a file. It hands hrad its own
// vertex and index arrays (a room of quads with a lamp, and a pentagonal table top that hrad
// splits into triangles), one material per face, and gets a validated Scene back; the report says
// what became of each polygon.
#include <cstdio>
#include <exception>
#include <vector>

#include <hrad/openmesh.hpp>

int main() {
  try {
    hrad::SceneBuilder builder("02_scene_from_arrays");
    const std::uint32_t wall = builder.add_material({"wall", {0.7f, 0.7f, 0.7f}, {}, false});
    const std::uint32_t lamp =
        builder.add_material({"lamp", {0.8f, 0.8f, 0.8f}, {5.0f, 5.0f, 5.0f}, false});
    const std::uint32_t wood = builder.add_material({"wood", {0.5f, 0.3f, 0.1f}, {}, true});

    // A 4 × 3 × 2.5 m room: the 8 corners, and 6 quads wound so their normals face inwards.
    const std::vector<glm::vec3> room = {{0, 0, 0}, {4, 0, 0}, {4, 0, 3},     {0, 0, 3},
                                         {0, 2.5f, 0}, {4, 2.5f, 0}, {4, 2.5f, 3}, {0, 2.5f, 3}};
    const std::vector<std::uint32_t> room_faces = {
        0, 3, 2, 1,  // floor (normal +y)
        4, 5, 6, 7,  // ceiling (-y)
        0, 1, 5, 4,  // wall z = 0 (+z)
        3, 7, 6, 2,  // wall z = 3 (-z)
        0, 4, 7, 3,  // wall x = 0 (+x)
        1, 2, 6, 5,  // wall x = 4 (-x)
    };
    const std::vector<std::uint32_t> quads(6, 4);
    const std::vector<std::uint32_t> room_materials = {wall, wall, wall, wall, wall, wall};
    builder.add_mesh({"room", room, room_faces, quads, room_materials, {}});

    // A 1 × 1 m lamp just below the ceiling, facing down, and a double-sided pentagonal table top.
    const std::vector<glm::vec3> lamp_v = {{1.5f, 2.49f, 1}, {2.5f, 2.49f, 1}, {2.5f, 2.49f, 2},
                                           {1.5f, 2.49f, 2}};
    const std::vector<std::uint32_t> lamp_f = {0, 1, 2, 3}, four = {4}, one_lamp = {lamp};
    builder.add_mesh({"lamp", lamp_v, lamp_f, four, one_lamp, {}});
    const std::vector<glm::vec3> top = {
        {1.6f, 0.75f, 1.2f}, {2.4f, 0.75f, 1.2f}, {2.6f, 0.75f, 1.7f}, {2.0f, 0.75f, 2.1f},
        {1.4f, 0.75f, 1.7f}};
    const std::vector<std::uint32_t> top_f = {0, 4, 3, 2, 1}, five = {5}, one_wood = {wood};
    builder.add_mesh({"table_top", top, top_f, five, one_wood, {}});

    const hrad::Scene scene = std::move(builder).build("room");
    const hrad::SceneReport& r = scene.report();
    std::printf("%zu polygons in, %zu faces out (%zu quads, %zu triangles), %zu split\n",
                r.input_polygons, scene.faces().size(), r.quads, r.triangles, r.triangulated);
    const glm::dvec3 power = scene.emitted_power();
    std::printf("emitted power %.4f W per channel from %zu emitting face(s)\n", power.x,
                r.emitting_faces);
    for (const std::string& w : r.warnings) std::printf("warning: %s\n", w.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
