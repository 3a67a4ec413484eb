# tests of hrad/io
hrad_add_test(test_io_gltf SOURCES test_gltf.cpp LIBS hrad::io)
