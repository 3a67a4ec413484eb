// One entry point for every scene source the command line accepts.
#pragma once

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>
#include <string>

#include "hrad/core/error.hpp"
#include "hrad/core/solve_status.hpp"
#include "hrad/io/gltf.hpp"
#include "hrad/openmesh/cornell_box.hpp"

namespace hrad {

/// The names of the built-in scenes.
inline constexpr const char* builtin_scene_names[] = {"cornell"};

/// Loads a scene by name, as load_scene(name_or_path) below, with load_gltf's progress (the
/// built-in scene reports nothing); returns nothing when progress returned false.
inline std::optional<Scene> load_scene(const std::string& name_or_path,
                                       const ProgressCallback& progress) {
  if (name_or_path == "cornell") return cornell_box();
  const std::filesystem::path path(name_or_path);
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext != ".gltf" && ext != ".glb")
    throw InputError(name_or_path,
                     "not a scene: expected a .gltf or .glb file, or the built-in 'cornell'");
  return load_gltf(path, progress);
}

/// Loads a scene by name: `cornell` is the built-in Cornell box; anything else is a path to a
/// .gltf or .glb file. Throws InputError naming the source when it cannot.
inline Scene load_scene(const std::string& name_or_path) {
  return *load_scene(name_or_path, {});
}

}  // namespace hrad
