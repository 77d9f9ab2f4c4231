#include "features/feature_cache.h"

namespace uwsfm {

FeatureCache::FeatureCache(const Database* database, std::size_t capacity)
    : cache_(capacity, [database](image_t image_id) {
        auto features = std::make_shared<ImageFeatures>();
        features->keypoints = database->ReadKeypoints(image_id);
        features->descriptors = NormalizedDescriptors(database->ReadDescriptors(image_id));
        return std::shared_ptr<const ImageFeatures>(features);
      }) {}

}  // namespace uwsfm
