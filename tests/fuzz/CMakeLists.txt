# The fuzz harness of the glTF loader (fuzz_gltf.hpp). In every build, fuzz_gltf_replay feeds it
# the stored broken files and the fuzzer's past findings; with -DHRAD_FUZZ=ON (clang++, make fuzz)
# fuzz_gltf is the libFuzzer target itself.
add_executable(fuzz_gltf_replay replay_main.cpp)
target_link_libraries(fuzz_gltf_replay PRIVATE hrad::io hrad_warnings)
# It runs in under a second: compiled like the GLUE unit tests (tests/CMakeLists.txt).
target_compile_options(fuzz_gltf_replay PRIVATE ${HRAD_GLUE_TEST_OPTIONS})
hrad_add_checked_test("fuzz replay: tests/data/bad and tests/fuzz/regressions"
  COMMAND fuzz_gltf_replay ${PROJECT_SOURCE_DIR}/tests/data/bad/expected.txt
          ${CMAKE_CURRENT_SOURCE_DIR}/regressions/expected.txt
  EXPECT "\n[1-9][0-9]* inputs, 0 failures\n")
# A hang is a failure too: the whole corpus loads in well under a second.
set_tests_properties("fuzz replay: tests/data/bad and tests/fuzz/regressions" PROPERTIES
                     TIMEOUT 120)

if(HRAD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "HRAD_FUZZ needs clang (libFuzzer): configure with "
                        "-DCMAKE_CXX_COMPILER=clang++ (make fuzz does)")
  endif()
  # tinygltf, OpenMesh and stb are Debian's prebuilt libraries, so neither instrumented nor
  # coverage-guided; ASan still sees their memcpy/memmove, and everything of ours (the loader, the
  # accessor reader, nlohmann::json, SceneBuilder) is both.
  set(_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  add_executable(fuzz_gltf fuzz_gltf.cpp)
  target_compile_options(fuzz_gltf PRIVATE ${_fuzz_flags} -g -O1 -fno-omit-frame-pointer)
  target_link_options(fuzz_gltf PRIVATE ${_fuzz_flags})
  target_link_libraries(fuzz_gltf PRIVATE hrad::io)
endif()
