#include "core/sim/force_mode.hpp"

#include <algorithm>
#include <cmath>

namespace drawerbench::sim {

namespace {

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& r) {
  const double a = r.norm();
  if (a < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, r / a).toRotationMatrix();
}

}  // namespace

void ForceModeController::start(const ForceModeSettings& settings) {
  // A new force_mode call keeps the compliant offset already built up (the robot does not jump),
  // with the new frame and targets.
  const double damping = active_ ? settings_.damping : settings.damping;
  const double gain = active_ ? settings_.gain_scaling : settings.gain_scaling;
  settings_ = settings;
  settings_.damping = damping;
  settings_.gain_scaling = gain;
  active_ = true;
  velocity_.setZero();
}

void ForceModeController::stop() {
  active_ = false;
  velocity_.setZero();
}

void ForceModeController::clear_offset() {
  offset_p_.setZero();
  offset_r_.setZero();
  deviation_.setZero();
  velocity_.setZero();
}

bool ForceModeController::has_offset() const {
  return offset_p_.squaredNorm() > 0.0 || offset_r_.squaredNorm() > 0.0 ||
         deviation_.squaredNorm() > 0.0;
}

Eigen::Matrix3d ForceModeController::force_frame(const Eigen::Isometry3d& program_tcp,
                                                 const Eigen::Vector3d& tcp_velocity) const {
  const Eigen::Matrix3d r = settings_.task_frame.linear();
  if (settings_.type == 1) {
    // y axis from the TCP towards the task frame's origin.
    Eigen::Vector3d y = settings_.task_frame.translation() - program_tcp.translation();
    if (y.norm() < 1e-6) return r;
    y.normalize();
    Eigen::Vector3d z = r.col(2) - r.col(2).dot(y) * y;
    if (z.norm() < 1e-6) z = r.col(0) - r.col(0).dot(y) * y;
    z.normalize();
    Eigen::Matrix3d out;
    out.col(0) = y.cross(z);
    out.col(1) = y;
    out.col(2) = z;
    return out;
  }
  if (settings_.type == 3) {
    // x axis: the TCP velocity projected on the task frame's x-y plane.
    const Eigen::Vector3d z = r.col(2);
    Eigen::Vector3d x = tcp_velocity - tcp_velocity.dot(z) * z;
    x = x.norm() > 1e-4 ? Eigen::Vector3d(x.normalized()) : last_x_;
    Eigen::Matrix3d out;
    out.col(0) = x;
    out.col(1) = z.cross(x);
    out.col(2) = z;
    return out;
  }
  return r;
}

Eigen::Isometry3d ForceModeController::apply(const Eigen::Isometry3d& program_tcp) const {
  Eigen::Isometry3d out = program_tcp;
  out.translation() += offset_p_;
  out.linear() = exp_so3(offset_r_) * program_tcp.linear();
  return out;
}

std::string ForceModeController::update(double h, const Vector6d& wrench_tcp,
                                        const Eigen::Isometry3d& program_tcp,
                                        const Eigen::Vector3d& tcp_velocity) {
  if (!active_) return {};
  const Eigen::Matrix3d frame = force_frame(program_tcp, tcp_velocity);
  if (settings_.type == 3) last_x_ = frame.col(0);
  // What the environment applies, in the force frame; the robot applies the opposite.
  Vector6d external;
  external.head<3>() = frame.transpose() * wrench_tcp.head<3>();
  external.tail<3>() = frame.transpose() * wrench_tcp.tail<3>();
  const Vector6d error = settings_.wrench + external;  // target - applied

  // First-order admittance: the speed follows error / damping with a 5 ms lag; the damping
  // setting (0..1) raises the admittance damping up to five times (slower, stiffer response).
  const double alpha = h / (0.005 + h);
  const double damping_scale = 1.0 + 4.0 * settings_.damping;
  const double beta = h / (0.05 + h);  // servo yield settles in about 50 ms
  Vector6d delta = Vector6d::Zero();   // force-frame motion this step
  std::string violation;
  static const char* kAxis[6] = {"x", "y", "z", "rx", "ry", "rz"};
  for (int i = 0; i < 6; ++i) {
    const bool rot = i >= 3;
    if (settings_.selection[static_cast<std::size_t>(i)]) {
      const double d = (rot ? kRotationalDamping : kTranslationalDamping) * damping_scale;
      double v = settings_.gain_scaling * error[i] / d;
      v = std::clamp(v, -settings_.limits[i], settings_.limits[i]);
      velocity_[i] += (v - velocity_[i]) * alpha;
      delta[i] = velocity_[i] * h;
      deviation_[i] = 0.0;
    } else {
      const double k = rot ? kServoRotationalStiffness : kServoStiffness;
      const double target = external[i] / k;
      const double step = (target - deviation_[i]) * beta;
      deviation_[i] += step;
      delta[i] = step;
      if (std::abs(deviation_[i]) > settings_.limits[i] && violation.empty()) {
        violation = "force mode: deviation " + std::to_string(deviation_[i]) + " along " +
                    kAxis[i] + " exceeds the limit " + std::to_string(settings_.limits[i]);
      }
    }
  }
  offset_p_ += frame * delta.head<3>();
  const Eigen::Vector3d dr = frame * delta.tail<3>();
  if (dr.squaredNorm() > 0.0) {
    const Eigen::AngleAxisd combined(exp_so3(dr) * exp_so3(offset_r_));
    offset_r_ = combined.angle() * combined.axis();
  }
  return violation;
}

}  // namespace drawerbench::sim
