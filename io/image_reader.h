#pragma once

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

namespace uwsfm {

// Reads an image file, refusing what a decoder would silently half-read: a missing or empty
// file, a JPEG without its end marker (libjpeg fills the missing rows with grey and only
// warns), anything OpenCV cannot decode. On failure returns an empty Mat and says why.
cv::Mat ReadImage(const std::filesystem::path& path, int flags, std::string* error);

}  // namespace uwsfm
