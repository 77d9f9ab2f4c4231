add_executable(uwsfm
  calibrate_command.cc
  cluster_command.cc
  dense_command.cc
  extract_command.cc
  main.cc
  map_command.cc
  eval_command.cc
  export_command.cc
  match_command.cc
  normalize_command.cc
  priors_command.cc
  report_command.cc
  run_command.cc
  simulate_command.cc)
target_compile_definitions(uwsfm PRIVATE UWSFM_VERSION="${PROJECT_VERSION}")
target_link_libraries(uwsfm PRIVATE uwsfm_pipeline uwsfm_dense uwsfm_mapper uwsfm_features uwsfm_sim uwsfm_io uwsfm_geometry uwsfm_core CLI11::CLI11)
if(TARGET uwsfm_distributed)
  target_link_libraries(uwsfm PRIVATE uwsfm_distributed)
  target_compile_definitions(uwsfm PRIVATE UWSFM_HAVE_MPI)
endif()
uwsfm_precompile_headers(uwsfm <CLI/CLI.hpp> <nlohmann/json.hpp>)
