add_library(uwsfm_geometry
  absolute_pose.cc
  alignment.cc
  noncentral_relative_pose.cc
  plane.cc
  triangulation.cc
  two_view.cc)
target_link_libraries(uwsfm_geometry PUBLIC uwsfm_core PRIVATE opengv opencv_core opencv_calib3d)
uwsfm_use_library_headers(uwsfm_geometry)
