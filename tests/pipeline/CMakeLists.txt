# tests of hrad/pipeline: the one-call bake() against the parts composed by hand
hrad_add_test(test_pipeline GLUE SOURCES test_bake.cpp test_animate.cpp LIBS hrad::hrad)
