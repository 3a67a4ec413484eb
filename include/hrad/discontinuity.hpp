// hrad::core's discontinuity meshing: the critical surfaces of emitters and occluders and their
// traces on receivers (GLM only).
#pragma once

#include "hrad/discontinuity/wedge.hpp"
