# Precompiled headers: the standard library, Eigen and spdlog are parsed once per target instead
# of once per file (they are half or more of most files' compile time), and a target adds the
# heavy headers most of its files include (OpenCV, nlohmann-json, CLI11, GoogleTest). A cold build
# on CI's 2 cores is the largest part of its time.
option(UWSFM_PRECOMPILED_HEADERS "Precompile the common third-party headers of each target" ON)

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
