#pragma once

#include <filesystem>

#include "core/reconstruction.h"

namespace uwsfm {

// COLMAP sparse models (cameras, images, points3D), in the text and binary formats of COLMAP
// 3.8, so that the COLMAP GUI, OpenMVS and the rest of the ecosystem read what we write.
// Only registered images are written (as COLMAP does); records are written in id order.
// Every file is written atomically. Readers throw InputError with file:line (text) or file and
// record (binary) for malformed input: an unknown camera model, a wrong parameter count, a
// point whose track references a missing image or 2D point, truncated files.
void WriteModelText(const std::filesystem::path& directory, const Reconstruction& reconstruction);
void WriteModelBinary(const std::filesystem::path& directory, const Reconstruction& reconstruction);
Reconstruction ReadModelText(const std::filesystem::path& directory);
Reconstruction ReadModelBinary(const std::filesystem::path& directory);
// Binary where cameras.bin exists, else text (COLMAP's rule).
Reconstruction ReadModel(const std::filesystem::path& directory);
// Whether `directory` holds a model ReadModel reads (cameras.bin or cameras.txt).
bool HasModel(const std::filesystem::path& directory);

}  // namespace uwsfm
