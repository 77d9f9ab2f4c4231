#pragma once

#include <memory>

#include "core/feature_types.h"
#include "core/image_cache.h"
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
  FeatureCache(const Database* database, std::size_t capacity);
  std::shared_ptr<const ImageFeatures> Get(image_t image_id) { return cache_.Get(image_id); }

 private:
  ImageCache<ImageFeatures> cache_;
};

}  // namespace uwsfm
