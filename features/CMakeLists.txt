add_library(uwsfm_features
  board_detection.cc
  color_normalization.cc
  descriptor_matching.cc
  extract_stage.cc
  feature_cache.cc
  match_stage.cc
  pairing.cc
  sift.cc)
target_link_libraries(uwsfm_features PUBLIC uwsfm_io uwsfm_geometry uwsfm_core opencv_core opencv_aruco
  PRIVATE OpenBLAS::OpenBLAS flann::flann_cpp opencv_imgproc opencv_imgcodecs opencv_features2d opencv_calib3d)
uwsfm_use_library_headers(uwsfm_features)
