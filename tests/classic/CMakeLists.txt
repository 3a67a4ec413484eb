hrad_add_test(test_classic
  SOURCES test_hemicube.cpp test_gathering.cpp test_progressive_adaptive.cpp
  LIBS hrad::core)
if(HRAD_WITH_EMBREE AND HRAD_WITH_OPENMESH)
  hrad_add_test(test_classic_cornell SOURCES test_classic_cornell.cpp
                LIBS hrad::core hrad::embree hrad::openmesh)
endif()
