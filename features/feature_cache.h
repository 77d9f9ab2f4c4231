#pragma once

#include <list>
#include <memory>
#include <mutex>
#include <unordered_map>

#include "core/feature_types.h"
#include "features/descriptor_matching.h"
#include "io/database.h"

namespace uwsfm {

struct ImageFeatures {
  FeatureKeypoints keypoints;
  DescriptorMatrix descriptors;  // unit rows
};

// The features of the most recently used images, loaded from the database on demand, so that
// matching thousands of images never holds all their descriptors. Thread-safe.
class FeatureCache {
 public:
  FeatureCache(const Database* database, std::size_t capacity) : database_(database), capacity_(capacity) {}
  std::shared_ptr<const ImageFeatures> Get(image_t image_id);

 private:
  const Database* database_;
  std::size_t capacity_;
  std::mutex mutex_;
  std::list<image_t> recent_;  // front: most recent
  std::unordered_map<image_t, std::pair<std::shared_ptr<const ImageFeatures>, std::list<image_t>::iterator>> entries_;
};

}  // namespace uwsfm
