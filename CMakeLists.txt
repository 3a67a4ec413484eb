# hrad: header-only hierarchical radiosity. See README.md and docs/design.md.
cmake_minimum_required(VERSION 3.25)  # as CMakePresets.json; Debian 12 has 3.25.1
# The version lives in one place, include/hrad/core/version.hpp (fmt's habit).
file(STRINGS include/hrad/core/version.hpp _hrad_version_lines REGEX "#define HRAD_VERSION_(MAJOR|MINOR|PATCH) ")
foreach(_part MAJOR MINOR PATCH)
  string(REGEX REPLACE ".*HRAD_VERSION_${_part} ([0-9]+).*" "\\1" _v_${_part} "${_hrad_version_lines}")
endforeach()
project(hrad VERSION ${_v_MAJOR}.${_v_MINOR}.${_v_PATCH} LANGUAGES CXX
        DESCRIPTION "Header-only hierarchical radiosity on OpenMesh surfaces with Embree visibility")

# Tests, examples and benchmarks are on only when hrad is the top-level project (fmt's habit), so a
# game engine that add_subdirectory()s hrad builds nothing of ours.
set(HRAD_TOP_LEVEL ${PROJECT_IS_TOP_LEVEL})
include(CMakeDependentOption)
option(HRAD_BUILD_TESTS "Build the tests" ${HRAD_TOP_LEVEL})
# The unit tests (every hrad_add_test program of tests/*/, Catch2). make test builds them once,
# under the sanitizers (the asan preset), and configures its release build without them.
cmake_dependent_option(HRAD_BUILD_UNIT_TESTS "Build the unit tests (with the tests)" ON
                       "HRAD_BUILD_TESTS" OFF)
option(HRAD_BUILD_EXAMPLES "Build the examples" ${HRAD_TOP_LEVEL})
option(HRAD_BUILD_BENCHMARKS "Build the benchmarks" ${HRAD_TOP_LEVEL})
# make test only checks that the benchmarks compile (-fsyntax-only: every template instantiated,
# no code generated), a quarter of the CPU of building them (bench_tradeoff: 11 s against 46 s);
# make bench builds them (it configures with OFF).
cmake_dependent_option(HRAD_BENCHMARKS_CHECK_ONLY
                       "Only check that the benchmarks compile (GCC and clang: -fsyntax-only)" OFF
                       "HRAD_BUILD_BENCHMARKS" OFF)
# The tests of the build itself (headers self-contained and built without exceptions, the package
# found and added, the repository self-contained, the test scripts able to fail): checks that a
# sanitizer build (the asan preset) need not repeat.
option(HRAD_BUILD_CHECKS "Build the header and packaging checks with the tests" ON)
# Compile options for the unit-test programs whose run is short but whose compile is long (glTF,
# export, the one-call bake: most of their time goes to instantiating the whole library), appended
# after the build type's. The asan preset sets -O0: ASan and UBSan instrument them as fully, and
# their compile takes half as long as at -O1 (test_bake.cpp: 52 s against 104 s), while their run
# stays in seconds. Empty: compiled like every other test.
set(HRAD_GLUE_TEST_OPTIONS "" CACHE STRING
    "Compile options for the short-running, long-compiling unit tests (the asan preset: -O0)")
option(HRAD_INSTALL "Generate the install target" ${HRAD_TOP_LEVEL})
# Each optional part can be left out; the core needs GLM alone.
option(HRAD_WITH_OPENMESH "hrad::openmesh (scene surfaces on OpenMesh)" ON)
option(HRAD_WITH_EMBREE "hrad::embree (visibility on Embree 3)" ON)
# glTF files load into a Scene, so hrad::io is offered only with hrad::openmesh.
cmake_dependent_option(HRAD_WITH_IO "hrad::io (glTF, EXR, PNG)" ON "HRAD_WITH_OPENMESH" OFF)
# The libFuzzer target of the glTF loader, tests/fuzz (clang only; make fuzz).
option(HRAD_FUZZ "Build the libFuzzer target fuzz_gltf (needs clang)" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(hradTargets)

if(HRAD_INSTALL)
  include(hradInstall)
endif()

if(HRAD_BUILD_TESTS OR HRAD_BUILD_EXAMPLES OR HRAD_BUILD_BENCHMARKS)
  include(hradWarnings)
endif()
if(HRAD_BUILD_TESTS OR HRAD_BUILD_EXAMPLES)
  include(hradTesting)  # hrad_add_checked_test
endif()
if(HRAD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HRAD_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(HRAD_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
