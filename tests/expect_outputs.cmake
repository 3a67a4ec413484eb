# Runs a command that must succeed: exit 0 (not a crash, not a non-zero code, whatever it printed
# first), its output (stdout and stderr together) matching every regular expression of EXPECT, and
# every file of OUTPUTS newly written (removed first, so an old file cannot pass) and not empty.
# Usage:
#   cmake -DCOMMAND="prog;arg1;arg2" [-DEXPECT="regex1;regex2"] [-DOUTPUTS="file1;file2"]
#         -P expect_outputs.cmake
# (CTest's PASS_REGULAR_EXPRESSION ignores the exit code: a program that prints the line and then
# exits with an error passes it. Use this instead, through hrad_add_checked_test.)
foreach(f IN LISTS OUTPUTS)
  file(REMOVE "${f}")
endforeach()
execute_process(COMMAND ${COMMAND} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(all "${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "it exited ${rc}:\n${all}")
endif()
foreach(re IN LISTS EXPECT)
  if(NOT all MATCHES "${re}")
    message(FATAL_ERROR "the output does not match '${re}':\n${all}")
  endif()
endforeach()
foreach(f IN LISTS OUTPUTS)
  if(NOT EXISTS "${f}")
    message(FATAL_ERROR "it did not write ${f}:\n${all}")
  endif()
  file(SIZE "${f}" size)
  if(size EQUAL 0)
    message(FATAL_ERROR "${f} is empty")
  endif()
  message(STATUS "wrote ${f} (${size} bytes)")
endforeach()
message(STATUS "${all}")
