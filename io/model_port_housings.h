#pragma once

#include <filesystem>

#include "core/reconstruction.h"

namespace uwsfm {

// A model folder's port_housings.txt: the housings of its refractive cameras, beside COLMAP's
// cameras.txt / cameras.bin, which hold the cameras inside them (COLMAP 3.8 has no refractive
// models and ignores the file). One line per refractive camera:
//   CAMERA_ID TYPE P1 P2 P3 P4 P5 N_AIR N_GLASS N_WATER
// with TYPE FLAT_PORT (P: interface normal x y z, interface distance, glass thickness) or
// DOME_PORT (P: dome centre x y z, inner radius, glass thickness), in metres, camera frame.
// Written only where a camera has a housing (a stale file is removed); read where present.
void WriteModelPortHousings(const std::filesystem::path& directory, const Reconstruction& reconstruction);
// Throws InputError naming the file and line for a malformed line, an unknown port or camera.
void ReadModelPortHousings(const std::filesystem::path& directory, Reconstruction* reconstruction);

}  // namespace uwsfm
