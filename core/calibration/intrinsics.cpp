#include "core/calibration/intrinsics.hpp"

#include <algorithm>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>

#include "core/calibration/board_internal.hpp"
#include "core/common/input_error.hpp"

namespace drawerbench::calibration {

namespace {

struct Solve {
  CameraIntrinsics k;
  double rms = 0.0;
};

Solve solve(const BoardConfig& board, const std::vector<const BoardDetection*>& views, int width,
            int height, const IntrinsicsOptions& o) {
  cv::Mat K = cv::Mat::eye(3, 3, CV_64F), dist = cv::Mat::zeros(1, 5, CV_64F);
  std::vector<cv::Mat> rvecs, tvecs;
  const int flags = o.fix_k3 ? cv::CALIB_FIX_K3 : 0;
  double rms = 0.0;
  if (board.type == BoardConfig::Type::kCharuco) {
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<std::vector<int>> ids;
    for (const BoardDetection* v : views) {
      std::vector<cv::Point2f> c;
      for (const auto& p : v->image_points)
        c.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
      corners.push_back(c);
      ids.push_back(v->ids);
    }
    rms = cv::aruco::calibrateCameraCharuco(corners, ids, detail::opencv_charuco_board(board),
                                            cv::Size(width, height), K, dist, rvecs, tvecs, flags);
  } else {
    std::vector<std::vector<cv::Point3f>> obj;
    std::vector<std::vector<cv::Point2f>> img;
    for (const BoardDetection* v : views) {
      std::vector<cv::Point3f> o3;
      std::vector<cv::Point2f> i2;
      for (std::size_t i = 0; i < v->size(); ++i) {
        o3.emplace_back(static_cast<float>(v->object_points[i].x()),
                        static_cast<float>(v->object_points[i].y()), 0.0f);
        i2.emplace_back(static_cast<float>(v->image_points[i].x()),
                        static_cast<float>(v->image_points[i].y()));
      }
      obj.push_back(o3);
      img.push_back(i2);
    }
    rms = cv::calibrateCamera(obj, img, cv::Size(width, height), K, dist, rvecs, tvecs, flags);
  }
  Solve s;
  s.rms = rms;
  s.k.width = width;
  s.k.height = height;
  s.k.fx = K.at<double>(0, 0);
  s.k.fy = K.at<double>(1, 1);
  s.k.cx = K.at<double>(0, 2);
  s.k.cy = K.at<double>(1, 2);
  for (int i = 0; i < 5; ++i) s.k.distortion[static_cast<std::size_t>(i)] = dist.at<double>(0, i);
  s.k.source = "calibrated";
  return s;
}

}  // namespace

IntrinsicsCalibration calibrate_intrinsics(const BoardConfig& board,
                                           const std::vector<BoardDetection>& views, int width,
                                           int height, const IntrinsicsOptions& o) {
  validate_board(board, "board");
  std::vector<const BoardDetection*> usable;
  std::vector<std::size_t> index;
  std::string unusable;
  for (std::size_t i = 0; i < views.size(); ++i) {
    if (views[i].usable() && views[i].size() >= 8) {
      usable.push_back(&views[i]);
      index.push_back(i);
    } else {
      unusable += "\n  view " + std::to_string(i) + ": " +
                  (views[i].problem.empty() ? "fewer than 8 corners" : views[i].problem);
    }
  }
  if (usable.size() < o.min_views) {
    throw InputError("intrinsics", "views",
                     std::to_string(usable.size()) + " of " + std::to_string(views.size()) +
                         " views show the board well enough, " + std::to_string(o.min_views) +
                         " are needed" + unusable,
                     "take more images with the whole board in view, tilted and in every part of "
                     "the image");
  }
  Solve first = solve(board, usable, width, height, o);
  IntrinsicsCalibration out;
  const auto view_errors = [&](const CameraIntrinsics& k) {
    std::vector<double> e(views.size(), -1.0);
    for (std::size_t i = 0; i < views.size(); ++i) {
      double rms = -1.0;
      if (board_pose(views[i], k, &rms)) e[i] = rms;
    }
    return e;
  };
  std::vector<double> errors = view_errors(first.k);
  std::vector<double> used_errors;
  for (std::size_t i : index) used_errors.push_back(errors[i]);
  std::nth_element(used_errors.begin(), used_errors.begin() + used_errors.size() / 2,
                   used_errors.end());
  const double median = used_errors[used_errors.size() / 2];
  const double limit = std::max(o.outlier_factor * median, o.outlier_floor_px);
  std::vector<const BoardDetection*> kept;
  for (std::size_t j = 0; j < index.size(); ++j) {
    if (errors[index[j]] > limit || errors[index[j]] < 0.0) {
      out.outliers.push_back(index[j]);
    } else {
      kept.push_back(usable[j]);
      out.used.push_back(index[j]);
    }
  }
  if (!out.outliers.empty() && kept.size() >= o.min_views) {
    first = solve(board, kept, width, height, o);
    errors = view_errors(first.k);
  } else if (!out.outliers.empty()) {
    out.warnings.push_back(std::to_string(out.outliers.size()) +
                           " views look like outliers but leaving them out would leave too few; "
                           "they were kept");
    out.used = index;
    out.outliers.clear();
  }
  out.intrinsics = first.k;
  out.rms_px = first.rms;
  out.per_view_px = errors;
  // Coverage: corners should reach every quarter of the image for the distortion to be defined.
  int quarters = 0;
  for (int q = 0; q < 4; ++q) {
    bool hit = false;
    for (std::size_t i : out.used) {
      for (const auto& p : views[i].image_points) {
        if ((p.x() < width / 2.0) == (q % 2 == 0) && (p.y() < height / 2.0) == (q < 2)) hit = true;
      }
    }
    quarters += hit ? 1 : 0;
  }
  if (quarters < 4) {
    out.warnings.push_back("the board was seen in only " + std::to_string(quarters) +
                           " of the image's four quarters: distortion is poorly defined");
  }
  return out;
}

}  // namespace drawerbench::calibration
