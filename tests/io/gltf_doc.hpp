// What the tests of hrad/io's glTF reading share: a small writer (Doc) that builds a glTF file's
// JSON with nlohmann::json, one binary buffer (as a data URI, a .bin side file, or a GLB BIN
// chunk) and PNG images with stb_image_write, so that every file a test loads is written by the
// test; and the checks they make of a loaded scene or of an error.
#pragma once

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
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

namespace gltf_test {

using Catch::Contains;
using json = nlohmann::json;
namespace fs = std::filesystem;

inline constexpr int kFloat = 5126, kUByte = 5121, kUShort = 5123, kUInt = 5125;

inline fs::path out_dir() {
  const fs::path d = fs::path(HRAD_TEST_OUTPUT_DIR) / "gltf";
  std::error_code ec;  // test programs may run at once: "already there" is fine
  fs::create_directories(d, ec);
  return d;
}

inline std::string base64(const std::vector<unsigned char>& in) {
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

inline std::vector<unsigned char> png(int w, int h, int comp, const std::vector<unsigned char>& px) {
  std::vector<unsigned char> out;
  auto sink = [](void* ctx, void* data, int size) {
    auto* o = static_cast<std::vector<unsigned char>*>(ctx);
    const auto* d = static_cast<const unsigned char*>(data);
    o->insert(o->end(), d, d + size);
  };
  REQUIRE(stbi_write_png_to_func(sink, &out, w, h, comp, px.data(), w * comp) != 0);
  return out;
}

inline void write_bytes(const fs::path& p, const std::vector<unsigned char>& bytes) {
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

inline const std::vector<glm::vec3> kQuad = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};  // about +z
inline const std::vector<std::uint32_t> kQuadIdx = {0, 1, 2, 0, 2, 3};

inline std::vector<glm::vec3> unindexed_quad() {
  std::vector<glm::vec3> v;
  for (std::uint32_t i : kQuadIdx) v.push_back(kQuad[i]);
  return v;
}

/// A one-quad file: mesh 0 under node 0 (with `node` merged in), in scene 0.
inline Doc quad_doc(const json& node = json::object(), bool indexed = true) {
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
inline glm::dvec3 rotate(const glm::dvec4& q, const glm::dvec3& v) {
  const glm::dvec3 u(q.x, q.y, q.z);
  return v + 2.0 * q.w * glm::cross(u, v) + 2.0 * glm::cross(u, glm::cross(u, v));
}
inline glm::dvec3 trs(const glm::dvec3& t, const glm::dvec4& q, const glm::dvec3& s, const glm::dvec3& p) {
  return t + rotate(q, s * p);
}

inline std::vector<glm::vec3> all_vertices(const hrad::Scene& s) {
  std::vector<glm::vec3> v;
  for (const hrad::InputFace& f : s.faces())
    for (const glm::vec3& p : f.vertices()) v.push_back(p);
  return v;
}

/// Every loaded vertex is one of `want` and every one of `want` is loaded, within `tol`.
inline void check_same_points(const std::vector<glm::vec3>& got, const std::vector<glm::dvec3>& want,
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

inline void check_normal(const hrad::Scene& s, const glm::dvec3& want) {
  for (const hrad::InputFace& f : s.faces()) {
    INFO("face normal (" << f.normal.x << ", " << f.normal.y << ", " << f.normal.z
                         << "), expected (" << want.x << ", " << want.y << ", " << want.z << ")");
    CHECK(glm::distance(glm::dvec3(f.normal), want) < 1e-5);
  }
}

inline const hrad::Material& material_named(const hrad::Scene& s, const std::string& name) {
  for (const hrad::Material& m : s.materials())
    if (m.name == name) return m;
  FAIL("no material named " << name);
  throw 0;  // not reached
}

/// Loading `p` throws an InputError whose source is `p` and whose message names the file and
/// contains every phrase.
inline void check_error(const fs::path& p, std::initializer_list<const char*> phrases) {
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

inline double srgb(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

inline const double kS = std::sqrt(0.5);  // sin 45° = cos 45°

}  // namespace gltf_test
