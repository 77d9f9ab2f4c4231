#include "mapper/global_mapper.h"

#include <algorithm>
#include <numeric>
#include <set>

#include <fmt/format.h>

#include "core/logging.h"
#include "core/median.h"
#include "core/phase_timer.h"
#include "core/progress.h"
#include "io/database.h"
#include "mapper/global_adjustment.h"
#include "mapper/late_registration.h"
#include "mapper/observation_filter.h"
#include "mapper/track_selection.h"
#include "mapper/unposed_images.h"
#include "mapper/weak_areas.h"

namespace uwsfm {
namespace {

// What the solve works on: the images with their keypoints (unposed), the verified pairs'
// relative rotations, their matches as tracks and as a correspondence graph.
struct GlobalProblem {
  Reconstruction model;
  std::vector<RelativeRotation> rotations;
  std::vector<std::vector<TrackElement>> tracks;
  CorrespondenceGraph correspondences;
  std::set<image_t> connected;  // images in a verified pair
};

GlobalProblem LoadProblem(const Database& database, const std::vector<image_t>& subset, int min_pair_inliers) {
  GlobalProblem problem;
  problem.model = UnposedImages(database, subset);
  TrackBuilder tracks;
  std::set<image_t> images;
  for (const auto& [image_id, image] : problem.model.Images()) images.insert(image_id);
  const std::vector<ImagePair> pairs = database.ReadImagePairsWithin(images, min_pair_inliers);
  Progress progress("map: global", pairs.size(), "pairs");
  for (const ImagePair& pair : pairs) {
    progress.Advance();
    const auto geometry = database.ReadTwoViewGeometry(pair.image_id1, pair.image_id2);
    if (!geometry || geometry->inlier_matches.empty()) continue;
    problem.rotations.push_back({pair.image_id1, pair.image_id2, geometry->cam2_from_cam1.rotation});
    problem.correspondences.AddPair(pair.image_id1, pair.image_id2, geometry->inlier_matches);
    for (const FeatureMatch& match : geometry->inlier_matches) {
      tracks.Link({pair.image_id1, match.point2D_idx1}, {pair.image_id2, match.point2D_idx2});
    }
    problem.connected.insert(pair.image_id1);
    problem.connected.insert(pair.image_id2);
  }
  progress.Finish();
  problem.correspondences.Finalize();
  problem.tracks = tracks.Tracks();
  return problem;
}

// The longest tracks, taken until each image has `per_image` of them (a track is taken while any
// of its images has fewer): what global positioning needs, at a fraction of the cost of all.
std::vector<std::size_t> PositioningTracks(const std::vector<std::vector<TrackElement>>& tracks, int per_image) {
  std::vector<std::size_t> order(tracks.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return tracks[a].size() > tracks[b].size(); });
  std::map<image_t, int> taken;
  std::vector<std::size_t> chosen;
  for (const std::size_t k : order) {
    const bool wanted = std::any_of(tracks[k].begin(), tracks[k].end(),
                                    [&](const TrackElement& e) { return taken[e.image_id] < per_image; });
    if (!wanted) continue;
    for (const TrackElement& element : tracks[k]) ++taken[element.image_id];
    chosen.push_back(k);
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

BearingTrack Bearings(const Reconstruction& model, const std::vector<TrackElement>& track) {
  BearingTrack bearings;
  for (const TrackElement& element : track) {
    const Image& image = model.GetImage(element.image_id);
    // Behind a port, the ray's direction in water: positioning's central approximation (the
    // bundle adjustment after it projects through the port).
    const auto ray = model.GetCamera(image.camera_id).RayFromImg(image.points2D[element.point2D_idx].xy);
    if (ray && ray->direction.allFinite()) bearings.push_back({element.image_id, ray->direction.normalized()});
  }
  return bearings;
}

// The tracks none of whose observations is in a point of the model.
std::vector<std::vector<TrackElement>> TracksWithoutPoint(const Reconstruction& model,
                                                          const std::vector<std::vector<TrackElement>>& tracks) {
  std::vector<std::vector<TrackElement>> left;
  for (const std::vector<TrackElement>& track : tracks) {
    const bool in_point = std::any_of(track.begin(), track.end(), [&](const TrackElement& e) {
      return model.GetImage(e.image_id).points2D[e.point2D_idx].HasPoint3D();
    });
    if (!in_point) left.push_back(track);
  }
  return left;
}

// Deletes the points of a feature seen in two images only where those two share at least
// `below_shared` points otherwise (IncrementalMapperOptions::two_view_tracks_below_shared).
std::size_t DeleteRedundantTwoViewPoints(const CorrespondenceGraph& graph, int below_shared, Reconstruction* model) {
  const std::map<std::pair<image_t, image_t>, int> shared = SharedPointsPerPair(*model);
  std::vector<point3D_t> redundant;
  for (const auto& [point3D_id, point] : model->Points3D()) {
    if (point.track.size() != 2 || !graph.IsTwoViewObservation(point.track[0].image_id, point.track[0].point2D_idx)) continue;
    const auto [a, b] = std::minmax(point.track[0].image_id, point.track[1].image_id);
    if (shared.at({a, b}) - 1 >= below_shared) redundant.push_back(point3D_id);
  }
  std::sort(redundant.begin(), redundant.end());
  for (const point3D_t point3D_id : redundant) model->DeletePoint3D(point3D_id);
  return redundant.size();
}

}  // namespace

void CheckGlobalResult(const Reconstruction& model, const std::map<image_t, PosePrior>& priors,
                       const GlobalResultCheck& check, GlobalMapperReport* report) {
  std::vector<double> offsets;
  for (const image_t image_id : model.RegisteredImageIds()) {
    const auto prior = priors.find(image_id);
    if (prior != priors.end()) offsets.push_back(CentreOffsetStds(model.GetImage(image_id).cam_from_world, prior->second));
  }
  report->median_prior_offset_stds = offsets.empty() ? 0 : Median(offsets);
  const double registered = report->connected ? static_cast<double>(report->registered) / report->connected : 0;
  report->failure.clear();
  if (registered < check.min_registered_fraction) {
    report->failure = fmt::format("{} of {} connected images registered (fewer than {:.0f}%)", report->registered,
                                  report->connected, 100 * check.min_registered_fraction);
  } else if (!(report->mean_reprojection_error_px <= check.max_mean_reprojection_error_px)) {
    report->failure = fmt::format("mean reprojection error {:.2f} px (above {:.2f})", report->mean_reprojection_error_px,
                                  check.max_mean_reprojection_error_px);
  } else if (!(report->median_prior_offset_stds <= check.max_median_prior_offset_stds)) {
    report->failure = fmt::format("centres a median {:.1f} prior standard deviations off the navigation (above {:.1f})",
                                  report->median_prior_offset_stds, check.max_median_prior_offset_stds);
  }
  report->passed = report->failure.empty();
}

Reconstruction RunGlobalMapper(const Database& database, const std::map<image_t, PosePrior>& all_priors,
                               const std::vector<image_t>& images, const GlobalMapperOptions& options,
                               GlobalMapperReport* report, RigExtrinsic* rig) {
  *report = {};
  const auto timed = [&](const char* phase, auto&& f) { return Timed(report->seconds, phase, f); };
  GlobalProblem problem = timed("load", [&] { return LoadProblem(database, images, options.min_pair_inliers); });
  Reconstruction& model = problem.model;
  std::map<image_t, PosePrior> priors;
  for (const auto& [id, prior] : all_priors) {
    if (model.HasImage(id)) priors.emplace(id, prior);
  }
  report->num_images = model.Images().size();
  report->connected = problem.connected.size();
  report->pairs = problem.rotations.size();
  report->tracks = problem.tracks.size();
  const auto fail = [&](std::string why) {
    report->failure = std::move(why);
    for (const auto& [id, image] : model.Images()) report->unregistered.push_back(image.name);
    return std::move(model);
  };
  if (priors.size() < 2 || PositionFixesOnly(priors)) {
    return fail("needs attitude and position priors (the navigation's) for at least two images");
  }

  // 1-2. Rotations.
  RotationAveragingOptions rotation_options = options.rotation_averaging;
  rotation_options.threads = options.threads;
  const std::map<image_t, Eigen::Quaterniond> rotations = timed("rotation_averaging", [&] {
    return AverageRotations(problem.rotations, priors, rotation_options, &report->rotations);
  });
  spdlog::info("map: global: rotations of {} images from {} pairs ({} against the attitude priors, {} outliers)",
               rotations.size(), report->pairs, report->rotations.rejected_by_priors.size(),
               report->rotations.outliers.size());

  // 3. Centres (and the positioning tracks' points) at those rotations, from the navigation's.
  std::map<image_t, Eigen::Vector3d> initial_centres;
  for (const auto& [image_id, prior] : priors) initial_centres[image_id] = prior.CentreInWorld();
  GlobalPositioningOptions positioning = options.positioning;
  positioning.threads = options.threads;
  GlobalPositions positions;
  try {
    positions = timed("global_positioning", [&] {
      const std::vector<std::size_t> chosen = PositioningTracks(problem.tracks, options.positioning_tracks_per_image);
      report->positioning_tracks = chosen.size();
      std::vector<BearingTrack> bearing_tracks;
      bearing_tracks.reserve(chosen.size());
      for (const std::size_t k : chosen) bearing_tracks.push_back(Bearings(model, problem.tracks[k]));
      return PositionGlobally(rotations, bearing_tracks, priors, initial_centres, positioning, &report->positioning);
    });
  } catch (const std::invalid_argument& error) {
    return fail(error.what());
  }
  for (const auto& [image_id, centre] : positions.centres) {
    Image& image = model.GetImage(image_id);
    const Eigen::Quaterniond& rotation = rotations.at(image_id);
    image.cam_from_world = Rigid3d(rotation, -(rotation * centre));
    model.RegisterImage(image_id);
  }
  spdlog::info("map: global: {} centres from {} tracks ({} observations): {}", report->positioning.cameras,
               report->positioning.points, report->positioning.observations, report->positioning.message);

  // 4. Tracks triangulated at those poses, adjusted with the priors, filtered, re-triangulated and
  // completed at the adjusted poses, adjusted again.
  MergeOptions triangulation = options.triangulation;
  triangulation.threads = options.threads;
  MergeOptions wide = triangulation;
  wide.max_reprojection_error_px = options.initial_max_error_px;
  timed("triangulate", [&] {
    TriangulateTracks(problem.tracks, wide, &model);
    DeleteRedundantTwoViewPoints(problem.correspondences, options.two_view_tracks_below_shared, &model);
  });
  BundleAdjustmentOptions ba = options.bundle_adjustment;
  ba.threads = options.threads;
  const auto filter = [&] {
    return FilterObservations(options.triangulation.max_reprojection_error_px,
                              options.triangulation.min_triangulation_angle_deg, {}, &model);
  };
  BundleAdjustmentOptions first_ba = ba;
  first_ba.function_tolerance = std::max(ba.function_tolerance, 1e-3);  // the final one refines it
  timed("ba", [&] {
    if (!options.first_ba_on_selected_tracks) {
      spdlog::info("map: global: first bundle adjustment: {}",
                   AdjustGlobally(first_ba, options.ba_tracks, priors, &model, rig).message);
      return;
    }
    model.UpdatePointErrors();  // what the selection ranks by
    const std::vector<point3D_t> selected = SelectTracks(model, options.ba_tracks);
    const std::size_t points = model.Points3D().size();
    spdlog::info("map: global: first bundle adjustment on {} of {} points: {}", selected.size(), points,
                 RunBundleAdjustment(first_ba, priors, &model, {}, nullptr, rig, &selected).message);
    // The other points were triangulated at the positioned poses: triangulating them again at
    // the adjusted ones (below) is cheaper than refining them there, and drops what no longer fits.
    for (const point3D_t point3D_id : UnselectedPoints(model, selected)) model.DeletePoint3D(point3D_id);
  });
  timed("filter", filter);
  timed("triangulate", [&] {
    TriangulateTracks(TracksWithoutPoint(model, problem.tracks), triangulation, &model);
    DeleteRedundantTwoViewPoints(problem.correspondences, options.two_view_tracks_below_shared, &model);
    report->completed_observations = CompleteAndMergeTracks(problem.correspondences, options.track_completion,
                                                            PointsSeenBy(model, {}), &model).completed;
    report->registered_again = RegisterImagesAgain(problem.correspondences, priors, options.late_registration, &model).size();
  });
  if (options.final_ba) {
    timed("final_ba", [&] {
      BundleAdjustmentOptions final_ba = ba;
      final_ba.function_tolerance = options.final_ba_function_tolerance;
      spdlog::info("map: global: final bundle adjustment: {}",
                   AdjustGlobally(final_ba, options.ba_tracks, priors, &model, rig).message);
    });
    timed("filter", filter);
  }
  for (const image_t image_id : model.RegisteredImageIds()) {
    if (static_cast<int>(model.GetImage(image_id).NumPoints3D()) < options.min_image_observations) {
      model.DeregisterImage(image_id);
    }
  }

  model.UpdatePointErrors();
  report->registered = model.NumRegisteredImages();
  report->points = model.Points3D().size();
  report->mean_track_length = model.MeanTrackLength();
  report->mean_reprojection_error_px = model.MeanReprojectionError();
  for (const auto& [id, image] : model.Images()) {
    if (!image.registered) report->unregistered.push_back(image.name);
  }
  CheckGlobalResult(model, priors, options.check, report);
  return std::move(model);
}

}  // namespace uwsfm
