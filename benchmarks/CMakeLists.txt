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
