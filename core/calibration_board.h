#pragma once

// A planar calibration target: a chessboard, or a ChArUco board (a chessboard with ArUco markers
// in its white squares, so that a view of part of it still names its corners).

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace uwsfm {

enum class BoardType : int { kChessboard = 0, kCharuco = 1 };

std::string_view BoardTypeName(BoardType type);  // "chessboard", "charuco"
std::optional<BoardType> BoardTypeFromName(std::string_view name);

// The board's frame: x along the columns, y along the rows (down the printed page), z = 0 on its
// face and pointing away from a viewer; the first inner corner (top left) at the origin.
struct CalibrationBoard {
  BoardType type = BoardType::kChessboard;
  int inner_columns = 9;  // inner corners (where four squares meet): one square more each way
  int inner_rows = 6;
  double square_m = 0.04;
  // ChArUco only: the markers' side and OpenCV's predefined dictionary they are drawn from (the
  // first ones, row by row over the white squares, as cv::aruco::CharucoBoard lays them out).
  double marker_m = 0.03;
  std::string dictionary = "DICT_5X5_100";
};

// The inner corners in the board's frame, row by row: the ids OpenCV's chessboard and ChArUco
// detectors give them.
std::vector<Eigen::Vector3d> BoardCorners(const CalibrationBoard& board);

// What is wrong with the board's description ("" if nothing): sizes and counts; the
// dictionary's name is checked where the markers are drawn and detected (features/).
std::string BoardError(const CalibrationBoard& board);

}  // namespace uwsfm
