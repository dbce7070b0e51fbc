// What a scan's sensor looks like, measured on the scan itself: point spacing, depth
// quantisation and local roughness. The face settings follow these (adapt_face_settings), so
// that one set of millimetre thresholds holds from a 0.5 mm laser scan to a 2.5 mm depth camera
// that keeps depth in 4 mm steps, and every result reports them (a caller can tell a weak scan
// from a good one).
#pragma once

#include <cstddef>

#include "mpuface/scan.hpp"

namespace mpuface {

struct ScanQuality {
  std::size_t points = 0;
  double spacing_mm = 0;     // median distance to the nearest other point
  double depth_step_mm = 0;  // median step between distinct depths (z); 0 = not quantised
  double noise_mm = 0;       // RMS distance to the local plane of 12 neighbours (roughness)
};

// Measured on up to ~2,000 points spread over the scan (every k-th); deterministic. A scan of
// fewer than 13 points gives zeros.
ScanQuality measure_scan(const Scan& scan);

}  // namespace mpuface
