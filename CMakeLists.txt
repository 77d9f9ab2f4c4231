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

option(UWSFM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (scripts/sanitize.sh)" OFF)
option(UWSFM_FUZZ "Build the libFuzzer targets under fuzz/ (clang; scripts/fuzz.sh)" OFF)

# Unity builds: each target's files are compiled eight to a file, so the template code they share
# (Eigen, Ceres, spdlog, the standard library) is instantiated once a batch, not once a file: a cold
# build on 2 cores takes 6-7 instead of 10 minutes (358 / 600 s here, 418 / 603 s in CI's fresh
# clone). The price: two files of one target must not define the same name in their anonymous
# namespaces (shared constants live in core/).
option(UWSFM_UNITY_BUILD "Compile each target's files in batches (faster cold builds)" ON)
set(CMAKE_UNITY_BUILD ${UWSFM_UNITY_BUILD})

add_compile_options(-Wall -Wextra)

# Sanitized builds stop at the first report, so a test cannot pass over one.
if(UWSFM_SANITIZE OR UWSFM_FUZZ)
  set(sanitizers -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_compile_options(${sanitizers})
  add_link_options(${sanitizers})
  # Under ASan, Eigen switches to its own aligned allocator (pointers offset into the malloc'd
  # block), while Debian's OpenGV and Ceres, built without it, use plain malloc and free; their
  # inline Eigen code and ours are one set of weak symbols at run time, so a block one allocates
  # the other frees ("free on address which was not malloc()-ed" in OpenGV's fivept_nister).
  # glibc's and ASan's malloc are 16-byte aligned: Eigen's plain allocator is right for both.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
if(UWSFM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "UWSFM_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Dependencies)
include(PrecompiledHeaders)

# Libraries in their one-way dependency order (DESIGN.md, "Source layout").
add_subdirectory(core)
add_subdirectory(geometry)
add_subdirectory(io)
add_subdirectory(features)
add_subdirectory(pgo)
add_subdirectory(mapper)
add_subdirectory(dense)
if(MPI_CXX_FOUND)
  add_subdirectory(distributed)  # cluster jobs on MPI ranks (`uwsfm map --mpi`)
else()
  message(STATUS "MPI not found: uwsfm map --mpi will say so (install libopenmpi-dev)")
endif()
add_subdirectory(pipeline)
add_subdirectory(sim)
add_subdirectory(tools)
add_subdirectory(fuzz)

if(UWSFM_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

if(UWSFM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
