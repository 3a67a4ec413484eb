hrad_add_test(test_core SOURCES test_polygon.cpp test_check.cpp test_material.cpp test_input_face.cpp
              test_random.cpp test_region_sampler.cpp test_error_metrics.cpp
              test_coplanar_overlap.cpp test_coplanar_merge.cpp test_floating_origin.cpp
              test_shaft.cpp
              LIBS hrad::core)
