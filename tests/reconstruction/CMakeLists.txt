hrad_add_test(test_reconstruction SOURCES test_vertex_radiosity.cpp test_cubic_patch.cpp
              LIBS hrad::core)
