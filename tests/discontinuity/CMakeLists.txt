# tests of hrad/discontinuity: the critical surfaces of an emitter and an occluder and their traces
# on a receiver, against the closed-form projections of a square plate under a square lamp, and
# where occluders touch or pierce a receiver.
hrad_add_test(test_discontinuity
  SOURCES test_wedge.cpp test_contact.cpp
  LIBS hrad::core)
