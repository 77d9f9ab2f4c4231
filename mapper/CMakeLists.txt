add_library(uwsfm_mapper
  bundle_adjustment.cc)
target_link_libraries(uwsfm_mapper PUBLIC uwsfm_geometry uwsfm_io uwsfm_core PRIVATE Ceres::ceres)
