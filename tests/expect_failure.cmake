# Runs a command that must fail: non-zero exit, and its output (stdout and stderr together) must
# match every regular expression given. Usage:
#   cmake -DCOMMAND="prog;arg1;arg2" -DEXPECT="regex1;regex2" -P expect_failure.cmake
execute_process(COMMAND ${COMMAND} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(all "${out}${err}")
if(rc EQUAL 0)
  message(FATAL_ERROR "expected a failure, but it exited 0:\n${all}")
endif()
if(rc MATCHES "[A-Za-z]")  # "Segmentation fault", "Child aborted": a crash is not a clean error
  message(FATAL_ERROR "it crashed (${rc}) instead of failing cleanly:\n${all}")
endif()
foreach(re IN LISTS EXPECT)
  if(NOT all MATCHES "${re}")
    message(FATAL_ERROR "the output does not match '${re}':\n${all}")
  endif()
endforeach()
message(STATUS "failed as expected (exit ${rc}):\n${all}")
