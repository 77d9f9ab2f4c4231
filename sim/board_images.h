#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/calibration_board.h"
#include "core/camera.h"
#include "core/rigid3.h"

namespace uwsfm::sim {

// 8-bit grayscale images of a calibration board (core/calibration_board.h) as `camera` sees it
// (through its port, if any): every pixel's rays (3 x 3 per pixel, computed once for the camera)
// meet the board's plane; a white margin of one square around the squares, a mid-grey
// background, sensor noise of `noise_dn`. A ChArUco board's markers are OpenCV's drawing of it,
// its squares' edges exact.
class BoardRenderer {
 public:
  BoardRenderer(const Camera& camera, const CalibrationBoard& board);
  cv::Mat Render(const Rigid3d& cam_from_board, double noise_dn, std::uint64_t seed) const;

 private:
  double Reflectance(double x, double y) const;

  int width_, height_;
  CalibrationBoard board_;
  cv::Mat charuco_;  // ChArUco: the squares and markers, kCharucoPixelsPerSquare per square
  std::vector<Eigen::Vector3f> origins_, directions_;  // per sample; direction NaN where none
};

// The poses of a calibration session: the board `min_distance_m` to `max_distance_m` away,
// tilted up to 35 degrees, turned, and shifted about the view so its corners reach the image's
// edges. A chessboard stays whole in the image; a ChArUco board, which names the corners it
// shows, is shifted further and may leave the image with up to half its corners. Deterministic
// for the seed.
std::vector<Rigid3d> BoardPoses(const Camera& camera, const CalibrationBoard& board, int count, double min_distance_m,
                                double max_distance_m, std::uint64_t seed);

}  // namespace uwsfm::sim
