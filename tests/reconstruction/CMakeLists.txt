hrad_add_test(test_reconstruction SOURCES test_vertex_radiosity.cpp LIBS hrad::core)
