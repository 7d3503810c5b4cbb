#pragma once

#include <array>
#include <cstdint>
#include <mutex>
#include <optional>

namespace drawerbench::sim {

// Grasping modes (rMOD / gMOD).
enum class GripperMode : int { kBasic = 0, kPinch = 1, kWide = 2, kScissor = 3 };

struct RobotiqGripperOptions {
  double activation_time_s = 1.0;                 // how long gIMC stays 1 (activating)
  double mode_change_time_s = 0.5;                // how long gIMC stays 2 (mode change)
  double min_speed_counts_per_s = 60.0;           // finger speed at rSP = 0, in position counts/s
  double max_speed_counts_per_s = 300.0;          // at rSP = 255
  double min_force_n = 15.0, max_force_n = 60.0;  // grip force at rFR = 0 / 255 (fingertip grip)
};

// A model of the Robotiq 3-Finger Adaptive gripper's register interface (16 output bytes written
// by the client, 16 input bytes of status) and of its finger motion, for the simulated cell.
// Layout, state machine and what is not modelled: core/sim/devices/README.md.
//
// Thread-safe: Modbus server threads read and write registers while the controller thread calls
// step(). Deterministic: the state is a function of the calls made (no clock, no randomness).
class RobotiqGripper {
 public:
  explicit RobotiqGripper(RobotiqGripperOptions options = {});

  static constexpr int kRegisterCount = 8;  // 16 bytes each way
  static constexpr int kByteCount = 2 * kRegisterCount;

  // --- Modbus side. Register r holds bytes 2r (high) and 2r+1 (low), as on the wire. ---
  // Throws std::out_of_range if [start, start+count) is outside 0..7 (or count < 0);
  // std::invalid_argument if values is null with count > 0. Edges (rACT rising, rACT falling,
  // rATR, a mode change) take effect at once; motion happens in step().
  void write_output_registers(int start, const std::uint16_t* values, int count);
  std::array<std::uint16_t, kRegisterCount> output_registers() const;  // what was written
  std::array<std::uint16_t, kRegisterCount> input_registers() const;   // status bytes
  // Convenience byte access (bytes 0..15) for the same data.
  std::array<std::uint8_t, kByteCount> output_bytes() const;
  std::array<std::uint8_t, kByteCount> input_bytes() const;
  // Byte-wise write of output bytes [start, start+count) (same rules as the register write).
  void write_output_bytes(int start, const std::uint8_t* values, int count);

  // --- Physics side, called once per controller cycle. ---
  // contact_at[i] is the position count (0..255, fractional) at which finger i (A, B, C) meets
  // an object while closing, or std::nullopt if nothing is in that finger's way.
  // Throws std::invalid_argument for a negative or non-finite dt or a non-finite contact.
  void step(double dt, const std::array<std::optional<double>, 3>& contact_at);

  // --- Derived state. ---
  bool activated() const;                          // gACT == 1 and gIMC == 3
  GripperMode mode() const;                        // current (not requested) mode
  std::array<double, 3> finger_positions() const;  // counts 0 (open) .. 255 (closed)
  double scissor_position() const;                 // counts 0 (open) .. 255 (closed)
  std::array<int, 3> object_status() const;        // gDTA, gDTB, gDTC (0..3 as the manual)
  bool holding_object() const;  // at least two fingers stopped on an object while closing
  double grip_force_n() const;  // from the requested rFR of finger A; 0 if not holding
  std::uint8_t fault() const;   // gFLT
  // Forces the fingers open and clears any "object" state (the object slipped out). The fingers
  // then follow their request again from the open position on the next step().
  void release_object();
  // Fault injection (safety drills, tests): the gripper reports `code` as its fault status
  // (gFLT) and stops moving, as a real one does after an activation or interference fault,
  // until inject_fault(kFaultNone). E.g. 0x0D, the manual's "activation fault".
  void inject_fault(std::uint8_t code);

  // Fault codes (gFLT) this model raises.
  static constexpr std::uint8_t kFaultNone = 0x00;
  static constexpr std::uint8_t kFaultActivationDelayed = 0x05;  // action while activating
  static constexpr std::uint8_t kFaultModeChangeDelayed = 0x06;  // action while changing mode
  static constexpr std::uint8_t kFaultNotActivated = 0x07;       // action requested, rACT not set
  static constexpr std::uint8_t kFaultAutoReleaseInProgress = 0x0B;
  static constexpr std::uint8_t kFaultAutoReleaseCompleted = 0x0F;  // reset + activation needed

  // Scissor-axis position each mode puts the scissor at (without rICS). Basic is the manual's
  // example value (0x89); the others are this model's choice.
  static double scissor_position_for(GripperMode mode);

 private:
  enum class Phase { kReset, kActivating, kModeChange, kReady, kAutoRelease, kAutoReleaseDone };
  enum class Axis { kMoving, kAtRequest, kContactClosing };

  struct Request {
    double position;
    double speed;
    double force_n;
  };

  void process_requests_locked();
  void start_activation_locked();
  Request finger_request_locked(int finger) const;
  Request scissor_request_locked() const;
  double speed_for(std::uint8_t rsp) const;
  double force_for(std::uint8_t rfr) const;
  Axis move_axis(double& position, const Request& request, std::optional<double> contact,
                 double dt) const;
  void refresh_axes_locked();
  std::array<std::uint8_t, kByteCount> input_bytes_locked() const;
  bool holding_locked() const;

  RobotiqGripperOptions options_;
  mutable std::mutex mutex_;
  std::array<std::uint8_t, kByteCount> out_{};
  bool last_ract_ = false;  // rACT as last processed (edge detection)
  Phase phase_ = Phase::kReset;
  double phase_elapsed_s_ = 0.0;
  GripperMode mode_ = GripperMode::kBasic;
  GripperMode target_mode_ = GripperMode::kBasic;  // of a mode change or activation
  std::array<double, 3> fingers_{};
  double scissor_ = 0.0;
  std::array<double, 3> fingers_start_{};  // positions when activation / mode change started
  double scissor_start_ = 0.0;
  std::array<Axis, 3> finger_axis_{Axis::kAtRequest, Axis::kAtRequest, Axis::kAtRequest};
  Axis scissor_axis_ = Axis::kAtRequest;
  std::array<bool, 3> finger_moved_{};  // moved in the last step (for the current reading)
  bool scissor_moved_ = false;
  std::uint8_t latched_fault_ = kFaultNone;  // 0x07, 0x0F
  std::uint8_t injected_fault_ = kFaultNone;
};

}  // namespace drawerbench::sim
