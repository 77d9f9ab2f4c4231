cmake_minimum_required(VERSION 3.25)
project(uwsfm VERSION 0.1.0 LANGUAGES CXX)

# Release unless asked otherwise: SfM on thousands of images is unusable in Debug.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(UWSFM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(UWSFM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

add_compile_options(-Wall -Wextra)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Dependencies)

# Libraries in their one-way dependency order (DESIGN.md, "Source layout").
add_subdirectory(core)
add_subdirectory(geometry)
add_subdirectory(io)
add_subdirectory(features)
add_subdirectory(pgo)
add_subdirectory(mapper)
add_subdirectory(pipeline)
add_subdirectory(sim)
add_subdirectory(tools)

if(UWSFM_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

if(UWSFM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
