#pragma once

#include <memory>

#include "core/robot/force_source.hpp"
#include "core/robot/rtde_client.hpp"

namespace drawerbench::robot {

// The controller's own TCP wrench as a force source: RTDE actual_TCP_force (at the TCP, in the
// base frame, payload-compensated; on CB3 without an FT sensor it is estimated from joint
// currents), with actual_TCP_pose and the controller's timestamp, at the controller's full rate
// (125 Hz CB, 500 Hz e-Series) unless frequency_hz says otherwise.
class RtdeForceSource : public ForceSource {
 public:
  explicit RtdeForceSource(RtdeClientOptions options, double frequency_hz = 0.0);
  ~RtdeForceSource() override;

  std::string name() const override;
  WrenchFrame frame() const override { return WrenchFrame::kBase; }
  void start() override;
  void stop() override;
  std::vector<ForceSample> take() override;
  std::optional<ForceSample> wait_next(std::chrono::milliseconds timeout) override;
  ForceSourceStats stats() const override;

  double rate_hz() const { return recipe_.rate_hz; }

 private:
  ForceSample convert(const DataPackage& p) const;
  RtdeClientOptions options_;
  double frequency_hz_;
  std::unique_ptr<RtdeClient> client_;
  OutputRecipe recipe_;
};

}  // namespace drawerbench::robot
