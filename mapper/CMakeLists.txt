add_library(uwsfm_mapper
  bundle_adjustment.cc
  camera_calibration.cc
  cluster_jobs.cc
  cluster_stage.cc
  clustering.cc
  correspondence_graph.cc
  eval_stage.cc
  hierarchical_mapper.cc
  evaluation.cc
  global_adjustment.cc
  global_mapper.cc
  incremental_mapper.cc
  incremental_models.cc
  late_registration.cc
  local_solver.cc
  map_stage.cc
  model_merging.cc
  observation_filter.cc
  packed_parameters.cc
  prior_alignment.cc
  track_completion.cc
  track_selection.cc
  unposed_images.cc
  weak_areas.cc)
target_link_libraries(uwsfm_mapper PUBLIC uwsfm_pgo uwsfm_geometry uwsfm_io uwsfm_core PRIVATE Ceres::ceres Spectra::Spectra opencv_calib3d OpenBLAS::OpenBLAS nlohmann_json::nlohmann_json)
uwsfm_precompile_headers(uwsfm_mapper <nlohmann/json.hpp>)
