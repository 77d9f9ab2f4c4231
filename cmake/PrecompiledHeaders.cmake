# Precompiled headers: the standard library, Eigen, spdlog, OpenCV's core and nlohmann-json are
# parsed once per build instead of once per file (they are half or more of most files' compile
# time); a cold build on CI's 2 cores is the largest part of its time. Each precompiled header is
# 150-200 MB, so targets share them: one for the libraries, one with Ceres for those that solve
# (Ceres brings glog's macros, which its headers test), and the test executables' own
# (tests/CMakeLists.txt). GCC takes a shared one only where every macro its headers test is
# defined alike (-Winvalid-pch says where not), so the set of each owner is the union of its users'.
option(UWSFM_PRECOMPILED_HEADERS "Precompile the common third-party headers" ON)

set(UWSFM_COMMON_HEADERS
  <algorithm> <array> <cmath> <cstdint> <filesystem> <fstream> <functional> <map> <memory>
  <optional> <set> <sstream> <string> <unordered_map> <utility> <vector>
  <Eigen/Core> <Eigen/Geometry> <spdlog/spdlog.h>)

# uwsfm_precompile_headers(target [header ...]): the common headers plus the target's own.
function(uwsfm_precompile_headers target)
  if(UWSFM_PRECOMPILED_HEADERS)
    target_precompile_headers(${target} PRIVATE ${UWSFM_COMMON_HEADERS} ${ARGN})
  endif()
endfunction()

# uwsfm_reuse_precompiled_headers(target from): the target compiles against from's.
function(uwsfm_reuse_precompiled_headers target from)
  if(UWSFM_PRECOMPILED_HEADERS)
    target_precompile_headers(${target} REUSE_FROM ${from})
  endif()
endfunction()

# The owners: object libraries of one empty file, built before the libraries that reuse them.
if(UWSFM_PRECOMPILED_HEADERS)
  set(library_headers <opencv2/core.hpp> <opencv2/imgproc.hpp> <nlohmann/json.hpp>)
  add_library(uwsfm_library_headers OBJECT ${CMAKE_CURRENT_LIST_DIR}/precompiled_headers.cc)
  target_link_libraries(uwsfm_library_headers PRIVATE Eigen3::Eigen spdlog::spdlog opencv_core opencv_imgproc
    nlohmann_json::nlohmann_json)
  uwsfm_precompile_headers(uwsfm_library_headers ${library_headers})

  add_library(uwsfm_solver_headers OBJECT ${CMAKE_CURRENT_LIST_DIR}/precompiled_headers.cc)
  target_link_libraries(uwsfm_solver_headers PRIVATE Eigen3::Eigen spdlog::spdlog opencv_core opencv_imgproc
    nlohmann_json::nlohmann_json Ceres::ceres)
  uwsfm_precompile_headers(uwsfm_solver_headers ${library_headers} <ceres/ceres.h>)
endif()

# uwsfm_use_library_headers(target) and uwsfm_use_solver_headers(target): a library's part.
function(uwsfm_use_library_headers target)
  uwsfm_reuse_precompiled_headers(${target} uwsfm_library_headers)
endfunction()
function(uwsfm_use_solver_headers target)
  uwsfm_reuse_precompiled_headers(${target} uwsfm_solver_headers)
endfunction()
