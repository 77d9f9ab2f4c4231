#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Core>

namespace uwsfm {

// A north-up raster in a projected CRS: cell (row 0, col 0) is the north-west corner.
struct RasterGrid {
  double west = 0, north = 0;  // of the raster's outer corner, CRS units (m)
  double cell = 1;             // square cells, m
  int cols = 0, rows = 0;
  int epsg = 0;                // the CRS, e.g. 32633 (WGS 84 / UTM zone 33N); 0: the world frame

  Eigen::Vector2d CellCentre(int col, int row) const { return {west + (col + 0.5) * cell, north - (row + 0.5) * cell}; }
  // The cells within `reach` of (x, y) along each axis, clipped to the raster (empty when
  // col0 > col1 or row0 > row1).
  struct CellBox {
    int col0, col1, row0, row1;
  };
  CellBox CellsAround(double x, double y, double reach) const {
    return {std::max(0, static_cast<int>(std::floor((x - reach - west) / cell))),
            std::min(cols - 1, static_cast<int>(std::floor((x + reach - west) / cell))),
            std::max(0, static_cast<int>(std::floor((north - y - reach) / cell))),
            std::min(rows - 1, static_cast<int>(std::floor((north - y + reach) / cell)))};
  }
  // The row-major index of the cell holding (x, y); nullopt off the raster.
  std::optional<std::size_t> CellIndex(double x, double y) const {
    const double col = std::floor((x - west) / cell), row = std::floor((north - y) / cell);
    if (!(col >= 0 && row >= 0 && col < cols && row < rows)) return std::nullopt;
    return static_cast<std::size_t>(row) * cols + static_cast<std::size_t>(col);
  }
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
