#include "io/geotiff.h"

#include <cstdlib>
#include <memory>
#include <mutex>
#include <stdexcept>

#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include "core/error.h"
#include "io/atomic_file.h"

namespace uwsfm {
namespace {

struct DatasetCloser {
  void operator()(GDALDataset* dataset) const { GDALClose(dataset); }
};

void RegisterGdal() {
  static std::once_flag registered;
  std::call_once(registered, [] { GDALAllRegister(); });
}

// Creates the dataset with its geo-reference, lets `fill` write the bands, then renames.
template <typename Fill>
void WriteGeoTiff(const std::filesystem::path& path, const RasterGrid& grid, int bands, GDALDataType type,
                  const Fill& fill) {
  RegisterGdal();
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  if (driver == nullptr) throw std::runtime_error("GDAL has no GTiff driver");
  if (grid.cols <= 0 || grid.rows <= 0) throw std::runtime_error(path.string() + ": empty raster");
  const std::filesystem::path temporary = TemporaryPathFor(path);
  const char* options[] = {"COMPRESS=DEFLATE", "TILED=YES", bands == 4 ? "PHOTOMETRIC=RGB" : nullptr,
                           bands == 4 ? "ALPHA=YES" : nullptr, nullptr};
  try {
    std::unique_ptr<GDALDataset, DatasetCloser> dataset(
        driver->Create(temporary.c_str(), grid.cols, grid.rows, bands, type, const_cast<char**>(options)));
    if (!dataset) throw std::runtime_error(temporary.string() + ": GDAL cannot create the GeoTIFF");
    double transform[6] = {grid.west, grid.cell, 0.0, grid.north, 0.0, -grid.cell};
    dataset->SetGeoTransform(transform);
    OGRSpatialReference crs;
    if (grid.epsg == 0) {
      crs.SetLocalCS("uwsfm world frame: local east-north-up, m");
    } else if (crs.importFromEPSG(grid.epsg) != OGRERR_NONE) {
      throw std::runtime_error(path.string() + ": unknown CRS EPSG:" + std::to_string(grid.epsg));
    }
    dataset->SetSpatialRef(&crs);
    fill(*dataset);
    dataset->FlushCache();
    dataset.reset();
    std::filesystem::rename(temporary, path);
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw;
  }
}

void Check(CPLErr error, const std::filesystem::path& path) {
  if (error != CE_None) throw std::runtime_error(path.string() + ": GDAL write failed: " + CPLGetLastErrorMsg());
}

}  // namespace

void WriteGeoTiffFloat(const std::filesystem::path& path, const RasterGrid& grid, const std::vector<float>& values,
                       float nodata) {
  WriteGeoTiff(path, grid, 1, GDT_Float32, [&](GDALDataset& dataset) {
    GDALRasterBand* band = dataset.GetRasterBand(1);
    band->SetNoDataValue(nodata);
    band->SetDescription("elevation (m, WGS84 ellipsoidal height = -depth)");
    Check(band->RasterIO(GF_Write, 0, 0, grid.cols, grid.rows, const_cast<float*>(values.data()), grid.cols,
                         grid.rows, GDT_Float32, 0, 0),
          path);
  });
}

void WriteGeoTiffRgba(const std::filesystem::path& path, const RasterGrid& grid,
                      const std::vector<std::uint8_t>& rgba) {
  WriteGeoTiff(path, grid, 4, GDT_Byte, [&](GDALDataset& dataset) {
    int band_map[4] = {1, 2, 3, 4};
    Check(dataset.RasterIO(GF_Write, 0, 0, grid.cols, grid.rows, const_cast<std::uint8_t*>(rgba.data()), grid.cols,
                           grid.rows, GDT_Byte, 4, band_map, 4, 4 * grid.cols, 1),
          path);
  });
}

FloatRaster ReadGeoTiffFloat(const std::filesystem::path& path) {
  RegisterGdal();
  std::unique_ptr<GDALDataset, DatasetCloser> dataset(
      static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly)));
  if (!dataset) throw InputError(path.string() + ": not a raster GDAL reads (" + CPLGetLastErrorMsg() + ")");
  double transform[6];
  if (dataset->GetGeoTransform(transform) != CE_None || transform[2] != 0 || transform[4] != 0 ||
      transform[1] != -transform[5] || transform[1] <= 0) {
    throw InputError(path.string() + ": not a north-up raster of square cells");
  }
  FloatRaster raster;
  raster.grid.west = transform[0];
  raster.grid.north = transform[3];
  raster.grid.cell = transform[1];
  raster.grid.cols = dataset->GetRasterXSize();
  raster.grid.rows = dataset->GetRasterYSize();
  if (const OGRSpatialReference* crs = dataset->GetSpatialRef(); crs && !crs->IsLocal()) {
    if (const char* code = crs->GetAuthorityCode(nullptr)) raster.grid.epsg = std::atoi(code);
  }
  GDALRasterBand* band = dataset->GetRasterBand(1);
  int has_nodata = 0;
  const double nodata = band->GetNoDataValue(&has_nodata);
  if (has_nodata) raster.nodata = static_cast<float>(nodata);
  raster.values.resize(static_cast<std::size_t>(raster.grid.cols) * raster.grid.rows);
  if (band->RasterIO(GF_Read, 0, 0, raster.grid.cols, raster.grid.rows, raster.values.data(), raster.grid.cols,
                     raster.grid.rows, GDT_Float32, 0, 0) != CE_None) {
    throw InputError(path.string() + ": cannot read its first band (" + CPLGetLastErrorMsg() + ")");
  }
  return raster;
}

}  // namespace uwsfm
