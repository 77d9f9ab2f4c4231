#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/rigid3.h"

namespace uwsfm::sim {

// A chessboard calibration target: inner corners (where four squares meet) in columns and
// rows, its squares' side. The board's frame: x along the columns, y along the rows, z = 0 on
// its face, the first inner corner at the origin.
struct BoardOptions {
  int inner_columns = 9;
  int inner_rows = 6;
  double square_m = 0.04;
};

// The inner corners in the board's frame, row by row: OpenCV's detectors' order.
std::vector<Eigen::Vector3d> BoardCorners(const BoardOptions& board);

// 8-bit grayscale images of the board as `camera` sees it (through its port, if any): every
// pixel's rays (3 x 3 per pixel, computed once for the camera) meet the board's plane; a white
// margin of one square around the squares, a mid-grey background, sensor noise of `noise_dn`.
class BoardRenderer {
 public:
  BoardRenderer(const Camera& camera, const BoardOptions& board);
  cv::Mat Render(const Rigid3d& cam_from_board, double noise_dn, std::uint64_t seed) const;

 private:
  int width_, height_;
  BoardOptions board_;
  std::vector<Eigen::Vector3f> origins_, directions_;  // per sample; direction NaN where none
};

// The poses of a calibration session: the board `min_distance_m` to `max_distance_m` away,
// tilted up to 35 degrees, turned, and shifted about the view so its corners reach the image's
// edges; every pose keeps the whole board in the image. Deterministic for the seed.
std::vector<Rigid3d> BoardPoses(const Camera& camera, const BoardOptions& board, int count, double min_distance_m,
                                double max_distance_m, std::uint64_t seed);

}  // namespace uwsfm::sim
