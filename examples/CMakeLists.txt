# Short programs, one idea each; they run in CTest too.
function(hrad_add_example name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE hrad_warnings ${ARG_LIBS})
endfunction()

if(HRAD_WITH_OPENMESH)
  hrad_add_example(02_scene_from_arrays LIBS hrad::openmesh)
  # 6 room quads + the lamp quad + a pentagon split into 3 triangles; π·5·1 m² = 15.7080 W.
  add_test(NAME "example: 02_scene_from_arrays" COMMAND 02_scene_from_arrays)
  set_tests_properties("example: 02_scene_from_arrays" PROPERTIES
    PASS_REGULAR_EXPRESSION "8 polygons in, 10 faces out \\(7 quads, 3 triangles\\), 1 split\nemitted power 15.7080 W")
endif()

if(HRAD_WITH_IO)
  hrad_add_example(01_scene_info LIBS hrad::io)
  add_test(NAME "example: 01_scene_info cornell"
           COMMAND 01_scene_info cornell --json ${CMAKE_CURRENT_BINARY_DIR}/cornell_scene.json)
  set_tests_properties("example: 01_scene_info cornell" PROPERTIES
    PASS_REGULAR_EXPRESSION "17 faces \\(15 quads, 2 triangles\\)")
  add_test(NAME "example: 01_scene_info reports a missing file"
           COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:01_scene_info>;no_such.gltf"
                   "-DEXPECT=no_such.gltf" -P ${PROJECT_SOURCE_DIR}/tests/expect_failure.cmake)
  add_test(NAME "example: 01_scene_info refuses an unknown option"
           COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:01_scene_info>;cornell;--frobnicate"
                   "-DEXPECT=unknown option '--frobnicate'"
                   -P ${PROJECT_SOURCE_DIR}/tests/expect_failure.cmake)
endif()
