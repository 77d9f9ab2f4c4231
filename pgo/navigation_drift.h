#pragma once

// The navigation's position error as it is (issue #29): a drift b(s) along the track, shared by
// neighbouring images, plus white noise w on top,
//   p_i = c_i + b(s_i) + w_i,
// with s the distance travelled. b is a first-order Gauss-Markov process (a random walk where
// its correlation length is infinite) that starts again at absolute fixes (USBL, GPS), plus dead
// reckoning's systematic error since it last started: (k I + psi J) times the navigation's
// displacement, with one velocity scale error k and one heading bias psi for the survey. N
// images then carry the information of the few correlation lengths they span, not of N
// independent errors of the stated std, so that a thousand priors cannot pull a model along the
// drift's low frequencies. The frame comes from the navigation (the drift's starts and the
// process between them), the scale from the altimeter (a DVL's scale error being estimated).
//
// b is sampled at knots every `knot_spacing_m` along the track, starting again at every fix and
// jump, and interpolated linearly; a bundle adjustment holds the knots, k and psi as parameters
// (mapper/bundle_adjustment.cc), and so does the pose graph (pose_graph.h).

#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/pose_prior.h"
#include "core/reconstruction.h"
#include "core/types.h"

namespace uwsfm {

struct NavigationErrorModel {
  enum class Kind {
    kIndependent,  // every image's prior an independent error of its stated std (before #29)
    kDrift,        // the drift above
  };
  Kind kind = Kind::kDrift;
  double knot_spacing_m = 5.0;
  // Dead reckoning's systematic error, one for the survey: a DVL's velocity scale error and a
  // heading bias, estimated with these stds (what a calibrated DVL and compass are good to). They
  // keep a scale error of the navigation out of the model's scale, which the altimeter holds.
  double dvl_scale_std = 0.03;
  double dvl_heading_std_deg = 3.0;
  // The drift's parameters (horizontal, per axis). Where any is 0 (the default) all three are
  // estimated from the model against the navigation (EstimateDriftParameters) before each
  // adjustment that carries the priors.
  double white_std_m = 0;               // per image, on top of the drift
  double random_walk_m_per_sqrt_m = 0;  // the drift's growth over short distances
  double correlation_length_m = 0;      // how far the drift stays correlated; infinity: a random walk
  // Fewer registered images with priors than this (an early model): the independent form.
  int min_images = 50;
};

struct DriftParameters {
  double white_std_m = 0;
  double random_walk_m_per_sqrt_m = 0;
  double correlation_length_m = 0;  // infinity: a random walk
  bool estimated = false;           // from the data, not given
  int images = 0;                   // the images they were estimated from
  // The drift's stationary std (infinite for a random walk): sqrt(q^2 L / 2).
  double MarginalStd() const;
};

// Each image's distance along the track (m, horizontal, through the prior centres in time order,
// or in id order where any prior has no time).
std::map<image_t, double> AlongTrackDistances(const std::map<image_t, PosePrior>& priors);

// The camera centres (world) the navigation is compared with: a model's registered images, or
// a pose graph's vertices.
using CameraCentres = std::map<image_t, Eigen::Vector3d>;
CameraCentres RegisteredCentres(const Reconstruction& reconstruction);

// The drift's parameters from the images' centres against their priors: the empirical
// semivariogram of the horizontal offsets over along-track lags, fitted by
// white^2 + sigma^2 (1 - exp(-d / L)) (or white^2 + q^2 d / 2 for a random walk).
DriftParameters EstimateDriftParameters(const CameraCentres& centres, const std::map<image_t, PosePrior>& priors,
                                        const std::map<image_t, double>& along_track);

// The parameters an adjustment takes: the model's where it gives all three, else estimated from
// the centres; bounded away from zero either way (a navigation that agrees with the model to
// the millimetre still has a floor of noise, and a drift that did not show still may wander).
DriftParameters DriftParametersFor(const NavigationErrorModel& model, const CameraCentres& centres,
                                   const std::map<image_t, PosePrior>& priors,
                                   const std::map<image_t, double>& along_track);

// The knots of b (east, north) over a set of images, and where each image sits between two.
class DriftKnots {
 public:
  struct Place {
    int knot = 0;       // b = (1 - weight) * b[knot] + weight * b[knot + 1]
    double weight = 0;
    Eigen::Vector2d displacement = Eigen::Vector2d::Zero();  // the navigation's since its segment began
  };
  // A step of the process between consecutive knots (none across a fix: it starts again).
  struct Step {
    int from = 0;
    double length_m = 0;
  };
  // The knots that start the position drift (the first one, and the one at every fix), each with
  // the image there, whose stated std bounds the drift's start.
  struct Start {
    int knot = 0;
    image_t image_id = 0;
  };

  // `resets`: images where the position drift starts again beside the priors' fixes (the jumps
  // a filter's unmarked fixes leave, NavigationJumps).
  DriftKnots(const std::vector<image_t>& images, const std::map<image_t, PosePrior>& priors,
             const std::map<image_t, double>& along_track, double spacing_m, const std::set<image_t>& resets = {});

  int size() const { return knots_; }  // each of 2 values, held by the adjustment
  const Place& PlaceOf(image_t image_id) const { return places_.at(image_id); }
  const std::vector<Step>& Steps() const { return steps_; }  // from k to k + 1
  const std::vector<Start>& Starts() const { return starts_; }

 private:
  int knots_ = 0;
  std::map<image_t, Place> places_;
  std::vector<Step> steps_;
  std::vector<Start> starts_;
};

// The images where the navigation jumps against the model: a filter that pulled its estimate
// towards a fix it does not mark. Between consecutive images (track order) the navigation's
// displacement and the model's differ by millimetres to centimetres; a jump differs by more than
// `min_jump_m` and 8 times their robust spread. Only between images that vision ties together
// (`tied`: they share points, or a relative edge): between two that it does not, the change may
// be the model's own, a break not yet closed, which a jump there would keep open (a featureless
// survey's two halves stayed 0.85 m apart so).
std::set<image_t> NavigationJumps(const CameraCentres& centres, const std::map<image_t, PosePrior>& priors,
                                  const std::vector<image_t>& images, const std::map<image_t, double>& along_track,
                                  const std::function<bool(image_t, image_t)>& tied, double min_jump_m = 0.05);

// The parameters of a drift from samples (along-track distance, horizontal offset) in track
// order: the semivariogram fit of EstimateDriftParameters.
DriftParameters FitDrift(const std::vector<std::pair<double, Eigen::Vector2d>>& samples);

// The step of a drift between knots `length_m` apart: phi and the std of b_to - phi b_from.
std::pair<double, double> DriftStep(const DriftParameters& parameters, double length_m);

// The horizontal std of an image's navigation without the drift: the white noise plus the
// drift's own wander between two knots (q^2 spacing / 6 on average over a span).
double WhiteHorizontalStd(const DriftParameters& parameters, double spacing_m);

// The per-image prior without the drift: the stated covariance with its horizontal position
// part replaced by the white noise plus the drift's own wander between two knots (q^2 spacing / 6
// on average over a span); rotation and vertical kept, their cross terms with it dropped.
Matrix6d WhiteCovariance(const PosePrior& prior, const DriftParameters& parameters, double spacing_m);

// For the logs: "navigation drift: white 0.012 m, 0.0200 m/sqrt(m), correlation length infinite
// (from 394 images), 0 jumps, dead reckoning's scale error +0.41%, heading bias -0.20 deg".
std::string DescribeDrift(const DriftParameters& parameters, std::size_t jumps, double dvl_scale_error,
                          double dvl_heading_bias_deg);

// The stated horizontal std of a prior's centre (m, the mean of east and north).
double HorizontalStd(const PosePrior& prior);

}  // namespace uwsfm
