hrad_add_test(test_openmesh SOURCES test_scene_builder.cpp test_cornell_box.cpp LIBS hrad::openmesh)
# The discontinuity mesh needs Embree to find the segments and to solve the scenes it makes.
hrad_add_test(test_discontinuity_mesh SOURCES test_discontinuity_mesh.cpp
              LIBS hrad::openmesh hrad::embree)
