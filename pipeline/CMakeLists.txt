add_library(uwsfm_pipeline
  calibrate_stage.cc
  emitted_jobs.cc
  export_stage.cc
  peak_memory.cc
  point_colors.cc
  raster_products.cc
  report_stage.cc
  run_config.cc
  run_pipeline.cc
  run_state.cc
  survey_plots.cc
  trajectory_export.cc
  undistorted_workspace.cc)
target_link_libraries(uwsfm_pipeline PUBLIC uwsfm_mapper uwsfm_dense uwsfm_features uwsfm_io uwsfm_core nlohmann_json::nlohmann_json
  PRIVATE GDAL::GDAL flann::flann_cpp opencv_imgproc opencv_imgcodecs spdlog::spdlog)
uwsfm_use_library_headers(uwsfm_pipeline)
