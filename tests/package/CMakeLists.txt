# Packaging: install hrad into a prefix of the build tree, then build and run a tiny consumer
# through find_package of that prefix and through add_subdirectory of the source tree, for the
# whole library and for the core alone. Each is a CTest test; the install is their fixture.
set(_prefix "${CMAKE_CURRENT_BINARY_DIR}/prefix")
set(_script "${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake")

add_test(NAME "package: install"
         COMMAND ${CMAKE_COMMAND} -E env --unset=DESTDIR
                 ${CMAKE_COMMAND} --install "${PROJECT_BINARY_DIR}" --prefix "${_prefix}")
set_tests_properties("package: install" PROPERTIES FIXTURES_SETUP hrad_installed)

foreach(mode find_package add_subdirectory)
  foreach(parts all core)
    set(name "package: ${mode} ${parts}")
    add_test(NAME "${name}"
             COMMAND ${CMAKE_COMMAND}
                     -DMODE=${mode} -DPARTS=${parts}
                     -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                     -DBINARY=${CMAKE_CURRENT_BINARY_DIR}/consumer_${mode}_${parts}
                     -DPREFIX=${_prefix} -DHRAD_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                     -DGENERATOR=${CMAKE_GENERATOR}
                     -P "${_script}")
    if(mode STREQUAL "find_package")
      set_tests_properties("${name}" PROPERTIES FIXTURES_REQUIRED hrad_installed)
    endif()
    if(parts STREQUAL "all")  # 20 s each, the release build's slowest tests: started first
      set_tests_properties("${name}" PROPERTIES COST 20)
    endif()
  endforeach()
endforeach()
