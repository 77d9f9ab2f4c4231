#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "io/navigation.h"

namespace uwsfm {

// What an image's EXIF says of its camera and position (exiv2): drone, surface-vehicle, diver
// and phone cameras write these.
struct ImageExif {
  std::optional<double> focal_length_mm;
  std::optional<double> focal_length_35mm;      // the 35 mm film equivalent
  std::optional<double> focal_plane_px_per_mm;  // from FocalPlaneXResolution and its unit
  std::optional<double> latitude_deg, longitude_deg, altitude_m;  // WGS84; altitude above sea level
  std::optional<double> heading_deg;            // GPSImgDirection (or a Mapillary compass heading)
  std::optional<double> horizontal_accuracy_m;  // GPSHPositioningError, else GPSDOP (as phones write it)

  // Focal length in pixels of an image `width` x `height`, where the tags allow.
  std::optional<double> FocalLengthPx(int width, int height) const;
};

// Empty (all unset) for an image without EXIF; throws InputError naming the file where it
// cannot be read at all.
ImageExif ReadImageExif(const std::filesystem::path& path);

// The navigation that the images' EXIF GPS gives (`uwsfm priors --from-exif`): one record per
// image with a GPS position, in the world frame of `options` (default origin: the first such
// image), its std from the stated horizontal accuracy (else `default_accuracy_m`), vertically
// twice that (GPS heights are worse); no attitude, so the priors are position-only (a compass
// heading alone is no attitude). Images without GPS are left out (and get no prior).
Navigation ReadExifNavigation(const std::filesystem::path& images_root, const std::vector<std::string>& names,
                              const NavigationOptions& options, double default_accuracy_m = 10.0);

}  // namespace uwsfm
