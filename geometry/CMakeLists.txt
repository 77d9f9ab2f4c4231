add_library(uwsfm_geometry
  alignment.cc)
target_link_libraries(uwsfm_geometry PUBLIC uwsfm_core)
