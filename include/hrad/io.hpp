// hrad::io: scene files in (glTF 2.0), images out.
#pragma once

#include "hrad/io/atomic_file.hpp"
#include "hrad/io/gltf.hpp"
#include "hrad/io/load_scene.hpp"
#include "hrad/openmesh.hpp"
