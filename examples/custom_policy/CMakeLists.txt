# An out-of-tree project on the installed mechsearch package: a search policy of its own,
# registered beside the built-in ones and run in a small study. Configure with
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<mechsearch install prefix>
cmake_minimum_required(VERSION 3.22)
project(mechsearch_custom_policy LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(mechsearch 0.2 REQUIRED CONFIG)

# the study runner brings the policies, the simulator and the object sets with it
add_executable(custom_policy custom_policy.cc)
target_link_libraries(custom_policy PRIVATE mechsearch::study)
target_compile_options(custom_policy PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
