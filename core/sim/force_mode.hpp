#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>

namespace drawerbench::sim {

using Vector6d = Eigen::Matrix<double, 6, 1>;

// force_mode(task_frame, selection_vector, wrench, type, limits) as the controller runs it.
struct ForceModeSettings {
  Eigen::Isometry3d task_frame = Eigen::Isometry3d::Identity();  // in the base frame
  std::array<bool, 6> selection{};     // compliant axes of the (possibly transformed) task frame
  Vector6d wrench = Vector6d::Zero();  // target wrench the robot applies to the environment
  int type = 2;
  Vector6d limits = Vector6d::Constant(0.1);  // compliant: max speed; others: max deviation
  double damping = 0.005;                     // force_mode_set_damping, 0..1
  double gain_scaling = 1.0;                  // force_mode_set_gain_scaling (e-Series), 0..2
};

// Admittance control in the task frame: along compliant axes the TCP moves with a speed
// proportional to the wrench error (target minus what the robot applies), limited to the axis's
// speed limit; along the other axes it follows the program, yielding only by its servo
// stiffness, and a deviation beyond the axis's limit is an error (protective stop). The
// controller keeps an offset (base frame) that is added to the program's TCP pose.
class ForceModeController {
 public:
  // Admittance damping (the wrench error that gives 1 m/s or 1 rad/s) and the stiffness of the
  // non-compliant axes while force mode runs.
  static constexpr double kTranslationalDamping = 200.0;      // N s/m
  static constexpr double kRotationalDamping = 3.0;           // N m s/rad
  static constexpr double kServoStiffness = 20000.0;          // N/m
  static constexpr double kServoRotationalStiffness = 300.0;  // N m/rad

  void start(const ForceModeSettings& settings);
  void stop();
  bool active() const { return active_; }
  const ForceModeSettings& settings() const { return settings_; }
  void set_damping(double d) { settings_.damping = d; }
  void set_gain_scaling(double s) { settings_.gain_scaling = s; }

  // The commanded TCP pose: the program's pose with the offset applied.
  Eigen::Isometry3d apply(const Eigen::Isometry3d& program_tcp) const;
  // One admittance step of h seconds. wrench_tcp: the wrench the environment applies to the TCP
  // (base frame, torque about the TCP), as the controller measures it. tcp_velocity: the TCP's
  // linear velocity (for type 3). Returns a non-empty message when a non-compliant axis has
  // deviated beyond its limit.
  std::string update(double h, const Vector6d& wrench_tcp, const Eigen::Isometry3d& program_tcp,
                     const Eigen::Vector3d& tcp_velocity);
  // Forgets the offset (after it has been folded into the program's target).
  void clear_offset();
  bool has_offset() const;

  // The force frame after the type's transformation (base frame rotation).
  Eigen::Matrix3d force_frame(const Eigen::Isometry3d& program_tcp,
                              const Eigen::Vector3d& tcp_velocity) const;

 private:
  ForceModeSettings settings_;
  bool active_ = false;
  Eigen::Vector3d offset_p_ = Eigen::Vector3d::Zero();  // compliant motion, base frame
  Eigen::Vector3d offset_r_ = Eigen::Vector3d::Zero();  // rotation vector, base frame
  Vector6d velocity_ = Vector6d::Zero();                // force frame
  Vector6d deviation_ = Vector6d::Zero();               // servo yield, force frame
  Eigen::Vector3d last_x_ = Eigen::Vector3d::UnitX();   // type 3 without motion
};

}  // namespace drawerbench::sim
