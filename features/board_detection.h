#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace uwsfm {

// The inner corners of a chessboard of `columns` x `rows` inner corners in a grayscale image,
// row by row (the order of sim::BoardCorners), in pixels with COLMAP's convention (the centre of
// the top-left pixel at 0.5, 0.5), to sub-pixel accuracy by OpenCV's sector-based detector
// (findChessboardCornersSB); nullopt where the whole board is not found.
std::optional<std::vector<Eigen::Vector2d>> DetectChessboard(const cv::Mat& gray, int columns, int rows);

}  // namespace uwsfm
