#include "dense/patch_match.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "core/thread_pool.h"

namespace uwsfm {

std::size_t DepthMap::ValidPixels() const {
  return static_cast<std::size_t>(std::count_if(depth.begin(), depth.end(), [](float d) { return d > 0; }));
}

namespace {

constexpr float kNoCost = 2.0f;  // 1 - NCC of a source that cannot see the patch

// Deterministic draws for one pixel in one half-sweep (SplitMix64), whatever thread runs it.
class PixelRandom {
 public:
  PixelRandom(std::uint64_t seed, std::size_t pixel, int half_sweep)
      : state_(seed ^ (0x9E3779B97F4A7C15ull * (pixel + 1)) ^ (static_cast<std::uint64_t>(half_sweep) << 56)) {}
  double Uniform() {  // [0, 1)
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
  }
  double Symmetric() { return 2.0 * Uniform() - 1.0; }  // [-1, 1)

 private:
  std::uint64_t state_;
};

struct Hypothesis {
  float depth = 0;
  Eigen::Vector3f normal = Eigen::Vector3f(0, 0, -1);
  float cost = kNoCost;
};

// A source as the reference sees it: the homography a plane n^T X = delta (reference frame)
// induces is K_s (R + t n^T / delta) K_r^-1.
struct SourceGeometry {
  const cv::Mat* image = nullptr;
  Eigen::Matrix3d K;
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
};

// At (x, y) >= 0, inside the image by a pixel.
float Bilinear(const cv::Mat& image, float x, float y) {
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float ax = x - static_cast<float>(x0), ay = y - static_cast<float>(y0);
  const float* row0 = image.ptr<float>(y0) + x0;
  const float* row1 = image.ptr<float>(y0 + 1) + x0;
  const float top = row0[0] + ax * (row0[1] - row0[0]), bottom = row1[0] + ax * (row1[1] - row1[0]);
  return top + ay * (bottom - top);
}

constexpr std::size_t kMaxWindowSamples = 1024;

// A level's planes, for the next finer level to start from (and, at the finest, the map).
struct LevelPlanes {
  int width = 0, height = 0;
  Eigen::Matrix3d K_inv;
  std::vector<Hypothesis> hypotheses;
  std::vector<std::uint8_t> textured;
  int iterations_done = 0;  // the sweeps of this level and the coarser ones

  Eigen::Vector3d Ray(int x, int y) const { return K_inv * Eigen::Vector3d(x + 0.5, y + 0.5, 1.0); }  // z = 1
};

class PatchMatcher {
 public:
  PatchMatcher(const StereoView& reference, const std::vector<StereoView>& sources,
               const DepthInitialization& initialization, const PatchMatchOptions& options)
      : reference_(reference), initialization_(initialization), options_(options), width_(reference.image.cols),
        height_(reference.image.rows), K_inv_(reference.K.inverse()) {
    for (const StereoView& source : sources) {
      const Rigid3d source_from_reference = source.cam_from_world * reference.cam_from_world.Inverse();
      sources_.push_back({&source.image, source.K, source_from_reference.rotation.toRotationMatrix(),
                          source_from_reference.translation});
    }
    for (int dy = -options.window_radius; dy <= options.window_radius; dy += options.window_step) {
      for (int dx = -options.window_radius; dx <= options.window_radius; dx += options.window_step) {
        window_.emplace_back(dx, dy);
        window_offsets_.emplace_back(static_cast<float>(dx), static_cast<float>(dy));
      }
    }
    if (window_.size() > kMaxWindowSamples) throw std::invalid_argument("patch match: window of more than 1024 samples");
    border_ = options.window_radius;
    window_low_ = static_cast<float>(-options.window_radius);
    window_high_ = static_cast<float>(window_.back().first);
  }

  // The planes of every pixel: started on the sparse model (or, given a coarser level's
  // planes, on those), then `sweeps` red-black sweeps; the first `first_iteration` of the
  // perturbations' shrinking sizes were the coarser levels' (and so were the random restarts).
  void Run(const LevelPlanes* coarse, int sweeps, int first_iteration) {
    const std::size_t pixels = static_cast<std::size_t>(width_) * height_;
    hypotheses_.assign(pixels, Hypothesis());
    changed_in_.assign(pixels, -1);  // the initialization's
    textured_.assign(pixels, 0);
    window_sum_.assign(pixels, 0.0f);
    window_variance_.assign(pixels, 0.0f);
    if (!coarse) FindNearestSparsePoints();
    ParallelFor(height_, options_.threads, [&](std::size_t y) { InitializeRow(static_cast<int>(y), coarse); });
    for (int sweep = 0; sweep < sweeps; ++sweep) {
      for (int colour = 0; colour < 2; ++colour) {
        ParallelFor(height_, options_.threads, [&](std::size_t y) {
          SweepRow(static_cast<int>(y), colour, 2 * sweep + colour, first_iteration + sweep);
        });
      }
    }
  }

  LevelPlanes TakePlanes(int iterations_done) {
    return {width_, height_, K_inv_, std::move(hypotheses_), std::move(textured_), iterations_done};
  }

 private:
  Eigen::Vector3d Ray(int x, int y) const { return K_inv_ * Eigen::Vector3d(x + 0.5, y + 0.5, 1.0); }  // z = 1

  bool InRange(double depth) const { return depth >= initialization_.min_depth && depth <= initialization_.max_depth; }

  bool Inside(int x, int y) const { return x >= border_ && y >= border_ && x < width_ - border_ && y < height_ - border_; }

  // The depth at (x, y) of the plane through `point` (reference frame) with `normal`; 0 where
  // the ray misses it or the depth is out of range.
  float DepthOnPlane(int x, int y, const Eigen::Vector3f& normal, const Eigen::Vector3d& point) const {
    const Eigen::Vector3d n = normal.cast<double>();
    const double along = n.dot(Ray(x, y));
    if (std::abs(along) < 1e-9) return 0;
    const double depth = n.dot(point) / along;
    return InRange(depth) ? static_cast<float>(depth) : 0.0f;
  }

  // A unit normal facing the camera along the ray, within about 80 degrees of it.
  Eigen::Vector3f RandomNormal(const Eigen::Vector3d& ray, PixelRandom& random) const {
    const Eigen::Vector3d view = ray.normalized();
    for (;;) {
      Eigen::Vector3d n(random.Symmetric(), random.Symmetric(), random.Symmetric());
      if (n.squaredNorm() > 1.0 || n.squaredNorm() < 1e-6) continue;
      n.normalize();
      if (n.dot(view) > 0) n = -n;
      if (-n.dot(view) > 0.17) return n.cast<float>();
    }
  }

  Eigen::Vector3f PerturbNormal(const Eigen::Vector3f& normal, double size, const Eigen::Vector3d& ray,
                                PixelRandom& random) const {
    Eigen::Vector3d n = normal.cast<double>() +
                        size * Eigen::Vector3d(random.Symmetric(), random.Symmetric(), random.Symmetric());
    n.normalize();
    const Eigen::Vector3d view = ray.normalized();
    if (n.dot(view) > 0) n = -n;
    return -n.dot(view) > 0.17 ? n.cast<float>() : normal;
  }

  float RandomDepth(PixelRandom& random) const {
    return static_cast<float>(initialization_.min_depth + random.Uniform() * (initialization_.max_depth - initialization_.min_depth));
  }

  // nearest_point_: for each pixel, the index of the sparse point nearest it in the image (-1
  // without any), by OpenCV's labelled distance transform from the points' pixels.
  void FindNearestSparsePoints() {
    const std::vector<Eigen::Vector3d>& points = initialization_.points_in_camera;
    cv::Mat not_a_point(height_, width_, CV_8U, cv::Scalar(1));
    std::vector<std::pair<int, int>> pixel_of(points.size(), {-1, -1});
    for (std::size_t k = 0; k < points.size(); ++k) {
      if (!(points[k].z() > 0)) continue;
      const Eigen::Vector3d projected = reference_.K * points[k];
      const double u = projected.x() / projected.z(), v = projected.y() / projected.z();
      if (!(u >= 0 && v >= 0 && u < width_ && v < height_)) continue;
      pixel_of[k] = {static_cast<int>(u), static_cast<int>(v)};
      not_a_point.at<std::uint8_t>(pixel_of[k].second, pixel_of[k].first) = 0;
    }
    nearest_point_.clear();
    if (cv::countNonZero(not_a_point) == static_cast<int>(not_a_point.total())) return;
    cv::Mat distance, labels;
    cv::distanceTransform(not_a_point, distance, labels, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
    std::vector<int> point_of_label(static_cast<std::size_t>(width_) * height_ + 1, -1);
    for (std::size_t k = 0; k < points.size(); ++k) {  // two points in one pixel: the first
      if (pixel_of[k].first < 0) continue;
      int& point = point_of_label[static_cast<std::size_t>(labels.at<int>(pixel_of[k].second, pixel_of[k].first))];
      if (point < 0) point = static_cast<int>(k);
    }
    nearest_point_.resize(static_cast<std::size_t>(width_) * height_);
    for (int y = 0; y < height_; ++y) {
      for (int x = 0; x < width_; ++x) {
        nearest_point_[static_cast<std::size_t>(y) * width_ + x] = point_of_label[static_cast<std::size_t>(labels.at<int>(y, x))];
      }
    }
  }

  // The plane of the coarser level's pixel over (x, y), at this pixel's ray: nullopt where that
  // pixel has none.
  std::optional<Hypothesis> FromCoarse(const LevelPlanes& coarse, int x, int y) const {
    const int cx = std::min(coarse.width - 1, static_cast<int>((x + 0.5) * coarse.width / width_));
    const int cy = std::min(coarse.height - 1, static_cast<int>((y + 0.5) * coarse.height / height_));
    const std::size_t coarse_index = static_cast<std::size_t>(cy) * coarse.width + cx;
    const Hypothesis& h = coarse.hypotheses[coarse_index];
    if (!coarse.textured[coarse_index] || !(h.depth > 0)) return std::nullopt;
    const float depth = DepthOnPlane(x, y, h.normal, h.depth * coarse.Ray(cx, cy));
    if (!(depth > 0)) return std::nullopt;
    return Hypothesis{depth, h.normal, kNoCost};
  }

  void InitializeRow(int y, const LevelPlanes* coarse) {
    for (int x = 0; x < width_; ++x) {
      const std::size_t index = static_cast<std::size_t>(y) * width_ + x;
      if (!Inside(x, y) || !MeasureWindow(x, y)) continue;
      textured_[index] = 1;
      Hypothesis& h = hypotheses_[index];
      if (coarse) {
        if (const std::optional<Hypothesis> start = FromCoarse(*coarse, x, y)) {
          h = *start;
          h.cost = Cost(x, y, h.depth, h.normal);
          continue;
        }
      }
      PixelRandom random(options_.seed, index, -1);
      const Eigen::Vector3d ray = Ray(x, y);
      h.depth = 0;
      if (initialization_.plane_in_camera) {
        const Eigen::Hyperplane<double, 3>& plane = *initialization_.plane_in_camera;
        const double along = plane.normal().dot(ray);
        if (std::abs(along) > 1e-9) {
          const double depth = -plane.offset() / along;
          if (InRange(depth)) {
            h.depth = static_cast<float>(depth);
            const Eigen::Vector3d normal = plane.normal();
            h.normal = (along > 0 ? Eigen::Vector3d(-normal) : normal).cast<float>();
          }
        }
      }
      const Eigen::Vector3f seafloor_normal = h.depth > 0 ? h.normal : Eigen::Vector3f(0, 0, -1);
      if (h.depth == 0) {
        h.depth = RandomDepth(random);
        h.normal = RandomNormal(ray, random);
      }
      h.cost = Cost(x, y, h.depth, h.normal);
      if (!nearest_point_.empty() && nearest_point_[index] >= 0) {
        const Eigen::Vector3d& point = initialization_.points_in_camera[static_cast<std::size_t>(nearest_point_[index])];
        Try(x, y, DepthOnPlane(x, y, seafloor_normal, point), seafloor_normal, &h);
      }
    }
  }

  // Keeps the reference window's grey-level sum and spread (times the sample count) at (x, y)
  // for every cost there, and says whether it has texture.
  bool MeasureWindow(int x, int y) {
    double sum = 0, squares = 0;
    for (const auto& [dx, dy] : window_) {
      const double value = reference_.image.at<float>(y + dy, x + dx);
      sum += value;
      squares += value * value;
    }
    const double n = static_cast<double>(window_.size());
    const std::size_t pixel = static_cast<std::size_t>(y) * width_ + x;
    window_sum_[pixel] = static_cast<float>(sum);
    window_variance_[pixel] = static_cast<float>(squares - sum * sum / n);
    return window_variance_[pixel] / n > options_.min_patch_std * options_.min_patch_std;
  }

  // The photo-consistency of the plane (depth, normal) at (x, y): the mean of the best sources'
  // 1 - NCC over the window. The window's samples in float: a pixel coordinate of a few
  // thousand keeps 1e-3 px there.
  float Cost(int x, int y, float depth, const Eigen::Vector3f& normal) const {
    const Eigen::Vector3d n = normal.cast<double>();
    const Eigen::Vector3d point = depth * Ray(x, y);
    const double delta = n.dot(point);
    if (!(depth > 0) || std::abs(delta) < 1e-12) return kNoCost;
    std::array<float, 16> costs;
    const std::size_t count = std::min<std::size_t>(sources_.size(), costs.size());
    const std::size_t samples = window_.size();
    const float count_in_window = static_cast<float>(samples);
    const std::size_t pixel = static_cast<std::size_t>(y) * width_ + x;
    const float sum_r = window_sum_[pixel], var_r = window_variance_[pixel];
    // The reference's window once for every source.
    float reference[kMaxWindowSamples];
    for (std::size_t k = 0; k < samples; ++k) reference[k] = reference_.image.at<float>(y + window_[k].second, x + window_[k].first);
    for (std::size_t s = 0; s < count; ++s) {
      const SourceGeometry& source = sources_[s];
      const Eigen::Matrix3d H = source.K * (source.R + source.t * n.transpose() / delta) * K_inv_;
      // H (x + dx + 0.5, y + dy + 0.5, 1), to first order in (dx, dy) about the window's centre:
      // the homography's second-order term is (dz/z)^2 of a pixel's coordinate across a window,
      // under 0.01 px for planes within 80 degrees of the view, and it saves a division a sample.
      const Eigen::Vector3d centre = H * Eigen::Vector3d(x + 0.5, y + 0.5, 1.0);
      if (!(centre.z() > 0)) {
        costs[s] = kNoCost;
        continue;
      }
      const Eigen::Vector2d projected = centre.head<2>() / centre.z();
      const Eigen::Vector2f along_x = ((H.col(0).head<2>() - projected * H(2, 0)) / centre.z()).cast<float>();
      const Eigen::Vector2f along_y = ((H.col(1).head<2>() - projected * H(2, 1)) / centre.z()).cast<float>();
      const Eigen::Vector2f origin = (projected - Eigen::Vector2d(0.5, 0.5)).cast<float>();  // pixel centres at +0.5
      const cv::Mat& image = *source.image;
      const float max_u = static_cast<float>(image.cols - 1), max_v = static_cast<float>(image.rows - 1);
      // The samples lie in the parallelogram of the window's corners: where those are in front of
      // the source and inside it, so is every sample.
      bool visible = true;
      for (const float dy : {window_low_, window_high_}) {
        for (const float dx : {window_low_, window_high_}) {
          const Eigen::Vector2f uv = origin + dx * along_x + dy * along_y;
          visible &= centre.z() + dx * H(2, 0) + dy * H(2, 1) > 0 && uv.x() >= 0 && uv.y() >= 0 && uv.x() < max_u &&
                     uv.y() < max_v;
        }
      }
      float sum_s = 0, sum_ss = 0, sum_rs = 0;
      for (std::size_t k = 0; visible && k < samples; ++k) {
        const Eigen::Vector2f uv = origin + window_offsets_[k].x() * along_x + window_offsets_[k].y() * along_y;
        const float s_value = Bilinear(image, uv.x(), uv.y());
        sum_s += s_value;
        sum_ss += s_value * s_value;
        sum_rs += reference[k] * s_value;
      }
      costs[s] = kNoCost;
      if (!visible) continue;
      const float var_s = sum_ss - sum_s * sum_s / count_in_window;
      if (var_s <= 1e-10f || var_r <= 1e-10f) continue;
      const float ncc = (sum_rs - sum_r * sum_s / count_in_window) / std::sqrt(var_r * var_s);
      costs[s] = 1.0f - std::clamp(ncc, -1.0f, 1.0f);
    }
    // Over the sources that see the whole window: near a survey's edge one may be all there is.
    const std::size_t seen = static_cast<std::size_t>(
        std::count_if(costs.begin(), costs.begin() + count, [](float cost) { return cost < kNoCost; }));
    const std::size_t best = std::min<std::size_t>(std::max(options_.best_sources, 1), seen);
    if (best == 0) return kNoCost;
    std::partial_sort(costs.begin(), costs.begin() + best, costs.begin() + count);
    float sum = 0;
    for (std::size_t i = 0; i < best; ++i) sum += costs[i];
    return sum / static_cast<float>(best);
  }

  void Try(int x, int y, float depth, const Eigen::Vector3f& normal, Hypothesis* best) const {
    if (!InRange(depth)) return;
    const float cost = Cost(x, y, depth, normal);
    if (cost < best->cost) *best = {depth, normal, cost};
  }

  // Every pixel of `colour` in row y: its own plane, its neighbours' of the other colour, and
  // perturbations that shrink with the iterations.
  void SweepRow(int y, int colour, int half_sweep, int iteration) {
    static constexpr std::array<std::array<int, 2>, 8> kNeighbours = {
        {{-1, 0}, {1, 0}, {0, -1}, {0, 1}, {-3, 0}, {3, 0}, {0, -3}, {0, 3}}};
    for (int x = (y + colour) % 2; x < width_; x += 2) {
      const std::size_t index = static_cast<std::size_t>(y) * width_ + x;
      if (!textured_[index]) continue;
      Hypothesis best = hypotheses_[index];
      // Neighbours often hold the plane this pixel already has, or each other's (propagation
      // copies planes): each distinct plane is scored once.
      std::array<std::pair<Eigen::Vector3f, float>, kNeighbours.size() + 1> tried;
      std::size_t num_tried = 0;
      tried[num_tried++] = {best.normal, best.depth};
      for (const auto& [dx, dy] : kNeighbours) {
        const int nx = x + dx, ny = y + dy;
        if (!Inside(nx, ny)) continue;
        const std::size_t neighbour_index = static_cast<std::size_t>(ny) * width_ + nx;
        if (!textured_[neighbour_index]) continue;
        // A neighbour that kept its plane since this pixel's last turn (from its second on) was
        // tried then, against a best that can only have improved since: only planes new since
        // then are worth a cost.
        if (half_sweep >= 2 && changed_in_[neighbour_index] < half_sweep - 1) continue;
        const Hypothesis& neighbour = hypotheses_[neighbour_index];
        const float depth = DepthOnPlane(x, y, neighbour.normal, neighbour.depth * Ray(nx, ny));
        const bool seen = std::any_of(tried.begin(), tried.begin() + num_tried, [&](const auto& plane) {
          return plane.first == neighbour.normal && std::abs(plane.second - depth) <= 1e-6f * depth;
        });
        if (seen) continue;
        tried[num_tried++] = {neighbour.normal, depth};
        Try(x, y, depth, neighbour.normal, &best);
      }
      PixelRandom random(options_.seed, index, half_sweep);
      const Eigen::Vector3d ray = Ray(x, y);
      const double size = std::pow(0.5, iteration);
      if (iteration == 0) Try(x, y, RandomDepth(random), RandomNormal(ray, random), &best);
      const float depth = best.depth * static_cast<float>(1.0 + 0.05 * size * random.Symmetric());
      const Eigen::Vector3f normal = PerturbNormal(best.normal, 0.25 * size, ray, random);
      Try(x, y, depth, best.normal, &best);
      Try(x, y, best.depth, normal, &best);
      Try(x, y, depth, normal, &best);
      if (best.cost < hypotheses_[index].cost) {
        hypotheses_[index] = best;
        changed_in_[index] = half_sweep;
      }
    }
  }

  const StereoView& reference_;
  const DepthInitialization& initialization_;
  const PatchMatchOptions& options_;
  const int width_, height_;
  const Eigen::Matrix3d K_inv_;
  std::vector<SourceGeometry> sources_;
  std::vector<std::pair<int, int>> window_;
  std::vector<Eigen::Vector2f> window_offsets_;  // the same, as floats
  int border_ = 0;
  float window_low_ = 0, window_high_ = 0;  // the outermost samples' offsets, px
  std::vector<Hypothesis> hypotheses_;
  std::vector<std::uint8_t> textured_;
  std::vector<int> changed_in_;  // the half-sweep a pixel last took a new plane in
  std::vector<int> nearest_point_;  // FindNearestSparsePoints
  std::vector<float> window_sum_, window_variance_;  // the reference windows' (MeasureWindow)
};

// A view at half the size: pixels averaged 2x2 (OpenCV's area interpolation), the intrinsics
// scaled with them (pixel centres at +0.5 map onto each other).
StereoView HalfSize(const StereoView& view) {
  StereoView half;
  cv::resize(view.image, half.image, cv::Size(view.image.cols / 2, view.image.rows / 2), 0, 0, cv::INTER_AREA);
  const double sx = static_cast<double>(half.image.cols) / view.image.cols;
  const double sy = static_cast<double>(half.image.rows) / view.image.rows;
  half.K = Eigen::DiagonalMatrix<double, 3>(sx, sy, 1.0) * view.K;
  half.cam_from_world = view.cam_from_world;
  return half;
}

// A level whose half would be smaller than this many windows across stays the coarsest.
constexpr int kMinWindowsAcross = 8;

// The planes of the finest level: the coarsest level's from the sparse model, each finer one's
// from the level below it.
LevelPlanes MatchPyramid(const StereoView& reference, const std::vector<StereoView>& sources,
                         const DepthInitialization& initialization, const PatchMatchOptions& options) {
  const int window = 2 * options.window_radius + 1;
  const int longer = std::max(reference.image.cols, reference.image.rows);
  const int shorter = std::min(reference.image.cols, reference.image.rows);
  std::optional<LevelPlanes> coarse;
  if (options.coarsest_side > 0 && longer > options.coarsest_side && shorter / 2 >= kMinWindowsAcross * window) {
    std::vector<StereoView> coarse_sources;
    for (const StereoView& source : sources) coarse_sources.push_back(HalfSize(source));
    coarse = MatchPyramid(HalfSize(reference), coarse_sources, initialization, options);
  }
  PatchMatcher matcher(reference, sources, initialization, options);
  const int done = coarse ? coarse->iterations_done : 0;
  const int sweeps = coarse ? options.fine_iterations : options.iterations;
  matcher.Run(coarse ? &*coarse : nullptr, sweeps, done);
  return matcher.TakePlanes(done + sweeps);
}

DepthMap MapOf(const LevelPlanes& planes, const PatchMatchOptions& options) {
  const std::size_t pixels = static_cast<std::size_t>(planes.width) * planes.height;
  DepthMap map;
  map.width = planes.width;
  map.height = planes.height;
  map.depth.assign(pixels, 0.0f);
  map.normal.assign(pixels, Eigen::Vector3f::Zero());
  map.cost.assign(pixels, kNoCost);
  for (std::size_t i = 0; i < pixels; ++i) {
    const Hypothesis& h = planes.hypotheses[i];
    map.cost[i] = h.cost;
    if (planes.textured[i] && h.cost <= options.max_cost) {
      map.depth[i] = h.depth;
      map.normal[i] = h.normal;
    }
  }
  return map;
}

}  // namespace

DepthMap ComputeDepthMap(const StereoView& reference, const std::vector<StereoView>& sources,
                         const DepthInitialization& initialization, const PatchMatchOptions& options) {
  if (!(initialization.min_depth > 0 && initialization.max_depth > initialization.min_depth)) {
    throw std::invalid_argument("patch match: the depth range must be 0 < min < max");
  }
  if (reference.image.type() != CV_32F) throw std::invalid_argument("patch match: images must be CV_32F");
  for (const StereoView& source : sources) {
    if (source.image.type() != CV_32F) throw std::invalid_argument("patch match: images must be CV_32F");
  }
  return MapOf(MatchPyramid(reference, sources, initialization, options), options);
}

}  // namespace uwsfm
