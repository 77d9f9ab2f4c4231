#include "io/exif.h"

#include <cmath>

#include <GeographicLib/LocalCartesian.hpp>
#include <exiv2/exiv2.hpp>
#include <nlohmann/json.hpp>

#include "core/error.h"

namespace uwsfm {
namespace {

std::optional<double> Number(const Exiv2::ExifData& exif, const char* key) {
  const auto it = exif.findKey(Exiv2::ExifKey(key));
  if (it == exif.end() || it->count() == 0) return std::nullopt;
  const Exiv2::Rational value = it->toRational(0);
  if (value.second == 0) return std::nullopt;
  return static_cast<double>(value.first) / value.second;
}

std::optional<std::string> Text(const Exiv2::ExifData& exif, const char* key) {
  const auto it = exif.findKey(Exiv2::ExifKey(key));
  if (it == exif.end()) return std::nullopt;
  return it->toString();
}

// Degrees from EXIF's degrees, minutes, seconds rationals and the hemisphere reference.
std::optional<double> Coordinate(const Exiv2::ExifData& exif, const char* key, const char* ref_key, char negative) {
  const auto it = exif.findKey(Exiv2::ExifKey(key));
  if (it == exif.end() || it->count() < 3) return std::nullopt;
  double degrees = 0;
  for (long i = 0; i < 3; ++i) {
    const Exiv2::Rational part = it->toRational(i);
    if (part.second == 0) return std::nullopt;
    degrees += static_cast<double>(part.first) / part.second / std::pow(60.0, i);
  }
  const std::optional<std::string> ref = Text(exif, ref_key);
  if (ref && !ref->empty() && std::toupper(static_cast<unsigned char>((*ref)[0])) == negative) degrees = -degrees;
  return degrees;
}

}  // namespace

std::optional<double> ImageExif::FocalLengthPx(int width, int height) const {
  if (focal_length_mm && focal_plane_px_per_mm && *focal_length_mm > 0 && *focal_plane_px_per_mm > 0) {
    return *focal_length_mm * *focal_plane_px_per_mm;
  }
  // The 35 mm equivalent relates the focal length to a 36 x 24 mm frame's diagonal.
  if (focal_length_35mm && *focal_length_35mm > 0) {
    return *focal_length_35mm / std::hypot(36.0, 24.0) * std::hypot(double(width), double(height));
  }
  return std::nullopt;
}

ImageExif ReadImageExif(const std::filesystem::path& path) {
  ImageExif result;
  Exiv2::ExifData exif;
  try {
    const auto image = Exiv2::ImageFactory::open(path.string());
    image->readMetadata();
    exif = image->exifData();
  } catch (const Exiv2::AnyError& error) {
    throw InputError(path.string() + ": cannot read its EXIF (" + error.what() + ")");
  }
  if (exif.empty()) return result;
  result.focal_length_mm = Number(exif, "Exif.Photo.FocalLength");
  result.focal_length_35mm = Number(exif, "Exif.Photo.FocalLengthIn35mmFilm");
  if (const auto resolution = Number(exif, "Exif.Photo.FocalPlaneXResolution")) {
    // Unit 2: inch, 3: centimetre, 4: millimetre (EXIF 2.3).
    const std::optional<double> unit = Number(exif, "Exif.Photo.FocalPlaneResolutionUnit");
    const double mm_per_unit = !unit || *unit == 2 ? 25.4 : *unit == 3 ? 10.0 : *unit == 4 ? 1.0 : 0.0;
    if (mm_per_unit > 0) result.focal_plane_px_per_mm = *resolution / mm_per_unit;
  }
  result.latitude_deg = Coordinate(exif, "Exif.GPSInfo.GPSLatitude", "Exif.GPSInfo.GPSLatitudeRef", 'S');
  result.longitude_deg = Coordinate(exif, "Exif.GPSInfo.GPSLongitude", "Exif.GPSInfo.GPSLongitudeRef", 'W');
  result.altitude_m = Number(exif, "Exif.GPSInfo.GPSAltitude");
  if (result.altitude_m && Number(exif, "Exif.GPSInfo.GPSAltitudeRef").value_or(0) == 1) *result.altitude_m *= -1;
  result.heading_deg = Number(exif, "Exif.GPSInfo.GPSImgDirection");
  result.horizontal_accuracy_m = Number(exif, "Exif.GPSInfo.GPSHPositioningError");
  if (!result.horizontal_accuracy_m) result.horizontal_accuracy_m = Number(exif, "Exif.GPSInfo.GPSDOP");
  // Mapillary's capture apps put the compass and the GPS accuracy in a JSON description.
  if (const std::optional<std::string> description = Text(exif, "Exif.Image.ImageDescription");
      description && !description->empty() && description->front() == '{') {
    const nlohmann::json json = nlohmann::json::parse(*description, nullptr, false);
    if (json.is_object()) {
      if (!result.heading_deg && json.contains("MAPCompassHeading") && json["MAPCompassHeading"].contains("TrueHeading")) {
        result.heading_deg = json["MAPCompassHeading"]["TrueHeading"].get<double>();
      }
      if (json.contains("MAPGPSAccuracyMeters")) {
        const nlohmann::json& accuracy = json["MAPGPSAccuracyMeters"];
        result.horizontal_accuracy_m = accuracy.is_string() ? std::stod(accuracy.get<std::string>()) : accuracy.get<double>();
      }
    }
  }
  if (!result.latitude_deg || !result.longitude_deg) result.latitude_deg.reset(), result.longitude_deg.reset();
  return result;
}

Navigation ReadExifNavigation(const std::filesystem::path& images_root, const std::vector<std::string>& names,
                              const NavigationOptions& options, double default_accuracy_m) {
  Navigation navigation;
  std::optional<GeographicLib::LocalCartesian> local;
  if (options.origin_lat_deg && options.origin_lon_deg) {
    navigation.origin_lat_deg = options.origin_lat_deg;
    navigation.origin_lon_deg = options.origin_lon_deg;
    local.emplace(*options.origin_lat_deg, *options.origin_lon_deg, 0.0);
  }
  for (const std::string& name : names) {
    const ImageExif exif = ReadImageExif(images_root / name);
    if (!exif.latitude_deg) continue;
    if (!std::isfinite(*exif.latitude_deg) || std::abs(*exif.latitude_deg) > 90 || !std::isfinite(*exif.longitude_deg) ||
        std::abs(*exif.longitude_deg) > 180) {
      throw InputError((images_root / name).string() + ": EXIF GPSLatitude/GPSLongitude out of range");
    }
    if (!local) {
      navigation.origin_lat_deg = exif.latitude_deg;
      navigation.origin_lon_deg = exif.longitude_deg;
      local.emplace(*exif.latitude_deg, *exif.longitude_deg, 0.0);
    }
    NavRecord record;
    record.image = name;
    local->Forward(*exif.latitude_deg, *exif.longitude_deg, exif.altitude_m.value_or(0.0), record.position_world.x(),
                   record.position_world.y(), record.position_world.z());
    const double accuracy = exif.horizontal_accuracy_m.value_or(default_accuracy_m);
    // Without an altitude tag the height is unknown: a std of kilometres leaves it free.
    record.position_std_m = Eigen::Vector3d(accuracy, accuracy, exif.altitude_m ? 2 * accuracy : 1e4);
    navigation.records.push_back(std::move(record));
  }
  return navigation;
}

}  // namespace uwsfm
