# The library's targets: one INTERFACE target per optional dependency (libigl's habit), each with a
# namespaced alias, so that a user links only what they use:
#   hrad::core      GLM only: patches, form factors, solvers, statistics
#   hrad::openmesh  + OpenMesh 9: the Scene of surfaces
#   hrad::embree    + Embree 3 (and TBB): visibility
#   hrad::io        + tinygltf, OpenEXR, stb: glTF input, image output
#   hrad::hrad      all of the above
include(GNUInstallDirs)
include(hradDependencies)

set(_hrad_include "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>"
                  "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")

add_library(hrad_core INTERFACE)
target_include_directories(hrad_core INTERFACE ${_hrad_include})
target_compile_features(hrad_core INTERFACE cxx_std_20)
target_link_libraries(hrad_core INTERFACE glm::glm)
set_target_properties(hrad_core PROPERTIES EXPORT_NAME core)
add_library(hrad::core ALIAS hrad_core)
set(HRAD_EXPORTED_TARGETS hrad_core)
set(HRAD_COMPONENTS core)

if(HRAD_WITH_OPENMESH)
  add_library(hrad_openmesh INTERFACE)
  target_link_libraries(hrad_openmesh INTERFACE hrad_core OpenMeshCore)
  # OpenMesh's headers use M_PI and friends.
  target_compile_definitions(hrad_openmesh INTERFACE _USE_MATH_DEFINES)
  set_target_properties(hrad_openmesh PROPERTIES EXPORT_NAME openmesh)
  add_library(hrad::openmesh ALIAS hrad_openmesh)
  list(APPEND HRAD_EXPORTED_TARGETS hrad_openmesh)
  list(APPEND HRAD_COMPONENTS openmesh)
endif()

if(HRAD_WITH_EMBREE)
  add_library(hrad_embree INTERFACE)
  target_link_libraries(hrad_embree INTERFACE hrad_core embree TBB::tbb)
  set_target_properties(hrad_embree PROPERTIES EXPORT_NAME embree)
  add_library(hrad::embree ALIAS hrad_embree)
  list(APPEND HRAD_EXPORTED_TARGETS hrad_embree)
  list(APPEND HRAD_COMPONENTS embree)
endif()

if(HRAD_WITH_IO)
  add_library(hrad_io INTERFACE)
  target_link_libraries(hrad_io INTERFACE hrad_openmesh TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json
                      OpenEXR::OpenEXR hrad::stb)
  set_target_properties(hrad_io PROPERTIES EXPORT_NAME io)
  add_library(hrad::io ALIAS hrad_io)
  list(APPEND HRAD_EXPORTED_TARGETS hrad_io)
  list(APPEND HRAD_COMPONENTS io)
endif()

add_library(hrad_all INTERFACE)
foreach(_t IN LISTS HRAD_EXPORTED_TARGETS)
  target_link_libraries(hrad_all INTERFACE ${_t})
endforeach()
set_target_properties(hrad_all PROPERTIES EXPORT_NAME hrad)
add_library(hrad::hrad ALIAS hrad_all)
list(APPEND HRAD_EXPORTED_TARGETS hrad_all)
