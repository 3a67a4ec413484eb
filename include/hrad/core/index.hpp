// Index types that do not convert into one another: an input face (an index into the faces a
// forest was built from, Scene::faces()) and a root patch (one side of one face: an index into
// PatchForest::roots()) are both small integers, and equal in a scene of one-sided faces, so
// passing one for the other would compile and be silently wrong as soon as a face is double-sided.
// Nodes stay the plain index of the forest's arena (PatchForest::nodes() and every per-node
// span), which neither type converts to.
//
//   const hrad::RootIndex r = forest.root_of_face(hrad::FaceIndex(face), back);
//   const std::uint32_t leaf = forest.locate(r, p);
#pragma once

#include <compare>
#include <cstdint>

namespace hrad {

/// A 32-bit index that only its own kind accepts: made explicitly from an integer, read back by
/// value(), compared with its kind alone.
template <class Tag>
class StrongIndex {
 public:
  constexpr StrongIndex() noexcept = default;
  constexpr explicit StrongIndex(std::uint32_t value) noexcept : value_(value) {}
  constexpr std::uint32_t value() const noexcept { return value_; }
  friend constexpr auto operator<=>(StrongIndex, StrongIndex) noexcept = default;

 private:
  std::uint32_t value_ = 0;
};

/// An input face: an index into the faces a forest or scene holds (Scene::faces()).
using FaceIndex = StrongIndex<struct FaceIndexTag>;
/// A root patch: an index into PatchForest::roots().
using RootIndex = StrongIndex<struct RootIndexTag>;

}  // namespace hrad
