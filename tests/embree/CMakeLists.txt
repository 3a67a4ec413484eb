# tests of hrad/embree
hrad_add_test(test_embree_visibility SOURCES test_visibility.cpp LIBS hrad::embree hrad::openmesh)
