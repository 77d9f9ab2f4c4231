#include "core/calibration_board.h"

namespace uwsfm {

std::string_view BoardTypeName(BoardType type) { return type == BoardType::kCharuco ? "charuco" : "chessboard"; }

std::optional<BoardType> BoardTypeFromName(std::string_view name) {
  for (const BoardType type : {BoardType::kChessboard, BoardType::kCharuco}) {
    if (name == BoardTypeName(type)) return type;
  }
  return std::nullopt;
}

std::vector<Eigen::Vector3d> BoardCorners(const CalibrationBoard& board) {
  std::vector<Eigen::Vector3d> corners;
  for (int row = 0; row < board.inner_rows; ++row) {
    for (int column = 0; column < board.inner_columns; ++column) {
      corners.emplace_back(column * board.square_m, row * board.square_m, 0.0);
    }
  }
  return corners;
}

std::string BoardError(const CalibrationBoard& board) {
  if (board.inner_columns < 2 || board.inner_rows < 2) {
    return "a board needs 2x2 inner corners at least, not " + std::to_string(board.inner_columns) + "x" +
           std::to_string(board.inner_rows);
  }
  if (!(board.square_m > 0)) return "square side " + std::to_string(board.square_m) + " m is not positive";
  if (board.type == BoardType::kCharuco && !(board.marker_m > 0 && board.marker_m < board.square_m)) {
    return "marker side " + std::to_string(board.marker_m) + " m must lie between 0 and the square's " +
           std::to_string(board.square_m) + " m";
  }
  return "";
}

}  // namespace uwsfm
