add_library(uwsfm_core
  camera.cc
  calibration_board.cc
  camera_models.cc
  error.cc
  logging.cc
  median.cc
  port_housing.cc
  pose_prior.cc
  natural_order.cc
  progress.cc
  reconstruction.cc
  rigid3.cc
  sim3.cc
  thread_pool.cc
  view_graph.cc)
target_include_directories(uwsfm_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uwsfm_core PUBLIC Eigen3::Eigen spdlog::spdlog Threads::Threads)
uwsfm_use_library_headers(uwsfm_core)
