#include "features/match_stage.h"

#include <cblas.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>

#include "core/error.h"
#include "core/logging.h"
#include "core/median.h"
#include "core/progress.h"
#include "core/thread_pool.h"
#include "features/feature_cache.h"
#include "io/csv_table.h"
#include "io/navigation.h"

namespace uwsfm {
namespace {

// Median altitude from nav.csv's `altitude` column, where it has one.
std::optional<double> MedianAltitude(const Workspace& workspace) {
  if (!std::filesystem::exists(workspace.Navigation())) return std::nullopt;
  const Navigation navigation = ReadNavigation(workspace.Navigation().string());
  std::vector<double> altitudes;
  for (const NavRecord& record : navigation.records) {
    if (record.altitude_m) altitudes.push_back(*record.altitude_m);
  }
  if (altitudes.empty()) return std::nullopt;
  return Median(altitudes);
}

// Half the field of view across the image diagonal, the widest a camera sees (in water, behind
// a port).
double HalfDiagonalFov(const Camera& camera) {
  const auto angle = [&](double x, double y) {
    const auto ray = camera.RayFromImg(Eigen::Vector2d(x, y));
    return ray ? std::atan2(ray->direction.head<2>().norm(), ray->direction.z()) : M_PI / 2;
  };
  return std::max(angle(0, 0), angle(camera.width, camera.height));
}

struct PairResult {
  image_t image_id1 = 0, image_id2 = 0;
  FeatureMatches matches;
  TwoViewGeometry geometry;
};

}  // namespace

MatchSummary RunMatch(const MatchOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const Workspace& workspace = options.workspace;
  if (!std::filesystem::exists(workspace.Database())) {
    throw InputError(workspace.Database().string() + ": no database (run `uwsfm extract` first)");
  }
  Database database(workspace.Database().string());
  const std::vector<DatabaseImage> images = database.ReadAllImages();
  std::map<camera_t, Camera> cameras;
  for (const Camera& camera : database.ReadAllCameras()) cameras[camera.camera_id] = camera;
  std::vector<DatabaseImage> with_features;
  for (const DatabaseImage& image : images) {
    if (database.ExistsDescriptors(image.image_id)) with_features.push_back(image);
  }
  if (with_features.size() < 2) {
    throw InputError(workspace.Database().string() + ": fewer than two images have features (run `uwsfm extract`)");
  }
  if (with_features.size() < images.size()) {
    spdlog::warn("{} of {} images have no features and are not matched", images.size() - with_features.size(),
                 images.size());
  }
  double widest = 0;
  for (const auto& [id, camera] : cameras) widest = std::max(widest, HalfDiagonalFov(camera));
  const std::vector<std::pair<image_t, image_t>> pairs = SelectPairs(
      options.pairing, with_features, database.ReadAllPosePriors(), MedianAltitude(workspace), widest);

  // Matching again from scratch (other options): the pairs of the earlier run go, those it does
  // not select again included, so the view graph is that of these options.
  if (options.overwrite) database.DeleteAllMatches();

  MatchSummary summary;
  summary.pairs = pairs.size();
  std::vector<std::pair<image_t, image_t>> todo;
  for (const auto& pair : pairs) {
    if (!options.overwrite && database.ExistsTwoViewGeometry(pair.first, pair.second)) {
      ++summary.already_done;
    } else {
      todo.push_back(pair);
    }
  }
  std::map<image_t, camera_t> camera_of;
  for (const DatabaseImage& image : images) camera_of[image.image_id] = image.camera_id;

  // Pairs run in parallel; each matrix product on one thread.
  openblas_set_num_threads(1);
  FeatureCache cache(&database, std::max<std::size_t>(options.cache_images, 2 * EffectiveNumThreads(options.threads)));
  Progress progress("match", todo.size(), "pairs");
  const std::size_t chunk = 64 * static_cast<std::size_t>(EffectiveNumThreads(options.threads));
  for (std::size_t begin = 0; begin < todo.size(); begin += chunk) {
    const std::size_t end = std::min(todo.size(), begin + chunk);
    std::vector<PairResult> results(end - begin);
    ParallelFor(end - begin, options.threads, [&](std::size_t k) {
      const auto [id1, id2] = todo[begin + k];
      const auto features1 = cache.Get(id1), features2 = cache.Get(id2);
      PairResult& result = results[k];
      result.image_id1 = id1;
      result.image_id2 = id2;
      result.matches = MatchDescriptors(features1->descriptors, features2->descriptors, options.descriptors);
      result.geometry = EstimateTwoViewGeometry(cameras.at(camera_of.at(id1)), features1->keypoints,
                                                cameras.at(camera_of.at(id2)), features2->keypoints, result.matches,
                                                options.verification);
      progress.Advance();
    });
    Database::Transaction transaction(&database);
    for (const PairResult& result : results) {
      database.WriteMatches(result.image_id1, result.image_id2, result.matches);
      database.WriteTwoViewGeometry(result.image_id1, result.image_id2, result.geometry);
    }
    transaction.Commit();
    summary.matched += results.size();
  }
  progress.Finish();

  // The summary covers every selected pair, this run's and earlier ones'.
  const ViewGraph graph = database.ReadViewGraph();
  std::set<image_t> connected;
  double inlier_sum = 0;
  for (const auto& [id1, id2] : pairs) {
    const ImagePair* pair = graph.FindPair(id1, id2);
    if (!pair || pair->num_inliers < options.verification.min_inliers) continue;
    ++summary.verified;
    inlier_sum += pair->num_inliers;
    connected.insert(id1);
    connected.insert(id2);
  }
  for (const DatabaseImage& image : images) {
    if (!connected.count(image.image_id)) summary.images_without_verified_pair.push_back(image.name);
  }
  summary.mean_inliers = summary.verified ? inlier_sum / summary.verified : 0;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace uwsfm
