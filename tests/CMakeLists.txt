# Tests mirror include/hrad/: tests/core for hrad/core, tests/embree for hrad/embree, and so on.
# Three kinds, so that `make test` builds each once: the build checks (HRAD_BUILD_CHECKS: headers,
# packaging, the repository, the test scripts), which its release build runs with the examples;
# the unit tests (HRAD_BUILD_UNIT_TESTS: every hrad_add_test program), which it builds and runs
# under the sanitizers (the asan preset); and the fuzz replay, which runs in both.

# The glTF loader's fuzz harness replayed on the stored corpus (libFuzzer itself with HRAD_FUZZ),
# in every build, since each checks what the other cannot: the release build limits the address
# space to 2 GiB, as the fuzzer does (an input that makes the loader allocate more fails), which
# AddressSanitizer's shadow memory does not allow; the asan build sees the memory errors that the
# fuzzer's sanitizers would report.
if(HRAD_WITH_IO)
  add_subdirectory(fuzz)
endif()

if(HRAD_BUILD_CHECKS)
  add_subdirectory(headers)
  if(HRAD_WITH_OPENMESH AND HRAD_WITH_EMBREE AND HRAD_WITH_IO)  # the consumer uses every part
    add_subdirectory(package)
  endif()
  # The project needs nothing outside its own tree (check_self_contained.cmake says what it
  # looks for).
  add_test(NAME "repository: no file refers to the machine's shared area outside it"
           COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_self_contained.cmake)
  # The scripts behind hrad_add_checked_test (cmake/hradTesting.cmake) can fail: a program that
  # prints what is expected and then exits with an error or aborts does not pass.
  add_test(NAME "test scripts: an error exit or a crash after the expected output fails"
           COMMAND ${CMAKE_COMMAND} -DTESTS_DIR=${CMAKE_CURRENT_SOURCE_DIR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_expect_scripts.cmake)
endif()

# In a sanitizer build, proof that the sanitizers are on and report: each canary must be caught.
if(CMAKE_CXX_FLAGS MATCHES "sanitize=[^ ]*address" AND CMAKE_CXX_FLAGS MATCHES "undefined")
  # Each must exit non-zero (not die of a signal: abort_on_error=0 makes the sanitizers exit 1
  # after the report) and print the report.
  add_executable(sanitizer_canary sanitizer_canary.cpp)
  hrad_add_checked_test("sanitizers: AddressSanitizer reports a heap overflow" FAILS
                        COMMAND sanitizer_canary overflow
                        EXPECT "AddressSanitizer: heap-buffer-overflow")
  hrad_add_checked_test("sanitizers: UndefinedBehaviorSanitizer reports a bad shift" FAILS
                        COMMAND sanitizer_canary shift EXPECT "runtime error: shift exponent 40")
  set_tests_properties("sanitizers: AddressSanitizer reports a heap overflow"
                       "sanitizers: UndefinedBehaviorSanitizer reports a bad shift"
                       PROPERTIES ENVIRONMENT "ASAN_OPTIONS=abort_on_error=0")
endif()

# The unit tests: the rest of this file.
if(NOT HRAD_BUILD_UNIT_TESTS)
  return()
endif()
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(hrad_catch_main STATIC catch_main.cpp)
target_link_libraries(hrad_catch_main PUBLIC Catch2::Catch2)
# Catch2's own runner: 41 s of CPU at -O1 under the sanitizers, and it runs no numerics.
target_compile_options(hrad_catch_main PRIVATE ${HRAD_GLUE_TEST_OPTIONS})
target_compile_features(hrad_catch_main PUBLIC cxx_std_20)

# Catch2's header, precompiled once for every test program: they all include it, and parsing it
# took 1.3 to 2.8 s of CPU of each source file's compile in the asan build (test_material.cpp:
# 4.2 s, 2.7 with it), about 60 s in all. Not hrad's headers: a test may define HRAD_CHECK_FAIL
# and the like before including them. (OpenMesh, Embree and GLM with it saved 13 s of the asan
# build's 357, and TBB's headers there left -O0 objects with references to TBB in programs that
# do not link it.) Every program reuses one of these (REUSE_FROM), so all must have its compile
# options (the build's flags and hrad_warnings); definitions and include directories of their
# own are fine. The second is for the GLUE programs, compiled with HRAD_GLUE_TEST_OPTIONS (a
# header precompiled at -O1 is not used at -O0: __OPTIMIZE__ differs).
set(_pch_source "${CMAKE_CURRENT_BINARY_DIR}/hrad_test_pch.cpp")
file(CONFIGURE OUTPUT "${_pch_source}" CONTENT "// Catch2, precompiled (tests/CMakeLists.txt)\n")
foreach(_pch hrad_test_pch hrad_test_pch_glue)
  if(_pch STREQUAL "hrad_test_pch_glue" AND NOT HRAD_GLUE_TEST_OPTIONS)
    continue()
  endif()
  add_library(${_pch} OBJECT "${_pch_source}")
  target_link_libraries(${_pch} PRIVATE Catch2::Catch2 hrad_warnings)
  target_compile_features(${_pch} PRIVATE cxx_std_20)
  target_precompile_headers(${_pch} PRIVATE <catch2/catch.hpp>)
endforeach()
if(HRAD_GLUE_TEST_OPTIONS)
  target_compile_options(hrad_test_pch_glue PRIVATE ${HRAD_GLUE_TEST_OPTIONS})
endif()

# hrad_add_test(NAME [GLUE] SOURCES a.cpp ... LIBS hrad::core ...): one Catch2 program, each of its
# test cases a CTest test. GLUE: a program that runs in seconds but compiles long (it
# instantiates much of the library around little numerics), compiled with HRAD_GLUE_TEST_OPTIONS. Test data lives in tests/data (HRAD_TEST_DATA_DIR) and the tests write their
# own files under the build tree (HRAD_TEST_OUTPUT_DIR).
function(hrad_add_test name)
  cmake_parse_arguments(ARG "GLUE" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  # One translation unit per program (CMake's unity build): the sources of a program instantiate
  # the same solvers, which most of the compile goes to (test_hierarchical under the sanitizers:
  # 117 s of CPU as one unit, 297 s as five). File-local names must therefore differ between the
  # sources of one program.
  set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  target_link_libraries(${name} PRIVATE hrad_catch_main hrad_warnings ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE
    HRAD_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    HRAD_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/out")
  if(ARG_GLUE AND HRAD_GLUE_TEST_OPTIONS)
    target_compile_options(${name} PRIVATE ${HRAD_GLUE_TEST_OPTIONS})
    target_precompile_headers(${name} REUSE_FROM hrad_test_pch_glue)
  else()
    target_precompile_headers(${name} REUSE_FROM hrad_test_pch)
  endif()
  file(MAKE_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/out")
  # CTest splits a test's name at ';' (it is a list), and Catch2 runs nothing for either half
  # and exits 0: a test whose name held one never ran. So such a name stops the configure, and
  # every test is run with --warn NoTests, which fails a name that matches no test case.
  foreach(_source IN LISTS ARG_SOURCES)
    file(READ "${CMAKE_CURRENT_SOURCE_DIR}/${_source}" _text)
    string(REGEX MATCH "TEST_CASE\\((\"[^\"]*\"[ \t\r\n]*)*\"[^\"]*;[^\"]*\"" _split "${_text}")
    if(_split)
      message(FATAL_ERROR "${CMAKE_CURRENT_SOURCE_DIR}/${_source}: a test name holds ';', which "
                          "CTest would split in two tests that run nothing: ${_split}")
    endif()
  endforeach()
  # A test that hangs (a FIFO nobody opens) fails after 15 minutes instead of holding CI.
  catch_discover_tests(${name} TEST_PREFIX "${name}: " DISCOVERY_TIMEOUT 60
                       EXTRA_ARGS --warn NoTests PROPERTIES TIMEOUT 900)
  # The slowest start first (tests/test_costs.cmake), read after every program's discovered
  # tests of the directory (TEST_INCLUDE_FILES are read in order): deferred to its end, once.
  get_property(_costs_deferred DIRECTORY PROPERTY HRAD_TEST_COSTS_DEFERRED)
  if(NOT _costs_deferred)
    set_property(DIRECTORY PROPERTY HRAD_TEST_COSTS_DEFERRED ON)
    cmake_language(DEFER CALL set_property DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
                   "${PROJECT_SOURCE_DIR}/tests/test_costs.cmake")
  endif()
endfunction()

add_subdirectory(core)
add_subdirectory(form_factor)
add_subdirectory(classic)
add_subdirectory(reconstruction)
add_subdirectory(bake)
add_subdirectory(discontinuity)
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
endif()
