#pragma once

#include "core/camera.h"

namespace uwsfm::sim {

struct CentralCalibration {
  Camera camera;         // the camera's own model, no housing
  double rms_px = 0;     // of the fit over the points it was fitted to
  double max_px = 0;
};

// The calibration a user without a refractive model would have for a camera behind a port: its
// own model fitted in water (by least squares in pixels) to where the refractive camera sees
// points across the whole image at distances spread over [min_range_m, max_range_m] along the
// optical axis, as a checkerboard waved through the survey's depths would give it. A flat
// port's refraction is absorbed exactly at one distance only, so the fit leaves an error that
// grows with the depth range.
CentralCalibration FitCentralCalibration(const Camera& refractive, double min_range_m, double max_range_m);

}  // namespace uwsfm::sim
