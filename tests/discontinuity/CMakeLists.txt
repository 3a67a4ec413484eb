# tests of hrad/discontinuity: the critical surfaces of an emitter and an occluder and their traces
# on a receiver, against the closed-form projections of a square plate under a square lamp, and
# where occluders touch or pierce a receiver; faces cut along segments into convex pieces.
hrad_add_test(test_discontinuity
  SOURCES test_wedge.cpp test_contact.cpp test_cut_polygon.cpp test_segment.cpp
  LIBS hrad::core)
