# Benchmarks: programs that measure and write their tables (under results/ in this build
# directory). They print and save, never assert, and are not part of CTest.
if(HRAD_WITH_EMBREE AND HRAD_WITH_OPENMESH)
  # Visibility queries per second: the wrapper against bare rtcOccluded1, one thread and all cores,
  # and the cost of Visibility::fraction per pair.
  add_executable(bench_visibility visibility_throughput.cpp)
  target_link_libraries(bench_visibility PRIVATE hrad::embree hrad::openmesh TBB::tbb hrad_warnings)
  target_compile_definitions(bench_visibility PRIVATE
    HRAD_BENCH_RESULTS_DIR="${CMAKE_CURRENT_BINARY_DIR}/results")
endif()

if(HRAD_WITH_EMBREE AND HRAD_WITH_OPENMESH)
  # The hierarchical solver on the Cornell box: time per phase, links, memory, rays per second.
  add_executable(bench_hierarchical hierarchical_cornell.cpp)
  target_link_libraries(bench_hierarchical PRIVATE hrad::embree hrad::openmesh hrad_warnings)
  target_compile_definitions(bench_hierarchical PRIVATE
    HRAD_BENCH_RESULTS_DIR="${CMAKE_CURRENT_BINARY_DIR}/results")
endif()

if(HRAD_WITH_EMBREE AND HRAD_WITH_OPENMESH)
  # Classic (gathering, progressive) against hierarchical on the Cornell box: time and memory
  # against N, lighting changes, log-log slopes.
  add_executable(bench_classic classic_scaling.cpp)
  target_link_libraries(bench_classic PRIVATE hrad::embree hrad::openmesh hrad_warnings)
  target_compile_definitions(bench_classic PRIVATE
    HRAD_BENCH_RESULTS_DIR="${CMAKE_CURRENT_BINARY_DIR}/results")
endif()

if(HRAD_WITH_EMBREE AND HRAD_WITH_OPENMESH)
  # The speed/accuracy trade: every solver on three scenes against a Monte Carlo reference; time,
  # memory, links and error, the time to reach 5/2/1 % error, scaling slopes (plot_tradeoff.py
  # draws the plots and RESULTS.md).
  add_executable(bench_tradeoff tradeoff.cpp)
  target_link_libraries(bench_tradeoff PRIVATE hrad::embree hrad::openmesh TBB::tbb hrad_warnings)
  target_compile_definitions(bench_tradeoff PRIVATE
    HRAD_BENCH_RESULTS_DIR="${CMAKE_CURRENT_BINARY_DIR}/results")
endif()

# The kernels' per-call cost, with Google Benchmark (Debian's libbenchmark-dev, which make bench
# installs); left out of a build without it.
find_package(benchmark CONFIG QUIET)
if(benchmark_FOUND AND HRAD_WITH_EMBREE AND HRAD_WITH_OPENMESH)
  add_executable(bench_kernels kernels.cpp)
  target_link_libraries(bench_kernels PRIVATE hrad::embree hrad::openmesh benchmark::benchmark
                                              hrad_warnings)
elseif(NOT benchmark_FOUND)
  message(STATUS "hrad: Google Benchmark not found: bench_kernels is not built (apt-get install libbenchmark-dev)")
endif()
