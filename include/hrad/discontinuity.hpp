// hrad::core's discontinuity meshing: the critical surfaces of emitters and occluders and their
// traces on receivers, and where occluders touch receivers (GLM only).
#pragma once

#include "hrad/discontinuity/contact.hpp"
#include "hrad/discontinuity/cut_polygon.hpp"
#include "hrad/discontinuity/segment.hpp"
#include "hrad/discontinuity/wedge.hpp"
