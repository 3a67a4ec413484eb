hrad_add_test(test_classic SOURCES test_hemicube.cpp test_gathering.cpp LIBS hrad::core)
