// Loading a glTF 2.0 scene (.gltf with external or data-URI buffers, or .glb) into a Scene, on
// top of tinygltf (docs/design.md, "The data flow" and "Radiometry").
#pragma once

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <nlohmann/json.hpp>
#include <stb_image.h>
#include <tiny_gltf.h>

#include "hrad/core/camera.hpp"
#include "hrad/core/error.hpp"
#include "hrad/core/material.hpp"
#include "hrad/io/gltf_accessor.hpp"
#include "hrad/openmesh/scene_builder.hpp"

namespace hrad {

namespace gltf {

/// The extensions a file may list in extensionsRequired. KHR_materials_emissive_strength is read;
/// any other required extension changes what the file means in a way we would silently get wrong.
inline constexpr const char* supported_required_extensions[] = {"KHR_materials_emissive_strength"};

/// The inverse of the sRGB transfer function (IEC 61966-2-1), for c in [0, 1].
inline double srgb_to_linear(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

/// The most texels an image may have for hrad to decode it (8192 × 8192). Decoding is how a texture
/// is averaged; a 23-byte JPEG header can claim 16000 × 16000 texels, so the size is checked
/// before any pixel memory is allocated.
inline constexpr std::uint64_t max_image_texels = std::uint64_t(1) << 26;

/// What our image callback shares with the loader: the model being filled (its buffers and
/// bufferViews are parsed before the images), the encoded bytes of each image, kept until a
/// material needs the image decoded, and, per image index, why an image cannot be read.
struct ImageLoadState {
  const tinygltf::Model* model = nullptr;
  std::map<int, std::vector<unsigned char>> encoded;
  std::map<int, std::string> failures;
};

/// tinygltf's image callback. tinygltf hands an image stored in a bufferView as
/// &buffer.data[byteOffset] with byteLength bytes without checking that they lie in the buffer;
/// this checks first, then keeps a copy of the encoded bytes. Nothing is decoded here: only the
/// images a material of ours uses are (Loader::texture_mean), after their size is checked, so an
/// unused normal map costs no pixel memory and one in a format stb does not read does not stop the
/// load. A failure is recorded rather than returned, and reported when the image is used.
inline bool load_image(tinygltf::Image* image, const int index, std::string* /*err*/,
                       std::string* /*warn*/, int /*req_width*/, int /*req_height*/,
                       const unsigned char* bytes, int size, void* user) {
  ImageLoadState& state = *static_cast<ImageLoadState*>(user);
  if (image->bufferView != -1) {
    const tinygltf::Model& m = *state.model;
    if (std::size_t(image->bufferView) >= m.bufferViews.size()) {
      state.failures[index] = "its bufferView " + std::to_string(image->bufferView) +
                              " does not exist";
      return true;
    }
    const tinygltf::BufferView& v = m.bufferViews[std::size_t(image->bufferView)];
    const std::size_t blen =
        v.buffer >= 0 && std::size_t(v.buffer) < m.buffers.size()
            ? m.buffers[std::size_t(v.buffer)].data.size()
            : 0;
    if (v.byteOffset > blen || v.byteLength > blen - v.byteOffset) {
      state.failures[index] = "its bufferView " + std::to_string(image->bufferView) +
                              " (byteOffset " + std::to_string(v.byteOffset) + ", byteLength " +
                              std::to_string(v.byteLength) + ") reaches past the end of buffer " +
                              std::to_string(v.buffer) + " (" + std::to_string(blen) + " bytes)";
      return true;
    }
    if (v.byteLength > std::size_t(INT_MAX)) {
      state.failures[index] = "its bufferView is 2 GiB or more, which stb cannot decode";
      return true;
    }
  }
  if (bytes == nullptr || size <= 0) {
    state.failures[index] = "it has no data";
    return true;
  }
  state.encoded[index].assign(bytes, bytes + size);
  return true;
}

/// tinygltf's file callbacks, for the files a .gltf names by uri (buffers and images). Its own
/// open a path before asking what it is: a uri naming a FIFO blocks forever (FileExists fopen()s
/// it and waits for a writer), and one naming a directory makes ReadWholeFile size its buffer by
/// the directory's "length", 2⁶³ bytes. These only stat() the path, read only regular files, and
/// know a file's size before allocating for it.
///
/// A uri that %-decodes to a NUL byte ("%00", or tinygltf's reading of "%%") names no file: the OS
/// would see only the part before it (the .gltf's own directory, for one the fuzzer found).
inline bool file_exists(const std::string& path, void* /*user*/) {
  if (path.find('\0') != std::string::npos) return false;
  std::error_code ec;
  return std::filesystem::exists(path, ec);
}

inline bool read_whole_file(std::vector<unsigned char>* out, std::string* err,
                            const std::string& path, void* /*user*/) {
  namespace fs = std::filesystem;
  auto refuse = [&](const std::string& why) {
    if (err) *err += why + "\n";  // tinygltf's message names the path
    return false;
  };
  if (path.find('\0') != std::string::npos) return refuse("contains a NUL byte");
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec) return refuse("cannot be accessed (" + ec.message() + ")");
  if (!fs::is_regular_file(st))
    return refuse(fs::is_directory(st) ? "is a directory, not a file"
                                       : "is not a regular file (a device, pipe or socket)");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) return refuse("cannot read its size (" + ec.message() + ")");
  if (size == 0) return refuse("is empty");
  if (size >= std::uintmax_t(UINT32_MAX)) return refuse("is 4 GiB or more");
  std::ifstream in(path, std::ios::binary);
  if (!in) return refuse("cannot be opened for reading");
  out->resize(std::size_t(size));
  in.read(reinterpret_cast<char*>(out->data()), std::streamsize(size));
  if (std::uintmax_t(in.gcount()) != size)
    return refuse("could not be read (" + std::to_string(in.gcount()) + " of " +
                  std::to_string(size) + " bytes)");
  return true;
}

/// Joins tinygltf's newline-separated messages into one line, writes other control characters as
/// \xHH (a %-decoded uri can hold a NUL, which would end the message where it is printed), and
/// shortens the words of more than 120 characters: tinygltf quotes a whole data URI when it fails
/// to decode one.
inline std::string one_line(const std::string& s) {
  std::string out, word;
  auto flush = [&] {
    if (word.size() > 120)
      word = word.substr(0, 60) + "...(" + std::to_string(word.size()) + " characters)";
    out += word;
    word.clear();
  };
  for (char c : s) {
    if (c == '\n' || c == '\r') {
      flush();
      if (!out.empty() && out.back() != ';') out += ';';
    } else if (c == ' ') {
      flush();
      if (!out.empty() && out.back() != ' ') out += ' ';
    } else {
      if (word.empty() && !out.empty() && out.back() == ';') out += ' ';
      word += printable(std::string(1, c));
    }
  }
  flush();
  while (!out.empty() && (out.back() == ';' || out.back() == ' ')) out.pop_back();
  return out;
}

/// The loader behind hrad::load_gltf; one object per file.
class Loader {
 public:
  explicit Loader(const std::filesystem::path& path)
      : path_(path), source_(path.string()), builder_(source_) {}

  Scene run() {
    try {
      check_file();
      parse();
      check_model();
      check_hierarchy();
      traverse(roots());
      return std::move(builder_).build(path_.stem().string());
    } catch (const InputError& e) {
      // Messages quote the file's names, which JSON lets hold any character: a "\u0000" in a
      // mesh's name would end the message where it is printed, and a newline split it.
      const std::string detail = printable(e.detail());
      if (detail == e.detail()) throw;
      throw InputError(e.source(), detail);
    }
  }

 private:
  // One mesh's TRIANGLES primitives, gathered in the mesh's own frame.
  struct MeshData {
    std::vector<glm::vec3> positions;
    std::vector<std::uint32_t> indices;  // three per triangle, into positions
    std::vector<int> face_material;      // per triangle: glTF material index, -1 for none
    std::vector<glm::vec2> uv1;          // per position when has_uv1
    bool has_uv1 = false;
  };

  [[noreturn]] void fail(const std::string& detail) const { throw InputError(source_, detail); }
  void warn(const std::string& w) { builder_.add_warning(w); }

  std::string node_label(int i) const {
    return "node " + std::to_string(i) + name_note(model_.nodes[std::size_t(i)].name);
  }
  std::string mesh_label(int i) const {
    return "mesh " + std::to_string(i) + name_note(model_.meshes[std::size_t(i)].name);
  }

  // --- the file itself ---------------------------------------------------------------------------

  void check_file() {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status st = fs::status(path_, ec);
    if (ec && ec != std::errc::no_such_file_or_directory)
      fail("cannot be accessed (" + ec.message() + ")");
    if (!fs::exists(st)) fail("no such file");
    if (fs::is_directory(st)) fail("is a directory, not a glTF file");
    std::string ext = path_.extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".gltf") {
      binary_ = false;
    } else if (ext == ".glb") {
      binary_ = true;
    } else {
      fail("unknown file extension '" + ext +
           "': a glTF file ends in .gltf (JSON) or .glb (binary)");
    }
    std::ifstream in(path_, std::ios::binary);
    if (!in) {
      const int e = errno;
      fail("cannot be opened for reading (" + std::generic_category().message(e) + ")");
    }
    const std::uintmax_t size = fs::file_size(path_, ec);
    if (ec) fail("cannot read its size (" + ec.message() + ")");
    if (size == 0) fail("the file is empty");
    // tinygltf passes sizes as unsigned int; GLB cannot be larger anyway.
    if (size >= std::uintmax_t(UINT32_MAX)) fail("files of 4 GiB or more are not supported");
    if (!binary_) return;

    // The GLB header (glTF 2.0 §4.4.3), checked here because tinygltf 2.7 ignores the version
    // and calls a truncated file only "Invalid glTF binary". The chunks are left to tinygltf.
    if (size < 12)
      fail("truncated: " + std::to_string(size) + " bytes is shorter than the 12-byte GLB header");
    unsigned char h[12];
    in.read(reinterpret_cast<char*>(h), 12);
    if (!in) fail("cannot read its GLB header");
    if (std::memcmp(h, "glTF", 4) != 0)
      fail("not a binary glTF file: wrong magic (the first 4 bytes are not 'glTF')");
    const std::uint32_t version = load_le<std::uint32_t>(h + 4);
    if (version != 2)
      fail("GLB container version " + std::to_string(version) +
           "; only version 2 (glTF 2.0) is supported");
    const std::uint32_t length = load_le<std::uint32_t>(h + 8);
    if (length > size)
      fail("truncated: the GLB header declares " + std::to_string(length) +
           " bytes but the file has " + std::to_string(size));
  }

  // The whole file, read once; tinygltf then parses it from memory.
  std::vector<unsigned char> read_all() const {
    std::ifstream in(path_, std::ios::binary);
    std::vector<unsigned char> bytes(std::istreambuf_iterator<char>(in), {});
    if (!in.eof() && in.fail()) fail("cannot be read");
    return bytes;
  }

  // The JSON text: the whole of a .gltf, the first chunk of a .glb (glTF 2.0 §4.4.3.1).
  std::string_view json_text(const std::vector<unsigned char>& bytes) const {
    const char* text = reinterpret_cast<const char*>(bytes.data());
    if (!binary_) return {text, bytes.size()};
    if (bytes.size() < 20) fail("truncated: the GLB file ends before its JSON chunk header");
    const std::uint32_t length = load_le<std::uint32_t>(bytes.data() + 12);
    if (load_le<std::uint32_t>(bytes.data() + 16) != 0x4E4F534Au)
      fail("the first GLB chunk is not JSON (its type is not 'JSON')");
    if (length > bytes.size() - 20)
      fail("truncated: the GLB JSON chunk declares " + std::to_string(length) +
           " bytes but only " + std::to_string(bytes.size() - 20) + " follow");
    return {text + 20, length};
  }

  // tinygltf parses JSON values recursively: "extras" nested 20,000 deep crash it (stack
  // overflow). A glTF file needs a few levels; extras get a generous 64.
  static constexpr int max_json_depth = 64;

  void check_json_depth(std::string_view text) const {
    int depth = 0;
    bool in_string = false, escaped = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
      const char c = text[i];
      if (in_string) {
        if (escaped) escaped = false;
        else if (c == '\\') escaped = true;
        else if (c == '"') in_string = false;
      } else if (c == '"') {
        in_string = true;
      } else if (c == '[' || c == '{') {
        if (++depth > max_json_depth)
          fail("its JSON is nested more than " + std::to_string(max_json_depth) +
               " levels deep (at byte " + std::to_string(i) + ")");
      } else if (c == ']' || c == '}') {
        --depth;
      }
    }
  }

  // tinygltf reads the glTF index and size fields as int or size_t and silently truncates what
  // does not fit ("mesh": 2^40 becomes mesh 0; "byteOffset": -4 becomes 0). Every such field is
  // checked here, in the JSON, to be a whole number in range; extras and extensions are the
  // file's own business and are not walked.
  void check_json_integers(const nlohmann::json& j, const std::string& where) const {
    static const char* const index_keys[] = {
        "buffer", "bufferView", "componentType", "count", "target", "indices", "material", "mode",
        "mesh", "camera", "skin", "children", "nodes", "scene", "joints", "skeleton",
        "inverseBindMatrices", "sampler", "source", "index", "texCoord", "magFilter",
        "minFilter", "wrapS", "wrapT", "input", "output", "node"};
    static const char* const byte_keys[] = {"byteOffset", "byteLength", "byteStride"};
    auto check = [&](const nlohmann::json& v, const std::string& at, double limit) {
      if (!v.is_number()) return;  // a wrong type is tinygltf's to report
      const double x = v.get<double>();
      if (!(x >= 0.0 && x <= limit && std::floor(x) == x))
        fail(at + " is " + v.dump() + ": it must be a whole number from 0 to " +
             std::to_string(std::uint64_t(limit)));
    };
    if (j.is_array()) {
      for (std::size_t i = 0; i < j.size(); ++i)
        check_json_integers(j[i], where + "[" + std::to_string(i) + "]");
      return;
    }
    if (!j.is_object()) return;
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string& key = it.key();
      if (key == "extras" || key == "extensions") continue;
      const std::string at = where.empty() ? key : where + "." + key;
      double limit = -1.0;
      for (const char* k : index_keys) limit = key == k ? double(INT_MAX) : limit;
      for (const char* k : byte_keys) limit = key == k ? double(UINT32_MAX) : limit;
      // Accessor indices by attribute name: "attributes": {"POSITION": 0, ...}, and in targets.
      const bool attributes = key == "attributes" || where.find(".targets[") != std::string::npos;
      if (limit >= 0.0) {
        if (it->is_array())
          for (std::size_t i = 0; i < it->size(); ++i)
            check((*it)[i], at + "[" + std::to_string(i) + "]", limit);
        else
          check(*it, at, limit);
      } else if (attributes && it->is_object()) {
        for (auto a = it->begin(); a != it->end(); ++a)
          check(*a, at + "." + a.key(), double(INT_MAX));
      }
      if (it->is_structured()) check_json_integers(*it, at);
    }
  }

  void parse() {
    const std::vector<unsigned char> bytes = read_all();
    if (bytes.empty()) fail("the file is empty");
    const std::string_view text = json_text(bytes);
    check_json_depth(text);
    nlohmann::json doc;
    try {
      doc = nlohmann::json::parse(text.begin(), text.end());
    } catch (const nlohmann::json::exception& e) {
      fail(std::string("its JSON is malformed: ") + e.what());
    }
    check_json_integers(doc, "");

    tinygltf::TinyGLTF tg;
    images_.model = &model_;
    tg.SetImageLoader(&load_image, &images_);
    tg.SetFsCallbacks({&file_exists, &tinygltf::ExpandFilePath, &read_whole_file,
                       &tinygltf::WriteWholeFile, nullptr});
    std::string err, warn_text;
    const std::string base_dir = path_.parent_path().string();
    bool ok = false;
    try {
      ok = binary_ ? tg.LoadBinaryFromMemory(&model_, &err, &warn_text, bytes.data(),
                                             unsigned(bytes.size()), base_dir)
                   : tg.LoadASCIIFromString(&model_, &err, &warn_text,
                                            reinterpret_cast<const char*>(bytes.data()),
                                            unsigned(bytes.size()), base_dir);
    } catch (const std::exception& e) {
      // tinygltf 2.7 throws std::out_of_range on some malformed input (an empty embedded BIN
      // buffer, for one) instead of reporting it.
      fail(std::string("tinygltf failed while parsing it: ") + e.what());
    }
    err = one_line(err);
    warn_text = one_line(warn_text);
    // tinygltf sometimes reports an error and carries on (a primitive without attributes is
    // dropped, a buffer without a uri is noted): part of the file would be silently lost, so an
    // error it reports is an error here even when it returned true.
    if (!ok || !err.empty())
      fail("tinygltf could not load it: " + (err.empty() ? std::string("no reason given") : err) +
           (warn_text.empty() ? std::string() : " (tinygltf warnings: " + warn_text + ")"));
    if (!warn_text.empty()) warn("tinygltf: " + warn_text);
    reader_.emplace(model_, source_);
  }

  void check_model() {
    const std::string& v = model_.asset.version;
    if (v.rfind("2.", 0) != 0)
      fail("asset.version is '" + v + "'; only glTF 2.x files can be loaded");
    const std::string& mv = model_.asset.minVersion;
    if (!mv.empty() && mv != "2.0")
      fail("asset.minVersion is '" + mv + "', newer than the glTF 2.0 this loader reads");
    for (const std::string& e : model_.extensionsRequired) {
      bool known = false;
      for (const char* s : supported_required_extensions) known = known || e == s;
      if (!known) {
        std::string list;
        for (const char* s : supported_required_extensions)
          list += (list.empty() ? "" : ", ") + std::string(s);
        fail("the file requires extension '" + e + "', which hrad does not support (supported: " +
             list + ")");
      }
    }
    for (const std::string& e : model_.extensionsUsed) {
      bool known = false;
      for (const char* s : supported_required_extensions) known = known || e == s;
      const bool required = std::find(model_.extensionsRequired.begin(),
                                      model_.extensionsRequired.end(), e) !=
                            model_.extensionsRequired.end();
      if (!known && !required) warn("extension '" + e + "' is used but ignored");
    }
  }

  // --- the node hierarchy -----------------------------------------------------------------------

  // glTF 2.0 §3.5.3: the nodes form disjoint strict trees. Checked over all nodes, before any
  // traversal, so that a cycle or a shared child is an error naming the node, never a hang.
  void check_hierarchy() {
    const std::size_t n = model_.nodes.size();
    parent_.assign(n, -1);
    for (std::size_t i = 0; i < n; ++i) {
      for (int c : model_.nodes[i].children) {
        const int ii = int(i);
        if (c < 0 || std::size_t(c) >= n)
          fail(node_label(ii) + ": child " + std::to_string(c) + " does not exist (the file has " +
               std::to_string(n) + " nodes)");
        if (c == ii) fail(node_label(ii) + " is its own child: a cycle in the node hierarchy");
        if (parent_[std::size_t(c)] == ii)
          fail(node_label(ii) + " lists child " + std::to_string(c) +
               " twice: the node hierarchy must be a tree");
        if (parent_[std::size_t(c)] != -1)
          fail(node_label(c) + " is a child of both node " +
               std::to_string(parent_[std::size_t(c)]) + " and node " + std::to_string(ii) +
               ": the node hierarchy must be a tree");
        parent_[std::size_t(c)] = ii;
      }
    }
    // Each node has at most one parent now, so walking up from any node either reaches a root or
    // comes back to a node of the same walk, which lies on a cycle.
    std::vector<unsigned char> state(n, 0);  // 0 unknown, 1 on this walk, 2 reaches a root
    std::vector<int> walk;
    for (std::size_t i = 0; i < n; ++i) {
      walk.clear();
      int j = int(i);
      while (j != -1 && state[std::size_t(j)] == 0) {
        state[std::size_t(j)] = 1;
        walk.push_back(j);
        j = parent_[std::size_t(j)];
      }
      if (j != -1 && state[std::size_t(j)] == 1) {
        std::string cycle = std::to_string(j);
        for (int k = parent_[std::size_t(j)]; k != j; k = parent_[std::size_t(k)])
          cycle += ", " + std::to_string(k);
        fail(node_label(j) + " is its own ancestor: a cycle in the node hierarchy (nodes " +
             cycle + ")");
      }
      for (int k : walk) state[std::size_t(k)] = 2;
    }
  }

  // The default scene, else scene 0, else (a file without scenes) every root node.
  std::vector<int> roots() {
    std::vector<int> r;
    if (model_.scenes.empty()) {
      for (std::size_t i = 0; i < model_.nodes.size(); ++i)
        if (parent_[i] == -1) r.push_back(int(i));
      return r;
    }
    int s = model_.defaultScene;
    if (s == -1) s = 0;
    if (s < 0 || std::size_t(s) >= model_.scenes.size())
      fail("the default scene is " + std::to_string(s) + " but the file has " +
           std::to_string(model_.scenes.size()) + " scenes");
    if (model_.scenes.size() > 1)
      warn("the file has " + std::to_string(model_.scenes.size()) + " scenes; scene " +
           std::to_string(s) + " is loaded");
    const std::string where =
        "scene " + std::to_string(s) + name_note(model_.scenes[std::size_t(s)].name);
    std::vector<unsigned char> listed(model_.nodes.size(), 0);
    for (int i : model_.scenes[std::size_t(s)].nodes) {
      if (i < 0 || std::size_t(i) >= model_.nodes.size())
        fail(where + " lists node " + std::to_string(i) + ", but the file has " +
             std::to_string(model_.nodes.size()) + " nodes");
      if (parent_[std::size_t(i)] != -1)
        fail(where + " lists " + node_label(i) + ", which is a child of node " +
             std::to_string(parent_[std::size_t(i)]) +
             " (it would be reached twice; a scene lists root nodes)");
      if (listed[std::size_t(i)])
        fail(where + " lists " + node_label(i) + " twice (it would be reached twice)");
      listed[std::size_t(i)] = 1;
      r.push_back(i);
    }
    return r;
  }

  glm::dmat4 local_transform(int i) const {
    const tinygltf::Node& n = model_.nodes[std::size_t(i)];
    auto check = [&](const std::vector<double>& v, const char* what, std::size_t len) {
      if (!v.empty() && v.size() != len)
        fail(node_label(i) + ": " + what + " has " + std::to_string(v.size()) +
             " numbers, not " + std::to_string(len));
      for (double d : v)
        if (!std::isfinite(d)) fail(node_label(i) + ": " + what + " is not finite");
    };
    check(n.matrix, "matrix", 16);
    if (!n.matrix.empty()) {
      glm::dmat4 m(1.0);
      for (int c = 0; c < 4; ++c)  // glTF matrices are column-major, as glm's
        for (int r = 0; r < 4; ++r) m[c][r] = n.matrix[std::size_t(4 * c + r)];
      if (std::abs(m[0][3]) > 1e-9 || std::abs(m[1][3]) > 1e-9 || std::abs(m[2][3]) > 1e-9 ||
          std::abs(m[3][3] - 1.0) > 1e-9)
        fail(node_label(i) + ": matrix is not affine (its last row is not 0 0 0 1)");
      return m;
    }
    check(n.translation, "translation", 3);
    check(n.rotation, "rotation", 4);
    check(n.scale, "scale", 3);
    glm::dvec3 t(0.0), s(1.0);
    if (!n.translation.empty()) t = {n.translation[0], n.translation[1], n.translation[2]};
    if (!n.scale.empty()) s = {n.scale[0], n.scale[1], n.scale[2]};
    double x = 0, y = 0, z = 0, w = 1;  // glTF stores the quaternion as (x, y, z, w)
    if (!n.rotation.empty()) {
      x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
      const double len = std::sqrt(x * x + y * y + z * z + w * w);
      if (!(len > 0.0)) fail(node_label(i) + ": rotation is the zero quaternion");
      // glTF asks for unit quaternions; writers round, so normalise rather than refuse.
      x /= len, y /= len, z /= len, w /= len;
    }
    // M = T·R·S; column j of R is the image of axis j.
    const glm::dmat3 r(1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y),
                       2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x),
                       2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y));
    glm::dmat4 m(1.0);
    for (int c = 0; c < 3; ++c) m[c] = glm::dvec4(r[c] * s[c], 0.0);
    m[3] = glm::dvec4(t, 1.0);
    return m;
  }

  // Depth first, children in file order, with an explicit stack (no recursion on file data).
  void traverse(const std::vector<int>& roots) {
    struct Item {
      int node;
      glm::dmat4 parent;
    };
    std::vector<Item> stack;
    for (auto it = roots.rbegin(); it != roots.rend(); ++it)
      stack.push_back({*it, glm::dmat4(1.0)});
    while (!stack.empty()) {
      const Item item = stack.back();
      stack.pop_back();
      const tinygltf::Node& n = model_.nodes[std::size_t(item.node)];
      const glm::dmat4 world = item.parent * local_transform(item.node);
      if (n.mesh != -1) add_instance(item.node, world);
      if (n.camera != -1) add_camera(item.node, world);
      for (auto it = n.children.rbegin(); it != n.children.rend(); ++it)
        stack.push_back({*it, world});
    }
  }

  // --- meshes -----------------------------------------------------------------------------------

  static std::string mode_name(int mode) {
    switch (mode) {
      case TINYGLTF_MODE_POINTS: return "0 (POINTS)";
      case TINYGLTF_MODE_LINE: return "1 (LINES)";
      case TINYGLTF_MODE_LINE_LOOP: return "2 (LINE_LOOP)";
      case TINYGLTF_MODE_LINE_STRIP: return "3 (LINE_STRIP)";
      case TINYGLTF_MODE_TRIANGLE_STRIP: return "5 (TRIANGLE_STRIP)";
      case TINYGLTF_MODE_TRIANGLE_FAN: return "6 (TRIANGLE_FAN)";
      default: return std::to_string(mode) + " (not a glTF mode)";
    }
  }

  const MeshData& mesh_data(int m) {
    if (auto it = meshes_.find(m); it != meshes_.end()) return it->second;
    const tinygltf::Mesh& mesh = model_.meshes[std::size_t(m)];
    MeshData d;
    std::size_t with_uv1 = 0, without_uv1 = 0;
    bool morph_warned = false;
    for (std::size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
      const tinygltf::Primitive& p = mesh.primitives[pi];
      const std::string where = mesh_label(m) + " primitive " + std::to_string(pi);
      if (p.mode != TINYGLTF_MODE_TRIANGLES)
        fail(where + ": mode " + mode_name(p.mode) +
             "; only TRIANGLES (4) primitives can be loaded");
      if (p.material < -1 ||
          (p.material >= 0 && std::size_t(p.material) >= model_.materials.size()))
        fail(where + ": material " + std::to_string(p.material) + " does not exist (the file has " +
             std::to_string(model_.materials.size()) + " materials)");
      if (!p.targets.empty() && !morph_warned) {
        warn(mesh_label(m) + ": morph targets ignored (the base positions are used)");
        morph_warned = true;
      }
      const auto pos = p.attributes.find("POSITION");
      if (pos == p.attributes.end()) {
        // glTF 2.0 §3.7.2.1: a primitive without positions is not rendered.
        warn(where + " has no POSITION and is skipped");
        continue;
      }
      const std::vector<glm::vec3> positions = reader_->positions(pos->second, where);
      const std::size_t nv = positions.size();
      if (d.positions.size() + nv > std::size_t(UINT32_MAX))
        fail(where + ": the mesh has more than 2³² vertices");
      std::vector<std::uint32_t> idx;
      if (p.indices != -1) {
        idx = reader_->indices(p.indices, where);
        for (std::size_t k = 0; k < idx.size(); ++k)
          if (idx[k] >= nv)
            fail(where + ": index " + std::to_string(k) + " (accessor " +
                 std::to_string(p.indices) + ") is " + std::to_string(idx[k]) +
                 ", past the vertex count " + std::to_string(nv) + " of its POSITION accessor " +
                 std::to_string(pos->second));
        if (idx.size() % 3 != 0)
          fail(where + ": " + std::to_string(idx.size()) +
               " indices is not a whole number of triangles");
      } else {
        if (nv % 3 != 0)
          fail(where + ": " + std::to_string(nv) +
               " vertices without indices is not a whole number of triangles");
        idx.resize(nv);
        for (std::size_t k = 0; k < nv; ++k) idx[k] = std::uint32_t(k);
      }
      const auto uv = p.attributes.find("TEXCOORD_1");
      if (uv != p.attributes.end()) {
        std::vector<glm::vec2> t = reader_->texcoords(uv->second, "TEXCOORD_1", where);
        if (t.size() != nv)
          fail(where + ": TEXCOORD_1 (accessor " + std::to_string(uv->second) + ") has " +
               std::to_string(t.size()) + " elements but POSITION has " + std::to_string(nv));
        d.uv1.insert(d.uv1.end(), t.begin(), t.end());
        ++with_uv1;
      } else {
        ++without_uv1;
      }
      const std::uint32_t base = std::uint32_t(d.positions.size());
      d.positions.insert(d.positions.end(), positions.begin(), positions.end());
      for (std::uint32_t i : idx) d.indices.push_back(base + i);
      d.face_material.insert(d.face_material.end(), idx.size() / 3, p.material);
    }
    // Lightmap coordinates are only useful over the whole surface: a mesh where some primitives
    // lack them loads without them (the rest of the file is still a valid scene to solve).
    d.has_uv1 = with_uv1 > 0 && without_uv1 == 0;
    if (with_uv1 > 0 && without_uv1 > 0)
      warn(mesh_label(m) + ": TEXCOORD_1 on " + std::to_string(with_uv1) + " of " +
           std::to_string(with_uv1 + without_uv1) +
           " primitives; lightmap coordinates dropped for the whole mesh");
    if (!d.has_uv1) d.uv1.clear();
    return meshes_.emplace(m, std::move(d)).first->second;
  }

  void add_instance(int node, const glm::dmat4& world) {
    const tinygltf::Node& n = model_.nodes[std::size_t(node)];
    if (n.mesh < 0 || std::size_t(n.mesh) >= model_.meshes.size())
      fail(node_label(node) + ": mesh " + std::to_string(n.mesh) +
           " does not exist (the file has " + std::to_string(model_.meshes.size()) + " meshes)");
    if (n.skin != -1)
      warn(node_label(node) + ": skin ignored (the mesh is placed by the node's transform)");
    const MeshData& d = mesh_data(n.mesh);
    if (d.indices.empty()) return;

    std::vector<glm::vec3> positions(d.positions.size());
    for (std::size_t i = 0; i < positions.size(); ++i)
      positions[i] = glm::vec3(world * glm::dvec4(glm::dvec3(d.positions[i]), 1.0));
    // A mirroring transform reverses the winding; swapping two corners restores it, so each face
    // still faces the physical side it faced in the mesh's frame.
    std::vector<std::uint32_t> indices = d.indices;
    if (glm::determinant(glm::dmat3(world)) < 0.0)
      for (std::size_t f = 0; f + 2 < indices.size(); f += 3)
        std::swap(indices[f + 1], indices[f + 2]);
    std::vector<std::uint32_t> materials(d.face_material.size());
    for (std::size_t f = 0; f < materials.size(); ++f) materials[f] = material(d.face_material[f]);

    const tinygltf::Mesh& mesh = model_.meshes[std::size_t(n.mesh)];
    MeshInput in;
    in.name = (n.name.empty() ? "node" + std::to_string(node) : n.name) + ":" +
              (mesh.name.empty() ? "mesh" + std::to_string(n.mesh) : mesh.name);
    in.positions = positions;
    in.indices = indices;
    in.materials = materials;
    if (d.has_uv1) in.uv1 = d.uv1;
    builder_.add_mesh(in);
  }

  // --- materials --------------------------------------------------------------------------------

  // Decodes image `src` (RGBA, 8 or 16 bits, by tinygltf's stb decoder) from the bytes the image
  // callback kept, after checking its declared size against max_image_texels.
  tinygltf::Image decode_image(int src, const std::string& tw) {
    tinygltf::Image img = model_.images[std::size_t(src)];
    std::string label = "image " + std::to_string(src) + name_note(img.name);
    if (!img.uri.empty()) label += " (uri '" + one_line(img.uri) + "')";
    if (auto it = images_.failures.find(src); it != images_.failures.end())
      fail(tw + ": " + label + " cannot be read: " + it->second);
    const auto enc = images_.encoded.find(src);
    if (enc == images_.encoded.end())
      fail(tw + ": " + label + " was not loaded (tinygltf could not read it; see its warnings)");
    const std::vector<unsigned char>& bytes = enc->second;
    int w = 0, h = 0, comp = 0;
    if (!stbi_info_from_memory(bytes.data(), int(bytes.size()), &w, &h, &comp))
      fail(tw + ": " + label + " did not decode: " +
           (stbi_failure_reason() ? stbi_failure_reason() : "stb does not read its format"));
    if (std::uint64_t(w) * std::uint64_t(h) > max_image_texels)
      fail(tw + ": " + label + " is " + std::to_string(w) + "×" + std::to_string(h) +
           " texels, more than the " + std::to_string(max_image_texels) +
           " that hrad decodes to average a texture");
    std::string message, warn_text;
    if (!tinygltf::LoadImageData(&img, src, &message, &warn_text, 0, 0, bytes.data(),
                                 int(bytes.size()), nullptr)) {
      message = one_line(message);
      fail(tw + ": " + label + " did not decode: " +
           (message.empty() ? std::string("stb could not decode it") : message));
    }
    return img;
  }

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

    const tinygltf::Image img = decode_image(src, tw);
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

  // The scene index of glTF material `i` (-1: the default material), added on first use so that
  // a material no mesh instance uses is neither read nor validated.
  std::uint32_t material(int i) {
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

  // --- cameras ----------------------------------------------------------------------------------

  void add_camera(int node, const glm::dmat4& world) {
    const tinygltf::Node& n = model_.nodes[std::size_t(node)];
    if (n.camera < 0 || std::size_t(n.camera) >= model_.cameras.size())
      fail(node_label(node) + ": camera " + std::to_string(n.camera) +
           " does not exist (the file has " + std::to_string(model_.cameras.size()) + " cameras)");
    const tinygltf::Camera& c = model_.cameras[std::size_t(n.camera)];
    if (c.type != "perspective") {
      warn(node_label(node) + ": " + c.type + " camera " + std::to_string(n.camera) +
           " skipped (hrad's cameras are perspective)");
      return;
    }
    Camera out;
    out.name = !c.name.empty() ? c.name
               : !n.name.empty() ? n.name
                                 : "camera " + std::to_string(n.camera);
    // A glTF camera looks down its local -Z with +Y up.
    const glm::dmat3 r(world);
    out.position = glm::vec3(world * glm::dvec4(0.0, 0.0, 0.0, 1.0));
    out.direction = glm::vec3(r * glm::dvec3(0.0, 0.0, -1.0));
    out.up = glm::vec3(r * glm::dvec3(0.0, 1.0, 0.0));
    out.yfov = float(c.perspective.yfov);
    // aspectRatio is optional (0 when absent); without it the image's own aspect applies, and
    // 1 is our stand-in.
    out.aspect = c.perspective.aspectRatio == 0.0 ? 1.0f : float(c.perspective.aspectRatio);
    builder_.add_camera(out);
  }

  std::filesystem::path path_;
  std::string source_;
  bool binary_ = false;
  tinygltf::Model model_;
  ImageLoadState images_;
  std::optional<AccessorReader> reader_;
  std::vector<int> parent_;
  SceneBuilder builder_;
  std::map<int, MeshData> meshes_;
  std::map<int, std::uint32_t> materials_;
  std::map<std::pair<int, bool>, glm::dvec3> texture_means_;
};

}  // namespace gltf

/// Loads a glTF 2.0 file (`.gltf` with external or data-URI buffers, or `.glb`) as a Scene named
/// after the file's stem.
///
/// What becomes of what:
/// - **Nodes** of the default scene (else scene 0; in a file without scenes, every root node),
///   their matrix or TRS composed down the tree in double precision. Positions are taken to world
///   space; under a mirroring transform (negative determinant) the winding is reversed back, so a
///   face keeps the physical side it faces.
/// - **Each node × mesh** is one Surface named "NODE:MESH" (unnamed ones "node3", "mesh2") with
///   all the mesh's TRIANGLES primitives, indexed (unsigned byte/short/int) or not, each face with
///   its primitive's material.
/// - **TEXCOORD_1** on every primitive of a mesh: Surface::uv1, per vertex. On only some of them:
///   dropped for that mesh, with a warning (lightmap coordinates must cover the whole surface).
/// - **Materials**: ρ = baseColorFactor.rgb × mean(baseColorTexture) × (1 − metallic), with
///   metallic = metallicFactor × mean(metallicRoughnessTexture.b) (glTF's c_diff; the texture is
///   linear, and metallicFactor defaults to 1 as in glTF); L_e = emissiveFactor ×
///   mean(emissiveTexture) × KHR_materials_emissive_strength.emissiveStrength (default 1); colour
///   textures are sRGB-decoded per texel before the mean; doubleSided is carried.
/// - **No material**: one "glTF default material" shared by all such primitives: ρ = 1, no
///   emission, one-sided.
/// - **Perspective cameras** on nodes: at the node's origin, looking down its -Z with +Y up; yfov;
///   aspectRatio, 1 when absent.
///
/// Ignored, with a warning: orthographic cameras, skins, morph targets, alphaMode, extensions the
/// file uses but does not require. Texture means are plain means over the texels (not weighted by
/// how the UVs cover the image); metallic and colour means are taken separately.
///
/// Throws InputError (source: the path) for a missing, unreadable or empty file, an extension other
/// than .gltf/.glb, a malformed GLB header (magic, version, truncation), a uri that names anything
/// but a regular file (a directory, device or FIFO is never opened), whatever tinygltf refuses,
/// an extension in extensionsRequired other than KHR_materials_emissive_strength, a node hierarchy
/// that is not a forest, primitives of another mode than TRIANGLES, accessors of the wrong type or
/// that read outside their bufferView or buffer (gltf_accessor.hpp), an index past its vertex
/// count, non-finite positions, a texture image that did not decode, metallic outside [0, 1], and
/// everything SceneBuilder refuses (ρ outside [0, 1], negative emission, bad cameras, an empty
/// scene). Each message names the element: mesh and primitive, accessor, material, node, image.
///
/// Warnings (what was ignored, and the builder's: degenerate faces dropped and such) are in the
/// Scene's report().warnings, one line each, starting with the path.
/// Thread-safe for different calls (no shared state).
inline Scene load_gltf(const std::filesystem::path& path) { return gltf::Loader(path).run(); }

}  // namespace hrad
