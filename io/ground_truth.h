#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/rigid3.h"

namespace uwsfm {

// gt_poses.csv: header `image,qw,qx,qy,qz,tx,ty,tz`, the true cam_from_world of each image.
// The reader throws InputError with file:line:column for bad rows and duplicate images.
std::map<std::string, Rigid3d> ReadGroundTruthPoses(const std::string& path);
void WriteGroundTruthPoses(const std::string& path, const std::vector<std::string>& names,
                           const std::vector<Rigid3d>& cams_from_world);

}  // namespace uwsfm
