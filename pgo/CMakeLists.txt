add_library(uwsfm_pgo
  navigation_drift.cc
  pose_graph.cc
  global_positioning.cc
  rotation_averaging.cc)
target_link_libraries(uwsfm_pgo PUBLIC uwsfm_geometry uwsfm_core PRIVATE Ceres::ceres)
uwsfm_use_solver_headers(uwsfm_pgo)
