// gltf_material.hpp: glTF materials as hrad's diffuse ones: factors, emissive strength, metallic,
// doubleSided and the default material; texture means of sRGB-decoded texels (the metallic
// texture's linear ones) from images beside the file, in data URIs and in bufferViews; and errors
// naming the material by index and name.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "hrad/io/gltf.hpp"
#include "hrad/io/gltf_material.hpp"

#include "gltf_doc.hpp"

using namespace gltf_test;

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

TEST_CASE("broken files: materials and textures", "[gltf][material][errors]") {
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
  SECTION("a texture that does not exist") {
    Doc d = quad_doc();
    d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 3}}}}}});
    d.j["meshes"][0]["primitives"][0]["material"] = 0;
    check_error(d.save("no_texture"), {"material 0 baseColorTexture: texture 3 does not exist"});
  }
}
