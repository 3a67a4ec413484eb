# Tests mirror include/hrad/: tests/core for hrad/core, tests/embree for hrad/embree, and so on.
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(hrad_catch_main STATIC catch_main.cpp)
target_link_libraries(hrad_catch_main PUBLIC Catch2::Catch2)
target_compile_features(hrad_catch_main PUBLIC cxx_std_20)

# hrad_add_test(NAME SOURCES a.cpp ... LIBS hrad::core ...): one Catch2 program, each of its test
# cases a CTest test. Test data lives in tests/data (HRAD_TEST_DATA_DIR) and the tests write their
# own files under the build tree (HRAD_TEST_OUTPUT_DIR).
function(hrad_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE hrad_catch_main hrad_warnings ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE
    HRAD_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    HRAD_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/out")
  file(MAKE_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/out")
  catch_discover_tests(${name} TEST_PREFIX "${name}: " DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(core)
add_subdirectory(form_factor)
add_subdirectory(classic)
add_subdirectory(reconstruction)
add_subdirectory(bake)
if(HRAD_WITH_EMBREE AND HRAD_WITH_OPENMESH)
  add_subdirectory(hierarchical)
endif()
if(HRAD_WITH_OPENMESH)
  add_subdirectory(openmesh)
endif()
if(HRAD_WITH_EMBREE AND HRAD_WITH_OPENMESH)  # the visibility tests build scenes too
  add_subdirectory(embree)
endif()
if(HRAD_WITH_IO AND HRAD_WITH_EMBREE)
  add_subdirectory(pipeline)
endif()
if(HRAD_WITH_IO)
  add_subdirectory(io)
  add_subdirectory(fuzz)  # the glTF loader's fuzz harness, replayed; libFuzzer with HRAD_FUZZ
endif()
if(HRAD_BUILD_CHECKS)
  add_subdirectory(headers)
  if(HRAD_WITH_OPENMESH AND HRAD_WITH_EMBREE AND HRAD_WITH_IO)  # the consumer uses every part
    add_subdirectory(package)
  endif()
endif()

# In a sanitizer build, proof that the sanitizers are on and report: each canary must be caught.
if(CMAKE_CXX_FLAGS MATCHES "sanitize=[^ ]*address" AND CMAKE_CXX_FLAGS MATCHES "undefined")
  add_executable(sanitizer_canary sanitizer_canary.cpp)
  add_test(NAME "sanitizers: AddressSanitizer reports a heap overflow" COMMAND sanitizer_canary overflow)
  # (exit, not abort, on the report: CTest fails a test that dies of a signal whatever it printed)
  set_tests_properties("sanitizers: AddressSanitizer reports a heap overflow" PROPERTIES
                       PASS_REGULAR_EXPRESSION "AddressSanitizer: heap-buffer-overflow"
                       ENVIRONMENT "ASAN_OPTIONS=abort_on_error=0")
  add_test(NAME "sanitizers: UndefinedBehaviorSanitizer reports a bad shift" COMMAND sanitizer_canary shift)
  set_tests_properties("sanitizers: UndefinedBehaviorSanitizer reports a bad shift" PROPERTIES
                       PASS_REGULAR_EXPRESSION "runtime error: shift exponent 40"
                       ENVIRONMENT "ASAN_OPTIONS=abort_on_error=0")
endif()
