add_library(uwsfm_sim
  board_images.cc
  geometry_only.cc
  inwater_calibration.cc
  options_json.cc
  navigation_error.cc
  presets.cc
  renderer.cc
  simulation.cc
  terrain.cc
  trajectory.cc)
target_link_libraries(uwsfm_sim PUBLIC uwsfm_io uwsfm_geometry uwsfm_core opencv_core
  PRIVATE uwsfm_features Ceres::ceres GeographicLib::GeographicLib nlohmann_json::nlohmann_json opencv_imgcodecs)
uwsfm_use_solver_headers(uwsfm_sim)
