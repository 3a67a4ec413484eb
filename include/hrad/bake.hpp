// Baking a solution into lightmaps (core: GLM only): rasterising a surface's lightmap charts,
// supersampled texels and padding. hrad/io/lightmaps.hpp writes them for a Scene.
#pragma once

#include "hrad/bake/lightmap.hpp"
