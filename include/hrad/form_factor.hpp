// hrad/form_factor: the form-factor estimators, exact and approximate, with no visibility.
#pragma once

#include "hrad/form_factor/area_quadrature.hpp"
#include "hrad/form_factor/gauss_legendre.hpp"
#include "hrad/form_factor/point_disk.hpp"
#include "hrad/form_factor/point_polygon.hpp"
