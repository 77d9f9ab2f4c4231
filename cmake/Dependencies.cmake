# Every dependency is a Debian package (scripts/setup.sh installs them); nothing is downloaded.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)  # Ceres::ceres, static, with SuiteSparse
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d aruco)
find_package(SQLite3 REQUIRED)
find_package(opengv REQUIRED)
find_package(flann REQUIRED)
# OpenBLAS: its sgemm (with run-time CPU dispatch) is the descriptor matcher's kernel.
find_package(OpenBLAS REQUIRED CONFIG)
if(NOT TARGET OpenBLAS::OpenBLAS)
  add_library(OpenBLAS::OpenBLAS INTERFACE IMPORTED)
  target_include_directories(OpenBLAS::OpenBLAS INTERFACE ${OpenBLAS_INCLUDE_DIRS})
  target_link_libraries(OpenBLAS::OpenBLAS INTERFACE ${OpenBLAS_LIBRARIES})
endif()
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
find_package(GDAL CONFIG REQUIRED)  # GeoTIFF products (DEM, orthomosaic)
find_package(yaml-cpp CONFIG REQUIRED)  # camera.yaml and rig.yaml (OpenCV's own reader hangs on some malformed files)
find_package(exiv2 CONFIG REQUIRED)  # EXIF focal length and GPS of images without calibration or navigation
find_package(MPI COMPONENTS CXX)  # optional: the cluster jobs across the ranks of an MPI run

# GeographicLib ships only an off-path Find module that sets variables: wrap them in a target.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
if(NOT TARGET GeographicLib::GeographicLib)
  add_library(GeographicLib::GeographicLib INTERFACE IMPORTED)
  target_include_directories(GeographicLib::GeographicLib INTERFACE ${GeographicLib_INCLUDE_DIRS})
  target_link_libraries(GeographicLib::GeographicLib INTERFACE ${GeographicLib_LIBRARIES})
endif()

# Spectra (Debian's libspectra-dev) is header-only and ships no CMake package.
find_path(SPECTRA_INCLUDE_DIR Spectra/SymEigsSolver.h REQUIRED)
add_library(Spectra::Spectra INTERFACE IMPORTED)
target_include_directories(Spectra::Spectra INTERFACE ${SPECTRA_INCLUDE_DIR})

if(UWSFM_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
