// hrad::hrad: the whole library (needs every part: OpenMesh, Embree and the io libraries).
#pragma once

#include "hrad/core.hpp"
#include "hrad/embree.hpp"
#include "hrad/io.hpp"
#include "hrad/openmesh.hpp"
#include "hrad/pipeline.hpp"
