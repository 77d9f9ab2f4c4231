#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <vector>

namespace uwsfm {

// A north-up raster in a projected CRS: cell (row 0, col 0) is the north-west corner.
struct RasterGrid {
  double west = 0, north = 0;  // of the raster's outer corner, CRS units (m)
  double cell = 1;             // square cells, m
  int cols = 0, rows = 0;
  int epsg = 0;                // the CRS, e.g. 32633 (WGS 84 / UTM zone 33N); 0: the world frame
};

// One Float32 band (elevation, m), nodata where a cell has no value; GeoTIFF through GDAL,
// deflate-compressed, written to a temporary file and renamed.
void WriteGeoTiffFloat(const std::filesystem::path& path, const RasterGrid& grid, const std::vector<float>& values,
                       float nodata);
// RGBA bytes, row-major, interleaved (alpha 0: no data).
void WriteGeoTiffRgba(const std::filesystem::path& path, const RasterGrid& grid,
                      const std::vector<std::uint8_t>& rgba);

// A single-band raster as read back (its nodata value, where it has one, NaN otherwise).
struct FloatRaster {
  RasterGrid grid;
  std::vector<float> values;  // row-major, row 0 north
  float nodata = std::numeric_limits<float>::quiet_NaN();
};

// The first band of a north-up GeoTIFF (or any raster GDAL reads). Throws InputError naming
// the file for one it cannot read or that is rotated.
FloatRaster ReadGeoTiffFloat(const std::filesystem::path& path);

}  // namespace uwsfm
