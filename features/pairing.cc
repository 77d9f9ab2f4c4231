#include "features/pairing.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <unordered_map>

#include <flann/flann.hpp>

#include "core/error.h"
#include "core/logging.h"
#include "core/natural_order.h"

namespace uwsfm {
namespace {

using PairSet = std::set<std::pair<image_t, image_t>>;

void AddPair(image_t a, image_t b, PairSet* pairs) {
  if (a != b) pairs->insert(std::minmax(a, b));
}

// Each image with the next `window` in name order; with `involving`, only pairs that include
// one of those images.
void SequentialPairs(const std::vector<DatabaseImage>& images, int window, const std::set<image_t>& involving,
                     PairSet* pairs) {
  // Natural name order is acquisition order for numbered file names (img_9 before img_10).
  std::vector<const DatabaseImage*> sorted;
  for (const DatabaseImage& image : images) sorted.push_back(&image);
  std::sort(sorted.begin(), sorted.end(), [](const auto* a, const auto* b) { return NaturalLess(a->name, b->name); });
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    for (std::size_t k = i + 1; k < sorted.size() && k <= i + window; ++k) {
      const image_t a = sorted[i]->image_id, b = sorted[k]->image_id;
      if (involving.empty() || involving.count(a) || involving.count(b)) AddPair(a, b, pairs);
    }
  }
}

void SpatialPairs(const PairingOptions& options, const std::vector<DatabaseImage>& images,
                  const std::map<image_t, PosePrior>& priors, double radius, PairSet* pairs) {
  std::vector<image_t> ids;
  std::vector<double> centres;
  for (const DatabaseImage& image : images) {
    const auto it = priors.find(image.image_id);
    if (it == priors.end()) continue;
    const Eigen::Vector3d centre = it->second.CentreInWorld();
    ids.push_back(image.image_id);
    centres.insert(centres.end(), {centre.x(), centre.y(), centre.z()});
  }
  if (ids.size() < 2) return;
  // A single k-d tree: exact and deterministic (FLANN's randomized trees are neither here).
  const flann::Matrix<double> dataset(centres.data(), ids.size(), 3);
  flann::Index<flann::L2<double>> index(dataset, flann::KDTreeSingleIndexParams(10));
  index.buildIndex();
  const int k = std::min<int>(options.max_neighbours + 1, static_cast<int>(ids.size()));
  std::vector<int> indices(ids.size() * k);
  std::vector<double> distances(ids.size() * k);
  flann::Matrix<int> index_matrix(indices.data(), ids.size(), k);
  flann::Matrix<double> distance_matrix(distances.data(), ids.size(), k);
  flann::SearchParams search(flann::FLANN_CHECKS_UNLIMITED);
  search.cores = 1;
  index.knnSearch(dataset, index_matrix, distance_matrix, k, search);
  for (std::size_t i = 0; i < ids.size(); ++i) {
    for (int n = 0; n < k; ++n) {
      if (distance_matrix[i][n] <= radius * radius) AddPair(ids[i], ids[index_matrix[i][n]], pairs);
    }
  }
}

void FilePairs(const std::string& path, const std::vector<DatabaseImage>& images, PairSet* pairs) {
  std::unordered_map<std::string, image_t> id_of_name;
  for (const DatabaseImage& image : images) id_of_name[image.name] = image.image_id;
  std::ifstream file(path);
  if (!file) throw InputError(path, 0, 0, "cannot open pairs file");
  std::string line;
  for (int number = 1; std::getline(file, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    std::string a, b;
    if (!(fields >> a >> b)) throw InputError(path, number, 0, "expected two image names");
    for (const std::string& name : {a, b}) {
      if (!id_of_name.count(name)) throw InputError(path, number, 0, "unknown image '" + name + "'");
    }
    AddPair(id_of_name[a], id_of_name[b], pairs);
  }
}

}  // namespace


PairingOptions::Mode PairingModeFromName(const std::string& name) {
  if (name == "spatial") return PairingOptions::Mode::kSpatial;
  if (name == "sequential") return PairingOptions::Mode::kSequential;
  if (name == "exhaustive") return PairingOptions::Mode::kExhaustive;
  if (name == "file") return PairingOptions::Mode::kFile;
  throw InputError("unknown pairing mode '" + name + "' (spatial, sequential, exhaustive, file)");
}

std::vector<std::pair<image_t, image_t>> SelectPairs(const PairingOptions& options,
                                                     const std::vector<DatabaseImage>& images,
                                                     const std::map<image_t, PosePrior>& priors,
                                                     std::optional<double> median_altitude_m,
                                                     double half_diagonal_fov_rad) {
  PairSet pairs;
  switch (options.mode) {
    case PairingOptions::Mode::kExhaustive:
      for (std::size_t i = 0; i < images.size(); ++i) {
        for (std::size_t k = i + 1; k < images.size(); ++k) AddPair(images[i].image_id, images[k].image_id, &pairs);
      }
      break;
    case PairingOptions::Mode::kSequential:
      SequentialPairs(images, options.window, {}, &pairs);
      break;
    case PairingOptions::Mode::kFile:
      FilePairs(options.pairs_file, images, &pairs);
      break;
    case PairingOptions::Mode::kSpatial: {
      if (priors.empty()) {
        spdlog::warn("no image has a prior (run `uwsfm priors`); matching sequentially instead");
        SequentialPairs(images, options.window, {}, &pairs);
        break;
      }
      // GPS fixes without attitude or altitude above ground (EXIF of a phone, a drone, a surface
      // vehicle) give no footprint: the cameras may look anywhere, metres or a street ahead, so
      // the nearest max_neighbours are matched whatever their distance (COLMAP's spatial matcher).
      const bool gps_fixes_only = !median_altitude_m && PositionFixesOnly(priors);
      const double altitude = median_altitude_m.value_or(options.max_altitude_m);
      const double radius = options.radius_m > 0 ? options.radius_m
                            : gps_fixes_only    ? std::numeric_limits<double>::infinity()
                                                : 0.6 * 2.0 * altitude * std::tan(std::min(half_diagonal_fov_rad, 1.4));
      SpatialPairs(options, images, priors, radius, &pairs);
      // Images without a prior still get their neighbours in acquisition order.
      std::set<image_t> without_prior;
      for (const DatabaseImage& image : images) {
        if (!priors.count(image.image_id)) without_prior.insert(image.image_id);
      }
      if (!without_prior.empty()) {
        spdlog::warn("{} images have no prior: matched with their {} neighbours in name order", without_prior.size(),
                     options.window);
        SequentialPairs(images, options.window, without_prior, &pairs);
      }
      break;
    }
  }
  return {pairs.begin(), pairs.end()};
}

}  // namespace uwsfm
