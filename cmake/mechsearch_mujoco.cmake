# MuJoCo, at the one version mechsearch is pinned to (tools/python_requirements.txt), as the
# imported target mujoco::mujoco. Looked for, in order:
#   -DMUJOCO_ROOT=DIR   an official release folder (DIR/include/mujoco/mujoco.h, DIR/lib/libmujoco.so*)
#                       or an installed `mujoco` Python package folder (DIR/include/..., DIR/libmujoco.so.*)
#   .venv/              the project's environment that tools/install_deps.sh makes with PyPI's wheel
# Configure stops, naming what it found, when the headers are of another version. Included by
# the build and by the exported package (mechsearchConfig.cmake), which passes MUJOCO_ROOT on.

if(TARGET mujoco::mujoco)
  return()
endif()

# the pinned version, from the one line that pins it (the build); the package passes its own
if(NOT DEFINED MECHSEARCH_MUJOCO_VERSION)
  file(STRINGS ${CMAKE_CURRENT_LIST_DIR}/../tools/python_requirements.txt _pin REGEX "^mujoco==")
  string(REGEX REPLACE "^mujoco==([0-9.]+).*" "\\1" MECHSEARCH_MUJOCO_VERSION "${_pin}")
endif()
if(NOT MECHSEARCH_MUJOCO_VERSION MATCHES "^[0-9]+\\.[0-9]+\\.[0-9]+$")
  message(FATAL_ERROR "mechsearch: no MuJoCo version pinned (tools/python_requirements.txt)")
endif()

# the candidate folders: the one given, else the project's environment's package
if(NOT DEFINED MUJOCO_ROOT)
  set(MUJOCO_ROOT "" CACHE PATH "MuJoCo release folder or installed mujoco Python package folder")
endif()
set(_roots)
if(MUJOCO_ROOT)
  list(APPEND _roots ${MUJOCO_ROOT})
else()
  file(GLOB _venv_roots ${CMAKE_CURRENT_LIST_DIR}/../.venv/lib/python3*/site-packages/mujoco)
  list(APPEND _roots ${_venv_roots})
endif()

# a new folder or pin looks again rather than keep what an earlier configure found
if(NOT "${MUJOCO_ROOT};${MECHSEARCH_MUJOCO_VERSION}" STREQUAL "${_MECHSEARCH_MUJOCO_SEARCHED}")
  unset(MUJOCO_INCLUDE_DIR CACHE)
  unset(MUJOCO_LIBRARY CACHE)
endif()
set(_MECHSEARCH_MUJOCO_SEARCHED "${MUJOCO_ROOT};${MECHSEARCH_MUJOCO_VERSION}" CACHE INTERNAL "")
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h PATHS ${_roots} PATH_SUFFIXES include NO_DEFAULT_PATH)
find_library(MUJOCO_LIBRARY NAMES mujoco libmujoco.so.${MECHSEARCH_MUJOCO_VERSION}
             PATHS ${_roots} PATH_SUFFIXES lib "" NO_DEFAULT_PATH)
# a new pin or a reinstalled MuJoCo configures again
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${CMAKE_CURRENT_LIST_DIR}/../tools/python_requirements.txt)
if(NOT MUJOCO_INCLUDE_DIR OR NOT MUJOCO_LIBRARY)
  message(FATAL_ERROR
    "mechsearch: MuJoCo ${MECHSEARCH_MUJOCO_VERSION} not found (looked in '${_roots}'). "
    "Run tools/install_deps.sh (it installs PyPI's mujoco==${MECHSEARCH_MUJOCO_VERSION} into .venv/), "
    "or give a release folder with -DMUJOCO_ROOT=DIR.")
endif()

# the headers' version, as mujoco.h states it (mjVERSION_HEADER = 1000000 major + 1000 minor + patch)
file(STRINGS ${MUJOCO_INCLUDE_DIR}/mujoco/mujoco.h _line REGEX "^#define mjVERSION_HEADER ")
string(REGEX REPLACE "^#define mjVERSION_HEADER ([0-9]+).*" "\\1" _code "${_line}")
if(_code LESS 1000)
  # before semantic versioning (3.5) the code was 100 major + 10 minor + patch (2.2.2: 222)
  math(EXPR _major "${_code} / 100")
  math(EXPR _minor "(${_code} / 10) % 10")
  math(EXPR _patch "${_code} % 10")
else()
  math(EXPR _major "${_code} / 1000000")
  math(EXPR _minor "(${_code} / 1000) % 1000")
  math(EXPR _patch "${_code} % 1000")
endif()
set(MUJOCO_VERSION ${_major}.${_minor}.${_patch})
if(NOT MUJOCO_VERSION VERSION_EQUAL MECHSEARCH_MUJOCO_VERSION)
  message(FATAL_ERROR
    "mechsearch: MuJoCo ${MUJOCO_VERSION} found (${MUJOCO_INCLUDE_DIR}), but mechsearch is pinned "
    "to ${MECHSEARCH_MUJOCO_VERSION}: its trials are reproducible on that engine only. Run "
    "tools/install_deps.sh or point -DMUJOCO_ROOT at a ${MECHSEARCH_MUJOCO_VERSION} release.")
endif()

# the imported target; the library's own folder goes on the build and install rpath
add_library(mujoco::mujoco SHARED IMPORTED GLOBAL)
set_target_properties(mujoco::mujoco PROPERTIES IMPORTED_LOCATION ${MUJOCO_LIBRARY}
                      INTERFACE_INCLUDE_DIRECTORIES ${MUJOCO_INCLUDE_DIR})
get_filename_component(MUJOCO_LIBRARY_DIR ${MUJOCO_LIBRARY} DIRECTORY)
# the folder found, which the exported package looks in first
get_filename_component(MUJOCO_FOUND_ROOT ${MUJOCO_INCLUDE_DIR} DIRECTORY)
message(STATUS "MuJoCo ${MUJOCO_VERSION}: ${MUJOCO_LIBRARY}")
