#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/calibration/board.hpp"
#include "core/calibration/camera_model.hpp"

namespace drawerbench::calibration {

// The board's corners found in one image.
struct BoardDetection {
  int markers = 0;                             // ArUco markers found (ChArUco)
  std::vector<int> ids;                        // corner ids (board_corners() index)
  std::vector<Eigen::Vector2d> image_points;   // sub-pixel, OpenCV pixel convention
  std::vector<Eigen::Vector3d> object_points;  // the same corners in the board frame
  std::string problem;                         // why too few corners were found ("" when fine)

  std::size_t size() const { return ids.size(); }
  // Enough corners, not all on one line, to fix the board's pose.
  bool usable() const { return problem.empty(); }
};

// Reads a PNG or JPEG file as grey; throws InputError naming the file when it cannot be read.
GreyImage read_grey_image(const std::string& path);

// An RGB8 image (row-major) turned to grey.
GreyImage grey_from_rgb(const std::uint8_t* rgb, int width, int height);

// Finds the board: ArUco markers, then ChArUco corners interpolated and refined to sub-pixel
// (with the intrinsics when given); a chessboard with OpenCV's findChessboardCornersSB. A board
// that is not found, or shows fewer than `min_corners` corners or corners on one line only, gives
// a detection whose `problem` says so.
BoardDetection detect_board(const BoardConfig& board, const GreyImage& image,
                            const CameraIntrinsics* intrinsics = nullptr, int min_corners = 6);

// The board's pose in the camera (T_C_board) from one detection (iterative PnP from IPPE's
// start); nullopt when the detection is not usable. `rms_px` receives the reprojection error.
std::optional<Eigen::Isometry3d> board_pose(const BoardDetection& detection,
                                            const CameraIntrinsics& intrinsics,
                                            double* rms_px = nullptr);

// RMS distance between the detected corners and the board's corners projected with T_C_board.
double reprojection_rms(const BoardDetection& detection, const CameraIntrinsics& intrinsics,
                        const Eigen::Isometry3d& T_C_board);

}  // namespace drawerbench::calibration
