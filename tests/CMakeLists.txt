include(GoogleTest)

add_library(uwsfm_test_utils STATIC test_utils.cc)
target_include_directories(uwsfm_test_utils PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uwsfm_test_utils PUBLIC uwsfm_core)
target_compile_definitions(uwsfm_test_utils PRIVATE UWSFM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                     UWSFM_BINARY="$<TARGET_FILE:uwsfm>")

# One test executable per library keeps link time down on a 2-core machine. All of them compile
# against geometry_test's precompiled headers (the fewest dependencies): the macros they add
# (glog's, through Ceres; UWSFM_HAVE_MPI) appear in none of those headers, so GCC takes the one
# file for all, and a build holds 0.2 GB of precompiled test headers instead of 1.9 GB. They are
# set at the end of this file, once the owner exists.
set(UWSFM_TEST_PCH_OWNER geometry_test)
function(uwsfm_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} uwsfm_test_utils GTest::gtest_main)
  set_property(GLOBAL APPEND PROPERTY UWSFM_TESTS ${name})
  target_compile_definitions(${name} PRIVATE UWSFM_BINARY="$<TARGET_FILE:uwsfm>"
                                             UWSFM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Each test is labelled with its executable, so scripts/sanitize.sh can pick the unit tests.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${name})
endfunction()

# First, and the real surveys first within it: CTest starts tests in this order (a fresh build
# has no timings to schedule by), so the longest begin at once instead of holding a core alone
# at the end of a 2-core run.
uwsfm_add_test(pipeline_test
  SOURCES pipeline/real_data_test.cc pipeline/pipeline_fixture.cc pipeline/dense_stage_test.cc pipeline/run_config_test.cc
          pipeline/run_pipeline_test.cc pipeline/export_test.cc pipeline/report_test.cc
  LIBS uwsfm_pipeline uwsfm_dense uwsfm_sim uwsfm_io uwsfm_core GDAL::GDAL opencv_core opencv_imgproc opencv_imgcodecs)

uwsfm_add_test(core_test
  SOURCES core/camera_test.cc core/pose_prior_test.cc core/reconstruction_test.cc core/rigid3_test.cc
          core/thread_pool_test.cc core/progress_test.cc core/view_graph_test.cc
          core/natural_order_test.cc core/port_housing_test.cc
  LIBS uwsfm_core opencv_core opencv_calib3d Ceres::ceres)

uwsfm_add_test(geometry_test
  SOURCES geometry/alignment_test.cc geometry/plane_test.cc geometry/pose_estimation_test.cc
  LIBS uwsfm_geometry)

uwsfm_add_test(dense_test
  SOURCES dense/depth_map_file_test.cc dense/fusion_test.cc dense/patch_match_test.cc dense/source_views_test.cc
    dense/stereo_camera_test.cc
  LIBS uwsfm_dense uwsfm_core opencv_core)

uwsfm_add_test(io_test
  SOURCES io/atomic_file_test.cc io/calibration_test.cc io/camera_prior_test.cc io/colmap_model_test.cc
          io/csv_table_test.cc io/database_test.cc io/navigation_test.cc io/ply_test.cc io/priors_stage_test.cc
  LIBS uwsfm_io uwsfm_core GeographicLib::GeographicLib SQLite::SQLite3 fmt::fmt opencv_core opencv_imgcodecs)

uwsfm_add_test(tools_test
  SOURCES tools/cli_test.cc tools/bad_input_test.cc tools/distributed_test.cc
  LIBS uwsfm_io uwsfm_core nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)
add_dependencies(tools_test uwsfm)
if(TARGET uwsfm_distributed)
  target_compile_definitions(tools_test PRIVATE UWSFM_HAVE_MPI)
endif()

uwsfm_add_test(sim_test
  SOURCES sim/simulation_test.cc
  LIBS uwsfm_sim uwsfm_io uwsfm_core opencv_core opencv_imgcodecs opencv_features2d)

uwsfm_add_test(features_test
  SOURCES features/features_unit_test.cc features/features_stage_test.cc
  LIBS uwsfm_features uwsfm_sim uwsfm_geometry uwsfm_io uwsfm_core opencv_core opencv_imgproc opencv_imgcodecs)

uwsfm_add_test(pgo_test
  SOURCES pgo/pose_graph_test.cc pgo/rotation_averaging_test.cc pgo/global_positioning_test.cc pgo/navigation_drift_test.cc
  LIBS uwsfm_pgo uwsfm_core)

uwsfm_add_test(mapper_test
  SOURCES mapper/bundle_adjustment_test.cc mapper/clustering_test.cc mapper/cost_functions_test.cc mapper/pose_block_cost_test.cc
          mapper/incremental_mapper_test.cc
          mapper/hierarchical_mapper_test.cc mapper/global_mapper_test.cc mapper/model_merging_test.cc mapper/prior_alignment_test.cc
          mapper/evaluation_test.cc mapper/track_completion_test.cc
          mapper/navigation_priors_test.cc mapper/refractive_survey_test.cc mapper/camera_calibration_test.cc
  LIBS uwsfm_mapper uwsfm_features uwsfm_sim uwsfm_io uwsfm_core Ceres::ceres opencv_core)

uwsfm_add_test(fuzz_corpus_test
  SOURCES fuzz/fuzz_corpus_test.cc
  LIBS uwsfm_fuzz_targets)

uwsfm_precompile_headers(${UWSFM_TEST_PCH_OWNER} <gtest/gtest.h>)
get_property(tests GLOBAL PROPERTY UWSFM_TESTS)
list(REMOVE_ITEM tests ${UWSFM_TEST_PCH_OWNER})
foreach(name IN LISTS tests)
  uwsfm_reuse_precompiled_headers(${name} ${UWSFM_TEST_PCH_OWNER})
endforeach()
