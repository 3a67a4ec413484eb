// hrad::io: scene files in (glTF 2.0), images out.
#pragma once

#include "hrad/io/exr.hpp"
#include "hrad/io/gltf.hpp"
#include "hrad/io/gltf_accessor.hpp"
#include "hrad/io/gltf_export.hpp"
#include "hrad/io/gltf_guard.hpp"
#include "hrad/io/gltf_material.hpp"
#include "hrad/io/image.hpp"
#include "hrad/io/lightmaps.hpp"
#include "hrad/io/load_scene.hpp"
#include "hrad/io/output_file.hpp"
#include "hrad/io/output_path.hpp"
#include "hrad/io/output_target.hpp"
#include "hrad/io/png.hpp"
#include "hrad/io/statistics_json.hpp"
#include "hrad/openmesh.hpp"
