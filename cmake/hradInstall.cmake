# install(EXPORT) of the header-only targets, a package config that finds the dependencies again
# with find_dependency, and a version file (fmt's and nlohmann/json's packaging habits).
include(CMakePackageConfigHelpers)

set(HRAD_CMAKE_DIR "${CMAKE_INSTALL_DATADIR}/cmake/hrad")

install(DIRECTORY include/hrad DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(TARGETS ${HRAD_EXPORTED_TARGETS} EXPORT hradTargets)
install(EXPORT hradTargets NAMESPACE hrad:: DESTINATION "${HRAD_CMAKE_DIR}")

configure_package_config_file(cmake/hradConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/hradConfig.cmake"
  INSTALL_DESTINATION "${HRAD_CMAKE_DIR}")
# The headers are architecture-independent: ARCH_INDEPENDENT lets a 32-bit consumer use them too.
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/hradConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/hradConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/hradConfigVersion.cmake"
              cmake/hradDependencies.cmake
        DESTINATION "${HRAD_CMAKE_DIR}")
