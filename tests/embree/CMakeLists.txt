# tests of hrad/embree
hrad_add_test(test_embree_visibility SOURCES test_visibility.cpp test_render.cpp test_enclosure.cpp
              test_path_reference.cpp test_escape.cpp test_discontinuities.cpp
              LIBS hrad::embree hrad::openmesh)
