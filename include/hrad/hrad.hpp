// hrad::hrad: the whole library.
#pragma once

#include "hrad/core.hpp"
#include "hrad/embree.hpp"
#include "hrad/io.hpp"
#include "hrad/openmesh.hpp"
