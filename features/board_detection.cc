#include "features/board_detection.h"

#include <algorithm>
#include <array>
#include <limits>
#include <stdexcept>
#include <utility>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace uwsfm {
namespace {

constexpr std::array<std::pair<const char*, cv::aruco::PREDEFINED_DICTIONARY_NAME>, 17> kDictionaries{{
    {"DICT_4X4_50", cv::aruco::DICT_4X4_50},       {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
    {"DICT_4X4_250", cv::aruco::DICT_4X4_250},     {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
    {"DICT_5X5_50", cv::aruco::DICT_5X5_50},       {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
    {"DICT_5X5_250", cv::aruco::DICT_5X5_250},     {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
    {"DICT_6X6_50", cv::aruco::DICT_6X6_50},       {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
    {"DICT_6X6_250", cv::aruco::DICT_6X6_250},     {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
    {"DICT_7X7_50", cv::aruco::DICT_7X7_50},       {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
    {"DICT_7X7_250", cv::aruco::DICT_7X7_250},     {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000},
    {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
}};

// OpenCV puts pixel centres at integers.
Eigen::Vector2d FromOpenCV(const cv::Point2f& pixel) { return Eigen::Vector2d(pixel.x + 0.5, pixel.y + 0.5); }

std::optional<BoardDetection> DetectChessboard(const cv::Mat& gray, const CalibrationBoard& board) {
  std::vector<cv::Point2f> corners;
  const int flags = cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY;
  if (!cv::findChessboardCornersSB(gray, cv::Size(board.inner_columns, board.inner_rows), corners, flags)) {
    return std::nullopt;
  }
  if (corners.size() != static_cast<std::size_t>(board.inner_columns) * board.inner_rows) return std::nullopt;
  BoardDetection detection;
  for (std::size_t k = 0; k < corners.size(); ++k) {
    detection.corner_ids.push_back(static_cast<int>(k));
    detection.pixels.push_back(FromOpenCV(corners[k]));
  }
  return detection;
}

std::optional<BoardDetection> DetectCharuco(const cv::Mat& gray, const cv::Ptr<cv::aruco::CharucoBoard>& charuco) {
  std::vector<std::vector<cv::Point2f>> marker_corners;
  std::vector<int> marker_ids;
  cv::aruco::detectMarkers(gray, charuco->dictionary, marker_corners, marker_ids);
  if (marker_ids.empty()) return std::nullopt;
  std::vector<cv::Point2f> corners;
  std::vector<int> ids;
  cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, gray, charuco, corners, ids);
  if (static_cast<int>(ids.size()) < kMinCharucoCorners || cv::aruco::testCharucoCornersCollinear(charuco, ids)) {
    return std::nullopt;
  }
  // Refined again, in a window a tenth of the square's side in the image (the distance to the
  // nearest other corner found): OpenCV's own window reaches, on small or slanted squares, the
  // markers' edges and pulls a corner by pixels, and from 4.5.4 until 4.13 it returns the
  // corners half a pixel right of and below the saddle points (opencv/opencv#25539).
  for (std::size_t k = 0; k < corners.size(); ++k) {
    double nearest = std::numeric_limits<double>::infinity();
    for (std::size_t other = 0; other < corners.size(); ++other) {
      if (other != k) nearest = std::min(nearest, static_cast<double>(cv::norm(corners[k] - corners[other])));
    }
    const int half_window = std::clamp(static_cast<int>(nearest / 10), 2, 10);
    std::vector<cv::Point2f> refined{corners[k]};
    cv::cornerSubPix(gray, refined, cv::Size(half_window, half_window), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 40, 0.001));
    corners[k] = refined[0];
  }
  BoardDetection detection;
  detection.corner_ids = ids;
  for (const cv::Point2f& corner : corners) detection.pixels.push_back(FromOpenCV(corner));
  return detection;
}

}  // namespace

BoardDetector::BoardDetector(const CalibrationBoard& board)
    : board_(board), charuco_(board.type == BoardType::kCharuco ? MakeCharucoBoard(board) : nullptr) {}

std::optional<BoardDetection> BoardDetector::Detect(const cv::Mat& gray) const {
  if (gray.empty() || gray.type() != CV_8UC1) return std::nullopt;
  return charuco_ ? DetectCharuco(gray, charuco_) : DetectChessboard(gray, board_);
}

cv::Ptr<cv::aruco::CharucoBoard> MakeCharucoBoard(const CalibrationBoard& board) {
  for (const auto& [name, id] : kDictionaries) {
    if (board.dictionary != name) continue;
    const cv::Ptr<cv::aruco::Dictionary> dictionary = cv::aruco::getPredefinedDictionary(id);
    const int squares = (board.inner_columns + 1) * (board.inner_rows + 1);
    const int white_squares = squares / 2;
    if (dictionary->bytesList.rows < white_squares) {
      throw std::invalid_argument("dictionary " + board.dictionary + " has " + std::to_string(dictionary->bytesList.rows) +
                                  " markers, the board's white squares need " + std::to_string(white_squares));
    }
    return cv::aruco::CharucoBoard::create(board.inner_columns + 1, board.inner_rows + 1,
                                           static_cast<float>(board.square_m), static_cast<float>(board.marker_m),
                                           dictionary);
  }
  throw std::invalid_argument("unknown ArUco dictionary '" + board.dictionary + "' (known: " + ArucoDictionaryNames() + ")");
}

std::string ArucoDictionaryNames() {
  std::string names;
  for (const auto& [name, id] : kDictionaries) names += (names.empty() ? "" : ", ") + std::string(name);
  return names;
}

}  // namespace uwsfm
