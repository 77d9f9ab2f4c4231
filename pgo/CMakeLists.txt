add_library(uwsfm_pgo
  pose_graph.cc
  rotation_averaging.cc)
target_link_libraries(uwsfm_pgo PUBLIC uwsfm_geometry uwsfm_core PRIVATE Ceres::ceres)
