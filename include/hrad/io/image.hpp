// hrad::Image out (and back in): linear float EXR (hrad/io/exr.hpp) and tone-mapped sRGB PNG
// previews (hrad/io/png.hpp). The Image itself is in the core (hrad/core/image.hpp).
#pragma once

#include "hrad/core/image.hpp"
#include "hrad/io/exr.hpp"
#include "hrad/io/png.hpp"
