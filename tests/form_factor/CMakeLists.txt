# tests of hrad/form_factor: the point-to-polygon and point-to-disk factors, clipping, Gauss-Legendre
# rules and the area-to-area quadrature, against the closed forms of docs/reference/view_factors.md.
hrad_add_test(test_form_factor
  SOURCES test_point_polygon.cpp test_point_disk.cpp test_area_quadrature.cpp
  LIBS hrad::core)
