#include "io/image_reader.h"

#include <fstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>

namespace uwsfm {

cv::Mat ReadImage(const std::filesystem::path& path, int flags, std::string* error) {
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    *error = "cannot open image";
    return {};
  }
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (bytes.empty()) {
    *error = "image file is empty";
    return {};
  }
  // A JPEG (by its start-of-image marker FF D8, whatever the file's extension) that was cut short
  // decodes with grey where the data ends: it must end with the end-of-image marker FF D9,
  // possibly followed by padding.
  if (bytes.size() >= 2 && bytes[0] == 0xFF && bytes[1] == 0xD8) {
    std::size_t end = bytes.size();
    while (end > 2 && bytes[end - 1] == 0) --end;
    if (end < 4 || bytes[end - 2] != 0xFF || bytes[end - 1] != 0xD9) {
      *error = "JPEG is truncated (no end-of-image marker)";
      return {};
    }
  }
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, flags);
  } catch (const cv::Exception& exception) {
    *error = "cannot decode image: " + exception.msg;
    return {};
  }
  if (image.empty()) *error = "cannot decode image (corrupt, truncated or of an unknown format)";
  return image;
}

}  // namespace uwsfm
