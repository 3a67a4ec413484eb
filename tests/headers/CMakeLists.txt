# Every public header compiles on its own (one translation unit each, nothing included before it),
# against only the target of its own folder: a core header that needed OpenMesh would fail here;
# the umbrella headers are checked by a script instead (check_umbrellas.cmake).
# And tests/headers/check_core_includes.cmake proves the core includes nothing but GLM and std.
set(_hrad_inc "${PROJECT_SOURCE_DIR}/include")
file(GLOB_RECURSE _headers RELATIVE "${_hrad_inc}" CONFIGURE_DEPENDS "${_hrad_inc}/hrad/*.hpp")

function(_hrad_header_target header out_target)
  # The folder decides the target: hrad/core, hrad/form_factor, hrad/hierarchical, hrad/classic,
  # hrad/reconstruction, hrad/bake, hrad/discontinuity -> core, hrad/X -> X; the umbrella
  # headers hrad/X.hpp -> X, hrad/hrad.hpp -> everything.
  string(REGEX REPLACE "^hrad/([^/.]+).*" "\\1" part "${header}")
  if(part STREQUAL "form_factor" OR part STREQUAL "core" OR part STREQUAL "hierarchical" OR
     part STREQUAL "classic" OR part STREQUAL "reconstruction" OR part STREQUAL "bake" OR
     part STREQUAL "discontinuity")
    set(part core)
  elseif(part STREQUAL "hrad" OR part STREQUAL "pipeline")
    set(part all)
  endif()
  set(${out_target} ${part} PARENT_SCOPE)
endfunction()

set(_parts_on core)
if(HRAD_WITH_OPENMESH)
  list(APPEND _parts_on openmesh)
endif()
if(HRAD_WITH_EMBREE)
  list(APPEND _parts_on embree)
endif()
if(HRAD_WITH_IO)
  list(APPEND _parts_on io)
endif()
# hrad/hrad.hpp is everything, so it compiles only in a build with every part.
if(HRAD_WITH_OPENMESH AND HRAD_WITH_EMBREE AND HRAD_WITH_IO)
  list(APPEND _parts_on all)
endif()

foreach(header IN LISTS _headers)
  _hrad_header_target("${header}" part)
  if(NOT part IN_LIST _parts_on)
    continue()
  endif()
  # The umbrella headers (hrad/X.hpp) hold only includes of headers compiled here, which
  # check_umbrellas.cmake proves: compiling them again would check nothing more.
  if(header MATCHES "^hrad/[^/]+\\.hpp$")
    continue()
  endif()
  string(MAKE_C_IDENTIFIER "${header}" id)
  set(src "${CMAKE_CURRENT_BINARY_DIR}/${id}.cpp")
  file(CONFIGURE OUTPUT "${src}" CONTENT "#include \"${header}\"\n#include \"${header}\"  // and twice: include guards\n")
  list(APPEND _sources_${part} "${src}")
endforeach()

foreach(part IN LISTS _parts_on)
  if(NOT _sources_${part})
    continue()
  endif()
  set(target hrad_headers_${part})
  add_library(${target} OBJECT ${_sources_${part}})
  if(part STREQUAL "all")
    target_link_libraries(${target} PRIVATE hrad::hrad hrad_warnings)
  else()
    target_link_libraries(${target} PRIVATE hrad::${part} hrad_warnings)
  endif()
endforeach()

add_test(NAME "headers: the umbrella headers hold only includes, and reach their whole folders"
         COMMAND ${CMAKE_COMMAND} -DINCLUDE_DIR=${_hrad_inc}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_umbrellas.cmake)

add_test(NAME "headers: core includes only GLM and the standard library"
         COMMAND ${CMAKE_COMMAND} -DINCLUDE_DIR=${_hrad_inc}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_core_includes.cmake)

# Game engines build with -fno-exceptions -fno-rtti. Every core and Embree header compiles so,
# and a solve built so runs and gives the furnace's closed form; its bad input goes to
# HRAD_ERROR_FAIL (core/error.hpp). The IO and OpenMesh parts need exceptions (tinygltf, OpenEXR
# and OpenMesh's readers report errors by them), so they are not in this build. no_exceptions.cpp
# includes the umbrella headers of the core and Embree; check_no_exceptions_coverage.cmake fails
# when a header of theirs is not reached from them, so none escapes this build.
if(HRAD_WITH_EMBREE AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_test(NAME "headers: the -fno-exceptions build includes every core and Embree header"
           COMMAND ${CMAKE_COMMAND} -DINCLUDE_DIR=${_hrad_inc}
                   -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/no_exceptions.cpp
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_exceptions_coverage.cmake)
  add_executable(hrad_no_exceptions no_exceptions.cpp)
  target_compile_options(hrad_no_exceptions PRIVATE -fno-exceptions -fno-rtti)
  target_link_libraries(hrad_no_exceptions PRIVATE hrad::embree hrad_warnings)
  add_test(NAME "headers: a solve built with -fno-exceptions -fno-rtti" COMMAND hrad_no_exceptions)
  add_test(NAME "headers: without exceptions, bad input goes to HRAD_ERROR_FAIL"
           COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:hrad_no_exceptions>;bad"
                   "-DEXPECT=engine log: hrad: EmbreeVisibility: a vertex has a non-finite coordinate"
                   -P ${PROJECT_SOURCE_DIR}/tests/expect_failure.cmake)
endif()
