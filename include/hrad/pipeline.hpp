// hrad's one-call path (needs every part: link hrad::hrad): bake() solves a scene and writes its
// pictures, glTF export, lightmaps and statistics; animate() moves a surface frame by frame.
#pragma once

#include "hrad/pipeline/animate.hpp"
#include "hrad/pipeline/bake.hpp"
#include "hrad/pipeline/peak_memory.hpp"
