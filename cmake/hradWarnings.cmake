# Warnings for our own programs (tests, examples, benchmarks), never pushed onto users' targets.
add_library(hrad_warnings INTERFACE)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(hrad_warnings INTERFACE -Wall -Wextra -Wpedantic
                         $<$<BOOL:${HRAD_WERROR}>:-Werror>)
endif()
option(HRAD_WERROR "Treat warnings as errors in hrad's own programs" OFF)
