#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace uwsfm {

// Image files under a folder, recursively, named by their path relative to it with '/'
// separators (DESIGN.md: images are named by their path relative to the images folder), in
// lexicographic order. Recognised by extension, case-insensitively: jpg, jpeg, png, tif, tiff,
// bmp, pgm, ppm. Hidden files and folders are skipped. Throws InputError if the folder is missing.
std::vector<std::string> ListImages(const std::filesystem::path& images_folder);

bool HasImageExtension(const std::filesystem::path& path);

// Where an output named after an image goes under `folder` (normalized images, undistorted
// images): throws InputError for a name that is absolute or climbs out with "..", so that no
// stage ever writes outside its output folder whatever a database's image names say.
std::filesystem::path PathInside(const std::filesystem::path& folder, const std::string& name);

}  // namespace uwsfm
