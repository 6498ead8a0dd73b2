cmake_minimum_required(VERSION 3.25)
project(graspd VERSION 0.1.0 LANGUAGES CXX)

option(GRASP_WERROR "Treat warnings as errors" OFF)
option(GRASP_BUILD_TESTS "Build the tests" ON)
option(GRASP_BUILD_BENCH "Build the benchmarks" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GraspHelpers)

find_package(Threads REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

add_subdirectory(core)
add_subdirectory(api)
add_subdirectory(client)
add_subdirectory(server)

if(GRASP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(GRASP_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
