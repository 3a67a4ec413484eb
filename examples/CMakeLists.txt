# Short programs, one idea each; they run in CTest too.
function(hrad_add_example name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE hrad_warnings ${ARG_LIBS})
endfunction()

if(HRAD_WITH_OPENMESH)
  hrad_add_example(02_scene_from_arrays LIBS hrad::openmesh)
  # 6 room quads + the lamp quad + a pentagon split into 3 triangles; π·5·1 m² = 15.7080 W.
  hrad_add_checked_test("example: 02_scene_from_arrays" COMMAND 02_scene_from_arrays
    EXPECT "8 polygons in, 10 faces out \\(7 quads, 3 triangles\\), 1 split\nemitted power 15.7080 W")
endif()

if(HRAD_WITH_IO)
  hrad_add_example(01_scene_info LIBS hrad::io)
  hrad_add_checked_test("example: 01_scene_info cornell"
    COMMAND 01_scene_info cornell --json ${CMAKE_CURRENT_BINARY_DIR}/cornell_scene.json
    EXPECT "17 faces \\(15 quads, 2 triangles\\)" OUTPUTS ${CMAKE_CURRENT_BINARY_DIR}/cornell_scene.json)
  add_test(NAME "example: 01_scene_info reports a missing file"
           COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:01_scene_info>;no_such.gltf"
                   "-DEXPECT=no_such.gltf" -P ${PROJECT_SOURCE_DIR}/tests/expect_failure.cmake)
  add_test(NAME "example: 01_scene_info refuses an unknown option"
           COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:01_scene_info>;cornell;--frobnicate"
                   "-DEXPECT=unknown option '--frobnicate'"
                   -P ${PROJECT_SOURCE_DIR}/tests/expect_failure.cmake)
endif()

if(HRAD_WITH_OPENMESH AND HRAD_WITH_EMBREE)
  hrad_add_example(03_solve_cornell LIBS hrad::embree hrad::openmesh)
  hrad_add_checked_test("example: 03_solve_cornell" COMMAND 03_solve_cornell
    EXPECT "converged after [0-9]+ iterations")
  hrad_add_example(04_custom_oracle LIBS hrad::embree hrad::openmesh)
  add_test(NAME "example: 04_custom_oracle" COMMAND 04_custom_oracle)
  hrad_add_example(05_classic_vs_hierarchical LIBS hrad::embree hrad::openmesh)
  # At eps 1e-4 (1 700 leaves) in 2 s; at the default, 5 300 leaves, the classic solve takes 13 s.
  hrad_add_checked_test("example: 05_classic_vs_hierarchical" COMMAND 05_classic_vs_hierarchical 1e-4
    EXPECT "floor mean B differs by [0-9.]+ %")
  add_test(NAME "example: 05_classic_vs_hierarchical refuses a bad eps"
           COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:05_classic_vs_hierarchical>;-1e-5"
                   "-DEXPECT=EPS must be a positive number, not '-1e-5'"
                   -P ${PROJECT_SOURCE_DIR}/tests/expect_failure.cmake)
endif()

if(HRAD_WITH_IO AND HRAD_WITH_EMBREE)
  hrad_add_example(06_bake_outputs LIBS hrad::hrad)
  target_compile_definitions(06_bake_outputs PRIVATE
    HRAD_EXAMPLE_SCENE="${PROJECT_SOURCE_DIR}/tests/data/gltf/wall_on_floor.gltf")
  hrad_add_checked_test("example: 06_bake_outputs"
    COMMAND 06_bake_outputs ${PROJECT_SOURCE_DIR}/tests/data/gltf/wall_on_floor.gltf
            ${CMAKE_CURRENT_BINARY_DIR}/06_bake_outputs.out
    EXPECT "converged.*baked.glb: [0-9]+ triangles.*2 lightmaps listed")
endif()

if(HRAD_WITH_IO AND HRAD_WITH_EMBREE)
  hrad_add_example(07_sliding_block LIBS hrad::hrad)
  # Four frames of the short block sliding, small pictures: each frame converges and is written.
  hrad_add_checked_test("example: 07_sliding_block"
    COMMAND 07_sliding_block ${CMAKE_CURRENT_BINARY_DIR}/07_sliding_block.out 4 48
    EXPECT "frame 3: [0-9.]+ s, [0-9]+ links traced again.*converged.*wrote 4 frames"
    OUTPUTS ${CMAKE_CURRENT_BINARY_DIR}/07_sliding_block.out/frame_0003.png
            ${CMAKE_CURRENT_BINARY_DIR}/07_sliding_block.out/frames.json)
endif()

# The command line, `hrad solve SCENE ...` (docs/design.md).
if(HRAD_WITH_IO AND HRAD_WITH_EMBREE)
  find_package(CLI11 2 CONFIG REQUIRED)
  add_executable(hrad_cli hrad.cpp)
  set_target_properties(hrad_cli PROPERTIES OUTPUT_NAME hrad)
  target_link_libraries(hrad_cli PRIVATE hrad::hrad CLI11::CLI11 hrad_warnings)
endif()

if(TARGET hrad_cli)
  # The demo's command, against the numbers a correct solve must give: it converges, and the
  # statistics JSON is written. (tests/hierarchical checks the radiosities themselves.)
  hrad_add_checked_test("hrad solve cornell"
    COMMAND hrad_cli solve cornell --quiet --width 64 --spp 1
            --render ${CMAKE_CURRENT_BINARY_DIR}/cornell.png
            --render ${CMAKE_CURRENT_BINARY_DIR}/cornell.exr
            --stats ${CMAKE_CURRENT_BINARY_DIR}/cornell.json
    EXPECT "cornell \\(hierarchical\\): converged after [0-9]+ iterations"
    OUTPUTS ${CMAKE_CURRENT_BINARY_DIR}/cornell.png ${CMAKE_CURRENT_BINARY_DIR}/cornell.exr
            ${CMAKE_CURRENT_BINARY_DIR}/cornell.json)
  # The classic back end through the command line (tests/classic checks its numbers).
  hrad_add_checked_test("hrad solve cornell --method classic"
    COMMAND hrad_cli solve cornell --quiet --method classic --elements 300 --hemicube 64
            --width 32 --spp 1 --render ${CMAKE_CURRENT_BINARY_DIR}/cornell_classic.png
            --stats ${CMAKE_CURRENT_BINARY_DIR}/cornell_classic.json
    EXPECT "cornell \\(classic\\): converged after [0-9]+ iterations"
    OUTPUTS ${CMAKE_CURRENT_BINARY_DIR}/cornell_classic.png
            ${CMAKE_CURRENT_BINARY_DIR}/cornell_classic.json)
  hrad_add_checked_test("hrad solve cornell --method classic --hemisphere-rays 256"
    COMMAND hrad_cli solve cornell --quiet --method classic --elements 300 --hemisphere-rays 256
    EXPECT "cornell \\(classic\\): converged after [0-9]+ iterations")
  # A memory limit stops refinement short of it, with a status and a warning, and the outputs.
  hrad_add_checked_test("hrad solve cornell --max-memory stops refining short of it"
    COMMAND hrad_cli solve cornell --quiet --eps 1e-6 --max-memory 6
            --stats ${CMAKE_CURRENT_BINARY_DIR}/cornell_memory.json
    EXPECT "cornell \\(hierarchical\\): memory_limit after [0-9]+ iterations"
           "warning: refinement stopped short of --max-memory 6 MiB"
    OUTPUTS ${CMAKE_CURRENT_BINARY_DIR}/cornell_memory.json)
  # Running out of memory is an answer, not a crash: under a 300 MB address space, a solve at
  # eps 1e-8 (which wants gigabytes) ends with an error that says what was being built and how
  # large the solver was (measured: while refining, 514 177 links, 18 MB held, after 2.6 s).
  hrad_add_checked_test("hrad solve reports running out of memory: what and how large" FAILS
    COMMAND sh -c "ulimit -v 300000 && exec \"$0\" solve cornell --quiet --eps 1e-8 --threads 2"
            $<TARGET_FILE:hrad_cli>
    EXPECT "cornell: hierarchical solver: out of memory while (linking|refining|solving) \\([0-9]+ links, [0-9]+ elements, [0-9]+ clusters, [0-9.e+]+ MB held\\)")
  # Dynamic radiosity through the command line: three frames of the tall block moved 1 cm a
  # frame, a picture each and the frames in the statistics (tests/hierarchical/test_dynamic.cpp
  # checks the radiosities).
  hrad_add_checked_test("hrad animate cornell"
    COMMAND hrad_cli animate cornell --quiet --node tall_block --translate 0.01,0,0 --frames 3
            --eps 1e-4 --width 32 --spp 1 --render ${CMAKE_CURRENT_BINARY_DIR}/animate_%04d.png
            --stats ${CMAKE_CURRENT_BINARY_DIR}/animate.json
    EXPECT "frames: 3; frame 0 \\(full solve\\) [0-9.]+s, later frames [0-9.]+s each"
    OUTPUTS ${CMAKE_CURRENT_BINARY_DIR}/animate_0000.png
            ${CMAKE_CURRENT_BINARY_DIR}/animate_0002.png
            ${CMAKE_CURRENT_BINARY_DIR}/animate.json)
  # A glTF scene's node: the box on the wall-on-floor scene's floor, 5 cm a frame.
  hrad_add_checked_test("hrad animate a glTF node"
    COMMAND hrad_cli animate ${PROJECT_SOURCE_DIR}/tests/data/gltf/wall_on_floor.gltf --quiet
            --node box --translate 0.05,0,0 --frames 3 --width 32 --spp 1 --escape-rays 0
            --render ${CMAKE_CURRENT_BINARY_DIR}/animate_gltf_%d.exr
    EXPECT "frames: 3; frame 0 \\(full solve\\)"
    OUTPUTS ${CMAKE_CURRENT_BINARY_DIR}/animate_gltf_0.exr
            ${CMAKE_CURRENT_BINARY_DIR}/animate_gltf_2.exr)
  hrad_add_checked_test("hrad animate names the nodes a scene has" FAILS
    COMMAND hrad_cli animate cornell --quiet --node lamp --translate 0,0.1,0 --frames 2
    EXPECT "cornell: no node or surface is named 'lamp' \\(it has: floor, ceiling")
  hrad_add_checked_test("hrad animate needs a frame number in --render" FAILS
    COMMAND hrad_cli animate cornell --quiet --node tall_block --translate 0,0.1,0 --frames 2
            --render ${CMAKE_CURRENT_BINARY_DIR}/animate_frame.png
    EXPECT "needs one %04d \\(or %d\\) for the frame number")
  hrad_add_checked_test("hrad animate refuses a non-finite step" FAILS
    COMMAND hrad_cli animate cornell --quiet --node tall_block --translate 0,nan,0 --frames 2
    EXPECT "--translate must be three finite numbers")
  hrad_add_checked_test("hrad solve cornell --method progressive"
    COMMAND hrad_cli solve cornell --quiet --method progressive --elements 100 --hemicube 32
            --tolerance 1e-3
    EXPECT "cornell \\(progressive\\): converged after [0-9]+ shots")
  # Bad options are refused before any work, with a message that names what is wrong.
  set(_bad_options
      "--eps 0|--eps must be a positive number"
      "--eps -1|--eps must be a positive number"
      "--min-area 0|--min-area must be in"
      "--spp 0|--spp must be at least 1"
      "--threads -2|--threads must be 0"
      "--method magic|--method magic: unknown"
      "--elements 0|--elements must be at least 1"
      "--reconstruction cubic|--reconstruction cubic: unknown"
      "--interpolation quadratic|--interpolation quadratic: unknown"
      "--crease 200|--crease must be between 0 and 180"
      "--hemicube 1|--hemicube must be between 2 and 4096"
      "--hemisphere-rays 0|--hemisphere-rays must be at least 1"
      "--max-memory 0|--max-memory must be a positive number"
      "--method classic --elements 30000 --max-memory 100|elements need a form-factor matrix of"
      "--max-memory 0.001|cornell: hierarchical solver: linking [0-9]+ root patches .* MB, more than the limit of 0.001048[0-9]* MB"
      "--method classic --elements 1000000000000|cornell: classic solver: [0-9]+ elements need a form-factor matrix"
      "--method progressive --elements 1000000000000|cornell: progressive solver: [0-9]+ elements need about"
      "--render /no/such/dir/x.png|directory '/no/such/dir' does not exist"
      "--render out.jpg|images are .exr or .png files"
      "--camera 3 --render x.png|the scene has 1 cameras"
      "--export out.obj|the glTF export writes .gltf or .glb"
      "--export /no/such/dir/x.glb|directory '/no/such/dir' does not exist"
      "--exposure -1 --export x.glb|--exposure must be a positive number"
      "--lightmaps /no/such/dir/maps|directory '/no/such/dir' does not exist"
      "--lightmaps ${PROJECT_SOURCE_DIR}/README.md|needs a directory, and this is a file"
      "--texel-size 0 --lightmaps maps|--texel-size must be a positive length"
      "--lightmap-samples 0 --lightmaps maps|--lightmap-samples must be between 1 and 64"
      "--oracle magic|--oracle magic: unknown"
      "--tolerance 0|--tolerance must be a positive number"
      "--tolerance inf|--tolerance must be a positive number"
      "--eps nan|--eps must be a positive number"
      "--max-iterations 0|--max-iterations must be at least 1"
      "--visibility-samples 0|--visibility-samples must be at least 1"
      "--hidden-link-samples -1|--hidden-link-samples must be 0 or more"
      "--width 0|--width and --spp must be at least 1"
      "--height -1|--height at least 0"
      "--width 2000000 --render x.png|--width and --height must be at most 16384 pixels"
      "--spp 100000000|--spp must be at most 4096"
      "--camera -1|--camera must be 0 or more"
      "--threads -1|--threads must be 0"
      "--stats /no/such/dir/x.json|x.json: cannot write the statistics: directory '/no/such/dir' does not exist"
      "--stats ${CMAKE_CURRENT_BINARY_DIR}|cannot write the statistics: it is a directory"
      "--render twice.png --render ./twice.png|given twice as an output \\(image and image\\)"
      "--render same.png --stats ./same.png|given twice as an output \\(image and statistics\\)")
  foreach(case IN LISTS _bad_options)
    string(REGEX MATCH "^([^|]*)\\|(.*)$" _ "${case}")
    set(label "${CMAKE_MATCH_1}")
    set(expect "${CMAKE_MATCH_2}")
    separate_arguments(args UNIX_COMMAND "${label}")
    add_test(NAME "hrad solve refuses ${label}"
             COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:hrad_cli>;solve;cornell;${args}"
                     "-DEXPECT=${expect}" -P ${PROJECT_SOURCE_DIR}/tests/expect_failure.cmake)
  endforeach()
  add_test(NAME "hrad solve refuses a missing scene file"
           COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:hrad_cli>;solve;missing.glb"
                   "-DEXPECT=missing.glb: no such file" -P ${PROJECT_SOURCE_DIR}/tests/expect_failure.cmake)
  # No output may be the scene being read (a copy, so that a broken check cannot harm the data),
  # and a scene whose camera would make a 512 × 512,000,000 image is refused before the solve.
  configure_file(${PROJECT_SOURCE_DIR}/tests/data/gltf/wall_on_floor.gltf
                 ${CMAKE_CURRENT_BINARY_DIR}/overwrite_me.gltf COPYONLY)
  add_test(NAME "hrad solve refuses to overwrite its scene file"
           COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:hrad_cli>;solve;${CMAKE_CURRENT_BINARY_DIR}/overwrite_me.gltf;--quiet;--export;${CMAKE_CURRENT_BINARY_DIR}/overwrite_me.gltf"
                   "-DEXPECT=overwrite_me.gltf: the glTF export would overwrite [^\n]*overwrite_me.gltf, which is an input"
                   -P ${PROJECT_SOURCE_DIR}/tests/expect_failure.cmake)
  add_test(NAME "hrad solve refuses a camera whose image would be 512,000,000 pixels tall"
           COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:hrad_cli>;solve;${PROJECT_SOURCE_DIR}/tests/data/bad/options/camera_aspect_1e-6.gltf;--quiet;--render;${CMAKE_CURRENT_BINARY_DIR}/slit.png"
                   "-DEXPECT=camera_aspect_1e-6.gltf: camera 'slit' has aspect ratio 0.000001, so a 512-pixel-wide image would be more than 16384 pixels tall"
                   -P ${PROJECT_SOURCE_DIR}/tests/expect_failure.cmake)

  # The broken files of tests/data/bad (made by make_bad.py, listed in expected.txt as
  # "FILE | FRAGMENT"): each must make `hrad solve` fail cleanly (no crash: expect_failure.cmake
  # tells a signal from an exit code) with "FILE: ...FRAGMENT" — the file named as the message's
  # source, then what is wrong — and within the TIMEOUT, so that a hang fails too.
  set(_bad_dir ${PROJECT_SOURCE_DIR}/tests/data/bad)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_bad_dir}/expected.txt)
  file(STRINGS ${_bad_dir}/expected.txt _bad_files ENCODING UTF-8 REGEX "^[^#].*\\|")
  foreach(line IN LISTS _bad_files)
    string(REGEX MATCH "^([^|]*[^| ]) *\\| *(.*[^ ]) *$" _ "${line}")
    set(file "${CMAKE_MATCH_1}")
    # The fragment is plain text; expect_failure.cmake matches regular expressions, so its
    # special characters are escaped, and ';' (a CMake list separator) becomes '.', which
    # matches it.
    string(REGEX REPLACE "([][+.*?()^$|\\])" "\\\\\\1" expect "${CMAKE_MATCH_2}")
    string(REPLACE ";" "." expect "${expect}")
    string(REPLACE "." "\\." file_re "${file}")
    add_test(NAME "hrad solve refuses tests/data/bad/${file}"
             COMMAND ${CMAKE_COMMAND}
                     "-DCOMMAND=$<TARGET_FILE:hrad_cli>;solve;${_bad_dir}/${file};--quiet"
                     "-DEXPECT=hrad: error: [^\n]*${file_re}: [^\n]*${expect}"
                     -P ${PROJECT_SOURCE_DIR}/tests/expect_failure.cmake)
    set_tests_properties("hrad solve refuses tests/data/bad/${file}" PROPERTIES TIMEOUT 30)
  endforeach()
  # The corpus is what make_bad.py writes (the script is its documentation).
  find_program(HRAD_PYTHON3 python3)
  if(HRAD_PYTHON3)
    hrad_add_checked_test("tests/data/bad is what make_bad.py writes"
      COMMAND ${HRAD_PYTHON3} ${_bad_dir}/make_bad.py --check
      EXPECT "[0-9]+ bytes. 0 differ from what make_bad.py writes")
  else()
    add_test(NAME "tests/data/bad: python3 not found, make_bad.py --check cannot run"
             COMMAND ${CMAKE_COMMAND} -E false)
  endif()
  # Outputs onto devices, pipes, sockets and links are written through or followed, never
  # replaced (io/output_file.hpp): /dev/null, /dev/full, /dev/stdout into a pipe, a FIFO with a
  # reader, links to a file, to a FIFO and to a directory, lightmaps onto a device. As root the
  # devices are copies made in the test's directory, so that a regression cannot harm /dev.
  find_program(HRAD_BASH bash)
  if(HRAD_BASH AND HRAD_PYTHON3)
    hrad_add_checked_test("hrad solve writes through devices, pipes and links, never replacing them"
      COMMAND ${HRAD_BASH} ${PROJECT_SOURCE_DIR}/tests/output_targets.sh $<TARGET_FILE:hrad_cli>
              ${CMAKE_CURRENT_BINARY_DIR}/output_targets
      EXPECT "all output targets kept")
    set_tests_properties("hrad solve writes through devices, pipes and links, never replacing them"
                         PROPERTIES TIMEOUT 600)
  else()
    add_test(NAME "output targets: bash or python3 not found, tests/output_targets.sh cannot run"
             COMMAND ${CMAKE_COMMAND} -E false)
  endif()

  # The glTF export, checked by the Khronos glTF Validator (cmake/test-tools.sh installs it; make
  # test runs that first). Without Node.js or the validator these tests fail, saying so: a check
  # that is silently skipped cannot fail.
  set(HRAD_TEST_TOOLS_DIR "${PROJECT_SOURCE_DIR}/build/tools/node_modules" CACHE PATH
      "node_modules with gltf-validator (cmake/test-tools.sh DIR installs it in DIR/node_modules)")
  find_program(HRAD_NODE node)
  set(_exports ${CMAKE_CURRENT_BINARY_DIR}/cornell_export.glb
               ${CMAKE_CURRENT_BINARY_DIR}/cornell_export.gltf
               ${CMAKE_CURRENT_BINARY_DIR}/wall_on_floor_export.glb)
  add_test(NAME "hrad solve cornell --export .glb"
           COMMAND hrad_cli solve cornell --quiet
                   --export ${CMAKE_CURRENT_BINARY_DIR}/cornell_export.glb)
  add_test(NAME "hrad solve cornell --export .gltf, constant"
           COMMAND hrad_cli solve cornell --quiet --eps 1e-4 --reconstruction constant
                   --export ${CMAKE_CURRENT_BINARY_DIR}/cornell_export.gltf)
  # A glTF scene with lightmap coordinates, through every output: the picture, the export (with
  # TEXCOORD_1) and the lightmaps with their index (tests/bake checks the lightmaps' numbers).
  add_test(NAME "hrad solve wall_on_floor.gltf: picture, export and lightmaps"
           COMMAND ${CMAKE_COMMAND}
                   "-DCOMMAND=$<TARGET_FILE:hrad_cli>;solve;${PROJECT_SOURCE_DIR}/tests/data/gltf/wall_on_floor.gltf;--quiet;--width;64;--spp;1;--render;${CMAKE_CURRENT_BINARY_DIR}/wall_on_floor.png;--export;${CMAKE_CURRENT_BINARY_DIR}/wall_on_floor_export.glb;--lightmaps;${CMAKE_CURRENT_BINARY_DIR}/wall_on_floor_lightmaps;--stats;${CMAKE_CURRENT_BINARY_DIR}/wall_on_floor.json"
                   "-DOUTPUTS=${CMAKE_CURRENT_BINARY_DIR}/wall_on_floor.png;${CMAKE_CURRENT_BINARY_DIR}/wall_on_floor_export.glb;${CMAKE_CURRENT_BINARY_DIR}/wall_on_floor_lightmaps/lightmaps.json;${CMAKE_CURRENT_BINARY_DIR}/wall_on_floor_lightmaps/lightmap_000_floor_floor.exr;${CMAKE_CURRENT_BINARY_DIR}/wall_on_floor_lightmaps/lightmap_001_box_box.exr"
                   -P ${PROJECT_SOURCE_DIR}/tests/expect_outputs.cmake)
  set_tests_properties("hrad solve cornell --export .glb"
                       "hrad solve cornell --export .gltf, constant"
                       "hrad solve wall_on_floor.gltf: picture, export and lightmaps"
                       PROPERTIES FIXTURES_SETUP cornell_export)
  if(HRAD_NODE)
    add_test(NAME "gltf-validator: the Cornell box exports have no errors or warnings"
             COMMAND ${HRAD_NODE} ${PROJECT_SOURCE_DIR}/tests/tools/validate_gltf.mjs
                     ${HRAD_TEST_TOOLS_DIR} ${_exports})
    set_tests_properties("gltf-validator: the Cornell box exports have no errors or warnings"
                         PROPERTIES FIXTURES_REQUIRED cornell_export)
    # The validator, and our reading of its report, must be able to fail.
    hrad_add_checked_test("gltf-validator rejects a broken file" FAILS
      COMMAND ${HRAD_NODE} ${PROJECT_SOURCE_DIR}/tests/tools/validate_gltf.mjs
              ${HRAD_TEST_TOOLS_DIR} ${PROJECT_SOURCE_DIR}/tests/tools/broken.gltf
      EXPECT "3 errors, 0 warnings.*ACCESSOR_NON_CLAMPED")
  else()
    add_test(NAME "gltf-validator: Node.js not found (run cmake/test-tools.sh)"
             COMMAND ${CMAKE_COMMAND} -E false)
  endif()
endif()
