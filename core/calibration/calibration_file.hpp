#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/calibration/board.hpp"
#include "core/calibration/camera_model.hpp"
#include "core/calibration/hand_eye.hpp"

namespace drawerbench::calibration {

inline constexpr int kCalibrationFormatVersion = 1;

// What a calibration file holds (docs/formats.md, "Calibration"): the camera's intrinsics, the
// hand-eye result T_T_C with its quality, and the TCP-to-gripper transform T_T_G. Each part is
// optional so that they can be made at different times; the planner needs all three.
struct CalibrationFile {
  std::string created_utc;  // ISO 8601, set when written
  std::string robot;        // e.g. "ur5", informational
  std::optional<CameraIntrinsics> camera;
  std::optional<BoardConfig> board;
  struct HandEye {
    Eigen::Isometry3d T_T_C = Eigen::Isometry3d::Identity();
    std::string method, initial_method;
    double reprojection_px = 0.0;
    std::size_t samples = 0, outliers = 0;
    double sigma_translation_m = 0.0, sigma_rotation_deg = 0.0;
    double max_rotation_deg = 0.0;  // pose diversity
    nlohmann::json report;          // per-sample residuals and every method (kept as written)
  };
  std::optional<HandEye> hand_eye;
  struct TcpToGripper {
    Eigen::Isometry3d T_T_G = Eigen::Isometry3d::Identity();
    std::string source;  // "measured" (from a TCP pose) or "entered"
  };
  std::optional<TcpToGripper> tcp_to_gripper;
};

CalibrationFile::HandEye hand_eye_entry(const HandEyeResult& result);

nlohmann::json calibration_to_json(const CalibrationFile& file);
// Throws InputError naming the file and field (wrong format or version, bad transforms...).
CalibrationFile calibration_from_json(const nlohmann::json& value, const std::string& source);
CalibrationFile read_calibration(const std::filesystem::path& path);
// Sets created_utc (now) and writes atomically.
void write_calibration(CalibrationFile file, const std::filesystem::path& path);

// When a calibration is good enough to plan with.
struct QualityThresholds {
  double max_reprojection_px = 1.0;
  std::size_t min_samples = 8;
  double max_sigma_translation_m = 0.002;
  double max_sigma_rotation_deg = 0.2;
  bool need_tcp_to_gripper = true;
};

// Why this calibration must not be used for planning (empty: usable). A null file gives "no
// calibration" with the command that makes one.
std::vector<std::string> calibration_problems(const CalibrationFile* file,
                                              const QualityThresholds& thresholds = {});

// The current UTC time as ISO 8601 ("2026-12-14T06:10:00Z").
std::string utc_now_iso8601();

}  // namespace drawerbench::calibration
