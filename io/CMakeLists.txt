add_library(uwsfm_io
  atomic_file.cc
  calibration.cc
  camera_prior.cc
  color_ramp.cc
  colmap_binary.cc
  colmap_model_checks.cc
  colmap_text.cc
  csv_table.cc
  ground_truth.cc
  database.cc
  exif.cc
  geo_frame.cc
  geotiff.cc
  image_list.cc
  image_reader.cc
  model_port_housings.cc
  navigation.cc
  plot_canvas.cc
  ply.cc
  priors_stage.cc
  workspace_images.cc)
target_link_libraries(uwsfm_io PUBLIC uwsfm_core
  PRIVATE SQLite::SQLite3 GeographicLib::GeographicLib GDAL::GDAL exiv2lib yaml-cpp nlohmann_json::nlohmann_json fmt::fmt opencv_core opencv_imgcodecs opencv_imgproc spdlog::spdlog)
uwsfm_use_library_headers(uwsfm_io)
