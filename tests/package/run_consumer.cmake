# Configures, builds and runs tests/package/consumer; any failing step fails the test with its
# output. Run as: cmake -DMODE=... -DPARTS=... -DSOURCE=... -DBINARY=... -DPREFIX=...
#                       -DHRAD_SOURCE_DIR=... -DGENERATOR=... -P run_consumer.cmake
function(step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "${what}: ok\n${out}")
endfunction()

# The core alone must not look for any other dependency: forbid finding them, so that a config
# that still asked for OpenMesh, Embree, TBB, tinygltf or OpenEXR fails this test.
set(forbid "")
if(PARTS STREQUAL "core")
  foreach(pkg OpenMesh embree TBB TinyGLTF nlohmann_json OpenEXR)
    list(APPEND forbid -DCMAKE_DISABLE_FIND_PACKAGE_${pkg}=ON)
  endforeach()
endif()

# No build type, so no optimisation: what is tested is that the targets carry the include paths,
# definitions and libraries a consumer needs, which the compiler's -O level does not change; the
# whole library through hrad/hrad.hpp: 40 s a test at -O3, 20 s so (configure, build and run).
file(REMOVE_RECURSE "${BINARY}")
step("configure (${MODE}, ${PARTS})" ${CMAKE_COMMAND} -S "${SOURCE}" -B "${BINARY}" -G "${GENERATOR}"
     -DCMAKE_BUILD_TYPE= -DHRAD_CONSUMER_MODE=${MODE} -DHRAD_CONSUMER_PARTS=${PARTS}
     -DCMAKE_PREFIX_PATH=${PREFIX} -DHRAD_SOURCE_DIR=${HRAD_SOURCE_DIR} ${forbid})
step("build" ${CMAKE_COMMAND} --build "${BINARY}")
step("run" "${BINARY}/consumer")
