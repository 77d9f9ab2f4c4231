#include "mapper/bundle_adjustment.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <chrono>
#include <cstdint>
#include <memory>
#include <type_traits>

#include <fmt/format.h>

#include "core/angles.h"
#include "core/logging.h"
#include "core/median.h"
#include "core/thread_pool.h"
#include "mapper/cost_functions.h"
#include "mapper/packed_parameters.h"
#include "mapper/pose_block_cost.h"
#include "mapper/prior_alignment.h"
#include "mapper/weak_areas.h"

namespace uwsfm {

bool InAltimeterFootprint(const Eigen::Vector3d& ray, double altitude_m, double cone_deg) {
  const double radius = altitude_m * std::tan(cone_deg * kDegToRad);
  return ray.z() < 0 && ray.head<2>().squaredNorm() <= radius * radius;
}

namespace {

// Two images sharing this many points are tied by vision (as a pose-graph edge needs,
// HierarchicalMapperOptions::min_shared_points).
constexpr int kMinTiedPoints = 15;

// The points an image sees in its altimeter's footprint (InAltimeterFootprint), where the
// beams hit, and their depths below the camera.
struct NadirView {
  std::vector<point3D_t> points;
  std::vector<double> heights;  // the camera's above each
  double mean_height = 0;

  // Whether a reading agrees with them, the model's heights taken at `scale` times the
  // readings (AltimeterScale): an altimeter that lost the bottom for a moment must not bend the
  // model, and a model whose scale is still off must not lose its altimeter.
  bool Plausible(double altitude_m, double max_deviation, double scale) const {
    return points.size() >= 3 && std::abs(mean_height - scale * altitude_m) <= max_deviation * scale * altitude_m;
  }
};

template <typename AdjustedPoint>
NadirView NadirOf(const Reconstruction& reconstruction, const Image& image, double altitude_m, double cone_deg,
                  const AdjustedPoint& adjusted_point) {
  const Eigen::Vector3d centre = image.CentreInWorld();
  NadirView nadir;
  for (const Point2D& point2D : image.points2D) {
    if (!adjusted_point(point2D)) continue;
    const Eigen::Vector3d ray = reconstruction.GetPoint3D(point2D.point3D_id).xyz - centre;
    if (InAltimeterFootprint(ray, altitude_m, cone_deg)) {
      nadir.points.push_back(point2D.point3D_id);
      nadir.heights.push_back(-ray.z());
      nadir.mean_height -= ray.z();
    }
  }
  if (!nadir.points.empty()) nadir.mean_height /= nadir.points.size();
  return nadir;
}

// The median ratio of the images' heights above their nadir points to their readings: 1 for a
// model at the altimeter's scale. A model whose global solve took its scale from metre-level
// fixes may be off by more than the dropout test allows (10%); one off by more than 30% is taken
// to be at its scale, with readings that are wrong (feet for metres), which then drop out.
constexpr double kMaxAltimeterScaleError = 0.3;
struct AltimeterRatio {
  double scale = 1.0;
  std::size_t readings = 0;  // the images it is the median over
};
AltimeterRatio AltimeterScale(const std::map<image_t, NadirView>& nadirs, const std::map<image_t, PosePrior>& priors) {
  std::vector<double> ratios;
  for (const auto& [image_id, nadir] : nadirs) {
    const double altitude = *priors.at(image_id).altitude_m;
    if (altitude > 0 && nadir.points.size() >= 3) ratios.push_back(nadir.mean_height / altitude);
  }
  if (ratios.empty()) return {};
  const double scale = Median(ratios);
  return {std::abs(scale - 1.0) <= kMaxAltimeterScaleError ? scale : 1.0, ratios.size()};
}

// The model's scale is the adjustment's slowest mode: every camera and point moving together,
// against the altimeter and the port's weak view of it, while Levenberg-Marquardt damps each by
// its own large curvature. An adjustment that starts a percent or two off stops there (a model
// behind a flat port stopped at 2.0% in one run of three and lost half its accuracy, the scale
// mattering to the refraction: issue #26); so the whole model starts at the altimeter's scale,
// scaled about its cameras' mean centre, and the adjustment refines it from there.
constexpr double kAltimeterRescaleAbove = 1e-3;
void RescaleToAltimeter(const std::vector<image_t>& registered, double altimeter_scale, Reconstruction* reconstruction,
                        std::map<image_t, NadirView>* nadirs) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const image_t image_id : registered) mean += reconstruction->GetImage(image_id).CentreInWorld();
  mean /= static_cast<double>(registered.size());
  const double scale = 1.0 / altimeter_scale;
  TransformReconstruction(Sim3d(scale, Eigen::Quaterniond::Identity(), (1.0 - scale) * mean), reconstruction);
  for (auto& [image_id, nadir] : *nadirs) {
    for (double& height : nadir.heights) height *= scale;
    nadir.mean_height *= scale;
  }
}

// The altimeter's std from the model: the robust spread of each image's mean height above the
// points in its footprint against its reading, as the altimeter term sees them (the
// reading's noise and the relief under its beams); none with too few readings.
std::optional<double> AltimeterStd(const std::map<image_t, NadirView>& nadirs, const std::map<image_t, PosePrior>& priors,
                                   const BundleAdjustmentOptions& options, double scale) {
  std::vector<double> residuals;
  for (const auto& [image_id, nadir] : nadirs) {
    const double altitude = *priors.at(image_id).altitude_m;
    if (nadir.Plausible(altitude, options.max_altitude_deviation, scale)) residuals.push_back(nadir.mean_height - scale * altitude);
  }
  if (static_cast<int>(residuals.size()) < options.navigation_error.min_images) return std::nullopt;
  const double median = Median(residuals);
  for (double& residual : residuals) residual = std::abs(residual - median);
  return std::max(1.4826 * Median(residuals), 0.005);
}

// The keypoints' noise (px, per coordinate) from the residuals of the observations in the
// adjustment: a squared residual norm is sigma^2 chi^2 with 2 degrees of freedom, whose median is
// 2 ln 2, so the median is robust to the outliers the loss is there for. It is the residuals'
// spread, a little below the keypoints' (each point takes 3 of its track's degrees of freedom:
// 0.39 px for 0.5 on the tests' surveys), which leans on the images where in doubt. At most
// 100,000 samples.
template <typename AdjustedPoint>
std::optional<double> ReprojectionStd(const Reconstruction& reconstruction, const std::vector<image_t>& images,
                                      const AdjustedPoint& adjusted_point) {
  std::size_t observations = 0;
  for (const image_t image_id : images) observations += reconstruction.GetImage(image_id).points2D.size();
  const std::size_t stride = std::max<std::size_t>(1, observations / 100000);
  std::vector<double> squared;
  std::size_t index = 0;
  for (const image_t image_id : images) {
    const Image& image = reconstruction.GetImage(image_id);
    const Camera& camera = reconstruction.GetCamera(image.camera_id);
    for (const Point2D& point2D : image.points2D) {
      if (index++ % stride != 0 || !adjusted_point(point2D)) continue;
      const auto pixel = camera.ImgFromPoint(image.cam_from_world * reconstruction.GetPoint3D(point2D.point3D_id).xyz);
      if (pixel) squared.push_back((*pixel - point2D.xy).squaredNorm());
    }
  }
  if (squared.size() < 100) return std::nullopt;
  return std::sqrt(Median(squared) / (2.0 * std::log(2.0)));
}

// The camera (its parameters and housing) must outlive the costs: the adjusted model's. The
// reprojection terms take a pose as one block (PackedParameters::Pose).
ceres::CostFunction* MakeReprojectionCost(const Camera& camera, const Eigen::Vector2d& observed) {
  return VisitCameraModel(camera.model_id, [&](auto camera_model) -> ceres::CostFunction* {
    return ReprojectionCost<decltype(camera_model)>::CreateOnPose(observed, &camera.housing);
  });
}

ceres::CostFunction* MakeFixedCameraReprojectionCost(const Camera& camera, const Eigen::Vector2d& observed) {
  return VisitCameraModel(camera.model_id, [&](auto camera_model) -> ceres::CostFunction* {
    return FixedCameraReprojectionCost<decltype(camera_model)>::Create(observed, camera.params.data(), &camera.housing);
  });
}

ceres::CostFunction* MakePortReprojectionCost(const Camera& camera, const Eigen::Vector2d& observed) {
  return VisitCameraModel(camera.model_id, [&](auto camera_model) -> ceres::CostFunction* {
    return PortReprojectionCost<decltype(camera_model)>::CreateOnPose(observed, camera.housing);
  });
}

ceres::CostFunction* MakeFixedPoseReprojectionCost(const Camera& camera, const Rigid3d& cam_from_world,
                                                   const Eigen::Vector2d& observed) {
  return VisitCameraModel(camera.model_id, [&](auto camera_model) -> ceres::CostFunction* {
    return FixedPoseReprojectionCost<decltype(camera_model)>::Create(observed, cam_from_world, camera.params.data(),
                                                                     &camera.housing);
  });
}

// Every image in the tracks of the given points.
template <typename PointIds>
std::set<image_t> ImagesSeeing(const Reconstruction& reconstruction, const PointIds& point_ids) {
  std::set<image_t> images;
  for (const point3D_t point3D_id : point_ids) {
    for (const TrackElement& element : reconstruction.GetPoint3D(point3D_id).track) images.insert(element.image_id);
  }
  return images;
}

// The parameter indices of a camera model that stay constant under the options.
std::vector<int> ConstantIntrinsics(const Camera& camera, const BundleAdjustmentOptions& options) {
  return VisitCameraModel(camera.model_id, [&](auto model) {
    using Model = decltype(model);
    std::vector<int> constant;
    for (int i = 0; i < Model::kNumParams; ++i) {
      const bool focal = i == Model::kFxIdx || i == Model::kFyIdx;
      const bool principal = i == Model::kCxIdx || i == Model::kCyIdx;
      const bool refine = focal ? options.refine_focal_length
                                : principal ? options.refine_principal_point : options.refine_extra_params;
      if (!refine) constant.push_back(i);
    }
    return constant;
  });
}

// The parameter indices of a camera model's focal length(s).
std::vector<int> FocalLengthIndices(const Camera& camera) {
  return VisitCameraModel(camera.model_id, [](auto model) {
    using Model = decltype(model);
    return Model::kFxIdx == Model::kFyIdx ? std::vector<int>{Model::kFxIdx} : std::vector<int>{Model::kFxIdx, Model::kFyIdx};
  });
}

// Each iteration at trace level: how a slow adjustment converges (its cost's relative change,
// the step, and whether Levenberg-Marquardt's trust region is still growing).
class IterationTrace : public ceres::IterationCallback {
 public:
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    spdlog::trace("bundle adjustment iteration {}: cost {:.6e} (relative change {:.1e}), step {:.2e}, trust region "
                  "{:.1e}, {}, {:.3f} s",
                  s.iteration, s.cost, s.cost > 0 ? s.cost_change / s.cost : 0.0, s.step_norm,
                  s.trust_region_radius, s.step_is_successful ? "taken" : "rejected", s.iteration_time_in_seconds);
    return ceres::SOLVER_CONTINUE;
  }
};

}  // namespace

ceres::LossFunction* NewReprojectionLoss(const BundleAdjustmentOptions& options) {
  switch (options.loss) {
    case BundleAdjustmentOptions::Loss::kTrivial: return nullptr;
    case BundleAdjustmentOptions::Loss::kHuber: return new ceres::HuberLoss(options.loss_scale_px);
    case BundleAdjustmentOptions::Loss::kCauchy: return new ceres::CauchyLoss(options.loss_scale_px);
  }
  return nullptr;
}

BundleAdjustmentReport RunBundleAdjustment(const BundleAdjustmentOptions& options,
                                           const std::map<image_t, PosePrior>& priors,
                                           Reconstruction* reconstruction,
                                           const std::set<image_t>& constant_images,
                                           const std::set<image_t>* variable_images,
                                           RigExtrinsic* rig,
                                           const std::vector<point3D_t>* points) {
  const auto start = std::chrono::steady_clock::now();
  BundleAdjustmentReport report;
  // One loss shared by every reprojection residual, owned here (a problem that owned it would
  // delete it once per block). The cost functions are owned here too: a problem that owns them
  // keeps a reference count of each in a std::map, a tree node per observation (about 64 bytes
  // and a logarithmic insertion each, for millions of observations in a global adjustment).
  const std::unique_ptr<ceres::LossFunction> loss(NewReprojectionLoss(options));
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  // A term's blocks: a PoseBlock enters as one block of 7 (PoseBlockCost), the others as they are.
  const auto add_residual = [&](ceres::CostFunction* cost, ceres::LossFunction* loss_function, auto... blocks) {
    std::array<double*, sizeof...(blocks)> outer{};
    std::uint32_t joined = 0;
    int count = 0, inner = 0;
    const auto place = [&](auto block) {
      if constexpr (std::is_same_v<decltype(block), PoseBlock>) {
        joined |= 1u << inner;
        outer[count++] = block.values;
        inner += 2;
      } else {
        outer[count++] = block;
        ++inner;
      }
    };
    (place(blocks), ...);
    if (joined) cost = new PoseBlockCost(std::unique_ptr<ceres::CostFunction>(cost), joined);
    costs.emplace_back(cost);
    problem.AddResidualBlock(cost, loss_function, outer.data(), count);
  };

  std::vector<image_t> registered = reconstruction->RegisteredImageIds();
  std::set<image_t> held = constant_images;
  std::set<point3D_t> local_points;
  if (variable_images) {
    // The points the variable images see, and every image that sees them (held constant).
    for (const image_t image_id : *variable_images) {
      for (const Point2D& point2D : reconstruction->GetImage(image_id).points2D) {
        if (point2D.HasPoint3D()) local_points.insert(point2D.point3D_id);
      }
    }
    const std::set<image_t> involved = ImagesSeeing(*reconstruction, local_points);
    registered.assign(involved.begin(), involved.end());
    for (const image_t image_id : involved) {
      if (!variable_images->count(image_id)) held.insert(image_id);
    }
  }
  if (points) {
    // Only the images that see the given points: a batch of points refined at held poses must
    // not scan every image of the survey (the batches grow with it too).
    const std::set<image_t> involved = ImagesSeeing(*reconstruction, *points);
    std::erase_if(registered, [&](image_t image_id) { return !involved.count(image_id); });
  }
  // Every point the images see (those of the variable images only, in a local adjustment) and
  // every camera, packed in id order.
  const auto adjusted_point = [&](const Point2D& point2D) {
    return point2D.HasPoint3D() && (!variable_images || local_points.count(point2D.point3D_id)) &&
           (!points || std::binary_search(points->begin(), points->end(), point2D.point3D_id));
  };
  std::vector<point3D_t> point_ids;
  std::set<camera_t> cameras;
  for (const image_t image_id : registered) {
    const Image& image = reconstruction->GetImage(image_id);
    cameras.insert(image.camera_id);
    for (const Point2D& point2D : image.points2D) {
      if (adjusted_point(point2D)) point_ids.push_back(point2D.point3D_id);
    }
  }
  std::sort(point_ids.begin(), point_ids.end());
  point_ids.erase(std::unique(point_ids.begin(), point_ids.end()), point_ids.end());
  // The navigation's drift as knots of the adjustment (navigation_drift.h), where the whole
  // model is adjusted: a local adjustment's held images fix its frame.
  std::optional<DriftParameters> drift_parameters;
  std::optional<double> altimeter_std;
  double altimeter_scale = 1.0;  // the model's heights against the readings, where the drift model looked
  // Each adjusted image's nadir points, for its altimeter reading (before the solve).
  std::map<image_t, NadirView> nadirs;
  if (options.use_pose_priors && options.use_altitude_priors) {
    for (const image_t image_id : registered) {
      const auto prior = priors.find(image_id);
      if (prior != priors.end() && prior->second.altitude_m && !held.count(image_id)) {
        nadirs.emplace(image_id, NadirOf(*reconstruction, reconstruction->GetImage(image_id), *prior->second.altitude_m,
                                         options.altitude_cone_deg, adjusted_point));
      }
    }
  }
  std::optional<DriftKnots> drift;
  if (options.use_pose_priors && !variable_images) {
    std::vector<image_t> with_priors;
    for (const image_t image_id : registered) {
      if (priors.count(image_id) && !held.count(image_id)) with_priors.push_back(image_id);
    }
    if (options.navigation_error.kind == NavigationErrorModel::Kind::kDrift &&
        static_cast<int>(with_priors.size()) >= options.navigation_error.min_images) {
      if (options.use_altitude_priors) {
        const AltimeterRatio ratio = AltimeterScale(nadirs, priors);
        altimeter_scale = ratio.scale;
        if (held.empty() && static_cast<int>(ratio.readings) >= options.navigation_error.min_images &&
            std::abs(altimeter_scale - 1.0) > kAltimeterRescaleAbove) {
          RescaleToAltimeter(registered, altimeter_scale, reconstruction, &nadirs);
          report.rescaled_by = 1.0 / altimeter_scale;
          altimeter_scale = 1.0;
        }
      }
      // Along the track through this problem's images only: a cluster job run in another
      // process, with only its own priors, then takes the same drift as one run in a thread.
      std::map<image_t, PosePrior> own_priors;
      for (const image_t image_id : with_priors) own_priors.emplace(image_id, priors.at(image_id));
      const std::map<image_t, double> along_track = AlongTrackDistances(own_priors);
      CameraCentres centres;
      for (const image_t image_id : with_priors) centres.emplace(image_id, reconstruction->GetImage(image_id).CentreInWorld());
      drift_parameters = DriftParametersFor(options.navigation_error, centres, own_priors, along_track);
      const std::set<image_t> jumps = NavigationJumps(centres, priors, with_priors, along_track, [&](image_t a, image_t b) {
        const std::map<image_t, int> shared = SharedPointsWith(*reconstruction, a);
        const auto with_b = shared.find(b);
        return with_b != shared.end() && with_b->second >= kMinTiedPoints;
      });
      drift.emplace(with_priors, priors, along_track, options.navigation_error.knot_spacing_m, jumps);
      report.navigation_jumps = jumps.size();
      if (options.use_altitude_priors) altimeter_std = AltimeterStd(nadirs, priors, options, altimeter_scale);
    }
  }
  // The priors weighed against the reprojection residuals at the keypoints' noise: the
  // reprojection terms are in pixels (loss_scale_px), the priors whitened, so a prior's weight
  // relative to the images' is sigma^2 (px). Taken as 1 px, keypoints good to half a pixel
  // would give every prior four times the information it has, and the navigation's errors would
  // bend the model (issue #29: 3.1 mm of shape error against 2.2 on the 196-image random walk).
  double prior_weight = 1.0;
  if (options.use_pose_priors && !priors.empty()) {
    double sigma = options.reprojection_std_px;
    if (!(sigma > 0)) sigma = ReprojectionStd(*reconstruction, registered, adjusted_point).value_or(1.0);
    // Above a pixel the model is still far from its optimum (a first adjustment after a merge)
    // rather than its keypoints that poor: the priors then weigh as before, never more.
    sigma = std::clamp(sigma, 0.05, 1.0);
    prior_weight = sigma * sigma;
    report.reprojection_std_px = sigma;
  }
  ceres::ScaledLoss prior_loss(nullptr, prior_weight, ceres::DO_NOT_TAKE_OWNERSHIP);
  PackedParameters packed(*reconstruction, registered, point_ids, {cameras.begin(), cameras.end()}, rig,
                          drift ? 2 * drift->size() + 2 : 0);
  // A partial fix between two knots (a filter pulled part-way) is a jump the knots cannot follow.
  ceres::HuberLoss huber(3.0);
  ceres::ScaledLoss drift_loss(&huber, prior_weight, ceres::DO_NOT_TAKE_OWNERSHIP);
  const auto knot = [&](int k) { return packed.Extra(2 * k); };
  double* dead_reckoning = drift ? packed.Extra(2 * drift->size()) : nullptr;  // k, psi
  std::set<camera_t> used_cameras;
  // The ports refined (options.refine_housing), a block per camera; std::map keeps them in place.
  std::map<camera_t, std::array<double, kPortNumParams>> ports;
  const auto port_block = [&](const Camera& camera) -> double* {
    if (!options.refine_housing || !camera.housing.IsRefractive()) return nullptr;
    const auto [it, added] = ports.try_emplace(camera.camera_id, camera.housing.Params());
    if (added && camera.housing.type == PortType::kFlat) {
      Eigen::Map<Eigen::Vector3d>(it->second.data()).normalize();  // the sphere manifold's ambient point
    }
    return it->second.data();
  };
  int altimeter_readings = 0;
  bool any_prior = false;
  for (const image_t image_id : registered) {
    Image& image = reconstruction->GetImage(image_id);
    const Camera& camera = reconstruction->GetCamera(image.camera_id);
    const PoseBlock pose{packed.Pose(image_id)};
    bool has_observation = false;
    double* port = port_block(camera);
    const bool fixed_camera = ConstantIntrinsics(camera, options).size() == camera.params.size() && !port;
    // A held image with fixed intrinsics has nothing to adjust: its residuals constrain the points
    // only (most residuals of a local adjustment), and its prior is a constant.
    const bool fixed_image = fixed_camera && held.count(image_id);
    const Rigid3d packed_pose = packed.InPackedFrame(image.cam_from_world);  // a fixed image's, once
    for (Point2D& point2D : image.points2D) {
      if (!adjusted_point(point2D)) continue;
      double* point = packed.Point(point2D.point3D_id);
      if (port) {
        add_residual(MakePortReprojectionCost(camera, point2D.xy), loss.get(), pose.values, point,
                     packed.Params(image.camera_id), port);
      } else if (fixed_image) {
        add_residual(MakeFixedPoseReprojectionCost(camera, packed_pose, point2D.xy), loss.get(), point);
      } else if (fixed_camera) {
        add_residual(MakeFixedCameraReprojectionCost(camera, point2D.xy), loss.get(), pose.values, point);
      } else {
        add_residual(MakeReprojectionCost(camera, point2D.xy), loss.get(), pose.values, point,
                     packed.Params(image.camera_id));
      }
      ++report.residuals;
      has_observation = true;
    }
    if (!has_observation || fixed_image) continue;
    if (!fixed_camera) used_cameras.insert(image.camera_id);
    problem.SetManifold(pose.values, PoseManifold());
    const auto prior = priors.find(image_id);
    if (options.use_pose_priors && prior != priors.end()) {
      if (drift && !held.count(image_id)) {
        const DriftKnots::Place& place = drift->PlaceOf(image_id);
        const Matrix6d white = WhiteCovariance(prior->second, *drift_parameters, options.navigation_error.knot_spacing_m);
        double* knot_a = knot(place.knot);
        double* knot_b = knot(place.knot + 1);
        if (rig && prior->second.HasRotation()) {
          const Rigid3d body_from_world = rig->nominal * packed.InPackedFrame(prior->second.cam_from_world);
          add_residual(RigPosePriorDriftCost::Create(body_from_world, white, place), &drift_loss, pose,
                       PoseBlock{packed.RigPose()}, knot_a, knot_b, dead_reckoning);
        } else {
          add_residual(PosePriorDriftCost::Create(packed.InPackedFrame(prior->second.cam_from_world), white, place),
                       &drift_loss, pose, knot_a, knot_b, dead_reckoning);
        }
      } else if (rig && prior->second.HasRotation()) {
        // T' = inverse(nominal) * body_from_world: the navigation's own pose, then the mounting.
        const Rigid3d body_from_world = rig->nominal * packed.InPackedFrame(prior->second.cam_from_world);
        add_residual(RigPosePriorCost::Create(body_from_world, prior->second.covariance), &prior_loss, pose,
                     PoseBlock{packed.RigPose()});
      } else {
        PosePrior packed_prior = prior->second;
        packed_prior.cam_from_world = packed.InPackedFrame(prior->second.cam_from_world);
        add_residual(PosePriorCost::Create(packed_prior), &prior_loss, pose);
      }
      any_prior = true;
      if (options.use_altitude_priors && prior->second.altitude_m && !held.count(image_id)) {
        const double altitude = *prior->second.altitude_m;
        const NadirView& nadir = nadirs.at(image_id);
        if (nadir.Plausible(altitude, options.max_altitude_deviation, altimeter_scale)) {
          // The std the data show where the drift model estimated one, else the stated.
          const double std_per_point =
              altimeter_std.value_or(prior->second.altitude_std_m) * std::sqrt(static_cast<double>(nadir.points.size()));
          for (std::size_t j = 0; j < nadir.points.size(); ++j) {
            add_residual(AltitudeCost::Create(altitude, nadir.heights[j] - nadir.mean_height, std_per_point),
                         &prior_loss, pose, packed.Point(nadir.points[j]));
          }
          ++altimeter_readings;
        }
      }
    }
    if (held.count(image_id)) {
      problem.SetParameterBlockConstant(pose.values);
    }
  }
  if (report.residuals == 0) {
    report.message = "nothing to adjust";
    return report;
  }
  if (drift) {
    AddDriftProcessTerms(*drift_parameters, *drift, priors, options.navigation_error, 1.0, knot(0), &drift_loss,
                         &prior_loss, add_residual);
    if (altimeter_readings < options.navigation_error.min_images) {
      // Without an altimeter the model's scale is the navigation's: a DVL scale error would take
      // it (the scale drifted by 4% on the tests' random walk), so dead reckoning's scale is held.
      problem.SetManifold(dead_reckoning, new ceres::SubsetManifold(2, {0}));
    }
    report.drift = drift_parameters;
    report.altimeter_std_m = altimeter_std;
  }
  if (rig && problem.HasParameterBlock(packed.RigPose())) {
    problem.SetManifold(packed.RigPose(), PoseManifold());
    if (!options.refine_body_from_camera || variable_images) {
      problem.SetParameterBlockConstant(packed.RigPose());
    } else {
      // The drawing's value as a prior: a lawnmower at constant attitude cannot see the
      // lever arm along every axis.
      PosePrior drawing;
      drawing.cam_from_world = rig->nominal;
      drawing.covariance.setZero();
      drawing.covariance.diagonal().head<3>().setConstant(std::pow(options.rig_rotation_std_deg * kDegToRad, 2));
      drawing.covariance.diagonal().tail<3>().setConstant(std::pow(options.rig_translation_std_m, 2));
      add_residual(PosePriorCost::Create(drawing), &prior_loss, PoseBlock{packed.RigPose()});
    }
  }
  for (const camera_t camera_id : used_cameras) {
    const Camera& camera = reconstruction->GetCamera(camera_id);
    const std::vector<int> constant = ConstantIntrinsics(camera, options);
    if (constant.size() == camera.params.size()) {
      problem.SetParameterBlockConstant(packed.Params(camera_id));
    } else if (!constant.empty()) {
      problem.SetManifold(packed.Params(camera_id), new ceres::SubsetManifold(camera.params.size(), constant));
    }
    const auto focal_prior = options.focal_length_priors.find(camera_id);
    if (options.refine_focal_length && focal_prior != options.focal_length_priors.end()) {
      const FocalLengthPrior& prior = focal_prior->second;
      const double relative_std = prior.from_exif ? options.exif_focal_length_std : options.guessed_focal_length_std;
      add_residual(new FocalLengthPriorCost(FocalLengthIndices(camera), static_cast<int>(camera.params.size()),
                                            prior.focal_length_px, relative_std * prior.focal_length_px),
                   &prior_loss, packed.Params(camera_id));
    }
  }
  for (auto& [camera_id, port] : ports) {
    problem.SetManifold(port.data(), PortManifold(reconstruction->GetCamera(camera_id).housing.type));
  }
  // The images in the problem (one whose points were all filtered away is not), in id order.
  std::vector<image_t> adjusted;
  for (const image_t image_id : registered) {
    if (problem.HasParameterBlock(packed.Pose(image_id))) {
      adjusted.push_back(image_id);
    }
  }
  if (!any_prior && held.empty() && adjusted.size() >= 2) {
    // COLMAP's gauge: the first image fixed, and the scale by one coordinate of the second.
    problem.SetParameterBlockConstant(packed.Pose(adjusted[0]));
    int largest = 0;
    Eigen::Map<const Eigen::Vector3d>(packed.Translation(adjusted[1])).cwiseAbs().maxCoeff(&largest);
    problem.SetManifold(packed.Pose(adjusted[1]), PoseManifoldHoldingTranslation(largest));
    report.gauge_fixed = true;
  }

  costs.shrink_to_fit();  // before the solver's own allocations
  ceres::Solver::Options solver;
  // The Schur ordering given, points first (packed: in id order within each group).
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  std::vector<double*> blocks;
  problem.GetParameterBlocks(&blocks);
  for (double* block : blocks) ordering->AddElementToGroup(block, packed.IsPoint(block) ? 0 : 1);
  solver.linear_solver_ordering = ordering;

  // The reduced camera system is of the variable poses only (Ceres drops constant blocks): a
  // local adjustment of a few images among many held ones is small and dense.
  const auto variable_poses = std::count_if(adjusted.begin(), adjusted.end(), [&](image_t id) { return !held.count(id); });
  solver.linear_solver_type = variable_poses < options.dense_below_images ? ceres::DENSE_SCHUR : ceres::SPARSE_SCHUR;
  if (options.iterative_from_images > 0 && variable_poses >= options.iterative_from_images) {
    solver.linear_solver_type = ceres::ITERATIVE_SCHUR;
    solver.preconditioner_type = ceres::SCHUR_JACOBI;
    solver.use_explicit_schur_complement = true;
    // Its conjugate gradients to a hundredth of the residual, not Ceres' tenth: with a pose as one
    // block the tenth's inexact steps crawled (8 images: 101 iterations, 8 mm from the dense
    // solver's optimum; a hundredth: 34 iterations, to it).
    solver.eta = 1e-2;
  }
  if (adjusted.empty() && used_cameras.empty()) {
    // Points alone at held poses: a block-diagonal system, nothing to eliminate them into.
    solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    solver.linear_solver_ordering.reset();
  }
  solver.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = options.function_tolerance;
  solver.initial_trust_region_radius = options.initial_trust_region_radius;
  solver.gradient_tolerance = 1e-2 * options.function_tolerance;
  solver.parameter_tolerance = 1e-2 * options.function_tolerance;
  solver.num_threads = EffectiveNumThreads(options.threads);
  solver.minimizer_progress_to_stdout = false;
  solver.logging_type = ceres::SILENT;
  IterationTrace trace;
  if (spdlog::should_log(spdlog::level::trace)) solver.callbacks.push_back(&trace);
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);

  packed.CopyBack(reconstruction, rig);
  for (const auto& [camera_id, port] : ports) reconstruction->GetCamera(camera_id).housing.SetParams(port.data());
  report.initial_cost = summary.initial_cost;
  report.final_cost = summary.final_cost;
  report.iterations = static_cast<int>(summary.iterations.size());
  report.converged = summary.termination_type == ceres::CONVERGENCE;
  report.message = summary.BriefReport();
  if (report.drift) {
    report.dvl_scale_error = dead_reckoning[0];
    report.dvl_heading_bias_deg = dead_reckoning[1] * kRadToDeg;
    report.message += "; " + DescribeDrift(*report.drift, report.navigation_jumps, report.dvl_scale_error,
                                           report.dvl_heading_bias_deg);
  }
  if (report.altimeter_std_m) report.message += fmt::format("; altimeter std {:.3f} m", *report.altimeter_std_m);
  if (report.rescaled_by != 1.0) report.message += fmt::format(" (started at its scale: x{:.4f})", report.rescaled_by);
  if (report.reprojection_std_px > 0) {
    report.message += fmt::format("; priors weighed against keypoints of {:.2f} px", report.reprojection_std_px);
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // Where a solve's time goes (problem building, Ceres' preprocessing, residuals and Jacobians,
  // the linear solver): what a faster local adjustment has to cut.
  spdlog::debug("bundle adjustment: {} images, {} residuals, {} iterations, {:.3f} s (build {:.3f}, preprocess {:.3f}, "
                "evaluate {:.3f}, jacobians {:.3f}, linear solver {:.3f})",
                registered.size(), report.residuals, report.iterations, report.seconds,
                report.seconds - summary.total_time_in_seconds, summary.preprocessor_time_in_seconds,
                summary.residual_evaluation_time_in_seconds, summary.jacobian_evaluation_time_in_seconds,
                summary.linear_solver_time_in_seconds);
  return report;
}

}  // namespace uwsfm
