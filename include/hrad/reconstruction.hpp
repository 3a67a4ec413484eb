// Reconstruction of a solved forest (core: GLM only): the policy and its two implementations,
// constant elements and smooth corner radiosities interpolated over the leaves (Gouraud).
#pragma once

#include "hrad/reconstruction/leaf_enclosure.hpp"
#include "hrad/reconstruction/policy.hpp"
#include "hrad/reconstruction/surface_radiance.hpp"
#include "hrad/reconstruction/vertex_radiosity.hpp"
