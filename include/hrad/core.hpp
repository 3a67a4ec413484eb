// hrad::core: everything that needs only GLM and the standard library.
#pragma once

#include "hrad/core/bounds.hpp"
#include "hrad/core/camera.hpp"
#include "hrad/core/check.hpp"
#include "hrad/core/error.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/material.hpp"
#include "hrad/core/polygon.hpp"
#include "hrad/core/random.hpp"
#include "hrad/core/region_sampler.hpp"
#include "hrad/core/version.hpp"
#include "hrad/form_factor.hpp"
