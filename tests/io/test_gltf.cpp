// load_gltf: transforms, winding under mirrors, materials (factors, sRGB texture means, metallic,
// emissive strength), cameras, TEXCOORD_1, sparse accessors, .gltf and .glb alike, and an error
// that names the file and the problem for each kind of broken file.
//
// Every file is written here: a small writer (Doc) builds the JSON with nlohmann::json, one binary
// buffer (as a data URI, a .bin side file, or a GLB BIN chunk) and PNG images with stb_image_write.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <nlohmann/json.hpp>
#include <stb_image_write.h>

#include "hrad/io/gltf.hpp"

// Failed comparisons of positions and colours print their values.
namespace Catch {
template <>
struct StringMaker<glm::vec3> {
  static std::string convert(const glm::vec3& v) {
    std::ostringstream out;  // not string concatenation: GCC 12 -O3 warns falsely (-Wrestrict)
    out << '(' << v.x << ", " << v.y << ", " << v.z << ')';
    return out.str();
  }
};
}  // namespace Catch

using Catch::Contains;
using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr int kFloat = 5126, kUByte = 5121, kUShort = 5123, kUInt = 5125;

fs::path out_dir() {
  const fs::path d = fs::path(HRAD_TEST_OUTPUT_DIR) / "gltf";
  std::error_code ec;  // test programs may run at once: "already there" is fine
  fs::create_directories(d, ec);
  return d;
}

std::string base64(const std::vector<unsigned char>& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const std::uint32_t v = std::uint32_t(in[i]) << 16 | std::uint32_t(in[i + 1]) << 8 | in[i + 2];
    for (int s = 18; s >= 0; s -= 6) out += t[(v >> s) & 63];
  }
  const std::size_t rest = in.size() - i;
  if (rest > 0) {
    std::uint32_t v = std::uint32_t(in[i]) << 16;
    if (rest == 2) v |= std::uint32_t(in[i + 1]) << 8;
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += rest == 2 ? t[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::vector<unsigned char> png(int w, int h, int comp, const std::vector<unsigned char>& px) {
  std::vector<unsigned char> out;
  auto sink = [](void* ctx, void* data, int size) {
    auto* o = static_cast<std::vector<unsigned char>*>(ctx);
    const auto* d = static_cast<const unsigned char*>(data);
    o->insert(o->end(), d, d + size);
  };
  REQUIRE(stbi_write_png_to_func(sink, &out, w, h, comp, px.data(), w * comp) != 0);
  return out;
}

void write_bytes(const fs::path& p, const std::vector<unsigned char>& bytes) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  REQUIRE(f.good());
}

enum class Buffers { data_uri, side_file };

/// A glTF document under construction: the JSON and the bytes of its single buffer.
struct Doc {
  json j = {{"asset", {{"version", "2.0"}, {"generator", "hrad test_gltf"}}}};
  std::vector<unsigned char> bin;

  std::size_t append(const void* p, std::size_t n) {
    while (bin.size() % 4 != 0) bin.push_back(0);
    const std::size_t off = bin.size();
    const auto* b = static_cast<const unsigned char*>(p);
    bin.insert(bin.end(), b, b + n);
    return off;
  }
  int view(const void* p, std::size_t n, std::size_t stride = 0) {
    json v = {{"buffer", 0}, {"byteOffset", append(p, n)}, {"byteLength", n}};
    if (stride != 0) v["byteStride"] = stride;
    j["bufferViews"].push_back(v);
    return int(j["bufferViews"].size()) - 1;
  }
  int accessor(int view, int ctype, std::size_t count, const char* type, bool normalized = false) {
    json a = {{"componentType", ctype}, {"count", count}, {"type", type}};
    if (view >= 0) a["bufferView"] = view;
    if (normalized) a["normalized"] = true;
    j["accessors"].push_back(a);
    return int(j["accessors"].size()) - 1;
  }
  int vec3s(const std::vector<glm::vec3>& v) {
    const int a = accessor(view(v.data(), v.size() * 12), kFloat, v.size(), "VEC3");
    bool finite = true;
    for (const glm::vec3& p : v) finite = finite && std::isfinite(p.x + p.y + p.z);
    if (finite && !v.empty()) {  // POSITION's min and max, as the spec asks
      glm::vec3 lo = v[0], hi = v[0];
      for (const glm::vec3& p : v) lo = glm::min(lo, p), hi = glm::max(hi, p);
      j["accessors"][a]["min"] = {lo.x, lo.y, lo.z};
      j["accessors"][a]["max"] = {hi.x, hi.y, hi.z};
    }
    return a;
  }
  int vec2s(const std::vector<glm::vec2>& v) {
    return accessor(view(v.data(), v.size() * 8), kFloat, v.size(), "VEC2");
  }
  int u16s(const std::vector<std::uint16_t>& v, const char* type = "SCALAR", bool norm = false) {
    const std::size_t per = std::string(type) == "VEC2" ? 2 : 1;
    return accessor(view(v.data(), v.size() * 2), kUShort, v.size() / per, type, norm);
  }
  int u32s(const std::vector<std::uint32_t>& v) {
    return accessor(view(v.data(), v.size() * 4), kUInt, v.size(), "SCALAR");
  }
  int u8s(const std::vector<std::uint8_t>& v) {
    return accessor(view(v.data(), v.size()), kUByte, v.size(), "SCALAR");
  }
  /// A TRIANGLES primitive; `idx` empty means non-indexed.
  json triangles(const std::vector<glm::vec3>& pos, const std::vector<std::uint32_t>& idx,
                 int material = -1) {
    json p = {{"attributes", {{"POSITION", vec3s(pos)}}}};
    if (!idx.empty()) {
      std::vector<std::uint16_t> i16(idx.begin(), idx.end());
      p["indices"] = u16s(i16);
    }
    if (material >= 0) p["material"] = material;
    return p;
  }
  int mesh(const json& primitives, const std::string& name = "") {
    json m = {{"primitives", primitives}};
    if (!name.empty()) m["name"] = name;
    j["meshes"].push_back(m);
    return int(j["meshes"].size()) - 1;
  }
  int node(const json& n) {
    j["nodes"].push_back(n);
    return int(j["nodes"].size()) - 1;
  }
  int material(const json& m) {
    j["materials"].push_back(m);
    return int(j["materials"].size()) - 1;
  }
  int texture_of_image(const json& image) {
    j["images"].push_back(image);
    j["textures"].push_back({{"source", int(j["images"].size()) - 1}});
    return int(j["textures"].size()) - 1;
  }
  int png_data_uri_texture(const std::vector<unsigned char>& png_bytes, const std::string& name) {
    return texture_of_image(
        {{"name", name}, {"uri", "data:image/png;base64," + base64(png_bytes)}});
  }
  int png_view_texture(const std::vector<unsigned char>& png_bytes, const std::string& name) {
    return texture_of_image(
        {{"name", name}, {"bufferView", view(png_bytes.data(), png_bytes.size())},
         {"mimeType", "image/png"}});
  }
  void scene(const std::vector<int>& roots) {
    j["scenes"] = json::array({{{"nodes", roots}}});
    j["scene"] = 0;
  }

  fs::path save(const std::string& name, Buffers how = Buffers::data_uri) const {
    const fs::path p = out_dir() / (name + ".gltf");
    json d = j;
    if (!bin.empty()) {
      json b = {{"byteLength", bin.size()}};
      if (how == Buffers::data_uri) {
        b["uri"] = "data:application/octet-stream;base64," + base64(bin);
      } else {
        b["uri"] = name + ".bin";
        write_bytes(out_dir() / (name + ".bin"), bin);
      }
      d["buffers"] = json::array({b});
    }
    const std::string text = d.dump(1);
    write_bytes(p, std::vector<unsigned char>(text.begin(), text.end()));
    return p;
  }

  std::vector<unsigned char> glb_bytes() const {
    json d = j;
    if (!bin.empty()) d["buffers"] = json::array({{{"byteLength", bin.size()}}});
    std::string text = d.dump();
    while (text.size() % 4 != 0) text += ' ';
    std::vector<unsigned char> body = bin;
    while (body.size() % 4 != 0) body.push_back(0);
    const std::size_t total = 12 + 8 + text.size() + (body.empty() ? 0 : 8 + body.size());
    // Sized up front: growing it by inserts makes GCC 12 at -O3 warn falsely (-Wstringop-overflow).
    std::vector<unsigned char> out;
    out.reserve(total);
    auto u32 = [&](std::uint32_t v) {
      for (int i = 0; i < 4; ++i) out.push_back(static_cast<unsigned char>(v >> (8 * i)));
    };
    for (char c : {'g', 'l', 'T', 'F'}) out.push_back(static_cast<unsigned char>(c));
    u32(2);
    u32(std::uint32_t(total));
    u32(std::uint32_t(text.size()));
    u32(0x4E4F534A);  // "JSON"
    out.insert(out.end(), text.begin(), text.end());
    if (!body.empty()) {
      u32(std::uint32_t(body.size()));
      u32(0x004E4942);  // "BIN\0"
      out.insert(out.end(), body.begin(), body.end());
    }
    REQUIRE(out.size() == total);
    return out;
  }
  fs::path save_glb(const std::string& name) const {
    const fs::path p = out_dir() / (name + ".glb");
    write_bytes(p, glb_bytes());
    return p;
  }
};

const std::vector<glm::vec3> kQuad = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};  // about +z
const std::vector<std::uint32_t> kQuadIdx = {0, 1, 2, 0, 2, 3};

std::vector<glm::vec3> unindexed_quad() {
  std::vector<glm::vec3> v;
  for (std::uint32_t i : kQuadIdx) v.push_back(kQuad[i]);
  return v;
}

/// A one-quad file: mesh 0 under node 0 (with `node` merged in), in scene 0.
Doc quad_doc(const json& node = json::object(), bool indexed = true) {
  Doc d;
  const json prim = indexed ? d.triangles(kQuad, kQuadIdx) : d.triangles(unindexed_quad(), {});
  d.mesh(json::array({prim}), "quad");
  json n = node;
  n["mesh"] = 0;
  n["name"] = "holder";
  d.node(n);
  d.scene({0});
  return d;
}

// Independent of the loader's matrix: rotate v by the unit quaternion (x, y, z, w).
glm::dvec3 rotate(const glm::dvec4& q, const glm::dvec3& v) {
  const glm::dvec3 u(q.x, q.y, q.z);
  return v + 2.0 * q.w * glm::cross(u, v) + 2.0 * glm::cross(u, glm::cross(u, v));
}
glm::dvec3 trs(const glm::dvec3& t, const glm::dvec4& q, const glm::dvec3& s, const glm::dvec3& p) {
  return t + rotate(q, s * p);
}

std::vector<glm::vec3> all_vertices(const hrad::Scene& s) {
  std::vector<glm::vec3> v;
  for (const hrad::InputFace& f : s.faces())
    for (const glm::vec3& p : f.vertices()) v.push_back(p);
  return v;
}

/// Every loaded vertex is one of `want` and every one of `want` is loaded, within `tol`.
void check_same_points(const std::vector<glm::vec3>& got, const std::vector<glm::dvec3>& want,
                       double tol = 1e-5) {
  for (const glm::vec3& g : got) {
    double best = 1e30;
    for (const glm::dvec3& w : want) best = std::min(best, glm::distance(glm::dvec3(g), w));
    INFO("loaded vertex (" << g.x << ", " << g.y << ", " << g.z << ")");
    CHECK(best < tol);
  }
  for (const glm::dvec3& w : want) {
    double best = 1e30;
    for (const glm::vec3& g : got) best = std::min(best, glm::distance(glm::dvec3(g), w));
    INFO("expected vertex (" << w.x << ", " << w.y << ", " << w.z << ")");
    CHECK(best < tol);
  }
}

void check_normal(const hrad::Scene& s, const glm::dvec3& want) {
  for (const hrad::InputFace& f : s.faces()) {
    INFO("face normal (" << f.normal.x << ", " << f.normal.y << ", " << f.normal.z
                         << "), expected (" << want.x << ", " << want.y << ", " << want.z << ")");
    CHECK(glm::distance(glm::dvec3(f.normal), want) < 1e-5);
  }
}

const hrad::Material& material_named(const hrad::Scene& s, const std::string& name) {
  for (const hrad::Material& m : s.materials())
    if (m.name == name) return m;
  FAIL("no material named " << name);
  throw 0;  // not reached
}

/// Loading `p` throws an InputError whose source is `p` and whose message names the file and
/// contains every phrase.
void check_error(const fs::path& p, std::initializer_list<const char*> phrases) {
  try {
    (void)hrad::load_gltf(p);
  } catch (const hrad::InputError& e) {
    const std::string msg = e.what();
    INFO("message: " << msg);
    CHECK(e.source() == p.string());
    CHECK_THAT(msg, Contains(p.filename().string()));
    for (const char* ph : phrases) CHECK_THAT(msg, Contains(ph));
    return;
  }
  FAIL("loading " << p << " gave no error");
}

double srgb(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

const double kS = std::sqrt(0.5);  // sin 45° = cos 45°

}  // namespace

TEST_CASE("a stored file, written by hand: a floor and a lamp", "[gltf]") {
  // tests/data/gltf/floor_and_lamp.gltf does not come from the writer below, so the two cannot
  // share a misreading of the format. Two meshes share one index accessor; the lamp's positions
  // start at byteOffset 48 of the positions' bufferView.
  const fs::path p = fs::path(HRAD_TEST_DATA_DIR) / "gltf" / "floor_and_lamp.gltf";
  const hrad::Scene s = hrad::load_gltf(p);
  const std::vector<std::string>& warnings = s.report().warnings;
  CHECK(warnings.empty());
  CHECK(s.name() == "floor_and_lamp");
  REQUIRE(s.surfaces().size() == 2);
  CHECK(s.surfaces()[0].name == "Floor:floor");
  CHECK(s.surfaces()[1].name == "Lamp:lamp");
  REQUIRE(s.faces().size() == 4);
  CHECK(s.area() == Approx(4.25));
  for (const hrad::InputFace& f : s.faces()) {
    const bool lamp = f.surface == 1;
    CHECK(f.normal == glm::vec3(0, lamp ? -1 : 1, 0));
    for (const glm::vec3& v : f.vertices()) CHECK(v.y == (lamp ? 1.9f : 0.0f));
    CHECK(s.material_of(f).name == (lamp ? "lamp" : "white"));
  }
  CHECK(material_named(s, "white").reflectance == glm::vec3(0.8f));
  CHECK(material_named(s, "lamp").emitted_radiance == glm::vec3(5.0f, 4.5f, 4.0f));
  CHECK(s.emitted_power().x == Approx(std::numbers::pi * 5.0 * 0.25));
  REQUIRE(s.cameras().size() == 1);
  CHECK(s.cameras()[0].name == "eye");
  CHECK(s.cameras()[0].position == glm::vec3(0, 1, 4));
  CHECK(s.cameras()[0].direction == glm::vec3(0, 0, -1));
  CHECK(s.cameras()[0].aspect == 1.5f);
}

TEST_CASE("a quad under a TRS node: positions, area and normal are transformed", "[gltf]") {
  const glm::dvec3 t(1, 2, 3), sc(2, 2, 2);
  const glm::dvec4 q(kS, 0, 0, kS);  // 90° about +x: +z goes to -y
  std::vector<glm::dvec3> want;
  for (const glm::vec3& p : kQuad) want.push_back(trs(t, q, sc, glm::dvec3(p)));
  const json node = {
      {"translation", {1, 2, 3}}, {"rotation", {kS, 0, 0, kS}}, {"scale", {2, 2, 2}}};

  for (bool indexed : {true, false}) {
    DYNAMIC_SECTION((indexed ? "indexed" : "non-indexed")) {
      const fs::path p = quad_doc(node, indexed).save(indexed ? "trs_indexed" : "trs_flat");
      const hrad::Scene s = hrad::load_gltf(p);
      CHECK(s.name() == (indexed ? "trs_indexed" : "trs_flat"));
      REQUIRE(s.surfaces().size() == 1);
      CHECK(s.surfaces()[0].name == "holder:quad");
      REQUIRE(s.faces().size() == 2);
      check_same_points(all_vertices(s), want);
      CHECK(s.area() == Approx(4.0).epsilon(1e-6));  // scale² × 1
      check_normal(s, {0, -1, 0});
      REQUIRE(s.materials().size() == 1);  // the default material, once
      CHECK(s.materials()[0].reflectance == glm::vec3(1.0f));
      CHECK_FALSE(s.has_emitter());
    }
  }

  SECTION("the same transform as a matrix gives the same vertices") {
    // Column-major T·R·S: columns 2·x, 2·z, -2·y, then the translation.
    const json m = {{"matrix", {2, 0, 0, 0, 0, 0, 2, 0, 0, -2, 0, 0, 1, 2, 3, 1}}};
    const hrad::Scene s = hrad::load_gltf(quad_doc(m).save("matrix"));
    const hrad::Scene r = hrad::load_gltf(quad_doc(node).save("matrix_ref"));
    REQUIRE(s.faces().size() == r.faces().size());
    for (std::size_t f = 0; f < s.faces().size(); ++f)
      for (std::size_t k = 0; k < 3; ++k)
        CHECK(glm::distance(s.faces()[f].vertex[k], r.faces()[f].vertex[k]) < 1e-5f);
    check_same_points(all_vertices(s), want);
    check_normal(s, {0, -1, 0});
  }
}

TEST_CASE("a mirroring node keeps each face facing the same physical side", "[gltf]") {
  // The front of the quad is +z. Under a diagonal scale S the front side's direction is
  // S⁻ᵀ·n (normalised): a mirror in x leaves it at +z, a mirror in z turns it to -z. Without the
  // winding flip the loaded normal would be the opposite in both cases.
  struct Case {
    const char* name;
    glm::dvec3 scale;
  };
  for (const Case& c : {Case{"mirror_x", {-1, 1, 1}}, Case{"mirror_z", {1, 1, -1}},
                        Case{"mirror_xyz", {-2, -1, -3}}}) {
    DYNAMIC_SECTION(c.name) {
      const json node = {{"scale", {c.scale.x, c.scale.y, c.scale.z}}};
      const hrad::Scene s = hrad::load_gltf(quad_doc(node).save(c.name));
      std::vector<glm::dvec3> want;
      for (const glm::vec3& p : kQuad) want.push_back(c.scale * glm::dvec3(p));
      check_same_points(all_vertices(s), want);
      const glm::dvec3 n = glm::normalize(glm::dvec3(0, 0, 1) / c.scale);
      check_normal(s, n);
      CHECK(s.area() == Approx(std::abs(c.scale.x * c.scale.y)));
    }
  }
}

TEST_CASE("a two-level hierarchy composes parent × child", "[gltf]") {
  Doc d;
  d.mesh(json::array({d.triangles(kQuad, kQuadIdx)}), "quad");
  const int child = d.node({{"mesh", 0}, {"translation", {1, 0, 0}}, {"scale", {2, 2, 2}}});
  const int parent =
      d.node({{"children", {child}}, {"translation", {10, 0, 0}}, {"rotation", {0, 0, kS, kS}}});
  d.scene({parent});
  const hrad::Scene s = hrad::load_gltf(d.save("hierarchy"));
  std::vector<glm::dvec3> want;
  for (const glm::vec3& p : kQuad) {
    const glm::dvec3 c = trs({1, 0, 0}, {0, 0, 0, 1}, {2, 2, 2}, glm::dvec3(p));
    want.push_back(trs({10, 0, 0}, {0, 0, kS, kS}, {1, 1, 1}, c));
  }
  // By hand: (1, 0, 0) → child (3, 0, 0) → parent (10, 3, 0); child × parent would give (21, 2, 0).
  CHECK(glm::distance(want[1], glm::dvec3(10, 3, 0)) < 1e-12);
  check_same_points(all_vertices(s), want);
  check_normal(s, {0, 0, 1});
  CHECK(s.surfaces()[0].name == "node0:quad");  // the child is node 0 and has no name
}

TEST_CASE("a node with no scene list: every root node is loaded", "[gltf]") {
  Doc d;
  d.mesh(json::array({d.triangles(kQuad, kQuadIdx)}), "quad");
  d.node({{"mesh", 0}, {"translation", {0, 0, 0}}});
  d.node({{"mesh", 0}, {"translation", {5, 0, 0}}});
  const hrad::Scene s = hrad::load_gltf(d.save("no_scene"));
  CHECK(s.surfaces().size() == 2);
  CHECK(s.area() == Approx(2.0));
}

TEST_CASE("materials: factors, emissive strength, metallic, doubleSided, default", "[gltf]") {
  Doc d;
  d.j["extensionsUsed"] = json::array({"KHR_materials_emissive_strength"});
  const int paint = d.material({{"name", "paint"},
                                {"doubleSided", true},
                                {"pbrMetallicRoughness",
                                 {{"baseColorFactor", {0.8, 0.5, 0.2, 1.0}},
                                  {"metallicFactor", 0}}}});
  const int lamp = d.material(
      {{"name", "lamp"},
       {"emissiveFactor", {1.0, 0.5, 0.25}},
       {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 10}}}}},
       {"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.5, 0.5, 1}}, {"metallicFactor", 0}}}});
  const int half = d.material(
      {{"name", "half metal"},
       {"pbrMetallicRoughness",
        {{"baseColorFactor", {0.8, 0.6, 0.4, 1}}, {"metallicFactor", 0.5}}}});
  // No metallicFactor: glTF's default is 1, a pure metal, whose diffuse part is black.
  const int metal = d.material(
      {{"name", "default metal"},
       {"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.6, 0.4, 1}}}}});
  d.material({{"name", "unused"}, {"pbrMetallicRoughness", {{"baseColorFactor", {2, 2, 2, 1}}}}});
  json prims = json::array();
  const int mats[] = {paint, lamp, half, metal, -1, -1};
  for (int k = 0; k < 6; ++k) {
    std::vector<glm::vec3> q = kQuad;
    for (glm::vec3& p : q) p.x += 2.0f * float(k);
    prims.push_back(d.triangles(q, kQuadIdx, mats[k]));
  }
  d.mesh(prims, "strip");
  d.node({{"mesh", 0}});
  d.scene({0});
  const hrad::Scene s = hrad::load_gltf(d.save("materials"));

  // Four of the file's five (the unused one, invalid, is never read) and the default, once.
  CHECK(s.materials().size() == 5);
  const hrad::Material& mp = material_named(s, "paint");
  CHECK(mp.reflectance == glm::vec3(0.8f, 0.5f, 0.2f));
  CHECK(mp.double_sided);
  CHECK_FALSE(mp.emits());
  const hrad::Material& ml = material_named(s, "lamp");
  CHECK(ml.emitted_radiance == glm::vec3(10.0f, 5.0f, 2.5f));
  CHECK(ml.emission().x == Approx(10.0 * std::numbers::pi));
  CHECK_FALSE(ml.double_sided);
  CHECK(ml.reflectance == glm::vec3(0.5f));
  const hrad::Material& mh = material_named(s, "half metal");
  CHECK(mh.reflectance.x == Approx(0.4f));
  CHECK(mh.reflectance.y == Approx(0.3f));
  CHECK(mh.reflectance.z == Approx(0.2f));
  CHECK(material_named(s, "default metal").reflectance == glm::vec3(0.0f));
  const hrad::Material& md = material_named(s, "glTF default material");
  CHECK(md.reflectance == glm::vec3(1.0f));
  CHECK_FALSE(md.emits());
  CHECK_FALSE(md.double_sided);

  // Each face carries its primitive's material: faces 2k, 2k+1 are primitive k (x in [2k, 2k+1]).
  REQUIRE(s.faces().size() == 12);
  const char* names[] = {"paint", "lamp", "half metal", "default metal", "glTF default material",
                         "glTF default material"};
  for (const hrad::InputFace& f : s.faces()) {
    const int k = int(std::floor(f.vertex[0].x / 2.0f + 0.25f));
    INFO("face at x = " << f.vertex[0].x);
    REQUIRE(k >= 0);
    REQUIRE(k < 6);
    CHECK(s.material_of(f).name == names[k]);
  }
  // Emitted power: 1 m² of lamp, one-sided: π·L_e.
  CHECK(s.emitted_power().x == Approx(10.0 * std::numbers::pi));
}

TEST_CASE("textures: ρ and L_e use the mean of the sRGB-decoded texels", "[gltf]") {
  // 2×2 RGB texels with known sRGB values.
  const std::vector<unsigned char> base_px = {255, 0, 0, 0, 255, 0, 0, 0, 255, 128, 64, 32};
  const std::vector<unsigned char> emit_px = {255, 255, 255, 10, 20, 30, 200, 100, 50, 0, 0, 0};
  // metallicRoughness: only blue (metallic) matters, and it is linear.
  const std::vector<unsigned char> metal_px = {0, 9, 0, 0, 9, 255, 0, 9, 128, 0, 9, 64};
  auto mean = [](const std::vector<unsigned char>& px, int ch, bool decode) {
    double s = 0;
    for (int k = 0; k < 4; ++k) {
      const double c = px[std::size_t(3 * k + ch)] / 255.0;
      s += decode ? srgb(c) : c;
    }
    return s / 4;
  };

  Doc d;
  // Three ways to store an image: a file beside the glTF, a data URI, a bufferView.
  write_bytes(out_dir() / "base_texture.png", png(2, 2, 3, base_px));
  const int base_tex = d.texture_of_image({{"name", "base"}, {"uri", "base_texture.png"}});
  const int emit_tex = d.png_data_uri_texture(png(2, 2, 3, emit_px), "glow");
  const int metal_tex = d.png_view_texture(png(2, 2, 3, metal_px), "metal");
  d.j["extensionsUsed"] = json::array({"KHR_materials_emissive_strength"});
  const int textured = d.material(
      {{"name", "textured"},
       {"emissiveFactor", {2, 2, 2}},
       {"emissiveTexture", {{"index", emit_tex}}},
       {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 3}}}}},
       {"pbrMetallicRoughness",
        {{"baseColorFactor", {0.5, 1.0, 0.8, 1}},
         {"baseColorTexture", {{"index", base_tex}}},
         {"metallicFactor", 0}}}});
  const int metallic = d.material(
      {{"name", "metallic"},
       {"pbrMetallicRoughness",
        {{"baseColorFactor", {0.8, 0.8, 0.8, 1}},
         {"metallicFactor", 1.0},
         {"metallicRoughnessTexture", {{"index", metal_tex}}}}}});
  std::vector<glm::vec3> q2 = kQuad;
  for (glm::vec3& p : q2) p.x += 2;
  d.mesh(json::array(
      {d.triangles(kQuad, kQuadIdx, textured), d.triangles(q2, kQuadIdx, metallic)}));
  d.node({{"mesh", 0}});
  d.scene({0});
  const hrad::Scene s = hrad::load_gltf(d.save("textures"));

  const hrad::Material& mt = material_named(s, "textured");
  const double factor[3] = {0.5, 1.0, 0.8};
  for (int c = 0; c < 3; ++c) {
    INFO("channel " << c);
    CHECK(mt.reflectance[c] == Approx(factor[c] * mean(base_px, c, true)).margin(1e-4));
    CHECK(mt.emitted_radiance[c] == Approx(6.0 * mean(emit_px, c, true)).margin(1e-4));
  }
  // The decoding matters: the raw mean of red would be 0.376, the linear one 0.304.
  CHECK(std::abs(mean(base_px, 0, true) - mean(base_px, 0, false)) > 0.05);

  const double m = mean(metal_px, 2, false);  // (0 + 1 + 128/255 + 64/255) / 4
  const hrad::Material& mm = material_named(s, "metallic");
  for (int c = 0; c < 3; ++c) CHECK(mm.reflectance[c] == Approx(0.8 * (1 - m)).margin(1e-4));
  CHECK(std::abs(0.8 * (1 - m) - 0.8 * (1 - mean(metal_px, 2, true))) > 0.01);
}

TEST_CASE("a .glb loads identically to the .gltf it was made from", "[gltf]") {
  Doc d;
  const std::vector<unsigned char> px = {200, 100, 50, 255, 255, 255, 0, 0, 0, 30, 60, 90};
  const int tex = d.png_view_texture(png(2, 2, 3, px), "checker");
  const int mat = d.material(
      {{"name", "m"},
       {"emissiveFactor", {0.5, 0.25, 1}},
       {"pbrMetallicRoughness",
        {{"baseColorFactor", {0.9, 0.7, 0.5, 1}}, {"baseColorTexture", {{"index", tex}}},
         {"metallicFactor", 0.25}}}});
  json prim = d.triangles(kQuad, kQuadIdx, mat);
  prim["attributes"]["TEXCOORD_1"] = d.vec2s({{0, 0}, {0.5f, 0}, {0.5f, 0.5f}, {0, 0.5f}});
  d.mesh(json::array({prim}), "quad");
  d.j["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", 0.6}, {"znear", 0.1}}}}};
  const int cam = d.node({{"camera", 0}, {"translation", {0, 0, 4}}});
  const int obj =
      d.node({{"mesh", 0}, {"rotation", {0, kS, 0, kS}}, {"translation", {1, 2, 3}},
              {"name", "o"}});
  d.scene({obj, cam});

  const hrad::Scene a = hrad::load_gltf(d.save("same_uri"));
  const hrad::Scene b = hrad::load_gltf(d.save("same_side", Buffers::side_file));
  const hrad::Scene c = hrad::load_gltf(d.save_glb("same_glb"));
  CHECK(a.name() == "same_uri");
  CHECK(c.name() == "same_glb");
  for (const hrad::Scene* o : {&b, &c}) {
    REQUIRE(o->faces().size() == a.faces().size());
    for (std::size_t f = 0; f < a.faces().size(); ++f) {
      const hrad::InputFace &x = a.faces()[f], &y = o->faces()[f];
      CHECK(x.vertex == y.vertex);
      CHECK(x.normal == y.normal);
      CHECK(x.material == y.material);
    }
    REQUIRE(o->materials().size() == a.materials().size());
    for (std::size_t m = 0; m < a.materials().size(); ++m) {
      CHECK(o->materials()[m].name == a.materials()[m].name);
      CHECK(o->materials()[m].reflectance == a.materials()[m].reflectance);
      CHECK(o->materials()[m].emitted_radiance == a.materials()[m].emitted_radiance);
    }
    REQUIRE(o->cameras().size() == 1);
    CHECK(o->cameras()[0].position == a.cameras()[0].position);
    CHECK(o->cameras()[0].direction == a.cameras()[0].direction);
    REQUIRE(o->surfaces().size() == 1);
    const hrad::Surface &sa = a.surfaces()[0], &so = o->surfaces()[0];
    REQUIRE(sa.has_uv1);
    REQUIRE(so.has_uv1);
    REQUIRE(so.mesh.n_vertices() == sa.mesh.n_vertices());
    for (hrad::Mesh::VertexHandle v : sa.mesh.vertices())
      CHECK(so.mesh.property(so.uv1, v) == sa.mesh.property(sa.uv1, v));
  }
  // And the texture was really used: ρ is not the bare factor.
  CHECK(a.materials()[0].reflectance.x < 0.9f * 0.75f - 0.05f);
  CHECK(a.cameras()[0].position == glm::vec3(0, 0, 4));
}

TEST_CASE("cameras: pose from the node's world transform, yfov, aspect", "[gltf]") {
  Doc d;
  d.mesh(json::array({d.triangles(kQuad, kQuadIdx)}), "quad");
  d.j["cameras"] = {
      {{"name", "main"}, {"type", "perspective"},
       {"perspective", {{"yfov", 0.7}, {"aspectRatio", 1.5}, {"znear", 0.01}}}},
      {{"type", "perspective"}, {"perspective", {{"yfov", 0.5}, {"znear", 0.01}, {"zfar", 100}}}},
      {{"type", "orthographic"},
       {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"znear", 0.01}, {"zfar", 10}}}}};
  const int q = d.node({{"mesh", 0}});
  // 90° about +y: the camera's -z turns to -x.
  const int c0 = d.node({{"camera", 0}, {"rotation", {0, kS, 0, kS}}, {"translation", {1, 2, 3}}});
  // Under a parent at z = 5, -90° about +x: looking down -y, with up along -z.
  const int c1 = d.node({{"camera", 1}, {"rotation", {-kS, 0, 0, kS}}, {"name", "looking down"}});
  const int p1 = d.node({{"children", {c1}}, {"translation", {0, 0, 5}}});
  const int c2 = d.node({{"camera", 2}});
  d.scene({q, c0, p1, c2});
  const hrad::Scene s = hrad::load_gltf(d.save("cameras"));
  const std::vector<std::string>& warnings = s.report().warnings;

  REQUIRE(s.cameras().size() == 2);  // the orthographic one is skipped
  const hrad::Camera& a = s.cameras()[0];
  CHECK(a.name == "main");
  CHECK(glm::distance(a.position, glm::vec3(1, 2, 3)) < 1e-6f);
  CHECK(glm::distance(a.direction, glm::vec3(-1, 0, 0)) < 1e-6f);
  CHECK(glm::distance(a.up, glm::vec3(0, 1, 0)) < 1e-6f);
  CHECK(a.yfov == Approx(0.7f));
  CHECK(a.aspect == Approx(1.5f));
  const hrad::Camera& b = s.cameras()[1];
  CHECK(b.name == "looking down");  // no camera name: the node's
  CHECK(glm::distance(b.position, glm::vec3(0, 0, 5)) < 1e-6f);
  CHECK(glm::distance(b.direction, glm::vec3(0, -1, 0)) < 1e-6f);
  CHECK(glm::distance(b.up, glm::vec3(0, 0, -1)) < 1e-6f);
  CHECK(b.yfov == Approx(0.5f));
  CHECK(b.aspect == 1.0f);  // no aspectRatio
  bool warned = false;
  for (const std::string& w : warnings)
    warned = warned || w.find("orthographic") != std::string::npos;
  CHECK(warned);
}

TEST_CASE("TEXCOORD_1 arrives per vertex in Surface::uv1", "[gltf]") {
  auto uv_of = [](const glm::vec3& p) { return glm::vec2(0.25f + 0.5f * p.x, 0.75f - 0.5f * p.y); };
  SECTION("float") {
    Doc d;
    json prim = d.triangles(kQuad, kQuadIdx);
    std::vector<glm::vec2> uv;
    for (const glm::vec3& p : kQuad) uv.push_back(uv_of(p));
    prim["attributes"]["TEXCOORD_1"] = d.vec2s(uv);
    d.mesh(json::array({prim}));
    d.node({{"mesh", 0}, {"translation", {0, 0, 0}}});
    const hrad::Scene s = hrad::load_gltf(d.save("uv1_float"));
    const hrad::Surface& sf = s.surfaces()[0];
    REQUIRE(sf.has_uv1);
    REQUIRE(sf.mesh.n_vertices() == 4);
    for (hrad::Mesh::VertexHandle v : sf.mesh.vertices()) {
      const auto& p = sf.mesh.point(v);
      const auto& t = sf.mesh.property(sf.uv1, v);
      const glm::vec2 want = uv_of({p[0], p[1], p[2]});
      INFO("vertex (" << p[0] << ", " << p[1] << ")");
      CHECK(t[0] == want.x);
      CHECK(t[1] == want.y);
    }
  }
  SECTION("normalized unsigned short") {
    Doc d;
    json prim = d.triangles(kQuad, kQuadIdx);
    std::vector<std::uint16_t> uv;
    for (const glm::vec3& p : kQuad) {
      uv.push_back(std::uint16_t(p.x * 65535));
      uv.push_back(std::uint16_t(p.y * 32768));
    }
    prim["attributes"]["TEXCOORD_1"] = d.u16s(uv, "VEC2", true);
    d.mesh(json::array({prim}));
    d.node({{"mesh", 0}});
    const hrad::Scene s = hrad::load_gltf(d.save("uv1_ushort"));
    const hrad::Surface& sf = s.surfaces()[0];
    REQUIRE(sf.has_uv1);
    for (hrad::Mesh::VertexHandle v : sf.mesh.vertices()) {
      const auto& p = sf.mesh.point(v);
      const auto& t = sf.mesh.property(sf.uv1, v);
      CHECK(t[0] == Approx(p[0]).margin(1e-6));
      CHECK(t[1] == Approx(p[1] * 32768.0 / 65535.0).margin(1e-6));
    }
  }
  SECTION("on only some primitives: dropped for that mesh, with a warning") {
    Doc d;
    json with = d.triangles(kQuad, kQuadIdx);
    with["attributes"]["TEXCOORD_1"] = d.vec2s({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
    std::vector<glm::vec3> q2 = kQuad;
    for (glm::vec3& p : q2) p.x += 2;
    d.mesh(json::array({with, d.triangles(q2, kQuadIdx)}), "partial");
    d.node({{"mesh", 0}});
    const hrad::Scene s = hrad::load_gltf(d.save("uv1_partial"));
    const std::vector<std::string>& warnings = s.report().warnings;
    CHECK_FALSE(s.surfaces()[0].has_uv1);
    CHECK(s.faces().size() == 4);
    REQUIRE(warnings.size() == 2);  // and: the scene has no emitter
    CHECK_THAT(warnings[0], Contains("TEXCOORD_1") && Contains("mesh 0 ('partial')"));
    CHECK_THAT(warnings[1], Contains("no emitter"));
  }
  SECTION("a normalized byte TEXCOORD_1 that is not marked normalized is refused") {
    Doc d;
    json prim = d.triangles(kQuad, kQuadIdx);
    const std::vector<std::uint8_t> uv = {0, 0, 255, 0, 255, 255, 0, 255};
    prim["attributes"]["TEXCOORD_1"] = d.accessor(d.view(uv.data(), 8), kUByte, 4, "VEC2");
    d.mesh(json::array({prim}));
    d.node({{"mesh", 0}});
    check_error(d.save("uv1_ubyte_raw"), {"TEXCOORD_1", "VEC2 of unsigned byte", "normalized"});
  }
}

// The unit quad with one sparse substitution: vertex `index` moved to (2, 2, 0).
static Doc sparse_quad(std::uint8_t index) {
  Doc d;
  json prim = d.triangles(kQuad, kQuadIdx);
  const glm::vec3 value(2, 2, 0);
  const int a = prim["attributes"]["POSITION"];
  d.j["accessors"][a]["sparse"] = {
      {"count", 1},
      {"indices", {{"bufferView", d.view(&index, 1)}, {"componentType", kUByte}}},
      {"values", {{"bufferView", d.view(&value, 12)}}}};
  d.mesh(json::array({prim}));
  d.node({{"mesh", 0}});
  return d;
}

TEST_CASE("sparse accessors are applied", "[gltf]") {
  SECTION("over a bufferView") {
    const hrad::Scene s = hrad::load_gltf(sparse_quad(2).save("sparse"));
    check_same_points(all_vertices(s), {{0, 0, 0}, {1, 0, 0}, {2, 2, 0}, {0, 1, 0}});
    CHECK(s.area() == Approx(2.0));
  }
  SECTION("over zeros (no bufferView)") {
    Doc d;
    const std::vector<std::uint16_t> which = {0, 1, 2};
    const std::vector<glm::vec3> value = {{0, 0, 1}, {3, 0, 1}, {0, 2, 1}};
    const int a = d.accessor(-1, kFloat, 3, "VEC3");
    d.j["accessors"][a]["sparse"] = {
        {"count", 3},
        {"indices", {{"bufferView", d.view(which.data(), 6)}, {"componentType", kUShort}}},
        {"values", {{"bufferView", d.view(value.data(), 36)}}}};
    d.mesh(json::array({{{"attributes", {{"POSITION", a}}}}}));
    d.node({{"mesh", 0}});
    const hrad::Scene s = hrad::load_gltf(d.save("sparse_zeros"));
    REQUIRE(s.faces().size() == 1);
    CHECK(s.area() == Approx(3.0));
  }
  SECTION("a sparse index past the count is an error") {
    check_error(sparse_quad(9).save("sparse_bad"), {"mesh 0 primitive 0", "sparse index 0 is 9"});
  }
}

TEST_CASE("broken files: the file itself", "[gltf][errors]") {
  const Doc good = quad_doc();
  SECTION("missing file") {
    const fs::path p = out_dir() / "does_not_exist.gltf";
    fs::remove(p);
    check_error(p, {"no such file"});
  }
  SECTION("wrong extension") {
    const fs::path g = good.save("wrong_ext");
    const fs::path p = out_dir() / "wrong_ext.obj";
    fs::copy_file(g, p, fs::copy_options::overwrite_existing);
    check_error(p, {"unknown file extension '.obj'"});
  }
  SECTION("a directory") {
    const fs::path p = out_dir() / "a_directory.gltf";
    fs::create_directories(p);
    check_error(p, {"is a directory"});
  }
  SECTION("an empty file") {
    const fs::path p = out_dir() / "empty.glb";
    write_bytes(p, {});
    check_error(p, {"empty"});
  }
  SECTION("unreadable file") {
    const fs::path p = good.save("unreadable");
    fs::permissions(p, fs::perms::none);
    if (std::ifstream(p).good()) {
      WARN("running with permission to read a mode-000 file (root?): skipped");
    } else {
      check_error(p, {"cannot be opened"});
    }
    fs::permissions(p, fs::perms::owner_read | fs::perms::owner_write);
  }
  SECTION("truncated .glb") {
    std::vector<unsigned char> b = good.glb_bytes();
    b.resize(b.size() / 2);
    const fs::path p = out_dir() / "truncated.glb";
    write_bytes(p, b);
    check_error(p, {"truncated"});
  }
  SECTION(".glb shorter than its header") {
    const fs::path p = out_dir() / "tiny.glb";
    write_bytes(p, {'g', 'l', 'T', 'F', 2, 0});
    check_error(p, {"truncated", "12-byte GLB header"});
  }
  SECTION(".glb with the wrong magic") {
    std::vector<unsigned char> b = good.glb_bytes();
    b[3] = 'X';
    const fs::path p = out_dir() / "magic.glb";
    write_bytes(p, b);
    check_error(p, {"wrong magic"});
  }
  SECTION(".glb of the wrong version") {
    std::vector<unsigned char> b = good.glb_bytes();
    b[4] = 1;
    const fs::path p = out_dir() / "version.glb";
    write_bytes(p, b);
    check_error(p, {"GLB container version 1", "only version 2"});
  }
  SECTION("a .glb whose JSON chunk is cut") {
    std::vector<unsigned char> b = good.glb_bytes();
    b[12] = 0xff;  // the JSON chunk's length, now past the file
    b[13] = 0xff;
    const fs::path p = out_dir() / "json_chunk.glb";
    write_bytes(p, b);
    check_error(p, {"truncated", "JSON chunk declares 65535 bytes but only"});
  }
  SECTION("a .glb whose first chunk is not JSON") {
    std::vector<unsigned char> b = good.glb_bytes();
    b[16] = 'X';
    const fs::path p = out_dir() / "chunk_type.glb";
    write_bytes(p, b);
    check_error(p, {"first GLB chunk is not JSON"});
  }
  SECTION("not JSON") {
    const fs::path p = out_dir() / "not_json.gltf";
    write_bytes(p, {'{', '"', 'a', 's', 's', 'e', 't', '"', ':'});
    check_error(p, {"its JSON is malformed", "line 1, column 10"});
  }
  SECTION("JSON nested 20,000 deep (tinygltf's recursive parser would overflow its stack)") {
    const std::string deep = "{\"asset\":{\"version\":\"2.0\"},\"extras\":" +
                             std::string(20000, '[') + std::string(20000, ']') + "}";
    const fs::path p = out_dir() / "deep.gltf";
    write_bytes(p, std::vector<unsigned char>(deep.begin(), deep.end()));
    check_error(p, {"nested more than 64 levels deep"});
  }
  SECTION("glTF 1.0") {
    Doc d = quad_doc();
    d.j["asset"]["version"] = "1.0";
    check_error(d.save("version_1"), {"asset.version is '1.0'", "2.x"});
  }
  SECTION("an unknown required extension") {
    Doc d = quad_doc();
    // json::array: a braced pair of strings would make an object
    d.j["extensionsUsed"] = json::array({"KHR_materials_emissive_strength", "EXT_made_up"});
    d.j["extensionsRequired"] = json::array({"KHR_materials_emissive_strength", "EXT_made_up"});
    check_error(d.save("required_ext"), {"requires extension 'EXT_made_up'", "not support"});
  }
  SECTION("a data-URI buffer shorter than its byteLength: tinygltf's message, shortened") {
    Doc d = quad_doc();
    d.bin.resize(d.bin.size() + 3000);  // a buffer of some size, as real ones are
    const fs::path p = d.save("uri_length");
    std::ifstream in(p);
    json j = json::parse(in);
    in.close();
    j["buffers"][0]["byteLength"] = d.bin.size() + 4;
    const std::string text = j.dump();
    write_bytes(p, {text.begin(), text.end()});
    try {
      (void)hrad::load_gltf(p);
      FAIL("no error");
    } catch (const hrad::InputError& e) {
      const std::string msg = e.what();
      INFO(msg);
      CHECK_THAT(msg, Contains("uri_length.gltf") && Contains("Failed to decode 'uri'") &&
                          Contains("characters)"));
      CHECK(msg.size() < 400);  // not the whole base64 text
    }
  }
  SECTION("a buffer uri naming a FIFO is refused, not waited on") {
    // tinygltf's own FileExists fopen()s the path, which blocks until a writer opens the FIFO.
    const fs::path fifo = out_dir() / "fifo.bin";
    fs::remove(fifo);
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    const fs::path p = good.save("fifo_uri");
    std::ifstream in(p);
    json j = json::parse(in);
    in.close();
    j["buffers"][0]["uri"] = "fifo.bin";
    const std::string text = j.dump();
    write_bytes(p, {text.begin(), text.end()});
    // Loaded on another thread, so that a loader stuck on the FIFO fails the test instead of
    // hanging it; Catch's assertions stay on this thread.
    auto load = std::async(std::launch::async, [&]() -> std::string {
      try {
        (void)hrad::load_gltf(p);
      } catch (const hrad::InputError& e) {
        return e.what();
      }
      return "no error";
    });
    const bool done = load.wait_for(std::chrono::seconds(20)) == std::future_status::ready;
    // Unblock a stuck loader: a writer that closes at once gives each of its opens end-of-file
    // (tinygltf opens the path twice, in FileExists and in ReadWholeFile).
    while (!done && load.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
      const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
      if (fd >= 0) ::close(fd);
    }
    const std::string msg = load.get();
    fs::remove(fifo);
    INFO("message: " << msg);
    REQUIRE(done);  // false: load_gltf was still waiting on the FIFO after 20 s
    CHECK_THAT(msg, Contains("fifo_uri.gltf") && Contains("fifo.bin") &&
                        Contains("is not a regular file (a device, pipe or socket)"));
  }
  SECTION("an external .bin that is missing") {
    const fs::path p = good.save("no_bin", Buffers::side_file);
    fs::remove(out_dir() / "no_bin.bin");
    check_error(p, {"tinygltf could not load it", "no_bin.bin"});
  }
}

TEST_CASE("broken files: buffers, bufferViews and accessors", "[gltf][errors]") {
  SECTION("a buffer shorter than its bufferView") {
    Doc d = quad_doc();
    d.j["bufferViews"][0]["byteLength"] = d.bin.size() + 64;
    check_error(d.save("short_buffer"),
                {"mesh 0 ('quad') primitive 0", "accessor 0 (POSITION)", "bufferView 0",
                 "reaches past the end of buffer 0"});
  }
  SECTION("an accessor past the end of its bufferView") {
    Doc d = quad_doc();
    d.j["accessors"][0]["count"] = 5;  // the view holds 4 VEC3
    check_error(d.save("long_accessor"),
                {"mesh 0 ('quad') primitive 0: accessor 0 (POSITION)",
                 "reads past the end of bufferView 0", "count 5"});
  }
  SECTION("an accessor count of 10⁹ over a small buffer: refused before any allocation") {
    Doc d = quad_doc();
    d.j["accessors"][0]["count"] = 1000000000;
    check_error(d.save("huge_count"),
                {"accessor 0 (POSITION)", "reads past the end of bufferView 0",
                 "count 1000000000"});
  }
  SECTION("integer fields tinygltf would truncate are refused") {
    Doc d = quad_doc();
    d.j["accessors"][0]["byteOffset"] = -4;
    check_error(d.save("negative_offset"),
                {"accessors[0].byteOffset is -4", "whole number from 0 to 4294967295"});
    Doc e = quad_doc();
    e.j["nodes"][0]["mesh"] = 1099511627776LL;  // 2^40, read by tinygltf as mesh 0
    check_error(e.save("huge_mesh_index"), {"nodes[0].mesh is 1099511627776"});
    Doc f = quad_doc();
    f.j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 0.5;
    check_error(f.save("fractional_index"), {"attributes.POSITION is 0.5"});
    Doc g = quad_doc();
    g.j["accessors"][0]["bufferView"] = -2;  // not -1, which would mean "all zeros"
    check_error(g.save("bufferview_minus_2"), {"accessors[0].bufferView is -2"});
  }
  SECTION("an accessor byteOffset past the view") {
    Doc d = quad_doc();
    d.j["accessors"][0]["byteOffset"] = 40;
    check_error(d.save("offset_accessor"), {"reads past the end of bufferView 0"});
  }
  SECTION("an index accessor past its view") {
    Doc d = quad_doc();
    d.j["accessors"][1]["count"] = 600;
    check_error(d.save("long_indices"),
                {"accessor 1 (indices)", "reads past the end of bufferView 1"});
  }
  SECTION("a byteStride smaller than the element") {
    Doc d = quad_doc();
    d.j["bufferViews"][0]["byteStride"] = 8;
    check_error(d.save("small_stride"), {"byteStride 8", "smaller than the element size 12"});
  }
  SECTION("POSITION of the wrong type") {
    Doc d = quad_doc();
    d.j["accessors"][0]["type"] = "VEC2";
    check_error(d.save("vec2_position"), {"accessor 0 (POSITION) is VEC2 of float",
                                          "POSITION must be VEC3 of float"});
  }
  SECTION("indices of a signed or float type") {
    Doc d = quad_doc();
    d.j["accessors"][1]["componentType"] = 5122;  // short
    check_error(d.save("short_indices"), {"accessor 1 (indices) is SCALAR of short"});
  }
  SECTION("a bufferView that does not exist") {
    Doc d = quad_doc();
    d.j["accessors"][0]["bufferView"] = 7;
    check_error(d.save("no_view"), {"accessor 0 (POSITION) refers to bufferView 7"});
  }
  SECTION("an accessor that does not exist") {
    Doc d = quad_doc();
    d.j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 42;
    check_error(d.save("no_accessor"), {"accessor 42 (POSITION) does not exist"});
  }
  SECTION("an index past the vertex count") {
    Doc d;
    d.mesh(json::array({d.triangles(kQuad, {0, 1, 2, 0, 2, 7})}), "quad");
    d.node({{"mesh", 0}});
    check_error(d.save("index_range"),
                {"mesh 0 ('quad') primitive 0", "index 5", "is 7", "past the vertex count 4"});
  }
  SECTION("an index past the vertex count of its own primitive, though not of the mesh") {
    Doc d;
    std::vector<glm::vec3> q2 = kQuad;
    for (glm::vec3& p : q2) p.x += 2;
    d.mesh(json::array({d.triangles(kQuad, {0, 1, 2, 0, 2, 5}), d.triangles(q2, kQuadIdx)}));
    d.node({{"mesh", 0}});
    check_error(d.save("index_range_own"), {"mesh 0 primitive 0", "past the vertex count 4"});
  }
  SECTION("a number of indices that is not a multiple of 3") {
    Doc d;
    d.mesh(json::array({d.triangles(kQuad, {0, 1, 2, 0})}));
    d.node({{"mesh", 0}});
    check_error(d.save("index_count"), {"4 indices is not a whole number of triangles"});
  }
  SECTION("a NaN position") {
    std::vector<glm::vec3> q = kQuad;
    q[2].y = std::numeric_limits<float>::quiet_NaN();
    Doc d;
    d.mesh(json::array({d.triangles(q, kQuadIdx)}), "quad");
    d.node({{"mesh", 0}});
    check_error(d.save("nan"), {"accessor 0 (POSITION)", "element 2 is not finite"});
  }
  SECTION("positions out of float's range after the transform (the builder's check)") {
    // Vertex 0 lands at x = 3e38 (finite, but beyond what areas in float can hold), the others
    // overflow to infinity.
    Doc d = quad_doc({{"scale", {1e38, 1e38, 1e38}}, {"translation", {3e38, 0, 0}}});
    check_error(d.save("overflow"), {"holder:quad", "vertex 0", "beyond ±1e18"});
    Doc e = quad_doc({{"scale", {1e39, 1e39, 1e39}}});
    check_error(e.save("overflow_inf"), {"holder:quad", "vertex 1 has a non-finite coordinate"});
  }
}

TEST_CASE("broken files: nodes, meshes and materials", "[gltf][errors]") {
  SECTION("a node cycle") {
    Doc d;
    d.mesh(json::array({d.triangles(kQuad, kQuadIdx)}));
    d.node({{"mesh", 0}, {"children", {1}}, {"name", "a"}});
    d.node({{"children", {2}}});
    d.node({{"children", {0}}});
    d.scene({0});
    check_error(d.save("cycle"), {"cycle", "node 0 ('a') is its own ancestor"});
  }
  SECTION("a node cycle with no scene, so no root") {
    Doc d;
    d.mesh(json::array({d.triangles(kQuad, kQuadIdx)}));
    d.node({{"mesh", 0}, {"children", {1}}});
    d.node({{"children", {0}}});
    check_error(d.save("cycle_no_scene"), {"cycle"});
  }
  SECTION("a node that is its own child") {
    Doc d = quad_doc();
    d.j["nodes"][0]["children"] = {0};
    check_error(d.save("self_child"), {"node 0 ('holder') is its own child"});
  }
  SECTION("a node reached twice") {
    Doc d;
    d.mesh(json::array({d.triangles(kQuad, kQuadIdx)}));
    d.node({{"mesh", 0}, {"name", "shared"}});
    d.node({{"children", {0}}});
    d.node({{"children", {0}}});
    d.scene({1, 2});
    check_error(d.save("shared_child"), {"node 0 ('shared') is a child of both node 1 and node 2"});
  }
  SECTION("a scene that lists a node twice") {
    Doc d = quad_doc();
    d.scene({0, 0});
    check_error(d.save("scene_twice"), {"scene 0 lists node 0 ('holder') twice"});
  }
  SECTION("a child that does not exist") {
    Doc d = quad_doc();
    d.j["nodes"][0]["children"] = {3};
    check_error(d.save("bad_child"), {"node 0 ('holder'): child 3 does not exist"});
  }
  SECTION("a bad TRS") {
    Doc d = quad_doc({{"rotation", {0, 0, 0, 0}}});
    check_error(d.save("zero_quat"), {"node 0 ('holder')", "zero quaternion"});
    Doc e = quad_doc({{"translation", {1, 2}}});
    check_error(e.save("short_translation"), {"node 0 ('holder')", "translation has 2 numbers"});
  }
  SECTION("mode LINES") {
    Doc d = quad_doc();
    d.j["meshes"][0]["primitives"][0]["mode"] = 1;
    check_error(d.save("lines"), {"mesh 0 ('quad') primitive 0", "mode 1 (LINES)", "TRIANGLES"});
  }
  SECTION("mode TRIANGLE_STRIP") {
    Doc d = quad_doc();
    d.j["meshes"][0]["primitives"][0]["mode"] = 5;
    check_error(d.save("strip"), {"mesh 0 ('quad') primitive 0", "TRIANGLE_STRIP"});
  }
  SECTION("a node's mesh that does not exist") {
    Doc d = quad_doc();
    d.j["nodes"][0]["mesh"] = 4;
    check_error(d.save("no_mesh"), {"node 0 ('holder'): mesh 4 does not exist"});
  }
  SECTION("a primitive's material that does not exist") {
    Doc d = quad_doc();
    d.j["meshes"][0]["primitives"][0]["material"] = 2;
    check_error(d.save("no_material"), {"primitive 0: material 2 does not exist"});
  }
  SECTION("baseColorFactor 1.5: ρ outside [0, 1]") {
    Doc d = quad_doc();
    d.material({{"name", "too bright"},
                {"pbrMetallicRoughness",
                 {{"baseColorFactor", {1.5, 0.5, 0.5, 1}}, {"metallicFactor", 0}}}});
    d.j["meshes"][0]["primitives"][0]["material"] = 0;
    check_error(d.save("rho_high"),
                {"material 0 ('too bright'): reflectance channel 0 is 1.5", "outside [0, 1]"});
  }
  SECTION("negative emission") {
    Doc d = quad_doc();
    d.material({{"name", "dark lamp"}, {"emissiveFactor", {1, 1, 1}},
                {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", -2}}}}}});
    d.j["meshes"][0]["primitives"][0]["material"] = 0;
    check_error(d.save("negative_emission"),
                {"material 0 ('dark lamp'): emitted radiance channel 0 is -2", "non-negative"});
  }
  SECTION("metallic outside [0, 1]") {
    Doc d = quad_doc();
    d.material({{"pbrMetallicRoughness", {{"metallicFactor", -0.5}}}});
    d.j["meshes"][0]["primitives"][0]["material"] = 0;
    check_error(d.save("metallic_range"), {"material 0", "metallic -0.5", "outside [0, 1]"});
  }
  SECTION("a texture image that does not decode") {
    Doc d = quad_doc();
    const std::string junk = "this is not a PNG at all";
    const int t = d.png_data_uri_texture({junk.begin(), junk.end()}, "junk");
    d.material({{"name", "m"},
                {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", t}}}}}});
    d.j["meshes"][0]["primitives"][0]["material"] = 0;
    check_error(d.save("bad_png"), {"material 0 ('m') baseColorTexture", "image 0 ('junk')",
                                    "did not decode"});
  }
  SECTION("an image that claims too many texels is refused before it is decoded") {
    // A 1×1 PNG whose header says 16000 × 16000 (the width and height at bytes 16-23 of the IHDR
    // chunk; its CRC is not rechecked by stb's header reader).
    std::vector<unsigned char> bytes = png(1, 1, 3, {10, 20, 30});
    for (int k : {16, 20}) {
      bytes[std::size_t(k) + 2] = 0x3e;  // 16000 = 0x00003e80, big-endian
      bytes[std::size_t(k) + 3] = 0x80;
    }
    Doc d = quad_doc();
    const int t = d.png_data_uri_texture(bytes, "huge");
    d.material({{"name", "m"},
                {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", t}}}}}});
    d.j["meshes"][0]["primitives"][0]["material"] = 0;
    check_error(d.save("huge_png"), {"image 0 ('huge')", "16000×16000 texels", "more than the"});
  }
  SECTION("an unused texture image that does not decode is not an error") {
    Doc d = quad_doc();
    const std::string junk = "this is not a PNG at all";
    d.png_data_uri_texture({junk.begin(), junk.end()}, "junk");
    CHECK_NOTHROW(hrad::load_gltf(d.save("bad_png_unused")));
  }
  SECTION("a texture image file that is missing") {
    Doc d = quad_doc();
    const int t = d.texture_of_image({{"uri", "nowhere.png"}});
    d.material({{"emissiveFactor", {1, 1, 1}}, {"emissiveTexture", {{"index", t}}}});
    d.j["meshes"][0]["primitives"][0]["material"] = 0;
    check_error(d.save("missing_png"), {"material 0 emissiveTexture", "image 0 (uri 'nowhere.png')",
                                        "was not loaded"});
  }
  SECTION("an image bufferView past the end of its buffer (tinygltf would read out of bounds)") {
    Doc d = quad_doc();
    const std::vector<unsigned char> px(12, 128);
    const int t = d.png_view_texture(png(2, 2, 3, px), "in view");
    d.j["bufferViews"].back()["byteLength"] = d.bin.size() * 4;
    d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", t}}}}}});
    d.j["meshes"][0]["primitives"][0]["material"] = 0;
    check_error(d.save_glb("image_view"),
                {"image 0 ('in view')", "reaches past the end of buffer 0"});
  }
  SECTION("a texture that does not exist") {
    Doc d = quad_doc();
    d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 3}}}}}});
    d.j["meshes"][0]["primitives"][0]["material"] = 0;
    check_error(d.save("no_texture"), {"material 0 baseColorTexture: texture 3 does not exist"});
  }
  SECTION("a camera that does not exist") {
    Doc d = quad_doc();
    d.j["nodes"][0]["camera"] = 0;
    check_error(d.save("no_camera"), {"node 0 ('holder'): camera 0 does not exist"});
  }
  SECTION("a GLB whose embedded buffer is empty") {
    // tinygltf 2.7 throws std::out_of_range here (it copies to &data.at(0) of an empty vector).
    Doc d = quad_doc();
    Doc e = d;
    e.j["buffers"] = json::array({{{"byteLength", 0}}});
    // Rebuild the JSON chunk by hand with byteLength 0 but keep the BIN chunk.
    std::string text = e.j.dump();
    while (text.size() % 4 != 0) text += ' ';
    std::vector<unsigned char> body = d.bin;
    while (body.size() % 4 != 0) body.push_back(0);
    std::vector<unsigned char> out = {'g', 'l', 'T', 'F'};
    auto u32 = [&](std::uint32_t v) {
      for (int i = 0; i < 4; ++i) out.push_back(static_cast<unsigned char>(v >> (8 * i)));
    };
    u32(2);
    u32(std::uint32_t(28 + text.size() + body.size()));
    u32(std::uint32_t(text.size()));
    u32(0x4E4F534A);
    out.insert(out.end(), text.begin(), text.end());
    u32(std::uint32_t(body.size()));
    u32(0x004E4942);
    out.insert(out.end(), body.begin(), body.end());
    const fs::path p = out_dir() / "empty_bin_buffer.glb";
    write_bytes(p, out);
    check_error(p, {"tinygltf"});
  }
}
