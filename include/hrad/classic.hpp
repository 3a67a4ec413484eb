// The classic back end (core: GLM only): hemicube form factors, full-matrix gathering and
// progressive shooting on uniform meshes of the same patch forest the hierarchical solver uses.
#pragma once

#include "hrad/classic/element_mesh.hpp"
#include "hrad/classic/gathering.hpp"
#include "hrad/classic/hemicube.hpp"
#include "hrad/classic/progressive.hpp"
#include "hrad/classic/statistics.hpp"
#include "hrad/classic/uniform_mesh.hpp"
