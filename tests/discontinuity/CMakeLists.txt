# tests of hrad/discontinuity: the critical surfaces of an emitter and an occluder and their traces
# on a receiver, against the closed-form projections of a square plate under a square lamp.
hrad_add_test(test_discontinuity
  SOURCES test_wedge.cpp
  LIBS hrad::core)
