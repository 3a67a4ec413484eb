# tests of hrad/bake
hrad_add_test(test_bake SOURCES test_lightmap.cpp LIBS hrad::core)
if(HRAD_WITH_IO AND HRAD_WITH_EMBREE)
  hrad_add_test(test_bake_scene GLUE SOURCES test_lightmap_scene.cpp LIBS hrad::hrad)
endif()
