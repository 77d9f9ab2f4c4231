add_library(uwsfm_mapper
  bundle_adjustment.cc
  incremental_mapper.cc
  map_stage.cc)
target_link_libraries(uwsfm_mapper PUBLIC uwsfm_geometry uwsfm_io uwsfm_core PRIVATE Ceres::ceres nlohmann_json::nlohmann_json)
