#include "io/image_list.h"

#include <algorithm>
#include <array>
#include <cctype>

#include "core/error.h"

namespace uwsfm {

bool HasImageExtension(const std::filesystem::path& path) {
  static constexpr std::array<std::string_view, 8> kExtensions = {".jpg", ".jpeg", ".png", ".tif",
                                                                  ".tiff", ".bmp", ".pgm", ".ppm"};
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return std::find(kExtensions.begin(), kExtensions.end(), extension) != kExtensions.end();
}

std::vector<std::string> ListImages(const std::filesystem::path& images_folder) {
  if (!std::filesystem::is_directory(images_folder)) {
    throw InputError(images_folder.string() + ": images folder not found");
  }
  std::vector<std::string> names;
  for (auto it = std::filesystem::recursive_directory_iterator(images_folder);
       it != std::filesystem::recursive_directory_iterator(); ++it) {
    const std::string filename = it->path().filename().string();
    if (!filename.empty() && filename.front() == '.') {
      if (it->is_directory()) it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file() && HasImageExtension(it->path())) {
      // Lexically: an image that is a symbolic link keeps its name here, never the target's path
      // (which, made relative, would lead outputs named after it out of the workspace).
      names.push_back(it->path().lexically_relative(images_folder).generic_string());
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::filesystem::path PathInside(const std::filesystem::path& folder, const std::string& name) {
  const std::filesystem::path relative(name);
  bool escapes = relative.empty() || relative.is_absolute() || relative.has_root_name();
  for (const std::filesystem::path& part : relative) escapes = escapes || part == "..";
  if (escapes) throw InputError("image name '" + name + "' leads out of " + folder.string() + ": refused");
  return folder / relative;
}

}  // namespace uwsfm
