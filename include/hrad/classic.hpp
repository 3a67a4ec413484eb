// The classic back end (core: GLM only): hemicube form factors, full-matrix gathering and
// progressive shooting on uniform meshes of the same patch forest the hierarchical solver uses.
#pragma once

#include "hrad/classic/hemicube.hpp"
