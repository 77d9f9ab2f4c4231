#pragma once

#include <cstdint>
#include <limits>
#include <utility>

namespace uwsfm {

// Identifier types and their widths as in COLMAP's files, so ids survive a round trip.
using camera_t = std::uint32_t;
using image_t = std::uint32_t;
using point2D_t = std::uint32_t;
using point3D_t = std::uint64_t;
using pair_t = std::uint64_t;

inline constexpr point3D_t kInvalidPoint3DId = std::numeric_limits<point3D_t>::max();
// COLMAP's database encodes an unordered image pair as one integer with this factor.
inline constexpr std::uint64_t kMaxNumImages = 2147483647;

inline pair_t PairId(image_t image_id1, image_t image_id2) {
  if (image_id1 > image_id2) std::swap(image_id1, image_id2);
  return kMaxNumImages * image_id1 + image_id2;
}

// The smaller id first.
inline std::pair<image_t, image_t> ImagesFromPairId(pair_t pair_id) {
  return {static_cast<image_t>(pair_id / kMaxNumImages),
          static_cast<image_t>(pair_id % kMaxNumImages)};
}

}  // namespace uwsfm
