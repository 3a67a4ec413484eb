// Smooth reconstruction of a solved forest (core: GLM only): corner radiosities, and bilinear
// (Gouraud) interpolation over the leaves.
#pragma once

#include "hrad/reconstruction/vertex_radiosity.hpp"
