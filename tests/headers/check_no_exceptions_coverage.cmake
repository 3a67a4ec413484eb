# Fails when a header of the core (hrad/core, hrad/form_factor, hrad/hierarchical, hrad/classic,
# hrad/reconstruction, hrad/bake, hrad/discontinuity) or of hrad/embree, or one of their umbrella headers, is not
# included, directly or through other hrad headers, by tests/headers/no_exceptions.cpp: that file is
# the build of these parts with -fno-exceptions -fno-rtti, and a new header must not escape it.
# Run as: cmake -DINCLUDE_DIR=.../include -DSOURCE=.../no_exceptions.cpp -P this file
cmake_minimum_required(VERSION 3.25)  # a -P script sets its own policies (IN_LIST)
set(parts core form_factor hierarchical classic reconstruction bake discontinuity embree)
set(wanted "")
foreach(part IN LISTS parts)
  file(GLOB_RECURSE found RELATIVE "${INCLUDE_DIR}" "${INCLUDE_DIR}/hrad/${part}/*.hpp")
  list(APPEND wanted ${found})
  if(EXISTS "${INCLUDE_DIR}/hrad/${part}.hpp")
    list(APPEND wanted "hrad/${part}.hpp")
  endif()
endforeach()
if(NOT wanted)
  message(FATAL_ERROR "no headers found under ${INCLUDE_DIR}/hrad")
endif()

include("${CMAKE_CURRENT_LIST_DIR}/hrad_reach.cmake")
hrad_reached("${INCLUDE_DIR}" "${SOURCE}" seen problems)
if(problems)
  message(FATAL_ERROR "headers that are included but do not exist:${problems}")
endif()

set(missing "")
foreach(h IN LISTS wanted)
  if(NOT h IN_LIST seen)
    string(APPEND missing "\n  ${h}")
  endif()
endforeach()
list(LENGTH wanted n_wanted)
list(LENGTH seen n_seen)
if(missing)
  message(FATAL_ERROR "not built with -fno-exceptions -fno-rtti: ${SOURCE} reaches ${n_seen} hrad "
                      "headers, but not these (include them in their umbrella header, or there):"
                      "${missing}")
endif()
message(STATUS "${SOURCE} reaches all ${n_wanted} core and Embree headers (${n_seen} hrad headers)")
