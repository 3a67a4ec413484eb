// glTF materials as hrad's diffuse materials (docs/design.md, "Radiometry"): the diffuse part of
// glTF's metallic-roughness BRDF as the reflectance, emissiveFactor × emissive strength as the
// emitted radiance, textures by the mean of their texels.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <utility>

#include <glm/vec3.hpp>

#include <tiny_gltf.h>

#include "hrad/core/check.hpp"
#include "hrad/core/error.hpp"
#include "hrad/core/material.hpp"
#include "hrad/io/gltf_accessor.hpp"
#include "hrad/io/gltf_guard.hpp"
#include "hrad/openmesh/scene_builder.hpp"

namespace hrad::gltf {

/// The inverse of the sRGB transfer function (IEC 61966-2-1), for c in [0, 1].
inline double srgb_to_linear(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

/// Adds the materials of one glTF file to a SceneBuilder as meshes come to use them (load_gltf's
/// table says what becomes of each field). Errors are InputErrors whose source is the file and
/// whose message names the material, texture and image; warnings go to the builder.
class MaterialMapper {
 public:
  MaterialMapper(const GuardedFile& file, SceneBuilder& builder)
      : file_(file), model_(file.model()), builder_(builder) {}

  /// The scene index of glTF material `i` (-1: the default material), added on first use so that
  /// a material no mesh instance uses is neither read nor validated. `i` must be -1 or an index
  /// of the file's materials.
  std::uint32_t scene_material(int i) {
    HRAD_CHECK_MSG(i >= -1 && (i < 0 || std::size_t(i) < model_.materials.size()),
                   "scene_material: material " << i << " of " << model_.materials.size());
    if (auto it = materials_.find(i); it != materials_.end()) return it->second;
    Material out;
    if (i < 0) {
      // glTF 2.0 §3.9.6 leaves the default to the client: white, not emitting, one-sided.
      out.name = "glTF default material";
      out.reflectance = glm::vec3(1.0f);
    } else {
      const tinygltf::Material& m = model_.materials[std::size_t(i)];
      const std::string where = "material " + std::to_string(i) + name_note(m.name);
      out.name = m.name.empty() ? "material " + std::to_string(i) : m.name;
      const tinygltf::PbrMetallicRoughness& pbr = m.pbrMetallicRoughness;
      if (pbr.baseColorFactor.size() != 4)
        fail(where + ": baseColorFactor has " + std::to_string(pbr.baseColorFactor.size()) +
             " numbers, not 4");
      glm::dvec3 base(pbr.baseColorFactor[0], pbr.baseColorFactor[1], pbr.baseColorFactor[2]);
      if (pbr.baseColorTexture.index != -1)
        base *= texture_mean(pbr.baseColorTexture.index, true, where + " baseColorTexture");
      double metallic = pbr.metallicFactor;
      if (pbr.metallicRoughnessTexture.index != -1)
        metallic *= texture_mean(pbr.metallicRoughnessTexture.index, false,
                                 where + " metallicRoughnessTexture").b;
      if (!(metallic >= 0.0 && metallic <= 1.0))
        fail(where + ": metallic " + std::to_string(metallic) + " is outside [0, 1]");
      // The diffuse part of glTF's BRDF: c_diff = lerp(base, black, metallic).
      const glm::dvec3 rho = base * (1.0 - metallic);

      if (m.emissiveFactor.size() != 3)
        fail(where + ": emissiveFactor has " + std::to_string(m.emissiveFactor.size()) +
             " numbers, not 3");
      glm::dvec3 le(m.emissiveFactor[0], m.emissiveFactor[1], m.emissiveFactor[2]);
      if (m.emissiveTexture.index != -1)
        le *= texture_mean(m.emissiveTexture.index, true, where + " emissiveTexture");
      double strength = 1.0;
      if (auto e = m.extensions.find("KHR_materials_emissive_strength"); e != m.extensions.end()) {
        const tinygltf::Value& v = e->second;
        if (v.IsObject() && v.Has("emissiveStrength")) {
          const tinygltf::Value& s = v.Get("emissiveStrength");
          if (!s.IsNumber())
            fail(where + ": KHR_materials_emissive_strength.emissiveStrength is not a number");
          strength = s.GetNumberAsDouble();
        }
      }
      le *= strength;  // emissiveFactor × strength is the emitted radiance L_e (docs/design.md)

      out.reflectance = glm::vec3(rho);
      out.emitted_radiance = glm::vec3(le);
      out.double_sided = m.doubleSided;
      if (m.alphaMode != "OPAQUE")
        warn(where + ": alphaMode " + m.alphaMode + " ignored (faces are opaque)");
    }
    std::uint32_t index = 0;
    try {
      index = builder_.add_material(out);
    } catch (const InputError& e) {
      // The builder names the material "material 'NAME': ..."; name it as the file does, by
      // index and name, like every other element.
      if (i < 0) throw;
      const std::string label = "material " + std::to_string(i) +
                                name_note(model_.materials[std::size_t(i)].name);
      const std::string theirs = "material '" + out.name + "': ";
      const std::string& d = e.detail();
      fail(d.rfind(theirs, 0) == 0 ? label + ": " + d.substr(theirs.size()) : label + ": " + d);
    }
    materials_.emplace(i, index);
    return index;
  }

 private:
  [[noreturn]] void fail(const std::string& detail) const {
    throw InputError(file_.source(), detail);
  }
  void warn(const std::string& w) { builder_.add_warning(w); }

  // The mean colour of a texture's image, sRGB-decoded per texel when `srgb` (colour textures),
  // else as stored (metallicRoughness, which is linear); alpha is ignored.
  glm::dvec3 texture_mean(int texture, bool srgb, const std::string& where) {
    if (texture < 0 || std::size_t(texture) >= model_.textures.size())
      fail(where + ": texture " + std::to_string(texture) + " does not exist (the file has " +
           std::to_string(model_.textures.size()) + " textures)");
    const tinygltf::Texture& t = model_.textures[std::size_t(texture)];
    const std::string tw = where + ": texture " + std::to_string(texture) + name_note(t.name);
    const int src = t.source;
    if (src < 0)
      fail(tw + " has no source image (images given only by an extension, such as "
                "KHR_texture_basisu or EXT_texture_webp, cannot be read)");
    if (std::size_t(src) >= model_.images.size())
      fail(tw + ": image " + std::to_string(src) + " does not exist (the file has " +
           std::to_string(model_.images.size()) + " images)");
    if (auto it = texture_means_.find({src, srgb}); it != texture_means_.end()) return it->second;

    const tinygltf::Image img = file_.decode_image(src, tw);
    const bool depth_ok = (img.bits == 8 || img.bits == 16);
    if (img.width < 1 || img.height < 1 || img.component < 1 || img.component > 4 || !depth_ok ||
        img.image.size() != std::size_t(img.width) * std::size_t(img.height) *
                                std::size_t(img.component) * std::size_t(img.bits / 8))
      fail(tw + ": image " + std::to_string(src) + " decoded to an inconsistent image (" + std::to_string(img.width) +
           "×" + std::to_string(img.height) + ", " + std::to_string(img.component) +
           " channels of " + std::to_string(img.bits) + " bits, " +
           std::to_string(img.image.size()) + " bytes)");

    double lut[256];
    for (int i = 0; i < 256; ++i) lut[i] = srgb ? srgb_to_linear(i / 255.0) : i / 255.0;
    const std::size_t texels = std::size_t(img.width) * std::size_t(img.height);
    const std::size_t comp = std::size_t(img.component);
    const int colour = img.component >= 3 ? 3 : 1;  // grey (+ alpha) images replicate one channel
    glm::dvec3 sum(0.0);
    const unsigned char* p = img.image.data();
    for (std::size_t k = 0; k < texels; ++k) {
      double c[3];
      for (int ch = 0; ch < colour; ++ch) {
        if (img.bits == 8) {
          c[ch] = lut[p[std::size_t(ch)]];
        } else {
          // stb returns 16-bit samples in host order
          std::uint16_t v;
          std::memcpy(&v, p + 2 * std::size_t(ch), 2);
          c[ch] = srgb ? srgb_to_linear(v / 65535.0) : v / 65535.0;
        }
      }
      if (colour == 1) c[1] = c[2] = c[0];
      sum += glm::dvec3(c[0], c[1], c[2]);
      p += comp * std::size_t(img.bits / 8);
    }
    const glm::dvec3 mean = sum / double(texels);
    texture_means_.emplace(std::make_pair(src, srgb), mean);
    return mean;
  }

  const GuardedFile& file_;
  const tinygltf::Model& model_;
  SceneBuilder& builder_;
  std::map<int, std::uint32_t> materials_;
  std::map<std::pair<int, bool>, glm::dvec3> texture_means_;
};

}  // namespace hrad::gltf
