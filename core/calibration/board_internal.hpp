#pragma once
// OpenCV's view of a board; only for core/calibration's own sources.
#include <opencv2/aruco/charuco.hpp>

#include "core/calibration/board.hpp"

namespace drawerbench::calibration::detail {

// The board as OpenCV's aruco module builds it (validate_board() first).
cv::Ptr<cv::aruco::CharucoBoard> opencv_charuco_board(const BoardConfig& board);

}  // namespace drawerbench::calibration::detail
