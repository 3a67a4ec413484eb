hrad_add_test(test_classic SOURCES test_hemicube.cpp LIBS hrad::core)
