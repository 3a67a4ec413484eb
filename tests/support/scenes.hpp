// The scenes of the speed/accuracy studies, beside the built-in Cornell box: a furnished room
// (many facing surfaces and small gaps: a table on legs, a shelf and a sofa 1 cm from the walls)
// and an open yard (a ground with a few houses under a large overhead emitter: most light
// escapes). Metres; each has a camera. For the dynamic benchmark, scenes with something to
// move: the Cornell box with one more box, the room with a stool, two rooms with a door.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <hrad/openmesh.hpp>

namespace bench {

// A box [lo, hi] as six quads facing out (or in, for a room), optionally without its bottom.
inline void add_box(hrad::SceneBuilder& b, const std::string& name, glm::vec3 lo, glm::vec3 hi,
                    std::uint32_t material, bool inward = false, bool bottom = true) {
  const std::vector<glm::vec3> p = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, lo.y, hi.z},
                                    {lo.x, lo.y, hi.z}, {lo.x, hi.y, lo.z}, {hi.x, hi.y, lo.z},
                                    {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
  const int q[6][4] = {{4, 7, 6, 5}, {0, 1, 2, 3}, {0, 3, 7, 4},
                       {1, 5, 6, 2}, {0, 4, 5, 1}, {3, 2, 6, 7}};  // outward; [1] the bottom
  std::vector<std::uint32_t> idx;
  for (int f = 0; f < 6; ++f) {
    if (f == 1 && !bottom) continue;
    for (int k = 0; k < 4; ++k) idx.push_back(std::uint32_t(q[f][inward ? 3 - k : k]));
  }
  const std::vector<std::uint32_t> sizes(idx.size() / 4, 4), mat = {material};
  b.add_mesh({name, p, idx, sizes, mat, {}});
}

// A room [0, size] facing in: "walls" (the ceiling and the four sides, one mesh) and "floor"
// (a mesh of its own, of its own material).
inline void add_room(hrad::SceneBuilder& b, glm::vec3 size, std::uint32_t wall,
                     std::uint32_t floor) {
  const float x = size.x, y = size.y, z = size.z;
  const std::vector<glm::vec3> p = {{0, 0, 0}, {x, 0, 0}, {x, 0, z}, {0, 0, z},
                                    {0, y, 0}, {x, y, 0}, {x, y, z}, {0, y, z}};
  const std::vector<std::uint32_t> walls = {5, 6, 7, 4, 4, 0, 1, 5, 7, 6, 2, 3,
                                            4, 7, 3, 0, 5, 1, 2, 6};
  const std::vector<std::uint32_t> s5(5, 4), w = {wall};
  b.add_mesh({"walls", p, walls, s5, w, {}});
  const std::vector<std::uint32_t> fl = {0, 3, 2, 1}, s1 = {4}, fm = {floor};
  b.add_mesh({"floor", p, fl, s1, fm, {}});
}

inline hrad::Camera look_at(glm::vec3 eye, glm::vec3 at, float yfov, float aspect) {
  hrad::Camera c;
  c.name = "view";
  c.position = eye;
  c.direction = glm::normalize(at - eye);
  c.up = glm::normalize(glm::cross(glm::cross(c.direction, glm::vec3(0, 1, 0)), c.direction));
  c.yfov = yfov;
  c.aspect = aspect;
  return c;
}

inline hrad::Scene furnished_room(bool stool = false) {
  hrad::SceneBuilder b("furnished_room");
  const auto wall = b.add_material({"wall", glm::vec3(0.7f), glm::vec3(0.0f), false});
  const auto floor = b.add_material({"floor", {0.5f, 0.35f, 0.2f}, glm::vec3(0.0f), false});
  const auto wood = b.add_material({"wood", {0.6f, 0.4f, 0.25f}, glm::vec3(0.0f), false});
  const auto fabric = b.add_material({"fabric", {0.2f, 0.3f, 0.6f}, glm::vec3(0.0f), false});
  const auto lamp = b.add_material({"lamp", glm::vec3(0.8f), glm::vec3(15.0f), false});
  // The room 5 × 2.6 × 4 m facing in; its floor a separate mesh of its own material.
  add_room(b, {5.0f, 2.6f, 4.0f}, wall, floor);
  // A 0.6 m square lamp 1 cm below the ceiling, facing down.
  {
    const std::vector<glm::vec3> p = {{2.2f, 2.59f, 1.7f}, {2.8f, 2.59f, 1.7f}, {2.8f, 2.59f, 2.3f},
                                      {2.2f, 2.59f, 2.3f}};
    const std::vector<std::uint32_t> i = {0, 1, 2, 3}, s = {4}, m = {lamp};
    b.add_mesh({"lamp", p, i, s, m, {}});
  }
  // A table: a top on four legs.
  add_box(b, "table_top", {1.5f, 0.72f, 1.2f}, {3.0f, 0.76f, 2.2f}, wood);
  for (const auto& [x, z] : {std::pair{1.55f, 1.25f}, std::pair{2.9f, 1.25f},
                             std::pair{1.55f, 2.1f}, std::pair{2.9f, 2.1f}})
    add_box(b, "table_leg", {x, 0.0f, z}, {x + 0.05f, 0.72f, z + 0.05f}, wood, false, false);
  // A shelf and a sofa 1 cm from the walls, a cabinet in a corner.
  add_box(b, "shelf", {0.01f, 0.0f, 0.5f}, {0.4f, 1.8f, 2.5f}, wood, false, false);
  add_box(b, "sofa", {3.6f, 0.0f, 2.8f}, {4.99f, 0.45f, 3.99f}, fabric, false, false);
  add_box(b, "sofa_back", {4.7f, 0.45f, 2.8f}, {4.99f, 0.9f, 3.99f}, fabric, false, true);
  add_box(b, "cabinet", {4.2f, 0.0f, 0.01f}, {4.99f, 1.0f, 0.6f}, wood, false, false);
  // For the dynamic benchmark: a 45 cm stool on the open floor left of the table, to push.
  if (stool) add_box(b, "stool", {0.8f, 0.0f, 2.9f}, {1.25f, 0.45f, 3.35f}, wood, false, false);
  b.add_camera(look_at({2.5f, 1.6f, 3.95f}, {2.5f, 0.7f, 1.0f}, 1.1f, 4.0f / 3.0f));
  return std::move(b).build("furnished_room");
}

inline hrad::Scene open_yard() {
  hrad::SceneBuilder b("open_yard");
  const auto ground = b.add_material({"ground", {0.35f, 0.4f, 0.3f}, glm::vec3(0.0f), false});
  const auto plaster = b.add_material({"plaster", {0.75f, 0.7f, 0.6f}, glm::vec3(0.0f), false});
  const auto roof = b.add_material({"roof", {0.5f, 0.2f, 0.15f}, glm::vec3(0.0f), false});
  const auto sky = b.add_material({"sky", glm::vec3(0.0f), glm::vec3(3.0f), false});
  {
    const std::vector<glm::vec3> p = {{-10, 0, -10}, {10, 0, -10}, {10, 0, 10}, {-10, 0, 10}};
    const std::vector<std::uint32_t> i = {0, 3, 2, 1}, s = {4}, m = {ground};
    b.add_mesh({"ground", p, i, s, m, {}});
  }
  add_box(b, "house_a", {-4, 0, -3}, {-1, 2.5f, 0}, plaster, false, false);
  add_box(b, "roof_a", {-4.2f, 2.5f, -3.2f}, {-0.8f, 2.7f, 0.2f}, roof);
  add_box(b, "house_b", {1, 0, -1}, {3, 2, 3}, plaster, false, false);
  add_box(b, "shed", {-2, 0, 3}, {-1, 1, 4}, plaster, false, false);
  {
    // A 12 m square "sky" 12 m up, facing down.
    const std::vector<glm::vec3> p = {{-6, 12, -6}, {6, 12, -6}, {6, 12, 6}, {-6, 12, 6}};
    const std::vector<std::uint32_t> i = {0, 1, 2, 3}, s = {4}, m = {sky};
    b.add_mesh({"sky", p, i, s, m, {}});
  }
  b.add_camera(look_at({8.0f, 6.0f, 12.0f}, {0.0f, 0.5f, 0.0f}, 0.8f, 4.0f / 3.0f));
  return std::move(b).build("open_yard");
}

// The built-in Cornell box rebuilt with one more surface: a box [lo, hi] named `name` (white,
// without a bottom: it stands on the floor).
inline hrad::Scene cornell_with_box(const std::string& name, glm::vec3 lo, glm::vec3 hi) {
  const hrad::Scene box = hrad::cornell_box();
  hrad::SceneBuilder b("cornell");
  for (const hrad::Material& m : box.materials()) b.add_material(m);
  for (std::uint32_t s = 0; s < box.surfaces().size(); ++s) {
    std::vector<glm::vec3> p;
    std::vector<std::uint32_t> idx, sizes, mats;
    for (const hrad::InputFace& f : box.faces()) {
      if (f.surface != s) continue;
      for (const glm::vec3& v : f.vertices()) {
        idx.push_back(std::uint32_t(p.size()));
        p.push_back(v);
      }
      sizes.push_back(f.vertex_count);
      mats.push_back(f.material);
    }
    b.add_mesh({box.surfaces()[s].name, p, idx, sizes, mats, {}});
  }
  add_box(b, name, lo, hi, 0, false, false);
  for (const hrad::Camera& c : box.cameras()) b.add_camera(c);
  return std::move(b).build("cornell");
}

// Two rooms, 3 × 2.6 × 4 m each, joined by a doorway 0.9 m wide and 2.1 m high in the wall
// between them; a lamp in the ceiling of the first, the camera in the second, and a door
// (surface "door", 4 cm thick) hinged at the doorway's edge on the second room's side, closed.
inline hrad::Scene two_rooms() {
  hrad::SceneBuilder b("two_rooms");
  const auto wall = b.add_material({"wall", glm::vec3(0.7f), glm::vec3(0.0f), false});
  const auto floor = b.add_material({"floor", {0.5f, 0.35f, 0.2f}, glm::vec3(0.0f), false});
  const auto wood = b.add_material({"wood", {0.6f, 0.4f, 0.25f}, glm::vec3(0.0f), false});
  const auto lamp = b.add_material({"lamp", glm::vec3(0.8f), glm::vec3(15.0f), false});
  add_room(b, {6.0f, 2.6f, 4.0f}, wall, floor);
  // The wall between, 10 cm thick at x = 3, around the doorway (z 1.5 to 2.4, up to 2.1 m).
  add_box(b, "wall_left", {2.95f, 0.0f, 0.0f}, {3.05f, 2.6f, 1.5f}, wall, false, false);
  add_box(b, "wall_right", {2.95f, 0.0f, 2.4f}, {3.05f, 2.6f, 4.0f}, wall, false, false);
  add_box(b, "lintel", {2.95f, 2.1f, 1.5f}, {3.05f, 2.6f, 2.4f}, wall, false, false);
  add_box(b, "door", {3.06f, 0.01f, 1.5f}, {3.1f, 2.09f, 2.39f}, wood);
  {
    const std::vector<glm::vec3> p = {{1.2f, 2.59f, 1.7f}, {1.8f, 2.59f, 1.7f},
                                      {1.8f, 2.59f, 2.3f}, {1.2f, 2.59f, 2.3f}};
    const std::vector<std::uint32_t> i = {0, 1, 2, 3}, s = {4}, m = {lamp};
    b.add_mesh({"lamp", p, i, s, m, {}});
  }
  b.add_camera(look_at({5.8f, 1.6f, 3.8f}, {3.0f, 1.0f, 1.9f}, 1.1f, 4.0f / 3.0f));
  return std::move(b).build("two_rooms");
}

inline hrad::Scene scene_by_name(const std::string& name) {
  if (name == "cornell") return hrad::cornell_box();
  if (name == "furnished_room") return furnished_room();
  if (name == "open_yard") return open_yard();
  throw hrad::Error("unknown study scene '" + name + "'");
}

}  // namespace bench
