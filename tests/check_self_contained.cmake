# Fails when a file of the repository refers to the shared area beside the work trees of the
# machine it was written on (a path up into it, or its absolute path): hrad must build and test
# from a clean clone anywhere, with nothing outside it. The files are those git tracks (git grep),
# or, without git, every file but .git and build/. The pattern is put together here so that this
# file does not match it. Run as: cmake -DSOURCE_DIR=... -P check_self_contained.cmake
cmake_minimum_required(VERSION 3.25)
string(CONCAT area "sha" "red")
set(pattern "\\.\\./${area}|/work/${area}")

find_program(GIT git)
set(in_git FALSE)
if(GIT)
  execute_process(COMMAND "${GIT}" -C "${SOURCE_DIR}" rev-parse --is-inside-work-tree
                  RESULT_VARIABLE rc OUTPUT_VARIABLE inside OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET)
  if(rc EQUAL 0 AND inside STREQUAL "true")
    set(in_git TRUE)
  endif()
endif()

if(in_git)
  # -a: binary files (a .glb's uri, a picture's metadata) are searched as text too.
  execute_process(COMMAND "${GIT}" -C "${SOURCE_DIR}" grep -n -a -E -e "${pattern}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE hits ERROR_VARIABLE err)
  if(rc EQUAL 1)  # git grep: 0 found, 1 nothing found, more an error
    execute_process(COMMAND "${GIT}" -C "${SOURCE_DIR}" ls-files
                    OUTPUT_VARIABLE files)
    string(REGEX MATCHALL "[^\n]+" files "${files}")
    list(LENGTH files count)
    message(STATUS "the ${count} files git tracks refer to nothing outside the repository")
    return()
  elseif(NOT rc EQUAL 0)
    message(FATAL_ERROR "git grep failed (${rc}): ${err}")
  endif()
else()
  file(GLOB_RECURSE files LIST_DIRECTORIES false RELATIVE "${SOURCE_DIR}" "${SOURCE_DIR}/*")
  list(FILTER files EXCLUDE REGEX "^(\\.git|build)/")
  set(hits "")
  foreach(f IN LISTS files)
    file(STRINGS "${SOURCE_DIR}/${f}" lines REGEX "${pattern}")
    foreach(line IN LISTS lines)
      string(APPEND hits "${f}: ${line}\n")
    endforeach()
  endforeach()
  list(LENGTH files count)
  if(NOT hits)
    message(STATUS "the ${count} files (not a git work tree: all but .git and build/) refer to "
                   "nothing outside the repository")
    return()
  endif()
endif()
message(FATAL_ERROR "these files refer to the shared area outside the repository; the project "
                    "must be self-contained (copy what it needs into it):\n${hits}")
