#include "features/feature_cache.h"

namespace uwsfm {

std::shared_ptr<const ImageFeatures> FeatureCache::Get(image_t image_id) {
  {
    std::lock_guard lock(mutex_);
    const auto it = entries_.find(image_id);
    if (it != entries_.end()) {
      recent_.splice(recent_.begin(), recent_, it->second.second);
      return it->second.first;
    }
  }
  // Loaded outside the lock: other threads keep using the cache meanwhile.
  auto features = std::make_shared<ImageFeatures>();
  features->keypoints = database_->ReadKeypoints(image_id);
  features->descriptors = NormalizedDescriptors(database_->ReadDescriptors(image_id));
  std::lock_guard lock(mutex_);
  const auto it = entries_.find(image_id);
  if (it != entries_.end()) return it->second.first;  // another thread was faster
  recent_.push_front(image_id);
  entries_[image_id] = {features, recent_.begin()};
  while (entries_.size() > capacity_) {
    entries_.erase(recent_.back());
    recent_.pop_back();
  }
  return features;
}

}  // namespace uwsfm
