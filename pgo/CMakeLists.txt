add_library(uwsfm_pgo
  pose_graph.cc)
target_link_libraries(uwsfm_pgo PUBLIC uwsfm_geometry uwsfm_core PRIVATE Ceres::ceres)
