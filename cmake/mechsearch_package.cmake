# the installable package: `cmake --install build --prefix P` puts the libraries, the public
# headers and lib/cmake/mechsearch/mechsearchConfig.cmake (+ version file) under P; a project
# then uses
#   find_package(mechsearch 0.2 REQUIRED CONFIG)   # with CMAKE_PREFIX_PATH=P
#   target_link_libraries(app PRIVATE mechsearch::study)
include(CMakePackageConfigHelpers)
set(MECHSEARCH_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/mechsearch)

# the config looks for Bullet only when the peer baseline was built and exported
if(TARGET mechsearch_peer_bullet)
  set(MECHSEARCH_WITH_BULLET ON)
else()
  set(MECHSEARCH_WITH_BULLET OFF)
endif()

install(EXPORT mechsearchTargets NAMESPACE mechsearch:: DESTINATION ${MECHSEARCH_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/mechsearchConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/mechsearchConfig.cmake
                              INSTALL_DESTINATION ${MECHSEARCH_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/mechsearchConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/mechsearchConfig.cmake
              ${PROJECT_BINARY_DIR}/mechsearchConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/mechsearch_mujoco.cmake
        DESTINATION ${MECHSEARCH_CMAKE_DIR})
