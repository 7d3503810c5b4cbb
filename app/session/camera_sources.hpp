#pragma once
// Camera sources that need the robot or the simulated cell (so not in core/camera): the
// simulated wrist camera as a live CameraSource, and the capture pose of each recorded frame
// read from a robot's RTDE stream.

#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>

#include "core/camera/camera_source.hpp"
#include "core/sim/scenario.hpp"
#include "core/sim/sim_camera.hpp"
#include "core/sim/sim_controller.hpp"

namespace drawerbench::session {

// The simulated wrist camera (L515 model): every next() renders the cell as it is now (drawer
// and door positions from the controller) from where the robot's camera is, and carries the
// robot's TCP pose and joints. A live source: frames() is nullopt.
class SimCameraSource : public camera::CameraSource {
 public:
  SimCameraSource(const sim::Scenario& scenario, const sim::SimController& controller,
                  std::uint64_t seed, sim::CameraOptions options = {});
  std::string name() const override { return "simulated wrist camera"; }
  std::string kind() const override { return "simulator"; }
  void open() override {}
  std::optional<std::size_t> frames() const override { return std::nullopt; }
  std::optional<camera::CameraFrame> next() override;

 private:
  const sim::Scenario& scenario_;
  const sim::SimController& controller_;
  sim::SimCell cell_;
  sim::SimCamera camera_;
  std::mt19937_64 rng_;
};

// The robot's pose at each frame's arrival, for record_demonstration's capture_pose: an RTDE
// connection to the robot (actual_TCP_pose, actual_q) kept open by the returned function. Throws
// (asio / std::runtime_error naming the host) when the robot does not answer; the function
// throws std::runtime_error when no state arrives within 2 s.
std::function<camera::CapturePose(const camera::CameraFrame&)> robot_capture_pose(
    const std::string& host, std::uint16_t rtde_port);

}  // namespace drawerbench::session
