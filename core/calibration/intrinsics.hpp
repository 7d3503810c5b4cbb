#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "core/calibration/camera_model.hpp"
#include "core/calibration/detection.hpp"

namespace drawerbench::calibration {

struct IntrinsicsOptions {
  std::size_t min_views = 5;
  // A view is an outlier when its RMS reprojection error exceeds both this factor times the
  // median view's and `outlier_floor_px`; outliers are reported and left out of a second solve.
  double outlier_factor = 3.0;
  double outlier_floor_px = 0.5;
  bool fix_k3 = true;  // k3 only for wide-angle lenses
};

struct IntrinsicsCalibration {
  CameraIntrinsics intrinsics;
  double rms_px = 0.0;                // over the views used
  std::vector<double> per_view_px;    // every view, with the final intrinsics
  std::vector<std::size_t> outliers;  // views left out (index into the input)
  std::vector<std::size_t> used;
  std::vector<std::string> warnings;  // e.g. too little coverage of the image corners
};

// OpenCV calibrateCameraCharuco (calibrateCamera for a chessboard) over the usable detections.
// Throws InputError when fewer than `min_views` views are usable, naming the views and why.
IntrinsicsCalibration calibrate_intrinsics(const BoardConfig& board,
                                           const std::vector<BoardDetection>& views, int width,
                                           int height, const IntrinsicsOptions& options = {});

}  // namespace drawerbench::calibration
