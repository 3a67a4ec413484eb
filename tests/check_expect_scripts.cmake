# The test scripts must be able to fail: expect_outputs.cmake (a command that must succeed)
# refuses a program that prints the expected line and then exits 2 (which CTest's
# PASS_REGULAR_EXPRESSION passes) or aborts; expect_failure.cmake (one that must fail cleanly)
# refuses one that prints it and then aborts, or exits 0. And each passes what it is meant to
# pass, so that a refusal is for the reason it gives.
# Run as: cmake -DTESTS_DIR=.../tests -P check_expect_scripts.cmake
cmake_minimum_required(VERSION 3.25)
find_program(SH sh REQUIRED)
set(line "converged after 3 iterations")
set(prints ${SH} -c "echo '${line}'")
set(prints_then_fails ${SH} -c "echo '${line}' && exit 2")
set(prints_then_aborts ${SH} -c "echo '${line}' && kill -ABRT $$")
set(failures "")

# check(SCRIPT WHAT WANT COMMAND...): runs tests/SCRIPT.cmake on COMMAND, expecting the line;
# WANT is "passes" or a regex that the refusal's message must match.
function(check script what want)
  execute_process(COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${ARGN}"
                          "-DEXPECT=converged after [0-9]+ iterations"
                          -P "${TESTS_DIR}/${script}.cmake"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(want STREQUAL "passes")
    set(ok FALSE)
    if(rc EQUAL 0)
      set(ok TRUE)
    endif()
  else()
    set(ok FALSE)
    if(NOT rc EQUAL 0 AND "${out}${err}" MATCHES "${want}")
      set(ok TRUE)
    endif()
  endif()
  if(ok)
    if(want STREQUAL "passes")
      message(STATUS "${script}.cmake on a program that ${what}: passes")
    else()
      message(STATUS "${script}.cmake on a program that ${what}: refused ('${want}')")
    endif()
  else()
    string(APPEND failures "\n  ${script}.cmake on a program that ${what}: wanted '${want}', "
                           "got exit ${rc}:\n${out}${err}")
    set(failures "${failures}" PARENT_SCOPE)
  endif()
endfunction()

check(expect_outputs "prints the line" passes ${prints})
check(expect_outputs "prints the line, then exits 2" "it exited 2" ${prints_then_fails})
check(expect_outputs "prints the line, then aborts" "it exited [A-Za-z]" ${prints_then_aborts})
check(expect_failure "prints the line, then exits 2" passes ${prints_then_fails})
check(expect_failure "prints the line, then aborts" "it crashed" ${prints_then_aborts})
check(expect_failure "prints the line, then exits 0" "expected a failure, but it exited 0" ${prints})
if(failures)
  message(FATAL_ERROR "the test scripts do not check what they say:${failures}")
endif()
