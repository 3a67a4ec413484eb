// hrad::core: everything that needs only GLM and the standard library.
#pragma once

#include "hrad/core/bounds.hpp"
#include "hrad/core/camera.hpp"
#include "hrad/core/check.hpp"
#include "hrad/core/color.hpp"
#include "hrad/core/executor.hpp"
#include "hrad/core/error.hpp"
#include "hrad/core/input_face.hpp"
#include "hrad/core/material.hpp"
#include "hrad/core/polygon.hpp"
#include "hrad/core/random.hpp"
#include "hrad/core/region_sampler.hpp"
#include "hrad/core/solve_status.hpp"
#include "hrad/core/traits.hpp"
#include "hrad/core/version.hpp"
#include "hrad/core/visibility.hpp"
#include "hrad/form_factor.hpp"
