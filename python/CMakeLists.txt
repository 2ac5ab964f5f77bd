# The Python package `mechsearch`: the C++ core as mechsearch._core (pybind11) and the
# pure-Python parts (SearchEnv, spaces, bench). Built into build/python (PYTHONPATH) and
# installed into lib/python3.X/dist-packages under the prefix.

# the compiled module (benchmarks/ holds the measurement of the Python overhead)
pybind11_add_module(mechsearch_python MODULE NO_EXTRAS src/module.cc src/actions.cc src/episode.cc src/arrays.cc
                    src/statistics.cc src/json_bridge.cc src/commands.cc)
set_target_properties(mechsearch_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/mechsearch)
target_link_libraries(mechsearch_python PRIVATE mechsearch_dataset mechsearch_evaluation mechsearch_profile mechsearch_report mechsearch_study mechsearch_policies mechsearch_sim
                      mechsearch_perception mechsearch_models mechsearch_base mechsearch_warnings)
# the Bullet peer (mechsearch.peer), only when Bullet was found
if(TARGET mechsearch_peer_bullet)
  target_link_libraries(mechsearch_python PRIVATE mechsearch_peer_bullet)
  target_compile_definitions(mechsearch_python PRIVATE MECHSEARCH_HAVE_BULLET)
endif()
# the isolated importer's worker, installed or in this build tree
target_compile_definitions(mechsearch_python PRIVATE
  MECHSEARCH_INSTALLED_IMPORT_WORKER="${CMAKE_INSTALL_FULL_BINDIR}/mechsearch-import-worker"
  MECHSEARCH_BUILD_IMPORT_WORKER="$<TARGET_FILE:mechsearch-import-worker>")
add_dependencies(mechsearch_python mechsearch-import-worker)

# the pure-Python files, copied beside it whenever they change
file(GLOB MECHSEARCH_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mechsearch/*.py)
set(copied)
foreach(src ${MECHSEARCH_PYTHON_SOURCES})
  get_filename_component(name ${src} NAME)
  set(dst ${CMAKE_BINARY_DIR}/python/mechsearch/${name})
  add_custom_command(OUTPUT ${dst} COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${dst}
                     DEPENDS ${src} COMMENT "python/mechsearch/${name}")
  list(APPEND copied ${dst})
endforeach()
add_custom_target(mechsearch_python_files ALL DEPENDS ${copied})
add_dependencies(mechsearch_python mechsearch_python_files)

# installed as a package of the interpreter it was built for
set(MECHSEARCH_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where cmake --install puts the mechsearch package, under the prefix")
install(TARGETS mechsearch_python LIBRARY DESTINATION ${MECHSEARCH_PYTHON_INSTALL_DIR}/mechsearch)
install(FILES ${MECHSEARCH_PYTHON_SOURCES} DESTINATION ${MECHSEARCH_PYTHON_INSTALL_DIR}/mechsearch)
