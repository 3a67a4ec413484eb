# Finds the dependencies of the parts that are switched on. Used both when hrad is built and,
# through hradConfig.cmake, when it is consumed (HRAD_FIND_DEP is find_package or find_dependency).
if(NOT DEFINED HRAD_FIND_DEP)
  set(HRAD_FIND_DEP find_package)
  set(_hrad_required REQUIRED)
else()
  set(_hrad_required)
endif()

cmake_language(CALL ${HRAD_FIND_DEP} glm ${_hrad_required})

if(HRAD_WITH_OPENMESH)
  cmake_language(CALL ${HRAD_FIND_DEP} OpenMesh ${_hrad_required})
endif()

if(HRAD_WITH_EMBREE)
  cmake_language(CALL ${HRAD_FIND_DEP} embree 3 ${_hrad_required})
  cmake_language(CALL ${HRAD_FIND_DEP} TBB ${_hrad_required})
endif()

if(HRAD_WITH_IO)
  cmake_language(CALL ${HRAD_FIND_DEP} TinyGLTF ${_hrad_required})
  cmake_language(CALL ${HRAD_FIND_DEP} nlohmann_json ${_hrad_required})
  # OpenEXR's config warns that PyImath is missing; that library is Python's and not ours.
  cmake_language(CALL ${HRAD_FIND_DEP} OpenEXR 3 ${_hrad_required})
  # Debian's libstb-dev ships compiled stb (stb_image, stb_image_write) with its headers in
  # /usr/include/stb; tinygltf's header includes them by their bare names.
  if(NOT TARGET hrad::stb)
    find_path(HRAD_STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb)
    find_library(HRAD_STB_LIBRARY stb)
    if(NOT HRAD_STB_INCLUDE_DIR OR NOT HRAD_STB_LIBRARY)
      message(FATAL_ERROR "hrad::io needs stb (Debian: libstb-dev); not found")
    endif()
    add_library(hrad::stb UNKNOWN IMPORTED)
    set_target_properties(hrad::stb PROPERTIES
      IMPORTED_LOCATION "${HRAD_STB_LIBRARY}"
      INTERFACE_INCLUDE_DIRECTORIES "${HRAD_STB_INCLUDE_DIR}")
  endif()
endif()
unset(_hrad_required)
