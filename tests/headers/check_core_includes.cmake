# Fails when a header of the core (hrad/core, hrad/form_factor, hrad/hierarchical, hrad/classic,
# hrad/reconstruction, hrad/bake, hrad/discontinuity) includes anything but
# the C++ standard library, GLM or another core header: a lightmapper that takes only hrad::core
# must not need OpenMesh, Embree or an image library.
file(GLOB_RECURSE core_headers "${INCLUDE_DIR}/hrad/core/*.hpp" "${INCLUDE_DIR}/hrad/form_factor/*.hpp"
     "${INCLUDE_DIR}/hrad/hierarchical/*.hpp" "${INCLUDE_DIR}/hrad/classic/*.hpp"
     "${INCLUDE_DIR}/hrad/reconstruction/*.hpp" "${INCLUDE_DIR}/hrad/bake/*.hpp"
     "${INCLUDE_DIR}/hrad/discontinuity/*.hpp")
list(APPEND core_headers "${INCLUDE_DIR}/hrad/core.hpp" "${INCLUDE_DIR}/hrad/form_factor.hpp"
     "${INCLUDE_DIR}/hrad/hierarchical.hpp" "${INCLUDE_DIR}/hrad/classic.hpp" "${INCLUDE_DIR}/hrad/reconstruction.hpp"
     "${INCLUDE_DIR}/hrad/bake.hpp" "${INCLUDE_DIR}/hrad/discontinuity.hpp")
set(bad "")
set(count 0)
foreach(h IN LISTS core_headers)
  if(NOT EXISTS "${h}")
    continue()
  endif()
  file(STRINGS "${h}" lines REGEX "^[ \t]*#[ \t]*include")
  foreach(line IN LISTS lines)
    math(EXPR count "${count} + 1")
    if(line MATCHES "#[ \t]*include[ \t]*\"(hrad/(core|form_factor|hierarchical|classic|reconstruction|bake|discontinuity)/[^\"]+|hrad/(core|form_factor|hierarchical|classic|reconstruction|bake|discontinuity)\\.hpp)\"")
      continue()
    elseif(line MATCHES "#[ \t]*include[ \t]*<glm/[^>]+>")
      continue()
    elseif(line MATCHES "#[ \t]*include[ \t]*<([a-z_0-9]+)>")
      continue()  # a standard header: no folder, no extension
    endif()
    string(APPEND bad "\n  ${h}: ${line}")
  endforeach()
endforeach()
if(bad)
  message(FATAL_ERROR "core headers include what the core may not:${bad}")
endif()
message(STATUS "checked ${count} includes of the core headers: GLM and std only")
