// Reading a glTF 2.0 file through tinygltf 2.7 behind guards: tinygltf reads what a file claims
// without checking it (an image's bufferView past its buffer, a uri naming a FIFO or directory,
// integer fields it silently truncates, JSON nested deep enough to overflow its recursive parser),
// so everything it would trust is checked first, its file and image callbacks are replaced by ones
// that check, and its messages are made fit to print. What the model means, as a Scene, is
// gltf.hpp's business (docs/design.md, "The data flow").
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
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <stb_image.h>
#include <tiny_gltf.h>

#include "hrad/core/check.hpp"
#include "hrad/core/error.hpp"
#include "hrad/io/gltf_accessor.hpp"

namespace hrad::gltf {

/// The extensions a file may list in extensionsRequired. KHR_materials_emissive_strength is read;
/// any other required extension changes what the file means in a way we would silently get wrong.
inline constexpr const char* supported_required_extensions[] = {"KHR_materials_emissive_strength"};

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
/// images a material of ours uses are (GuardedFile::decode_image), after their size is checked, so an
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

/// How one_line() shortens a word of a message. A message that names a file must name it, and
/// tinygltf's name a file by the path it tried (its directory joined to the uri), followed by what
/// went wrong: such a word is kept whole up to `max_word` characters (4096, Linux's PATH_MAX: the
/// longest path the OS resolves, so any path a load could have opened), and past that keeps its
/// first `head` characters and its last `tail` (256, more than NAME_MAX's 255: the file's whole
/// name and what is joined to it). A data URI, which tinygltf quotes whole when it fails to decode
/// one, says what it is in its first characters and is base64 after them: past `max_data_uri` it
/// keeps only its head.
struct MessageWordLimits {
  std::size_t max_word = 4096;
  std::size_t max_data_uri = 120;
  std::size_t head = 60;
  std::size_t tail = 256;
};

/// `word` shortened as MessageWordLimits says, the cut marked "...(N characters)" with N the
/// word's length. Cuts fall between UTF-8 characters.
inline std::string shorten_word(const std::string& word, const MessageWordLimits& lim = {}) {
  const auto continuation = [&](std::size_t i) {
    return i < word.size() && (static_cast<unsigned char>(word[i]) & 0xC0u) == 0x80u;
  };
  constexpr std::string_view quotes = "'\"([";  // a data URI may be quoted: 'data:...'
  std::size_t lead = 0;
  while (lead < 2 && lead < word.size() && quotes.find(word[lead]) != std::string_view::npos) ++lead;
  const bool data_uri = word.compare(lead, 5, "data:") == 0;
  if (word.size() <= (data_uri ? lim.max_data_uri : lim.max_word)) return word;
  std::size_t head = std::min(lim.head, word.size());
  while (head > 0 && continuation(head)) --head;
  const std::string mark = "...(" + std::to_string(word.size()) + " characters)";
  if (data_uri) return word.substr(0, head) + mark;
  std::size_t from = word.size() - std::min(lim.tail, word.size() - head);
  while (from < word.size() && continuation(from)) ++from;
  return word.substr(0, head) + mark + "..." + word.substr(from);
}

/// Joins tinygltf's newline-separated messages into one line, writes other control characters as
/// \xHH (a %-decoded uri can hold a NUL, which would end the message where it is printed), and
/// shortens words that are too long to read (shorten_word).
inline std::string one_line(const std::string& s) {
  std::string out, word;
  auto flush = [&] {
    out += shorten_word(word);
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

/// Runs `f` (a load) and returns what it returns, with the detail of any InputError it throws
/// made printable: messages quote the file's names, which JSON lets hold any character, and a
/// "\u0000" in a mesh's name would end the message where it is printed, a newline split it.
template <class F>
auto with_printable_errors(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const InputError& e) {
    const std::string detail = printable(e.detail());
    if (detail == e.detail()) throw;
    throw InputError(e.source(), detail);
  }
}

/// A glTF file as tinygltf parsed it, behind the guards: the file itself checked (a regular file,
/// its extension, its size, the GLB header), its JSON checked (nesting depth; every index and size
/// field a whole number in range), tinygltf's file and image callbacks replaced by the ones above,
/// its messages made one line, and then the model's asset version and required extensions checked.
/// Images are not decoded until decode_image() is asked for one.
///
/// Every error is an InputError whose source is the path. Not copyable or movable (tinygltf's
/// image callback holds the address of the model while it parses).
class GuardedFile {
 public:
  explicit GuardedFile(const std::filesystem::path& path) : path_(path), source_(path.string()) {
    check_file();
    parse();
    check_model();
  }
  GuardedFile(const GuardedFile&) = delete;
  GuardedFile& operator=(const GuardedFile&) = delete;

  const std::filesystem::path& path() const { return path_; }
  /// The path as errors and warnings name it.
  const std::string& source() const { return source_; }
  const tinygltf::Model& model() const { return model_; }
  /// What tinygltf warned of and the extensions that are used but ignored, one line each (without
  /// the path).
  const std::vector<std::string>& warnings() const { return warnings_; }

  /// Decodes image `src` (RGBA, 8 or 16 bits, by tinygltf's stb decoder) from the bytes the image
  /// callback kept, after checking its declared size against max_image_texels. `where` starts
  /// each message (e.g. "material 0 baseColorTexture: texture 1").
  tinygltf::Image decode_image(int src, const std::string& where) const {
    HRAD_CHECK_MSG(src >= 0 && std::size_t(src) < model_.images.size(),
                   "decode_image: image " << src << " of " << model_.images.size());
    tinygltf::Image img = model_.images[std::size_t(src)];
    std::string label = "image " + std::to_string(src) + name_note(img.name);
    if (!img.uri.empty()) label += " (uri '" + one_line(img.uri) + "')";
    if (auto it = images_.failures.find(src); it != images_.failures.end())
      fail(where + ": " + label + " cannot be read: " + it->second);
    const auto enc = images_.encoded.find(src);
    if (enc == images_.encoded.end())
      fail(where + ": " + label + " was not loaded (tinygltf could not read it; see its warnings)");
    const std::vector<unsigned char>& bytes = enc->second;
    int w = 0, h = 0, comp = 0;
    if (!stbi_info_from_memory(bytes.data(), int(bytes.size()), &w, &h, &comp))
      fail(where + ": " + label + " did not decode: " +
           (stbi_failure_reason() ? stbi_failure_reason() : "stb does not read its format"));
    if (std::uint64_t(w) * std::uint64_t(h) > max_image_texels)
      fail(where + ": " + label + " is " + std::to_string(w) + "×" + std::to_string(h) +
           " texels, more than the " + std::to_string(max_image_texels) +
           " that hrad decodes to average a texture");
    std::string message, warn_text;
    if (!tinygltf::LoadImageData(&img, src, &message, &warn_text, 0, 0, bytes.data(),
                                 int(bytes.size()), nullptr)) {
      message = one_line(message);
      fail(where + ": " + label + " did not decode: " +
           (message.empty() ? std::string("stb could not decode it") : message));
    }
    return img;
  }

 private:
  [[noreturn]] void fail(const std::string& detail) const { throw InputError(source_, detail); }
  void warn(const std::string& w) { warnings_.push_back(w); }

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

  std::filesystem::path path_;
  std::string source_;
  bool binary_ = false;
  tinygltf::Model model_;
  ImageLoadState images_;
  std::vector<std::string> warnings_;
};

}  // namespace hrad::gltf
