cmake_minimum_required(VERSION 3.22)
project(mechsearch VERSION 0.2.0 LANGUAGES C CXX)

# release by default: researchers run thousands of heaps
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MECHSEARCH_BUILD_TESTS "Build the GoogleTest suites" ON)
option(MECHSEARCH_BUILD_BENCHMARKS "Build the Google Benchmark microbenchmarks (when Google Benchmark is found)" ON)
option(MECHSEARCH_WERROR "Treat warnings as errors" OFF)
option(MECHSEARCH_BUILD_PYTHON "Build the Python package (when pybind11 and Python 3 are found)" ON)
# the standard library, nlohmann/json, Eigen, OpenCV core and MuJoCo parsed once per target
# (cmake/precompiled.h): a fresh build of the program took 428 s against 486 s without, 2 cores
option(MECHSEARCH_PRECOMPILED_HEADERS "Precompile the heavy shared headers once per target" ON)

include(GNUInstallDirs)
include(cmake/mechsearch_library.cmake)

# warnings on for our own targets only (exported: static libraries name it as a link-only dependency)
add_library(mechsearch_warnings INTERFACE)
set_target_properties(mechsearch_warnings PROPERTIES EXPORT_NAME warnings)
install(TARGETS mechsearch_warnings EXPORT mechsearchTargets)
target_compile_options(mechsearch_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wunused
                       -Woverloaded-virtual -Wdouble-promotion)
if(MECHSEARCH_WERROR)
  target_compile_options(mechsearch_warnings INTERFACE -Werror)
endif()

# MuJoCo: the pinned release, PyPI's wheel in .venv/ (tools/install_deps.sh) or -DMUJOCO_ROOT
include(cmake/mechsearch_mujoco.cmake)
# an installed program or module finds the libmujoco it was linked with where it was found
list(APPEND CMAKE_INSTALL_RPATH ${MUJOCO_LIBRARY_DIR})
# packaged dependencies (Debian 12)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(assimp REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(CGAL 5.5 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS EGL OpenGL)
# optional: Bullet 3.24 (single precision, Bullet's default build) for the peer baseline
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(BULLET QUIET IMPORTED_TARGET bullet>=3.24)
endif()

# the core libraries, bottom up: base -> models -> sim -> perception -> policies
add_subdirectory(base)
add_subdirectory(models)
add_subdirectory(sim)
add_subdirectory(perception)
add_subdirectory(policies)
if(BULLET_FOUND)
  add_subdirectory(peer/bullet)
else()
  message(STATUS "Bullet not found: the peer baseline (mechsearch peer) is not built")
endif()
# the applications built on the core (study, report, evaluation, profile, dataset) and the CLI
add_subdirectory(tools)

# the Python package over the core and the tools (pybind11): the project's environment .venv/
# (Debian's interpreter with its python3-numpy and python3-pytest, and PyPI's mujoco), else
# Debian's interpreter, unless one is named
if(MECHSEARCH_BUILD_PYTHON)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS ${PROJECT_SOURCE_DIR}/.venv/bin/python)
    set(Python3_EXECUTABLE ${PROJECT_SOURCE_DIR}/.venv/bin/python)
  elseif(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 3.9 COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    find_package(pybind11 2.6 CONFIG)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "pybind11 or Python 3 not found: the Python package is not built")
  endif()
endif()

# the installable package: libraries, public headers and mechsearchConfig.cmake
include(cmake/mechsearch_package.cmake)

if(MECHSEARCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
