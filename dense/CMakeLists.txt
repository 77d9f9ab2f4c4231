add_library(uwsfm_dense
  fusion.cc
  patch_match.cc
  source_views.cc)
target_link_libraries(uwsfm_dense PUBLIC uwsfm_core opencv_core)
