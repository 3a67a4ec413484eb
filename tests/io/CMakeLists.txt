# tests of hrad/io
hrad_add_test(test_io GLUE
              SOURCES test_gltf.cpp test_gltf_accessor.cpp test_gltf_guard.cpp test_gltf_material.cpp
                      test_gltf_export.cpp test_output_file.cpp test_image.cpp
              LIBS hrad::io)
# The floating origin end to end (glTF in, Embree solve and render, glTF out): everything.
if(HRAD_WITH_EMBREE)
  hrad_add_test(test_far_from_origin GLUE SOURCES test_far_from_origin.cpp LIBS hrad::hrad)
endif()
