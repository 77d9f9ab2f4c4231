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
// induces is K_s (R + t n^T / delta) K_r^-1 between central cameras.
struct SourceGeometry {
  const cv::Mat* image = nullptr;
  const StereoCamera* camera = nullptr;
  Eigen::Matrix3d K;
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
};

// Where a window's samples lie in a source: origin + dx along_x + dy along_y for the sample at
// offset (dx, dy) from the window's centre (source pixel coordinates, centres at 0).
struct WindowInSource {
  Eigen::Vector2f origin, along_x, along_y;
  bool visible = false;  // every sample in front of the source and inside its image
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

// The ray of pixel (x, y) of a view (its centre); a pixel whose ray misses the port (none
// inside an undistorted image) takes the pinhole's.
PixelRay RayOfPixel(const StereoCamera& camera, int x, int y) {
  const std::optional<PixelRay> ray = camera.RayAt(x + 0.5, y + 0.5);
  return ray ? *ray : PixelRay{Eigen::Vector3d::Zero(), camera.K().inverse() * Eigen::Vector3d(x + 0.5, y + 0.5, 1.0)};
}

// A level's planes, for the next finer level to start from (and, at the finest, the map).
struct LevelPlanes {
  int width = 0, height = 0;
  StereoCamera camera;
  std::vector<Hypothesis> hypotheses;
  std::vector<std::uint8_t> textured;
  int iterations_done = 0;  // the sweeps of this level and the coarser ones
};

class PatchMatcher {
 public:
  PatchMatcher(const StereoView& reference, const std::vector<StereoView>& sources,
               const DepthInitialization& initialization, const PatchMatchOptions& options)
      : reference_(reference), initialization_(initialization), options_(options), width_(reference.image.cols),
        height_(reference.image.rows), K_inv_(reference.camera.K().inverse()), central_(reference.camera.IsCentral()) {
    for (const StereoView& source : sources) {
      const Rigid3d source_from_reference = source.cam_from_world * reference.cam_from_world.Inverse();
      sources_.push_back({&source.image, &source.camera, source.camera.K(),
                          source_from_reference.rotation.toRotationMatrix(), source_from_reference.translation});
      central_ = central_ && source.camera.IsCentral();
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
    // The coarsest level converges from its starts by small steps, every one of them offered;
    // a finer level starts on planes already found.
    min_propagated_gain_ = coarse ? static_cast<float>(options_.min_propagated_gain) : 0.0f;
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
    return {width_, height_, reference_.camera, std::move(hypotheses_), std::move(textured_), iterations_done};
  }

 private:
  PixelRay Ray(int x, int y) const {
    if (central_) return {Eigen::Vector3d::Zero(), K_inv_ * Eigen::Vector3d(x + 0.5, y + 0.5, 1.0)};
    return RayOfPixel(reference_.camera, x, y);
  }

  bool InRange(double depth) const { return depth >= initialization_.min_depth && depth <= initialization_.max_depth; }

  bool Inside(int x, int y) const { return x >= border_ && y >= border_ && x < width_ - border_ && y < height_ - border_; }

  // The depth at (x, y) of the plane through `point` (reference frame) with `normal`; 0 where
  // the ray misses it or the depth is out of range.
  float DepthOnPlane(int x, int y, const Eigen::Vector3f& normal, const Eigen::Vector3d& point) const {
    const double depth = DepthOnPlane(Ray(x, y), normal.cast<double>(), point);
    return InRange(depth) ? static_cast<float>(depth) : 0.0f;
  }

  static double DepthOnPlane(const PixelRay& ray, const Eigen::Vector3d& normal, const Eigen::Vector3d& point) {
    const double along = normal.dot(ray.direction);
    if (std::abs(along) < 1e-9) return 0;
    return ray.origin.z() + normal.dot(point - ray.origin) / along;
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
      const std::optional<Eigen::Vector2d> projected = reference_.camera.Project(points[k]);
      if (!projected) continue;
      const double u = projected->x(), v = projected->y();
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
    const float depth = DepthOnPlane(x, y, h.normal, RayOfPixel(coarse.camera, cx, cy).PointAtDepth(h.depth));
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
      const Eigen::Vector3d ray = Ray(x, y).direction;
      h.depth = 0;
      if (initialization_.plane_in_camera) {
        const Eigen::Hyperplane<double, 3>& plane = *initialization_.plane_in_camera;
        const Eigen::Vector3d normal = plane.normal();
        const Eigen::Vector3f facing = (normal.dot(ray) > 0 ? Eigen::Vector3d(-normal) : normal).cast<float>();
        h.depth = DepthOnPlane(x, y, facing, -plane.offset() * normal);
        if (h.depth > 0) h.normal = facing;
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

  // Where the window at (x, y) on the plane n^T X = delta lies in a source, between central
  // cameras: the plane's homography H (x + dx + 0.5, y + dy + 0.5, 1) to first order in (dx, dy)
  // about the window's centre (its second-order term is (dz/z)^2 of a pixel's coordinate across
  // a window, under 0.01 px for planes within 80 degrees of the view, and it saves a division a
  // sample).
  WindowInSource MapWindow(const SourceGeometry& source, int x, int y, const Eigen::Vector3d& n, double delta) const {
    WindowInSource window;
    const Eigen::Matrix3d H = source.K * (source.R + source.t * n.transpose() / delta) * K_inv_;
    const Eigen::Vector3d centre = H * Eigen::Vector3d(x + 0.5, y + 0.5, 1.0);
    if (!(centre.z() > 0)) return window;
    const Eigen::Vector2d projected = centre.head<2>() / centre.z();
    window.along_x = ((H.col(0).head<2>() - projected * H(2, 0)) / centre.z()).cast<float>();
    window.along_y = ((H.col(1).head<2>() - projected * H(2, 1)) / centre.z()).cast<float>();
    window.origin = (projected - Eigen::Vector2d(0.5, 0.5)).cast<float>();  // pixel centres at +0.5
    window.visible = true;
    for (const float dy : {window_low_, window_high_}) {
      for (const float dx : {window_low_, window_high_}) window.visible &= centre.z() + dx * H(2, 0) + dy * H(2, 1) > 0;
    }
    return window;
  }

  // Behind a port: the window's centre on the plane seen through the source's port, the
  // window's shape about it the pinholes' homography's. The refraction's offsets change by
  // hundredths of a pixel across a window (StereoCamera), so its first-order map is the
  // homography's to that; one projection a source instead of the five of central differences.
  WindowInSource MapWindowThroughPorts(const SourceGeometry& source, int x, int y, const Eigen::Vector3d& n,
                                       double delta, const Eigen::Vector3d& point) const {
    WindowInSource window = MapWindow(source, x, y, n, delta);
    const std::optional<Eigen::Vector2d> centre = source.camera->Project(source.R * point + source.t);
    if (!window.visible || !centre) return WindowInSource();
    window.origin = (*centre - Eigen::Vector2d(0.5, 0.5)).cast<float>();
    return window;
  }

  // The photo-consistency of the plane (depth, normal) at (x, y): the mean of the best sources'
  // 1 - NCC over the window. The window's samples in float: a pixel coordinate of a few
  // thousand keeps 1e-3 px there.
  float Cost(int x, int y, float depth, const Eigen::Vector3f& normal) const {
    const Eigen::Vector3d n = normal.cast<double>();
    const Eigen::Vector3d point = Ray(x, y).PointAtDepth(depth);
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
      const WindowInSource window =
          central_ ? MapWindow(source, x, y, n, delta) : MapWindowThroughPorts(source, x, y, n, delta, point);
      costs[s] = kNoCost;
      if (!window.visible) continue;
      const cv::Mat& image = *source.image;
      const float max_u = static_cast<float>(image.cols - 1), max_v = static_cast<float>(image.rows - 1);
      // The samples lie in the parallelogram of the window's corners: where those are inside
      // the image, so is every sample.
      bool inside = true;
      for (const float dy : {window_low_, window_high_}) {
        for (const float dx : {window_low_, window_high_}) {
          const Eigen::Vector2f uv = window.origin + dx * window.along_x + dy * window.along_y;
          inside &= uv.x() >= 0 && uv.y() >= 0 && uv.x() < max_u && uv.y() < max_v;
        }
      }
      if (!inside) continue;
      float sum_s = 0, sum_ss = 0, sum_rs = 0;
      for (std::size_t k = 0; k < samples; ++k) {
        const Eigen::Vector2f uv =
            window.origin + window_offsets_[k].x() * window.along_x + window_offsets_[k].y() * window.along_y;
        const float s_value = Bilinear(image, uv.x(), uv.y());
        sum_s += s_value;
        sum_ss += s_value * s_value;
        sum_rs += reference[k] * s_value;
      }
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
        // then are worth a cost (and at a finer level, those that gained their pixel more than
        // min_propagated_gain: a refinement is nearly the plane tried before).
        if (half_sweep >= 2 && changed_in_[neighbour_index] < half_sweep - 1) continue;
        const Hypothesis& neighbour = hypotheses_[neighbour_index];
        const float depth = DepthOnPlane(x, y, neighbour.normal, Ray(nx, ny).PointAtDepth(neighbour.depth));
        const bool seen = std::any_of(tried.begin(), tried.begin() + num_tried, [&](const auto& plane) {
          return plane.first == neighbour.normal && std::abs(plane.second - depth) <= 1e-6f * depth;
        });
        if (seen) continue;
        tried[num_tried++] = {neighbour.normal, depth};
        Try(x, y, depth, neighbour.normal, &best);
      }
      PixelRandom random(options_.seed, index, half_sweep);
      const Eigen::Vector3d ray = Ray(x, y).direction;
      const double size = std::pow(0.5, iteration);
      if (iteration == 0) Try(x, y, RandomDepth(random), RandomNormal(ray, random), &best);
      const float depth = best.depth * static_cast<float>(1.0 + 0.05 * size * random.Symmetric());
      const Eigen::Vector3f normal = PerturbNormal(best.normal, 0.25 * size, ray, random);
      Try(x, y, depth, best.normal, &best);
      Try(x, y, best.depth, normal, &best);
      Try(x, y, depth, normal, &best);
      if (best.cost < hypotheses_[index].cost) {
        if (hypotheses_[index].cost - best.cost > min_propagated_gain_) changed_in_[index] = half_sweep;
        hypotheses_[index] = best;
      }
    }
  }

  const StereoView& reference_;
  const DepthInitialization& initialization_;
  const PatchMatchOptions& options_;
  const int width_, height_;
  const Eigen::Matrix3d K_inv_;
  bool central_;  // the reference and every source: the homographies hold
  std::vector<SourceGeometry> sources_;
  std::vector<std::pair<int, int>> window_;
  std::vector<Eigen::Vector2f> window_offsets_;  // the same, as floats
  int border_ = 0;
  float window_low_ = 0, window_high_ = 0;  // the outermost samples' offsets, px
  std::vector<Hypothesis> hypotheses_;
  std::vector<std::uint8_t> textured_;
  std::vector<int> changed_in_;  // the half-sweep a pixel last took a new plane in (by min_propagated_gain_)
  float min_propagated_gain_ = 0;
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
  half.camera = view.camera.Scaled(sx, sy);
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
