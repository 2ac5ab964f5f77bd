# A project that only finds MuJoCo as mechsearch does (ctest mujoco_pin): configured by
# tests/tools/mujoco_pin.cmake against a release folder of another version, which it must refuse.
cmake_minimum_required(VERSION 3.22)
project(mujoco_pin LANGUAGES C)
include(${CMAKE_CURRENT_SOURCE_DIR}/../../../cmake/mechsearch_mujoco.cmake)
