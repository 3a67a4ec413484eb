// hrad::embree: visibility by shadow rays and images by primary rays on Embree 3 (link the CMake
// target hrad::embree).
#pragma once

#include "hrad/embree/device.hpp"
#include "hrad/embree/tbb_executor.hpp"
#include "hrad/core.hpp"
#include "hrad/embree/discontinuities.hpp"
#include "hrad/embree/enclosure.hpp"
#include "hrad/embree/escape.hpp"
#include "hrad/embree/hemisphere_factors.hpp"
#include "hrad/embree/overlay.hpp"
#include "hrad/embree/path_reference.hpp"
#include "hrad/embree/render.hpp"
#include "hrad/embree/solvers.hpp"
#include "hrad/embree/visibility.hpp"
