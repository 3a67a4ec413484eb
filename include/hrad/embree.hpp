// hrad::embree: visibility by shadow rays on Embree 3 (link the CMake target hrad::embree).
#pragma once

#include "hrad/embree/device.hpp"
#include "hrad/core.hpp"
#include "hrad/embree/visibility.hpp"
