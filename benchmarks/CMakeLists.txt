# Benchmarks: programs that measure and write their tables (under results/ in this build
# directory). They print and save, never assert, and are not part of CTest.
if(NOT (HRAD_WITH_EMBREE AND HRAD_WITH_OPENMESH))
  return()
endif()

# hrad_add_benchmark(NAME SOURCE [LIBS ...]): a program on Embree and OpenMesh, with its results
# directory.
# With HRAD_BENCHMARKS_CHECK_ONLY, an object library compiled with -fsyntax-only instead (no
# object file is written, so it is checked again at every build).
function(hrad_add_benchmark name source)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  if(HRAD_BENCHMARKS_CHECK_ONLY AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    add_library(${name} OBJECT ${source})
    target_compile_options(${name} PRIVATE -fsyntax-only)
  else()
    add_executable(${name} ${source})
  endif()
  target_link_libraries(${name} PRIVATE hrad::embree hrad::openmesh ${ARG_LIBS} hrad_warnings)
  target_compile_definitions(${name} PRIVATE
    HRAD_BENCH_RESULTS_DIR="${CMAKE_CURRENT_BINARY_DIR}/results")
endfunction()

# EmbreeVisibility queries per second: the wrapper against bare rtcOccluded1, one thread and all cores,
# and the cost of EmbreeVisibility::fraction per pair.
hrad_add_benchmark(bench_visibility visibility_throughput.cpp LIBS TBB::tbb)
# The hierarchical solver on the Cornell box: time per phase, links, memory, rays per second.
hrad_add_benchmark(bench_hierarchical hierarchical_cornell.cpp)
# Classic (gathering, progressive) against hierarchical on the Cornell box: time and memory
# against N, lighting changes, log-log slopes.
hrad_add_benchmark(bench_classic classic_scaling.cpp)
# The speed/accuracy trade: every solver on three scenes against a Monte Carlo reference; time,
# memory, links and error, the time to reach 5/2/1 % error, scaling slopes (plot_tradeoff.py
# draws the plots and RESULTS.md).
hrad_add_benchmark(bench_tradeoff tradeoff.cpp LIBS TBB::tbb hrad::io)
# Cost against the input faces with clusters and without: a furnished hall of N props, the
# Cornell box cut into k × k per face, a closed sphere (exact solution); time per phase, memory,
# links per face, error, log-log slopes.
hrad_add_benchmark(bench_clusters clusters_scaling.cpp LIBS TBB::tbb)
# The study scenes written out for Mitsuba 3 (benchmarks/mitsuba_reference.py), a second,
# independent reference beside hrad::PathReference.
hrad_add_benchmark(bench_mitsuba_scene mitsuba_scene.cpp)

# Dynamic radiosity: a moved surface's frames (set_transform) against full solves of the moved
# scenes: time, links traced again, the picture's difference, drift over many frames.
hrad_add_benchmark(bench_dynamic dynamic.cpp)
# Where a solution's light goes wrong, link by link: the carried factors against area means, the
# 2 × 2 cubature mean, ∫∫K·v by Monte Carlo with the source's mean B and with B where each source
# point lies, and the light between pairs no link joins.
hrad_add_benchmark(bench_link_budget link_budget.cpp LIBS TBB::tbb)
# The kernels' per-call cost, with Google Benchmark (Debian's libbenchmark-dev, which make bench
# installs); left out of a build without it.
find_package(benchmark CONFIG QUIET)
if(benchmark_FOUND)
  hrad_add_benchmark(bench_kernels kernels.cpp LIBS benchmark::benchmark)
else()
  message(STATUS "hrad: Google Benchmark not found: bench_kernels is not built (apt-get install libbenchmark-dev)")
endif()
