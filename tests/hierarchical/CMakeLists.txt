# tests of hrad/hierarchical: the hierarchical solver (with its clusters) against the closed forms of
# docs/reference/analytic_radiosity.md, and on the Cornell box (Embree visibility) against a Monte
# Carlo energy count, a fine reference solution and itself across thread counts.
hrad_add_test(test_hierarchical
  SOURCES test_closed_forms.cpp test_cornell.cpp test_extremes.cpp test_extremes_geometry.cpp
          test_clusters.cpp test_estimator.cpp test_hidden_links.cpp test_linear_irradiance.cpp
          test_oracle.cpp
  LIBS hrad::embree hrad::openmesh)
# Dynamic radiosity (set_transform, set_materials): a block moved in the Cornell box against full
# solves of the moved scene, moved back, across thread counts, and the transforms refused.
hrad_add_test(test_dynamic
  SOURCES test_dynamic.cpp
  LIBS hrad::embree hrad::openmesh)
