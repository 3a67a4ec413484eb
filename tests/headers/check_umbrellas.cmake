# The umbrella headers (hrad/X.hpp beside the folder hrad/X/, and hrad/hrad.hpp) hold nothing but
# #pragma once and includes of hrad headers, and each reaches, directly or through the headers it
# includes, every header of its folder (hrad/hrad.hpp: every header). Each header they include is
# compiled on its own by the header checks, so an umbrella of nothing else is self-contained too,
# and these are not compiled again (they were 53 s of the build's CPU time, hrad/hrad.hpp 12 s).
# Run as: cmake -DINCLUDE_DIR=.../include -P this file
cmake_minimum_required(VERSION 3.25)  # a -P script sets its own policies (IN_LIST)
file(GLOB umbrellas RELATIVE "${INCLUDE_DIR}" "${INCLUDE_DIR}/hrad/*.hpp")
if(NOT umbrellas)
  message(FATAL_ERROR "no umbrella headers found under ${INCLUDE_DIR}/hrad")
endif()

include("${CMAKE_CURRENT_LIST_DIR}/hrad_reach.cmake")

set(problems "")
foreach(u IN LISTS umbrellas)
  # Nothing but blank lines, comments, #pragma once and #include "hrad/...".
  file(STRINGS "${INCLUDE_DIR}/${u}" lines)
  set(has_pragma FALSE)
  foreach(line IN LISTS lines)
    if(line MATCHES "^[ \t]*$" OR line MATCHES "^[ \t]*//" OR
       line MATCHES "^[ \t]*#[ \t]*include[ \t]*\"hrad/[^\"]+\"[ \t]*(//.*)?$")
      continue()
    endif()
    if(line MATCHES "^[ \t]*#[ \t]*pragma[ \t]+once[ \t]*$")
      set(has_pragma TRUE)
      continue()
    endif()
    string(APPEND problems "\n  ${u}: holds more than includes: ${line}")
  endforeach()
  if(NOT has_pragma)
    string(APPEND problems "\n  ${u}: no #pragma once")
  endif()

  hrad_reached("${INCLUDE_DIR}" "${INCLUDE_DIR}/${u}" seen missing_headers)
  string(APPEND problems "${missing_headers}")

  string(REGEX REPLACE "\\.hpp$" "" folder "${u}")
  if(u STREQUAL "hrad/hrad.hpp")
    file(GLOB_RECURSE wanted RELATIVE "${INCLUDE_DIR}" "${INCLUDE_DIR}/hrad/*.hpp")
    list(REMOVE_ITEM wanted "${u}")
  elseif(IS_DIRECTORY "${INCLUDE_DIR}/${folder}")
    file(GLOB_RECURSE wanted RELATIVE "${INCLUDE_DIR}" "${INCLUDE_DIR}/${folder}/*.hpp")
  else()
    string(APPEND problems "\n  ${u}: no folder ${folder}/ beside it")
    continue()
  endif()
  foreach(h IN LISTS wanted)
    if(NOT h IN_LIST seen)
      string(APPEND problems "\n  ${u} does not reach ${h}")
    endif()
  endforeach()
endforeach()

list(LENGTH umbrellas n)
if(problems)
  message(FATAL_ERROR "umbrella headers:${problems}")
endif()
message(STATUS "${n} umbrella headers: only includes, each reaching every header of its folder")
