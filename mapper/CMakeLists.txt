add_library(uwsfm_mapper
  bundle_adjustment.cc
  cluster_jobs.cc
  cluster_stage.cc
  clustering.cc
  eval_stage.cc
  hierarchical_mapper.cc
  evaluation.cc
  incremental_mapper.cc
  incremental_models.cc
  map_stage.cc
  model_merging.cc
  observation_filter.cc
  packed_parameters.cc
  prior_alignment.cc
  weak_areas.cc)
target_link_libraries(uwsfm_mapper PUBLIC uwsfm_pgo uwsfm_geometry uwsfm_io uwsfm_core PRIVATE Ceres::ceres Spectra::Spectra OpenBLAS::OpenBLAS nlohmann_json::nlohmann_json)
