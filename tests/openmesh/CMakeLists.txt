hrad_add_test(test_openmesh SOURCES test_scene_builder.cpp test_cornell_box.cpp LIBS hrad::openmesh)
