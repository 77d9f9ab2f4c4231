add_library(uwsfm_dense
  dem.cc
  dense_evaluation.cc
  dense_stage.cc
  depth_map_file.cc
  fusion.cc
  orthomosaic.cc
  patch_match.cc
  source_views.cc
  stereo_camera.cc
  undistortion.cc)
target_link_libraries(uwsfm_dense PUBLIC uwsfm_geometry uwsfm_io uwsfm_core opencv_core nlohmann_json::nlohmann_json
  PRIVATE flann::flann_cpp opencv_imgproc opencv_imgcodecs spdlog::spdlog)
uwsfm_use_library_headers(uwsfm_dense)
