// Board detection with OpenCV's aruco module (4.6 API) and calib3d.
#include "core/calibration/detection.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/calibration/board_internal.hpp"
#include "core/common/input_error.hpp"

namespace drawerbench::calibration {

namespace {

cv::Mat camera_matrix(const CameraIntrinsics& k) {
  return (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
}

cv::Mat distortion(const CameraIntrinsics& k) {
  return (cv::Mat_<double>(1, 5) << k.distortion[0], k.distortion[1], k.distortion[2],
          k.distortion[3], k.distortion[4]);
}

// The corners span two directions on the board (not one row or one column).
bool spans_a_plane(const std::vector<Eigen::Vector3d>& pts) {
  if (pts.size() < 4) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
  for (const auto& p : pts) {
    const Eigen::Vector2d d = (p - mean).head<2>();
    c += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(c / static_cast<double>(pts.size()));
  return std::sqrt(std::max(0.0, es.eigenvalues()(0))) > 1e-4;  // > 0.1 mm spread
}

}  // namespace

GreyImage read_grey_image(const std::string& path) {
  const cv::Mat grey = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (grey.empty()) {
    throw InputError(path, "", "cannot read the image", "check that the file is a PNG or JPEG");
  }
  GreyImage g;
  g.width = grey.cols;
  g.height = grey.rows;
  g.pixels.assign(grey.datastart, grey.dataend);
  return g;
}

GreyImage grey_from_rgb(const std::uint8_t* rgb, int width, int height) {
  GreyImage g;
  g.width = width;
  g.height = height;
  const cv::Mat in(height, width, CV_8UC3, const_cast<std::uint8_t*>(rgb));
  cv::Mat out;
  cv::cvtColor(in, out, cv::COLOR_RGB2GRAY);
  g.pixels.assign(out.datastart, out.dataend);
  return g;
}

BoardDetection detect_board(const BoardConfig& board, const GreyImage& image,
                            const CameraIntrinsics* intrinsics, int min_corners) {
  BoardDetection d;
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * image.height) {
    d.problem = "empty or malformed image";
    return d;
  }
  const cv::Mat grey(image.height, image.width, CV_8UC1,
                     const_cast<std::uint8_t*>(image.pixels.data()));
  const std::vector<Eigen::Vector3d> corners3d = board_corners(board);
  std::vector<cv::Point2f> corners;
  std::vector<int> ids;
  if (board.type == BoardConfig::Type::kCharuco) {
    const auto cvboard = detail::opencv_charuco_board(board);
    std::vector<std::vector<cv::Point2f>> marker_corners, rejected;
    std::vector<int> marker_ids;
    const auto params = cv::aruco::DetectorParameters::create();
    cv::aruco::detectMarkers(grey, cvboard->dictionary, marker_corners, marker_ids, params,
                             rejected);
    d.markers = static_cast<int>(marker_ids.size());
    if (marker_ids.size() < 2) {
      d.problem = "board not found: " + std::to_string(marker_ids.size()) + " ArUco markers of " +
                  board.dictionary + " seen";
      return d;
    }
    if (intrinsics != nullptr) {
      cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, grey, cvboard, corners, ids,
                                           camera_matrix(*intrinsics), distortion(*intrinsics), 2);
    } else {
      cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, grey, cvboard, corners, ids);
    }
  } else {
    const cv::Size pattern(board.squares_x - 1, board.squares_y - 1);
    if (cv::findChessboardCornersSB(
            grey, pattern, corners,
            cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY)) {
      for (std::size_t i = 0; i < corners.size(); ++i) ids.push_back(static_cast<int>(i));
    } else {
      d.problem = "chessboard not found (the whole inner grid of " + std::to_string(pattern.width) +
                  " x " + std::to_string(pattern.height) + " corners must be visible)";
      return d;
    }
  }
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] < 0 || static_cast<std::size_t>(ids[i]) >= corners3d.size()) continue;
    d.ids.push_back(ids[i]);
    d.image_points.emplace_back(corners[i].x, corners[i].y);
    d.object_points.push_back(corners3d[static_cast<std::size_t>(ids[i])]);
  }
  if (static_cast<int>(d.size()) < min_corners) {
    d.problem = "board partly seen: " + std::to_string(d.size()) + " corners (at least " +
                std::to_string(min_corners) + " needed)";
  } else if (!spans_a_plane(d.object_points)) {
    d.problem = "the corners found lie on one line of the board";
  }
  return d;
}

std::optional<Eigen::Isometry3d> board_pose(const BoardDetection& d, const CameraIntrinsics& k,
                                            double* rms_px) {
  if (!d.usable()) return std::nullopt;
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (std::size_t i = 0; i < d.size(); ++i) {
    obj.emplace_back(d.object_points[i].x(), d.object_points[i].y(), d.object_points[i].z());
    img.emplace_back(d.image_points[i].x(), d.image_points[i].y());
  }
  cv::Mat rvec, tvec;
  if (!cv::solvePnP(obj, img, camera_matrix(k), distortion(k), rvec, tvec, false,
                    cv::SOLVEPNP_IPPE)) {
    return std::nullopt;
  }
  cv::solvePnPRefineLM(obj, img, camera_matrix(k), distortion(k), rvec, tvec);
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d Re;
  Eigen::Vector3d te;
  cv::cv2eigen(R, Re);
  cv::cv2eigen(tvec, te);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Re;
  T.translation() = te;
  if (T.translation().z() <= 0.0) return std::nullopt;
  if (rms_px != nullptr) *rms_px = reprojection_rms(d, k, T);
  return T;
}

double reprojection_rms(const BoardDetection& d, const CameraIntrinsics& k,
                        const Eigen::Isometry3d& T_C_board) {
  if (d.size() == 0) return 0.0;
  double sum = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const Eigen::Vector3d p = T_C_board * d.object_points[i];
    if (p.z() <= 1e-6) return std::numeric_limits<double>::infinity();
    sum += (k.project(p) - d.image_points[i]).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(d.size()));
}

}  // namespace drawerbench::calibration
