#include "mapper/incremental_mapper.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <set>
#include <unordered_map>

#include "core/angles.h"
#include "core/logging.h"
#include "core/median.h"
#include "core/phase_timer.h"
#include "core/progress.h"
#include "geometry/plane.h"
#include "geometry/triangulation.h"
#include "io/database.h"
#include "mapper/observation_filter.h"
#include "mapper/track_completion.h"
#include "mapper/unposed_images.h"
#include "mapper/weak_areas.h"

namespace uwsfm {
namespace {

struct VerifiedPair {
  image_t image_id1 = 0, image_id2 = 0;
  TwoViewGeometry geometry;
};

// What the mapper works on: the model, every image's bearings and the verified
// correspondences of each 2D point to 2D points of other images.
class MapperState {
 public:
  MapperState(const Database& database, const std::vector<image_t>& subset, const IncrementalMapperOptions& options)
      : options_(options) {
    reconstruction = UnposedImages(database, subset);
    for (const auto& [image_id, image] : reconstruction.Images()) ComputeBearings(image_id);
    std::set<image_t> images;
    for (const auto& [image_id, image] : reconstruction.Images()) images.insert(image_id);
    for (const ImagePair& pair : database.ReadImagePairsWithin(images, kMinTrackPairInliers)) {
      VerifiedPair verified{pair.image_id1, pair.image_id2, *database.ReadTwoViewGeometry(pair.image_id1, pair.image_id2)};
      correspondences.AddPair(pair.image_id1, pair.image_id2, verified.geometry.inlier_matches);
      pairs.push_back(std::move(verified));
    }
    correspondences.Finalize();
    std::sort(pairs.begin(), pairs.end(), [](const VerifiedPair& a, const VerifiedPair& b) {
      if (a.geometry.inlier_matches.size() != b.geometry.inlier_matches.size()) {
        return a.geometry.inlier_matches.size() > b.geometry.inlier_matches.size();
      }
      return std::tie(a.image_id1, a.image_id2) < std::tie(b.image_id1, b.image_id2);
    });
    retriangulation_trials.assign(pairs.size(), 0);
  }

  // The ray of every 2D point of an image, camera frame: its unit bearing (NaN where the camera
  // model has none) and, for a camera behind a port, its origin on the glass (central cameras
  // keep none: their rays start at the centre).
  void ComputeBearings(image_t image_id) {
    const Image& image = reconstruction.GetImage(image_id);
    const Camera& camera = reconstruction.GetCamera(image.camera_id);
    std::vector<Eigen::Vector3d>& image_bearings = bearings[image_id];
    std::vector<Eigen::Vector3d>& image_origins = origins[image_id];
    image_bearings.clear();
    image_origins.clear();
    const Eigen::Vector3d none = Eigen::Vector3d::Constant(NAN);
    for (const Point2D& point : image.points2D) {
      const std::optional<Ray3d> ray = camera.RayFromImg(point.xy);
      image_bearings.push_back(ray ? ray->direction : none);
      if (camera.housing.IsRefractive()) image_origins.push_back(ray ? ray->origin : none);
    }
  }
  Eigen::Vector3d Origin(image_t image_id, point2D_t idx) const {
    const std::vector<Eigen::Vector3d>& image_origins = origins.at(image_id);
    return image_origins.empty() ? Eigen::Vector3d::Zero() : image_origins[idx];
  }
  // After a bundle adjustment that refined the intrinsics: registration and triangulation go on
  // with the calibration as refined, not as guessed.
  void RefreshBearings() {
    for (const auto& [image_id, image] : reconstruction.Images()) ComputeBearings(image_id);
  }

  double AngularThreshold(image_t image_id, double pixels) const {
    return reconstruction.GetCamera(reconstruction.GetImage(image_id).camera_id).AngleOfPixels(pixels);
  }

  BearingObservation Observation(image_t image_id, point2D_t idx) const {
    return {reconstruction.GetImage(image_id).cam_from_world, bearings.at(image_id)[idx], Origin(image_id, idx)};
  }

  // Continues tracks and triangulates new points for the 2D points of a newly posed image. A
  // new point takes the observations that agree on it (a wrong match among them is left out),
  // within the wide creation threshold; the bundle adjustment and the filter that follow trim.
  // Past the initial pair, a feature matched in this image and one other only makes a point
  // only where the two share fewer than options.two_view_tracks_below_shared points otherwise.
  void Triangulate(image_t image_id, bool initial_pair = false) {
    const int two_view_below = initial_pair ? std::numeric_limits<int>::max() : options_.two_view_tracks_below_shared;
    std::vector<std::pair<std::vector<TrackElement>, std::vector<BearingObservation>>> two_view;
    const double create_rad = options_.create_max_angle_error_deg * kDegToRad;
    const std::size_t num_points = reconstruction.GetImage(image_id).points2D.size();
    for (point2D_t idx = 0; idx < num_points; ++idx) {
      if (reconstruction.GetImage(image_id).points2D[idx].HasPoint3D() || !bearings[image_id][idx].allFinite()) continue;
      std::vector<TrackElement> track{{image_id, idx}};
      std::vector<BearingObservation> observations{Observation(image_id, idx)};
      bool continued = false;
      for (const auto& [other, other_idx] : correspondences.Matches(image_id, idx)) {
        const Image& other_image = reconstruction.GetImage(other);
        if (!other_image.registered || !bearings[other][other_idx].allFinite()) continue;
        const Point2D& other_point = other_image.points2D[other_idx];
        if (other_point.HasPoint3D()) {
          // Continue that track if this observation agrees with it; a second track it agrees
          // with is the same point seen twice: merge them.
          const point3D_t own = reconstruction.GetImage(image_id).points2D[idx].point3D_id;
          if (continued) {
            if (TryMergePoints(own, other_point.point3D_id, options_.max_reprojection_error_px, &reconstruction)) {
              ++merged_tracks;
            }
            continue;
          }
          const Point3D& point = reconstruction.GetPoint3D(other_point.point3D_id);
          const bool seen = std::any_of(point.track.begin(), point.track.end(),
                                        [&](const TrackElement& e) { return e.image_id == image_id; });
          if (!seen && IsInFront(observations[0], point.xyz) && AngularError(observations[0], point.xyz) < create_rad) {
            reconstruction.AddObservation(other_point.point3D_id, {image_id, idx});
            continued = true;
          }
          continue;
        }
        if (continued) continue;
        if (std::any_of(track.begin(), track.end(), [&](const TrackElement& e) { return e.image_id == other; })) continue;
        track.push_back({other, other_idx});
        observations.push_back(Observation(other, other_idx));
      }
      if (continued || track.size() < 2) continue;
      if (track.size() == 2 && correspondences.IsTwoViewObservation(image_id, idx)) {
        two_view.push_back({std::move(track), std::move(observations)});
        continue;
      }
      CreatePoint(track, observations);
    }
    if (two_view.empty()) return;
    const std::map<image_t, int> shared = SharedPointsWith(reconstruction, image_id);
    for (const auto& [track, observations] : two_view) {
      const auto other = shared.find(track[1].image_id);
      if (other == shared.end() || other->second < two_view_below) CreatePoint(track, observations);
    }
  }

  // A point from the observations that agree on it (a wrong match among them is left out).
  void CreatePoint(const std::vector<TrackElement>& track, const std::vector<BearingObservation>& observations) {
    const auto point = TriangulateRobustly(observations, options_.create_max_angle_error_deg * kDegToRad,
                                           options_.min_triangulation_angle_deg * kDegToRad);
    if (!point) return;
    std::vector<TrackElement> agreeing;
    for (const int k : point->inliers) agreeing.push_back(track[k]);
    reconstruction.AddPoint3D(point->xyz, agreeing);
  }


  // Pairs of registered images that share fewer of their verified matches as 3D points than
  // `min_ratio` get the matches of both images triangulated again (the poses have improved
  // since), at most `max_trials` times each.
  void Retriangulate(double min_ratio, int max_trials) {
    std::set<image_t> images;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const VerifiedPair& pair = pairs[k];
      if (!reconstruction.GetImage(pair.image_id1).registered || !reconstruction.GetImage(pair.image_id2).registered ||
          retriangulation_trials[k] >= max_trials) {
        continue;
      }
      const auto& points1 = reconstruction.GetImage(pair.image_id1).points2D;
      const auto& points2 = reconstruction.GetImage(pair.image_id2).points2D;
      std::size_t shared = 0;
      for (const FeatureMatch& match : pair.geometry.inlier_matches) {
        const Point2D& p1 = points1[match.point2D_idx1];
        shared += p1.HasPoint3D() && p1.point3D_id == points2[match.point2D_idx2].point3D_id;
      }
      if (shared >= min_ratio * pair.geometry.inlier_matches.size()) continue;
      ++retriangulation_trials[k];
      images.insert(pair.image_id1);
      images.insert(pair.image_id2);
    }
    for (const image_t image_id : images) Triangulate(image_id);
  }

  // The tracks of the points seen by `images` (empty: all) completed and merged at the current poses.
  void CompleteAndMerge(const std::set<image_t>& images) {
    const TrackCompletionReport done = CompleteAndMergeTracks(correspondences, options_.track_completion,
                                                              PointsSeenBy(reconstruction, images), &reconstruction);
    completed_observations += done.completed;
    merged_tracks += done.merged;
  }

  std::size_t Filter(const std::set<image_t>& images) {
    return FilterObservations(options_.max_reprojection_error_px, options_.min_triangulation_angle_deg, images,
                              &reconstruction);
  }

  Reconstruction reconstruction;
  std::unordered_map<image_t, std::vector<Eigen::Vector3d>> bearings;
  std::unordered_map<image_t, std::vector<Eigen::Vector3d>> origins;  // behind a port only
  CorrespondenceGraph correspondences;
  std::vector<VerifiedPair> pairs;
  std::vector<int> retriangulation_trials;  // by index into pairs
  std::size_t merged_tracks = 0, completed_observations = 0;

 private:
  const IncrementalMapperOptions& options_;
};

// `in_world`: the first camera goes to its prior pose (priors with attitude); else to the
// origin, the model up to a similarity until it enters the world frame.
bool Initialize(MapperState* state, const std::map<image_t, PosePrior>& priors, bool in_world, int min_inliers,
                double min_angle_deg, const IncrementalMapperOptions& options) {
  Reconstruction& reconstruction = state->reconstruction;
  for (const VerifiedPair& pair : state->pairs) {
    if (static_cast<int>(pair.geometry.inlier_matches.size()) < min_inliers) break;
    const auto prior1 = priors.find(pair.image_id1), prior2 = priors.find(pair.image_id2);
    const bool with_priors = !priors.empty();
    if (with_priors && (prior1 == priors.end() || prior2 == priors.end())) continue;
    // First camera at its prior; the second from the two-view pose, scaled by the prior baseline.
    const Rigid3d cam1_from_world = with_priors && in_world ? prior1->second.cam_from_world : Rigid3d();
    const double baseline =
        with_priors ? (prior2->second.CentreInWorld() - prior1->second.CentreInWorld()).norm() : 1.0;
    if (!(baseline > 1e-6)) continue;
    Rigid3d cam2_from_cam1 = pair.geometry.cam2_from_cam1;
    cam2_from_cam1.translation = cam2_from_cam1.translation.normalized() * baseline;
    Rigid3d cam2_from_world = cam2_from_cam1 * cam1_from_world;
    // Enough parallax? And the height of the first camera above the points in its altimeter's footprint.
    // A plain double beside its flag: GCC 12 takes an optional's value here for uninitialized.
    const bool has_altitude1 = with_priors && prior1->second.altitude_m.has_value();
    const double altitude1 = has_altitude1 ? *prior1->second.altitude_m : 0.0;
    const Eigen::Vector3d centre1 = cam1_from_world.InverseTranslation();
    std::vector<double> angles, heights;
    for (const FeatureMatch& match : pair.geometry.inlier_matches) {
      const Eigen::Vector3d& f1 = state->bearings[pair.image_id1][match.point2D_idx1];
      const Eigen::Vector3d& f2 = state->bearings[pair.image_id2][match.point2D_idx2];
      const auto xyz = TriangulatePoint({{cam1_from_world, f1, state->Origin(pair.image_id1, match.point2D_idx1)},
                                         {cam2_from_world, f2, state->Origin(pair.image_id2, match.point2D_idx2)}});
      if (!xyz) continue;
      angles.push_back(MaxTriangulationAngle({centre1, cam2_from_world.InverseTranslation()}, *xyz));
      const Eigen::Vector3d ray = *xyz - centre1;
      if (has_altitude1 && InAltimeterFootprint(ray, altitude1, options.bundle_adjustment.altitude_cone_deg)) {
        heights.push_back(-ray.z());
      }
    }
    if (angles.size() < 2) continue;
    if (Median(angles) < min_angle_deg * kDegToRad) continue;
    // The altimeter knows the scale far better than two position fixes' difference does.
    constexpr std::size_t kMinHeights = 10;
    if (has_altitude1 && options.bundle_adjustment.use_altitude_priors && heights.size() >= kMinHeights) {
      const double height = Median(heights);
      if (height > 0) {
        cam2_from_cam1.translation *= altitude1 / height;
        cam2_from_world = cam2_from_cam1 * cam1_from_world;
      }
    }
    reconstruction.GetImage(pair.image_id1).cam_from_world = cam1_from_world;
    reconstruction.GetImage(pair.image_id2).cam_from_world = cam2_from_world;
    reconstruction.RegisterImage(pair.image_id1);
    reconstruction.RegisterImage(pair.image_id2);
    state->Triangulate(pair.image_id2, /*initial_pair=*/true);
    spdlog::info("map: initial pair {} - {} ({} inliers, {} points)", reconstruction.GetImage(pair.image_id1).name,
                 reconstruction.GetImage(pair.image_id2).name, pair.geometry.inlier_matches.size(),
                 reconstruction.Points3D().size());
    return true;
  }
  return false;
}

// How many and how spread over the frame an image's 2D points with a 3D point are: the cells
// they occupy in grids of 2x2, 4x4 and 8x8 cells, a finer grid's cells weighing more (COLMAP's
// visibility pyramid). Well-spread points give a well-conditioned absolute pose.
double VisibilityScore(const Camera& camera, const Image& image,
                       const std::vector<std::pair<point2D_t, point3D_t>>& matches) {
  double score = 0;
  for (int level = 1; level <= 3; ++level) {
    const int cells = 1 << level;
    std::set<int> occupied;
    for (const auto& [idx, point3D_id] : matches) {
      const Eigen::Vector2d& xy = image.points2D[idx].xy;
      const int cx = std::clamp(static_cast<int>(xy.x() * cells / camera.width), 0, cells - 1);
      const int cy = std::clamp(static_cast<int>(xy.y() * cells / camera.height), 0, cells - 1);
      occupied.insert(cy * cells + cx);
    }
    score += static_cast<double>(occupied.size()) * cells;
  }
  // Between images that cover the same cells, more points win.
  return score + 1e-6 * static_cast<double>(matches.size());
}

// The images sharing the most 3D points with `image_id`.
std::set<image_t> CovisibleImages(const Reconstruction& reconstruction, image_t image_id, int count) {
  std::vector<std::pair<int, image_t>> ranked;
  for (const auto& [other, n] : SharedPointsWith(reconstruction, image_id)) ranked.push_back({-n, other});
  std::sort(ranked.begin(), ranked.end());
  std::set<image_t> images{image_id};
  for (std::size_t k = 0; k < ranked.size() && static_cast<int>(k) < count; ++k) images.insert(ranked[k].second);
  return images;
}

// An unregistered image posed from its strongest verified pair with a registered image (the
// anchor), where it sees too few of the model's points for P3P: the two share a part of the
// scene no third image saw. Its pose relative to the anchor is the one the homography of the
// pair's matches gives with the plane of the 3D points in the anchor's view (a flat seafloor),
// within P3P's wide threshold (the relief is off the plane). `accept` may refuse a pose (one
// its prior disagrees with). Each pair is tried once (`tried`, by index into state.pairs).
std::optional<std::pair<image_t, Rigid3d>> PoseAcrossScenePlane(
    const MapperState& state, int min_inliers, const PlanePoseOptions& options, double max_error_px, int neighbours,
    const std::function<bool(image_t, const Rigid3d&)>& accept, std::vector<char>* tried) {
  const Reconstruction& reconstruction = state.reconstruction;
  for (std::size_t k = 0; k < state.pairs.size(); ++k) {  // the strongest first
    const VerifiedPair& pair = state.pairs[k];
    if (static_cast<int>(pair.geometry.inlier_matches.size()) < min_inliers) break;
    if ((*tried)[k]) continue;
    const bool first_is_anchor = reconstruction.GetImage(pair.image_id1).registered;
    if (first_is_anchor == reconstruction.GetImage(pair.image_id2).registered) continue;
    (*tried)[k] = true;  // once: a long survey must not try every failed pair after each image
    const image_t anchor_id = first_is_anchor ? pair.image_id1 : pair.image_id2;
    const image_t image_id = first_is_anchor ? pair.image_id2 : pair.image_id1;
    const Image& anchor = reconstruction.GetImage(anchor_id);
    // The scene the anchor sees, in its frame: the points of it and its neighbours in its field
    // of view (more than its own where it is new and shares few).
    const Camera& camera = reconstruction.GetCamera(anchor.camera_id);
    std::set<point3D_t> nearby;
    for (const image_t neighbour : CovisibleImages(reconstruction, anchor_id, neighbours)) {
      for (const Point2D& point : reconstruction.GetImage(neighbour).points2D) {
        if (point.HasPoint3D()) nearby.insert(point.point3D_id);
      }
    }
    std::vector<Eigen::Vector3d> scene_in_anchor;
    for (const point3D_t point3D_id : nearby) {
      const Eigen::Vector3d in_anchor = anchor.cam_from_world * reconstruction.GetPoint3D(point3D_id).xyz;
      const auto pixel = camera.ImgFromPoint(in_anchor);
      if (pixel && camera.IsInImage(*pixel)) scene_in_anchor.push_back(in_anchor);
    }
    std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> matches;
    for (const FeatureMatch& match : pair.geometry.inlier_matches) {
      const point2D_t anchor_idx = first_is_anchor ? match.point2D_idx1 : match.point2D_idx2;
      const point2D_t image_idx = first_is_anchor ? match.point2D_idx2 : match.point2D_idx1;
      const Eigen::Vector3d& anchor_bearing = state.bearings.at(anchor_id)[anchor_idx];
      const Eigen::Vector3d& image_bearing = state.bearings.at(image_id)[image_idx];
      if (anchor_bearing.allFinite() && image_bearing.allFinite()) matches.push_back({anchor_bearing, image_bearing});
    }
    PlanePoseOptions plane = options;
    plane.max_error_rad = state.AngularThreshold(anchor_id, max_error_px);
    const auto plane_pose = PoseFromScenePlane(scene_in_anchor, matches, plane);
    if (!plane_pose) continue;
    const Rigid3d cam_from_world = plane_pose->cam2_from_cam1 * anchor.cam_from_world;
    if (!accept(image_id, cam_from_world)) continue;
    spdlog::debug("map: {} posed across the scene plane from {} ({} matches, normals {:.1f} degrees apart)",
                  reconstruction.GetImage(image_id).name, anchor.name, plane_pose->matches,
                  plane_pose->normal_angle_deg);
    return std::make_pair(image_id, cam_from_world);
  }
  return std::nullopt;
}

}  // namespace

Reconstruction RunIncrementalMapper(const Database& database, const std::map<image_t, PosePrior>& all_priors,
                                    const std::vector<image_t>& images, const IncrementalMapperOptions& options,
                                    IncrementalMapperReport* report, RigExtrinsic* rig) {
  IncrementalMapperReport local_report;
  if (!report) report = &local_report;
  const auto timed = [&](const char* phase, auto&& f) { return Timed(report->seconds, phase, f); };

  MapperState state = timed("load", [&] { return MapperState(database, images, options); });
  Reconstruction& reconstruction = state.reconstruction;
  std::map<image_t, PosePrior> priors;
  for (const auto& [id, prior] : all_priors) {
    if (reconstruction.HasImage(id)) priors.emplace(id, prior);
  }
  report->num_images = reconstruction.Images().size();
  // Priors without attitude cannot start a model in the world frame: it is built up to a
  // similarity and moved there once its images span enough of their priors, which then hold it.
  bool in_world = !PositionFixesOnly(priors);
  const std::map<image_t, PosePrior> no_priors;
  const auto ba_priors = [&]() -> const std::map<image_t, PosePrior>& { return in_world ? priors : no_priors; };
  const auto enter_world = [&](const PriorAlignmentOptions& alignment) {
    if (in_world) return false;
    const auto world_from_model = WorldFromModelByPriorCentres(reconstruction, priors, alignment);
    if (!world_from_model) return false;
    TransformReconstruction(*world_from_model, &reconstruction);
    spdlog::debug("map: {} images moved into the world frame by their prior centres (scale {:.3f})",
                  reconstruction.NumRegisteredImages(), world_from_model->scale);
    return in_world = true;
  };
  // An image with a prior in the model's frame registers on fewer inliers where the prior
  // agrees with the pose they give.
  const auto min_inliers_for = [&](image_t image_id) {
    const bool vouched = in_world && priors.count(image_id) && options.min_inliers_with_prior > 0;
    return vouched ? std::min(options.min_inliers_with_prior, options.absolute_pose.min_inliers)
                   : options.absolute_pose.min_inliers;
  };
  BundleAdjustmentOptions ba = options.bundle_adjustment;
  ba.threads = options.threads;
  // The adjustments along the way need not converge as tightly as the final one.
  BundleAdjustmentOptions growth_ba = ba;
  growth_ba.function_tolerance = options.local_ba_function_tolerance;
  BundleAdjustmentOptions local_ba = ba;
  local_ba.max_iterations = options.local_ba_max_iterations;
  local_ba.function_tolerance = options.local_ba_function_tolerance;

  const bool refines_intrinsics = ba.refine_focal_length || ba.refine_principal_point || ba.refine_extra_params;
  const auto global_ba = [&](const BundleAdjustmentOptions& adjustment) {
    timed("global_ba", [&] { return RunBundleAdjustment(adjustment, ba_priors(), &reconstruction, {}, nullptr, rig); });
    if (refines_intrinsics) timed("bearings", [&] { state.RefreshBearings(); });
  };

  const bool initialized = timed("initialize", [&] {
    int min_inliers = options.min_initial_inliers;
    double min_angle_deg = options.min_initial_angle_deg;
    for (int relaxation = 0;; ++relaxation) {
      if (Initialize(&state, priors, in_world, min_inliers, min_angle_deg, options)) return true;
      if (relaxation == options.initial_relaxations) return false;
      min_inliers = std::max(options.absolute_pose.min_inliers, min_inliers / 2);
      min_angle_deg /= 2;
      spdlog::info("map: no initial pair yet; trying with {} inliers and {} degrees of parallax", min_inliers,
                   min_angle_deg);
    }
  });
  if (!initialized) {
    spdlog::warn("map: no initial pair with {} inliers and {} degrees of parallax, even relaxed {} times",
                 options.min_initial_inliers, options.min_initial_angle_deg, options.initial_relaxations);
  } else {
    global_ba(growth_ba);
    timed("filter", [&] { return state.Filter({}); });
    std::map<image_t, int> trials;
    std::vector<char> bridge_tried(state.pairs.size(), false);  // by index into state.pairs
    std::size_t last_global = reconstruction.NumRegisteredImages();
    Progress progress("map", reconstruction.Images().size(), "images");
    progress.Advance(2);
    // A pose not from P3P (across the scene plane) must agree with the image's prior where it has one.
    const auto agrees_with_prior = [&](image_t image_id, const Rigid3d& cam_from_world) {
      return !in_world || !priors.count(image_id) ||
             AgreesWithPrior(cam_from_world, priors.at(image_id), options.prior_agreement_stds);
    };
    // A newly registered image: its points, the adjustments, and new chances for the others.
    const auto grow = [&](image_t image_id) {
      timed("triangulate", [&] { state.Triangulate(image_id); });
      if (enter_world(options.prior_alignment)) global_ba(growth_ba);
      const std::set<image_t> local = CovisibleImages(reconstruction, image_id, options.local_ba_images);
      timed("local_ba", [&] { return RunBundleAdjustment(local_ba, ba_priors(), &reconstruction, {}, &local, rig); });
      timed("filter", [&] { return state.Filter(local); });
      timed("complete_tracks", [&] { state.CompleteAndMerge(local); });
      if (reconstruction.NumRegisteredImages() >= (1.0 + options.global_ba_growth) * last_global) {
        global_ba(growth_ba);
        timed("filter", [&] { return state.Filter({}); });
        timed("triangulate", [&] {
          state.Retriangulate(options.retriangulation_min_ratio, options.max_retriangulation_trials);
        });
        timed("complete_tracks", [&] { state.CompleteAndMerge({}); });
        last_global = reconstruction.NumRegisteredImages();
      }
      for (auto& [id, count] : trials) count = 0;  // a grown model: failed images get new chances
      progress.Advance();
    };
    for (;;) {
      // The unregistered image that sees the most 3D points, spread the widest over its frame,
      // with its 2D-3D correspondences.
      image_t best = 0;
      double best_score = 0;
      std::vector<std::pair<point2D_t, point3D_t>> best_matches;
      timed("next_image", [&] {
      for (const auto& [image_id, image] : reconstruction.Images()) {
        if (image.registered || trials[image_id] >= options.max_registration_trials) continue;
        std::vector<std::pair<point2D_t, point3D_t>> matches;
        for (point2D_t idx = 0; idx < image.points2D.size(); ++idx) {
          if (!state.bearings[image_id][idx].allFinite()) continue;
          for (const auto& [other, other_idx] : state.correspondences.Matches(image_id, idx)) {
            const Image& other_image = reconstruction.GetImage(other);
            if (other_image.registered && other_image.points2D[other_idx].HasPoint3D()) {
              matches.push_back({idx, other_image.points2D[other_idx].point3D_id});
              break;
            }
          }
        }
        if (static_cast<int>(matches.size()) < min_inliers_for(image_id)) continue;
        const double score = VisibilityScore(reconstruction.GetCamera(image.camera_id), image, matches);
        if (score > best_score) {
          best = image_id;
          best_score = score;
          best_matches = std::move(matches);
        }
      }
      });
      if (best == 0) {
        // Nothing registers by P3P: the model would stop here. Reach across a pair instead.
        if (options.plane_bridge_min_inliers <= 0) break;
        const auto bridged = timed("bridge", [&] {
          return PoseAcrossScenePlane(state, options.plane_bridge_min_inliers, options.plane_bridge,
                                      options.registration_max_error_px, options.local_ba_images, agrees_with_prior,
                                      &bridge_tried);
        });
        if (!bridged) break;
        reconstruction.GetImage(bridged->first).cam_from_world = bridged->second;
        reconstruction.RegisterImage(bridged->first);
        grow(bridged->first);
        continue;
      }
      std::vector<Ray3d> rays;
      std::vector<Eigen::Vector3d> points;
      for (const auto& [idx, point3D_id] : best_matches) {
        rays.push_back({state.Origin(best, idx), state.bearings[best][idx]});
        points.push_back(reconstruction.GetPoint3D(point3D_id).xyz);
      }
      AbsolutePoseOptions pose_options = options.absolute_pose;
      pose_options.min_inliers = min_inliers_for(best);
      pose_options.max_error_rad = state.AngularThreshold(best, options.registration_max_error_px);
      auto pose = timed("register", [&] { return EstimateAbsolutePoseFromRays(rays, points, pose_options); });
      if (pose && static_cast<int>(pose->inliers.size()) < options.absolute_pose.min_inliers &&
          !AgreesWithPrior(pose->cam_from_world, priors.at(best), options.prior_agreement_stds)) {
        pose.reset();  // too few inliers to stand alone, and the prior does not vouch for it
      }
      if (!pose) {
        spdlog::debug("map: {} not registered ({} 2D-3D correspondences)", reconstruction.GetImage(best).name,
                      best_matches.size());
        ++trials[best];
        continue;
      }
      spdlog::debug("map: {} registered: {} of {} correspondences", reconstruction.GetImage(best).name,
                    pose->inliers.size(), best_matches.size());
      reconstruction.GetImage(best).cam_from_world = pose->cam_from_world;
      reconstruction.RegisterImage(best);
      for (const int k : pose->inliers) {
        const auto [idx, point3D_id] = best_matches[k];
        if (!reconstruction.HasPoint3D(point3D_id) || reconstruction.GetImage(best).points2D[idx].HasPoint3D()) continue;
        const auto& track = reconstruction.GetPoint3D(point3D_id).track;
        if (std::none_of(track.begin(), track.end(), [&](const TrackElement& e) { return e.image_id == best; })) {
          reconstruction.AddObservation(point3D_id, {best, idx});
        }
      }
      grow(best);
    }
    progress.Finish();
    // A model that never spanned enough of its priors still goes where they say, as well as they can.
    PriorAlignmentOptions any_extent = options.prior_alignment;
    any_extent.min_extent_stds = 0;
    enter_world(any_extent);
    timed("complete_tracks", [&] { state.CompleteAndMerge({}); });
    const BundleAdjustmentReport final_ba =
        timed("final_ba", [&] { return RunBundleAdjustment(ba, ba_priors(), &reconstruction, {}, nullptr, rig); });
    timed("filter", [&] { return state.Filter({}); });
    spdlog::info("map: final bundle adjustment: {}", final_ba.message);
  }

  reconstruction.UpdatePointErrors();
  report->registered = reconstruction.NumRegisteredImages();
  report->points = reconstruction.Points3D().size();
  report->merged_tracks = state.merged_tracks;
  report->completed_observations = state.completed_observations;
  report->mean_track_length = reconstruction.MeanTrackLength();
  report->mean_reprojection_error_px = reconstruction.MeanReprojectionError();
  for (const auto& [id, image] : reconstruction.Images()) {
    if (!image.registered) report->unregistered.push_back(image.name);
  }
  return reconstruction;
}

}  // namespace uwsfm
