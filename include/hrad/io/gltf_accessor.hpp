// Reading glTF accessors into arrays, checked by us. tinygltf parses the JSON and loads the
// buffers, but it checks no accessor against its bufferView and no bufferView against its buffer:
// reading through its structures as they come would read past the end of a buffer for any file
// that lies about its sizes. Everything here is checked before it is read or allocated.
#pragma once

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <tiny_gltf.h>

#include "hrad/core/error.hpp"

namespace hrad::gltf {

/// `s` with its control characters written as \xHH, for messages that quote the file's text.
inline std::string printable(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      static const char* const hex = "0123456789abcdef";
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 15];
    } else {
      out += c;
    }
  }
  return out;
}

/// " ('name')", or nothing for an unnamed element: error messages name elements by index and name.
inline std::string name_note(const std::string& name) {
  return name.empty() ? std::string() : " ('" + name + "')";
}

/// The glTF name of an accessor's component type, for messages.
inline std::string component_type_name(int t) {
  switch (t) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return "byte";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "unsigned byte";
    case TINYGLTF_COMPONENT_TYPE_SHORT: return "short";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "unsigned short";
    case TINYGLTF_COMPONENT_TYPE_INT: return "int";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "unsigned int";
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return "float";
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: return "double";
    default: return "component type " + std::to_string(t);
  }
}

/// The glTF name of an accessor's element type, for messages.
inline std::string type_name(int t) {
  switch (t) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT2: return "MAT2";
    case TINYGLTF_TYPE_MAT3: return "MAT3";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
    default: return "type " + std::to_string(t);
  }
}

/// Little-endian loads (glTF's byte order) that do not depend on the host's order or alignment.
template <class U>
U load_le(const unsigned char* p) {
  static_assert(sizeof(U) <= 4);
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < sizeof(U); ++i) v |= std::uint32_t(p[i]) << (8 * i);
  return static_cast<U>(v);
}
inline float load_float(const unsigned char* p) {
  return std::bit_cast<float>(load_le<std::uint32_t>(p));
}

/// Bytes of a buffer, checked to lie inside it.
struct ByteRange {
  const unsigned char* data = nullptr;
  std::size_t size = 0;
};

/// Reads the accessors of one loaded model. Every error is an InputError whose source is `source`
/// (the file) and whose message starts with the `where` the caller gives (e.g. "mesh 2 ('chair')
/// primitive 0") and names the accessor, its role and the bufferView or buffer at fault.
///
/// What is checked: the accessor, bufferView and buffer indices; the element type and component
/// type the role allows; byteStride ≥ the element size; that byteOffset + stride·(count−1) +
/// element size fits in the bufferView and the bufferView in its buffer (in arithmetic that cannot
/// overflow, and before anything is allocated, so a count of 10⁹ over a small buffer is refused).
/// Sparse accessors are supported (indices of unsigned byte/short/int, values tightly packed).
/// An accessor without a bufferView is zeros (glTF 2.0 §3.6.2), with its sparse substitutions;
/// since such an accessor stores nothing, its count may not exceed the total bytes of the file's
/// buffers (a larger count can only come from a corrupt file, and would make us allocate for
/// data the file does not contain).
class AccessorReader {
 public:
  AccessorReader(const tinygltf::Model& model, std::string source)
      : model_(model), source_(std::move(source)) {
    for (const tinygltf::Buffer& b : model_.buffers) total_buffer_bytes_ += b.data.size();
  }

  /// POSITION: VEC3 of float, every coordinate finite.
  std::vector<glm::vec3> positions(int accessor, const std::string& where) const {
    const std::string what = describe(accessor, "POSITION", where);
    const tinygltf::Accessor& a = get(accessor, what);
    if (a.type != TINYGLTF_TYPE_VEC3 || a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
      fail(what + " is " + type_name(a.type) + " of " + component_type_name(a.componentType) +
           "; POSITION must be VEC3 of float");
    std::vector<glm::vec3> out = gather<glm::vec3>(a, what, 12, [](const unsigned char* p) {
      return glm::vec3(load_float(p), load_float(p + 4), load_float(p + 8));
    });
    for (std::size_t i = 0; i < out.size(); ++i) {
      const glm::vec3& v = out[i];
      if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
        fail(what + ": element " + std::to_string(i) + " is not finite (" + std::to_string(v.x) +
             ", " + std::to_string(v.y) + ", " + std::to_string(v.z) + ")");
    }
    return out;
  }

  /// Vertex indices: SCALAR of unsigned byte, short or int (not normalized).
  std::vector<std::uint32_t> indices(int accessor, const std::string& where) const {
    const std::string what = describe(accessor, "indices", where);
    const tinygltf::Accessor& a = get(accessor, what);
    const std::size_t size = index_size(a.componentType);
    if (a.type != TINYGLTF_TYPE_SCALAR || size == 0 || a.normalized)
      fail(what + " is " + type_name(a.type) + " of " + (a.normalized ? "normalized " : "") +
           component_type_name(a.componentType) +
           "; indices must be SCALAR of unsigned byte, short or int");
    return gather<std::uint32_t>(a, what, size, [size](const unsigned char* p) {
      return read_index(p, size);
    });
  }

  /// Texture coordinates (`role` is "TEXCOORD_1" etc.): VEC2 of float, or of normalized unsigned
  /// byte or short (mapped to [0, 1]).
  std::vector<glm::vec2> texcoords(int accessor, const std::string& role,
                                   const std::string& where) const {
    const std::string what = describe(accessor, role, where);
    const tinygltf::Accessor& a = get(accessor, what);
    const int ct = a.componentType;
    const bool fl = ct == TINYGLTF_COMPONENT_TYPE_FLOAT;
    const bool ub = ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && a.normalized;
    const bool us = ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT && a.normalized;
    if (a.type != TINYGLTF_TYPE_VEC2 || !(fl || ub || us))
      fail(what + " is " + type_name(a.type) + " of " + (a.normalized ? "normalized " : "") +
           component_type_name(ct) + "; " + role +
           " must be VEC2 of float, or of normalized unsigned byte or short");
    std::vector<glm::vec2> out;
    if (fl) {
      out = gather<glm::vec2>(a, what, 8, [](const unsigned char* p) {
        return glm::vec2(load_float(p), load_float(p + 4));
      });
    } else if (ub) {
      out = gather<glm::vec2>(a, what, 2, [](const unsigned char* p) {
        return glm::vec2(float(p[0]) / 255.0f, float(p[1]) / 255.0f);
      });
    } else {
      out = gather<glm::vec2>(a, what, 4, [](const unsigned char* p) {
        return glm::vec2(float(load_le<std::uint16_t>(p)) / 65535.0f,
                         float(load_le<std::uint16_t>(p + 2)) / 65535.0f);
      });
    }
    for (std::size_t i = 0; i < out.size(); ++i)
      if (!std::isfinite(out[i].x) || !std::isfinite(out[i].y))
        fail(what + ": element " + std::to_string(i) + " is not finite");
    return out;
  }

  /// The bytes of bufferView `view`, checked to lie inside its buffer. `what` begins the message.
  ByteRange buffer_view(int view, const std::string& what) const {
    if (view < 0 || std::size_t(view) >= model_.bufferViews.size())
      fail(what + " refers to bufferView " + std::to_string(view) + ", but the file has " +
           std::to_string(model_.bufferViews.size()) + " bufferViews");
    const tinygltf::BufferView& v = model_.bufferViews[std::size_t(view)];
    const std::string bv = "bufferView " + std::to_string(view) + name_note(v.name);
    if (v.buffer < 0 || std::size_t(v.buffer) >= model_.buffers.size())
      fail(what + ": " + bv + " refers to buffer " + std::to_string(v.buffer) +
           ", but the file has " + std::to_string(model_.buffers.size()) + " buffers");
    const tinygltf::Buffer& b = model_.buffers[std::size_t(v.buffer)];
    // Written so that no sum can overflow: byteOffset and byteLength come from the file.
    if (v.byteOffset > b.data.size() || v.byteLength > b.data.size() - v.byteOffset)
      fail(what + ": " + bv + " (byteOffset " + std::to_string(v.byteOffset) + ", byteLength " +
           std::to_string(v.byteLength) + ") reaches past the end of buffer " +
           std::to_string(v.buffer) + name_note(b.name) + " (" + std::to_string(b.data.size()) +
           " bytes)");
    return {b.data.data() + v.byteOffset, v.byteLength};
  }

 private:
  [[noreturn]] void fail(const std::string& detail) const { throw InputError(source_, detail); }

  std::string describe(int accessor, const std::string& role, const std::string& where) const {
    std::string s = where + ": accessor " + std::to_string(accessor);
    if (accessor >= 0 && std::size_t(accessor) < model_.accessors.size())
      s += name_note(model_.accessors[std::size_t(accessor)].name);
    return s + " (" + role + ")";
  }

  const tinygltf::Accessor& get(int accessor, const std::string& what) const {
    if (accessor < 0 || std::size_t(accessor) >= model_.accessors.size())
      fail(what + " does not exist: the file has " + std::to_string(model_.accessors.size()) +
           " accessors");
    return model_.accessors[std::size_t(accessor)];
  }

  static std::size_t index_size(int component_type) {
    switch (component_type) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return 4;
      default: return 0;
    }
  }

  static std::uint32_t read_index(const unsigned char* p, std::size_t size) {
    if (size == 1) return p[0];
    if (size == 2) return load_le<std::uint16_t>(p);
    return load_le<std::uint32_t>(p);
  }

  // True when `count` elements of `elem` bytes, `stride` apart from `offset`, fit in `length`
  // bytes; no intermediate value can overflow.
  static bool fits(std::size_t offset, std::size_t count, std::size_t stride, std::size_t elem,
                   std::size_t length) {
    if (count == 0) return offset <= length;
    if (offset > length || elem > length - offset) return false;
    return count - 1 <= (length - offset - elem) / stride;
  }

  // Decodes every element of `a` with `decode(const unsigned char* element)`; the caller has
  // checked the element type, and `elem` is the element size in bytes.
  template <class T, class Decode>
  std::vector<T> gather(const tinygltf::Accessor& a, const std::string& what, std::size_t elem,
                        Decode decode) const {
    const std::size_t n = a.count;
    std::vector<T> out;
    if (a.bufferView != -1) {  // -1: no bufferView, all zeros; any other value is checked
      const ByteRange view = buffer_view(a.bufferView, what);
      const tinygltf::BufferView& bv = model_.bufferViews[std::size_t(a.bufferView)];
      const std::size_t stride = bv.byteStride != 0 ? bv.byteStride : elem;
      if (stride < elem)
        fail(what + ": byteStride " + std::to_string(stride) + " of bufferView " +
             std::to_string(a.bufferView) + " is smaller than the element size " +
             std::to_string(elem));
      if (!fits(a.byteOffset, n, stride, elem, view.size))
        fail(what + " reads past the end of bufferView " + std::to_string(a.bufferView) +
             name_note(bv.name) + ": count " + std::to_string(n) + " × stride " +
             std::to_string(stride) + " from byteOffset " + std::to_string(a.byteOffset) +
             " (element size " + std::to_string(elem) + ") does not fit in its " +
             std::to_string(view.size) + " bytes");
      out.reserve(n);
      const unsigned char* p = view.data + a.byteOffset;
      for (std::size_t i = 0; i < n; ++i, p += stride) out.push_back(decode(p));
    } else {
      if (n > total_buffer_bytes_)
        fail(what + " has no bufferView (all zeros) and count " + std::to_string(n) +
             ", more than the " + std::to_string(total_buffer_bytes_) +
             " bytes of the file's buffers: the file is corrupt");
      const unsigned char zeros[16] = {};
      out.assign(n, decode(zeros));
    }
    if (a.sparse.isSparse) apply_sparse(a, what, elem, decode, out);
    return out;
  }

  template <class T, class Decode>
  void apply_sparse(const tinygltf::Accessor& a, const std::string& what, std::size_t elem,
                    Decode& decode, std::vector<T>& out) const {
    const std::string sw = what + " sparse";
    if (a.sparse.count < 1 || std::size_t(a.sparse.count) > out.size())
      fail(sw + " count " + std::to_string(a.sparse.count) + " is not in [1, count " +
           std::to_string(out.size()) + "]");
    const std::size_t n = std::size_t(a.sparse.count);
    const std::size_t isize = index_size(a.sparse.indices.componentType);
    if (isize == 0)
      fail(sw + " indices are " + component_type_name(a.sparse.indices.componentType) +
           "; they must be unsigned byte, short or int");
    const ByteRange iv = buffer_view(a.sparse.indices.bufferView, sw + " indices");
    const ByteRange vv = buffer_view(a.sparse.values.bufferView, sw + " values");
    const int ioff = a.sparse.indices.byteOffset, voff = a.sparse.values.byteOffset;
    if (ioff < 0 || !fits(std::size_t(ioff), n, isize, isize, iv.size))
      fail(sw + " indices (" + std::to_string(n) + " from byteOffset " + std::to_string(ioff) +
           ") read past the end of bufferView " + std::to_string(a.sparse.indices.bufferView));
    if (voff < 0 || !fits(std::size_t(voff), n, elem, elem, vv.size))
      fail(sw + " values (" + std::to_string(n) + " from byteOffset " + std::to_string(voff) +
           ") read past the end of bufferView " + std::to_string(a.sparse.values.bufferView));
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t i = read_index(iv.data + std::size_t(ioff) + k * isize, isize);
      if (i >= out.size())
        fail(sw + " index " + std::to_string(k) + " is " + std::to_string(i) +
             ", past the accessor's count " + std::to_string(out.size()));
      out[i] = decode(vv.data + std::size_t(voff) + k * elem);
    }
  }

  const tinygltf::Model& model_;
  std::string source_;
  std::size_t total_buffer_bytes_ = 0;
};

}  // namespace hrad::gltf
