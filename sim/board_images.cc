#include "sim/board_images.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "core/angles.h"
#include "features/board_detection.h"
#include "sim/noise.h"

namespace uwsfm::sim {
namespace {

constexpr int kSamples = 3;                   // per pixel and axis
constexpr int kCharucoPixelsPerSquare = 120;  // the squares' edges on the drawing's pixel edges
constexpr double kBlack = 0.08, kWhite = 0.9;

}  // namespace

// The board's reflectance at a point of its plane: the squares (and markers), a white margin,
// grey beyond.
double BoardRenderer::Reflectance(double x, double y) const {
  const double s = board_.square_m;
  // Squares span [-s, inner_columns * s] x [-s, inner_rows * s]; the margin one square more.
  const double left = -s, right = board_.inner_columns * s, top = -s, bottom = board_.inner_rows * s;
  if (x < left - s || x > right + s || y < top - s || y > bottom + s) return 0.5;
  if (x < left || x >= right || y < top || y >= bottom) return kWhite;
  if (!charuco_.empty()) {
    const int u = static_cast<int>((x - left) / s * kCharucoPixelsPerSquare);
    const int v = static_cast<int>((y - top) / s * kCharucoPixelsPerSquare);
    return kBlack + (kWhite - kBlack) * charuco_.at<std::uint8_t>(v, u) / 255.0;
  }
  const int column = static_cast<int>(std::floor((x - left) / s)), row = static_cast<int>(std::floor((y - top) / s));
  return (column + row) % 2 == 0 ? kBlack : kWhite;
}

BoardRenderer::BoardRenderer(const Camera& camera, const CalibrationBoard& board)
    : width_(camera.width), height_(camera.height), board_(board) {
  if (board.type == BoardType::kCharuco) {
    const cv::Size size((board.inner_columns + 1) * kCharucoPixelsPerSquare, (board.inner_rows + 1) * kCharucoPixelsPerSquare);
    MakeCharucoBoard(board)->draw(size, charuco_, 0, 1);
  }
  const std::size_t samples = static_cast<std::size_t>(width_) * height_ * kSamples * kSamples;
  origins_.resize(samples);
  directions_.resize(samples);
  std::size_t index = 0;
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      for (int j = 0; j < kSamples; ++j) {
        for (int i = 0; i < kSamples; ++i, ++index) {
          const std::optional<Ray3d> ray =
              camera.RayFromImg(Eigen::Vector2d(x + (i + 0.5) / kSamples, y + (j + 0.5) / kSamples));
          origins_[index] = ray ? Eigen::Vector3f(ray->origin.cast<float>()) : Eigen::Vector3f::Zero();
          directions_[index] = ray ? Eigen::Vector3f(ray->direction.cast<float>()) : Eigen::Vector3f::Constant(NAN);
        }
      }
    }
  }
}

cv::Mat BoardRenderer::Render(const Rigid3d& cam_from_board, double noise_dn, std::uint64_t seed) const {
  const Rigid3d board_from_cam = cam_from_board.Inverse();
  const Eigen::Matrix3d rotation = board_from_cam.rotation.toRotationMatrix();
  cv::Mat image(height_, width_, CV_8UC1);
  std::size_t index = 0;
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      double sum = 0;
      for (int k = 0; k < kSamples * kSamples; ++k, ++index) {
        double value = 0.5;
        if (std::isfinite(directions_[index].x())) {
          const Eigen::Vector3d origin = board_from_cam * origins_[index].cast<double>();
          const Eigen::Vector3d direction = rotation * directions_[index].cast<double>();
          const double s = std::abs(direction.z()) > 1e-9 ? -origin.z() / direction.z() : -1;
          if (s > 0) {
            const Eigen::Vector3d hit = origin + s * direction;
            value = Reflectance(hit.x(), hit.y());
          }
        }
        sum += value;
      }
      const std::uint64_t h = Hash(seed, static_cast<std::int64_t>(y) * width_ + x, 0);
      const double level = 255.0 * sum / (kSamples * kSamples) + noise_dn * HashToApproxNormal(h);
      image.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(std::clamp(std::lround(level), 0L, 255L));
    }
  }
  return image;
}

std::vector<Rigid3d> BoardPoses(const Camera& camera, const CalibrationBoard& board, int count, double min_distance_m,
                                double max_distance_m, std::uint64_t seed) {
  const bool partial = board.type == BoardType::kCharuco;
  const std::vector<Eigen::Vector3d> corners = BoardCorners(board);
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> unit(0, 1), symmetric(-1, 1);
  const Eigen::Vector3d centre_in_board(0.5 * (board.inner_columns - 1) * board.square_m,
                                        0.5 * (board.inner_rows - 1) * board.square_m, 0);
  // The outline of the board with its margin, which must stay in view.
  std::vector<Eigen::Vector3d> outline;
  const double s = board.square_m;
  for (const double x : {-2 * s, board.inner_columns * s + s}) {
    for (const double y : {-2 * s, board.inner_rows * s + s}) outline.emplace_back(x, y, 0);
  }
  std::vector<Rigid3d> poses;
  for (int attempt = 0; static_cast<int>(poses.size()) < count && attempt < 1000 * count; ++attempt) {
    const double distance = min_distance_m + (max_distance_m - min_distance_m) * unit(random);
    const double reach = partial ? 0.7 : 0.45;
    const Eigen::Vector2d across = reach * distance * Eigen::Vector2d(symmetric(random), symmetric(random));
    const Eigen::Quaterniond tilt(Eigen::AngleAxisd(35 * kDegToRad * symmetric(random), Eigen::Vector3d::UnitX()) *
                                  Eigen::AngleAxisd(35 * kDegToRad * symmetric(random), Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(M_PI * symmetric(random), Eigen::Vector3d::UnitZ()));
    // The board's centre at (across, distance) in the camera, its face turned towards the camera.
    const Eigen::Quaterniond rotation = tilt;
    const Eigen::Vector3d translation = Eigen::Vector3d(across.x(), across.y(), distance) - rotation * centre_in_board;
    const Rigid3d cam_from_board(rotation, translation);
    const auto in_image = [&](const Eigen::Vector3d& corner) {
      const std::optional<Eigen::Vector2d> pixel = camera.ImgFromPoint(cam_from_board * corner);
      return pixel && camera.IsInImage(*pixel);
    };
    const bool visible = partial ? 2 * std::count_if(corners.begin(), corners.end(), in_image) >=
                                       static_cast<std::ptrdiff_t>(corners.size())
                                 : std::all_of(outline.begin(), outline.end(), in_image);
    if (visible) poses.push_back(cam_from_board);
  }
  return poses;
}

}  // namespace uwsfm::sim
