# hrad_add_checked_test(NAME [FAILS] COMMAND program args... [EXPECT regex...] [OUTPUTS file...]):
# a CTest test that checks the exit code as well as the output. Without FAILS it runs through
# tests/expect_outputs.cmake: exit 0, the output (stdout and stderr) matching every EXPECT, every
# file of OUTPUTS newly written. With FAILS, through tests/expect_failure.cmake: a non-zero exit
# that is not a crash (a signal), the output matching every EXPECT. PROGRAM may be a target.
# CTest's own PASS_REGULAR_EXPRESSION ignores the exit code (a program that prints the line and
# then fails, as after a sanitizer's report, passes it; only death by a signal fails), so hrad's
# tests never use it. A regex may not contain ';' (a list separator): write '.' for it.
function(hrad_add_checked_test name)
  cmake_parse_arguments(ARG "FAILS" "" "COMMAND;EXPECT;OUTPUTS" ${ARGN})
  if(NOT ARG_COMMAND OR ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "hrad_add_checked_test(${name}): COMMAND missing or unknown arguments "
                        "'${ARG_UNPARSED_ARGUMENTS}'")
  endif()
  list(POP_FRONT ARG_COMMAND program)
  if(TARGET ${program})
    set(program "$<TARGET_FILE:${program}>")
  endif()
  set(command ${program} ${ARG_COMMAND})
  if(ARG_FAILS)
    if(ARG_OUTPUTS)
      message(FATAL_ERROR "hrad_add_checked_test(${name}): FAILS takes no OUTPUTS")
    endif()
    set(script "${PROJECT_SOURCE_DIR}/tests/expect_failure.cmake")
  else()
    set(script "${PROJECT_SOURCE_DIR}/tests/expect_outputs.cmake")
  endif()
  add_test(NAME "${name}"
           COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${command}" "-DEXPECT=${ARG_EXPECT}"
                   "-DOUTPUTS=${ARG_OUTPUTS}" -P "${script}")
endfunction()
