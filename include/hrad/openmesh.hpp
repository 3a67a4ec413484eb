// hrad::openmesh: scenes of surfaces held as OpenMesh meshes.
#pragma once

#include "hrad/core.hpp"
#include "hrad/openmesh/cornell_box.hpp"
#include "hrad/openmesh/discontinuity_mesh.hpp"
#include "hrad/openmesh/mesh.hpp"
#include "hrad/openmesh/scene.hpp"
#include "hrad/openmesh/scene_builder.hpp"
