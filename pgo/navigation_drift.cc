#include "pgo/navigation_drift.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace uwsfm {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Images with priors in track order: by time where every prior has one, else by id.
std::vector<image_t> TrackOrder(const std::map<image_t, PosePrior>& priors) {
  std::vector<image_t> order;
  bool timed = true;
  for (const auto& [image_id, prior] : priors) {
    order.push_back(image_id);
    timed = timed && prior.time_s.has_value();
  }
  if (timed) {
    std::stable_sort(order.begin(), order.end(),
                     [&](image_t a, image_t b) { return *priors.at(a).time_s < *priors.at(b).time_s; });
  }
  return order;
}

// One bin of the semivariogram: the mean lag and half the mean squared offset difference per axis.
struct LagBin {
  double lag_m = 0, semivariance = 0;
  int pairs = 0;
};

// The fit of a + c f(d) to the bins with a, c >= 0, weighted by relative error (the bins span
// decades); returns the weighted squared error.
double FitBins(const std::vector<LagBin>& bins, double length_m, double* white2, double* sill) {
  const auto shape = [&](double d) { return std::isinf(length_m) ? d : 1.0 - std::exp(-d / length_m); };
  Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
  Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
  for (const LagBin& bin : bins) {
    const double w = bin.pairs / (bin.semivariance * bin.semivariance);
    const Eigen::Vector2d row(1.0, shape(bin.lag_m));
    normal += w * row * row.transpose();
    rhs += w * row * bin.semivariance;
  }
  Eigen::Vector2d x = normal.ldlt().solve(rhs);
  if (!(x[0] >= 0) || !(x[1] >= 0)) {
    // One of the two at zero: the other alone.
    const double only_white = rhs[0] / normal(0, 0), only_sill = rhs[1] / normal(1, 1);
    x = x[1] < 0 || !std::isfinite(x[1]) ? Eigen::Vector2d(std::max(only_white, 0.0), 0.0)
                                         : Eigen::Vector2d(0.0, std::max(only_sill, 0.0));
  }
  double error = 0;
  for (const LagBin& bin : bins) {
    const double relative = (x[0] + x[1] * shape(bin.lag_m) - bin.semivariance) / bin.semivariance;
    error += bin.pairs * relative * relative;
  }
  *white2 = x[0];
  *sill = x[1];
  return error;
}

}  // namespace

double DriftParameters::MarginalStd() const {
  return std::isinf(correlation_length_m)
             ? kInfinity
             : random_walk_m_per_sqrt_m * std::sqrt(correlation_length_m / 2.0);
}

std::string DescribeDrift(const DriftParameters& parameters, std::size_t jumps, double dvl_scale_error,
                          double dvl_heading_bias_deg) {
  const double length = parameters.correlation_length_m;
  return fmt::format("navigation drift: white {:.3f} m, {:.4f} m/sqrt(m), correlation length {}{}, {} jumps, dead "
                     "reckoning's scale error {:+.2f}%, heading bias {:+.2f} deg",
                     parameters.white_std_m, parameters.random_walk_m_per_sqrt_m,
                     std::isinf(length) ? std::string("infinite") : fmt::format("{:.0f} m", length),
                     parameters.estimated ? fmt::format(" (from {} images)", parameters.images) : std::string(), jumps,
                     100 * dvl_scale_error, dvl_heading_bias_deg);
}

double HorizontalStd(const PosePrior& prior) {
  const Eigen::Matrix3d world = prior.CentreCovarianceInWorld();
  return std::sqrt(0.5 * (world(0, 0) + world(1, 1)));
}

std::map<image_t, double> AlongTrackDistances(const std::map<image_t, PosePrior>& priors) {
  std::map<image_t, double> along_track;
  double s = 0;
  Eigen::Vector2d previous = Eigen::Vector2d::Zero();
  bool first = true;
  for (const image_t image_id : TrackOrder(priors)) {
    const Eigen::Vector2d centre = priors.at(image_id).CentreInWorld().head<2>();
    if (!first) s += (centre - previous).norm();
    along_track[image_id] = s;
    previous = centre;
    first = false;
  }
  return along_track;
}

CameraCentres RegisteredCentres(const Reconstruction& reconstruction) {
  CameraCentres centres;
  for (const image_t image_id : reconstruction.RegisteredImageIds()) {
    centres.emplace(image_id, reconstruction.GetImage(image_id).CentreInWorld());
  }
  return centres;
}

DriftParameters EstimateDriftParameters(const CameraCentres& centres, const std::map<image_t, PosePrior>& priors,
                                        const std::map<image_t, double>& along_track) {
  // The offsets p - c of the images with a centre, in track order.
  std::vector<std::pair<double, Eigen::Vector2d>> offsets;
  for (const image_t image_id : TrackOrder(priors)) {
    const auto centre = centres.find(image_id);
    if (centre == centres.end()) continue;
    offsets.emplace_back(along_track.at(image_id), (priors.at(image_id).CentreInWorld() - centre->second).head<2>());
  }
  return FitDrift(offsets);
}

DriftParameters DriftParametersFor(const NavigationErrorModel& model, const CameraCentres& centres,
                                   const std::map<image_t, PosePrior>& priors,
                                   const std::map<image_t, double>& along_track) {
  DriftParameters parameters;
  if (model.white_std_m > 0 && model.random_walk_m_per_sqrt_m > 0 && model.correlation_length_m > 0) {
    parameters.white_std_m = model.white_std_m;
    parameters.random_walk_m_per_sqrt_m = model.random_walk_m_per_sqrt_m;
    parameters.correlation_length_m = model.correlation_length_m;
    for (const auto& [image_id, centre] : centres) parameters.images += priors.count(image_id) ? 1 : 0;
  } else {
    parameters = EstimateDriftParameters(centres, priors, along_track);
  }
  parameters.white_std_m = std::max(parameters.white_std_m, 0.005);
  parameters.random_walk_m_per_sqrt_m = std::max(parameters.random_walk_m_per_sqrt_m, 1e-4);
  if (!(parameters.correlation_length_m > 0)) parameters.correlation_length_m = kInfinity;
  return parameters;
}

DriftParameters FitDrift(const std::vector<std::pair<double, Eigen::Vector2d>>& samples) {
  DriftParameters parameters;
  parameters.estimated = true;
  parameters.images = static_cast<int>(samples.size());
  parameters.correlation_length_m = kInfinity;
  if (samples.size() < 3) return parameters;
  // Pairs i, i + 2^m: every lag scale at N log N pairs; binned by that index step.
  std::vector<LagBin> bins;
  for (std::size_t step = 1; step < samples.size() / 2; step *= 2) {
    LagBin bin;
    for (std::size_t i = 0; i + step < samples.size(); ++i) {
      bin.lag_m += std::abs(samples[i + step].first - samples[i].first);
      bin.semivariance += 0.25 * (samples[i + step].second - samples[i].second).squaredNorm();  // half, per axis
      ++bin.pairs;
    }
    bin.lag_m /= bin.pairs;
    bin.semivariance /= bin.pairs;
    if (bin.semivariance > 0 && bin.lag_m > 0) bins.push_back(bin);
  }
  if (bins.size() < 2) return parameters;
  // The correlation length that fits best, from a metre to beyond the track (a random walk).
  double best_error = kInfinity, white2 = 0, sill = 0;
  const double longest = bins.back().lag_m;
  std::vector<double> lengths{kInfinity};
  for (double length = 1.0; length < 1e5; length *= 1.25) lengths.push_back(length);
  for (const double length : lengths) {
    double a = 0, c = 0;
    const double error = FitBins(bins, length, &a, &c);
    if (error < best_error) {
      best_error = error;
      white2 = a;
      sill = c;
      parameters.correlation_length_m = length;
    }
  }
  // A correlation length beyond the longest lag seen is a sill the data never reached: a random
  // walk's semivariogram, linear in expectation, bends at the long lags of one short track, and a
  // Gauss-Markov fit to it pulls the model towards the navigation's mean (on a 320-image random
  // walk L came out at 212 m over 85 m of lags, and the pose graph put the model 0.72 m off where
  // the random walk gives 0.04: tests/pgo/pose_graph_test.cc). The walk takes the frame from
  // the starts and fixes instead.
  if (parameters.correlation_length_m > longest) {
    parameters.correlation_length_m = kInfinity;
    FitBins(bins, kInfinity, &white2, &sill);
  }
  parameters.white_std_m = std::sqrt(white2);
  // c is sigma^2 for a Gauss-Markov process (q^2 = 2 sigma^2 / L) and q^2 / 2 for a random walk.
  parameters.random_walk_m_per_sqrt_m = std::isinf(parameters.correlation_length_m)
                                            ? std::sqrt(2 * sill)
                                            : std::sqrt(2 * sill / parameters.correlation_length_m);
  return parameters;
}

std::pair<double, double> DriftStep(const DriftParameters& parameters, double length_m) {
  if (std::isinf(parameters.correlation_length_m)) {
    return {1.0, parameters.random_walk_m_per_sqrt_m * std::sqrt(length_m)};
  }
  const double phi = std::exp(-length_m / parameters.correlation_length_m);
  return {phi, parameters.MarginalStd() * std::sqrt(1.0 - phi * phi)};
}

std::set<image_t> NavigationJumps(const CameraCentres& centres, const std::map<image_t, PosePrior>& priors,
                                  const std::vector<image_t>& images, const std::map<image_t, double>& along_track,
                                  const std::function<bool(image_t, image_t)>& tied, double min_jump_m) {
  std::vector<image_t> sorted = images;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [&](image_t a, image_t b) { return along_track.at(a) < along_track.at(b); });
  std::vector<double> differences;
  for (std::size_t i = 1; i < sorted.size(); ++i) {
    const auto offset = [&](image_t id) {
      return (priors.at(id).CentreInWorld() - centres.at(id)).head<2>().eval();
    };
    differences.push_back((offset(sorted[i]) - offset(sorted[i - 1])).norm());
  }
  std::set<image_t> jumps;
  if (differences.size() < 10) return jumps;
  std::vector<double> sorted_differences = differences;
  std::nth_element(sorted_differences.begin(), sorted_differences.begin() + sorted_differences.size() / 2,
                   sorted_differences.end());
  const double spread = 1.4826 * sorted_differences[sorted_differences.size() / 2];
  for (std::size_t i = 0; i < differences.size(); ++i) {
    if (differences[i] > std::max(min_jump_m, 8 * spread) && tied(sorted[i], sorted[i + 1])) jumps.insert(sorted[i + 1]);
  }
  return jumps;
}

DriftKnots::DriftKnots(const std::vector<image_t>& images, const std::map<image_t, PosePrior>& priors,
                       const std::map<image_t, double>& along_track, double spacing_m, const std::set<image_t>& resets) {
  std::vector<image_t> sorted = images;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [&](image_t a, image_t b) { return along_track.at(a) < along_track.at(b); });
  // Segments from one fix (or jump) to the next: the drift starts again at each.
  std::size_t begin = 0;
  while (begin < sorted.size()) {
    std::size_t end = begin + 1;
    while (end < sorted.size() && !priors.at(sorted[end]).fix && !resets.count(sorted[end])) ++end;
    const double start = along_track.at(sorted[begin]);
    const double length = along_track.at(sorted[end - 1]) - start;
    const int spans = std::max(1, static_cast<int>(std::ceil(length / spacing_m)));
    const int first = size();
    starts_.push_back({first, sorted[begin]});
    for (int k = 0; k <= spans; ++k) {
      ++knots_;
      if (k > 0) steps_.push_back({first + k - 1, spacing_m});
    }
    for (std::size_t i = begin; i < end; ++i) {
      const double position = (along_track.at(sorted[i]) - start) / spacing_m;
      const int span = std::clamp(static_cast<int>(std::floor(position)), 0, spans - 1);
      const Eigen::Vector2d displacement =
          (priors.at(sorted[i]).CentreInWorld() - priors.at(sorted[begin]).CentreInWorld()).head<2>();
      places_[sorted[i]] = {first + span, std::clamp(position - span, 0.0, 1.0), displacement};
    }
    begin = end;
  }
}

double WhiteHorizontalStd(const DriftParameters& parameters, double spacing_m) {
  const double q = parameters.random_walk_m_per_sqrt_m;
  return std::sqrt(parameters.white_std_m * parameters.white_std_m + q * q * spacing_m / 6.0);
}

Matrix6d WhiteCovariance(const PosePrior& prior, const DriftParameters& parameters, double spacing_m) {
  const double horizontal = std::pow(WhiteHorizontalStd(parameters, spacing_m), 2);
  const Eigen::Matrix3d prior_from_world = prior.cam_from_world.rotation.toRotationMatrix();
  const Eigen::Vector3d world_variance(horizontal, horizontal, prior.CentreCovarianceInWorld()(2, 2));
  Matrix6d covariance = Matrix6d::Zero();
  covariance.topLeftCorner<3, 3>() = prior.covariance.topLeftCorner<3, 3>();
  covariance.bottomRightCorner<3, 3>() = prior_from_world * world_variance.asDiagonal() * prior_from_world.transpose();
  return covariance;
}

}  // namespace uwsfm
