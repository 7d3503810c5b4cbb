#include "core/sim/devices/robotiq_gripper.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace drawerbench::sim {

namespace {

// Output (request) bytes.
constexpr int kActionRequest = 0;   // rACT | rMOD << 1 | rGTO << 3 | rATR << 4
constexpr int kGripperOptions = 1;  // rGLV | rICF << 2 | rICS << 3
constexpr int kFingerA = 3;         // rPRA, rSPA, rFRA; B at 6, C at 9, scissor at 12
constexpr int kScissor = 12;

// Input (status) bytes.
constexpr int kGripperStatus = 0;  // gACT | gMOD << 1 | gGTO << 3 | gIMC << 4 | gSTA << 6
constexpr int kObjectStatus = 1;   // gDTA | gDTB << 2 | gDTC << 4 | gDTS << 6
constexpr int kFaultStatus = 2;    // gFLT

// Finger current (gCU) while an axis moves freely, about 120 mA at 0.1 * gCU mA per count (the
// manual's examples read 0x0B..0x10 during motion).
constexpr std::uint8_t kMovingCurrent = 0x0C;

// Timers end when their time is reached within this tolerance, so that N steps of dt end a
// phase of N * dt despite rounding in the sum.
constexpr double kTimeEpsilon = 1e-9;

constexpr double kMaxCount = 255.0;

std::uint8_t to_count_byte(double position) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(position, 0.0, kMaxCount)));
}

void check_range(int start, int count, int size, const char* what) {
  if (count < 0 || start < 0 || start > size || count > size - start) {
    throw std::out_of_range(std::string("RobotiqGripper: ") + what + " [" + std::to_string(start) +
                            ", " + std::to_string(start) + "+" + std::to_string(count) +
                            ") is outside 0.." + std::to_string(size - 1));
  }
}

}  // namespace

RobotiqGripper::RobotiqGripper(RobotiqGripperOptions options) : options_(options) {
  const auto finite_non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!finite_non_negative(options_.activation_time_s) ||
      !finite_non_negative(options_.mode_change_time_s)) {
    throw std::invalid_argument(
        "RobotiqGripperOptions: activation_time_s and mode_change_time_s must be finite and >= 0");
  }
  if (!std::isfinite(options_.min_speed_counts_per_s) ||
      !std::isfinite(options_.max_speed_counts_per_s) || options_.min_speed_counts_per_s <= 0.0 ||
      options_.max_speed_counts_per_s < options_.min_speed_counts_per_s) {
    throw std::invalid_argument(
        "RobotiqGripperOptions: need 0 < min_speed_counts_per_s <= max_speed_counts_per_s");
  }
  if (!finite_non_negative(options_.min_force_n) || !std::isfinite(options_.max_force_n) ||
      options_.max_force_n < options_.min_force_n || options_.max_force_n <= 0.0) {
    throw std::invalid_argument(
        "RobotiqGripperOptions: need 0 <= min_force_n <= max_force_n, max_force_n > 0");
  }
  scissor_ = scissor_position_for(GripperMode::kBasic);
}

double RobotiqGripper::scissor_position_for(GripperMode mode) {
  switch (mode) {
    case GripperMode::kBasic:
      return 137.0;  // 0x89, the manual's example readings in basic mode
    case GripperMode::kPinch:
      return 220.0;  // fingers B and C turned towards each other
    case GripperMode::kWide:
      return 30.0;  // fingers B and C spread
    case GripperMode::kScissor:
      return 0.0;  // scissor opened, ready to close on the object
  }
  return 137.0;
}

// ---------------------------------------------------------------------------------------------
// Modbus side

void RobotiqGripper::write_output_registers(int start, const std::uint16_t* values, int count) {
  check_range(start, count, kRegisterCount, "output registers");
  if (count > 0 && values == nullptr) {
    throw std::invalid_argument("RobotiqGripper::write_output_registers: values is null");
  }
  std::lock_guard lock(mutex_);
  for (int i = 0; i < count; ++i) {
    const auto r = static_cast<std::size_t>(start + i);
    out_[2 * r] = static_cast<std::uint8_t>(values[i] >> 8);
    out_[2 * r + 1] = static_cast<std::uint8_t>(values[i] & 0xFF);
  }
  process_requests_locked();
}

void RobotiqGripper::write_output_bytes(int start, const std::uint8_t* values, int count) {
  check_range(start, count, kByteCount, "output bytes");
  if (count > 0 && values == nullptr) {
    throw std::invalid_argument("RobotiqGripper::write_output_bytes: values is null");
  }
  std::lock_guard lock(mutex_);
  std::copy(values, values + count, out_.begin() + start);
  process_requests_locked();
}

std::array<std::uint8_t, RobotiqGripper::kByteCount> RobotiqGripper::output_bytes() const {
  std::lock_guard lock(mutex_);
  return out_;
}

std::array<std::uint8_t, RobotiqGripper::kByteCount> RobotiqGripper::input_bytes() const {
  std::lock_guard lock(mutex_);
  return input_bytes_locked();
}

namespace {
std::array<std::uint16_t, RobotiqGripper::kRegisterCount> to_registers(
    const std::array<std::uint8_t, RobotiqGripper::kByteCount>& bytes) {
  std::array<std::uint16_t, RobotiqGripper::kRegisterCount> regs{};
  for (std::size_t r = 0; r < regs.size(); ++r) {
    regs[r] = static_cast<std::uint16_t>((bytes[2 * r] << 8) | bytes[2 * r + 1]);
  }
  return regs;
}
}  // namespace

std::array<std::uint16_t, RobotiqGripper::kRegisterCount> RobotiqGripper::output_registers() const {
  return to_registers(output_bytes());
}

std::array<std::uint16_t, RobotiqGripper::kRegisterCount> RobotiqGripper::input_registers() const {
  return to_registers(input_bytes());
}

// ---------------------------------------------------------------------------------------------
// Requests and the state machine

double RobotiqGripper::speed_for(std::uint8_t rsp) const {
  return options_.min_speed_counts_per_s +
         (options_.max_speed_counts_per_s - options_.min_speed_counts_per_s) * rsp / kMaxCount;
}

double RobotiqGripper::force_for(std::uint8_t rfr) const {
  return options_.min_force_n + (options_.max_force_n - options_.min_force_n) * rfr / kMaxCount;
}

RobotiqGripper::Request RobotiqGripper::finger_request_locked(int finger) const {
  const bool individual = (out_[kGripperOptions] >> 2) & 1;  // rICF
  const int base = individual ? kFingerA + 3 * finger : kFingerA;
  const auto b = static_cast<std::size_t>(base);
  return {static_cast<double>(out_[b]), speed_for(out_[b + 1]), force_for(out_[b + 2])};
}

RobotiqGripper::Request RobotiqGripper::scissor_request_locked() const {
  const bool individual_scissor = (out_[kGripperOptions] >> 3) & 1;  // rICS
  if (individual_scissor) {
    return {static_cast<double>(out_[kScissor]), speed_for(out_[kScissor + 1]),
            force_for(out_[kScissor + 2])};
  }
  if (mode_ == GripperMode::kScissor) {
    // In scissor mode the scissor axis does the grip, commanded by the general (finger A) bytes.
    return {static_cast<double>(out_[kFingerA]), speed_for(out_[kFingerA + 1]),
            force_for(out_[kFingerA + 2])};
  }
  return {scissor_position_for(mode_), options_.max_speed_counts_per_s, options_.max_force_n};
}

void RobotiqGripper::start_activation_locked() {
  phase_ = Phase::kActivating;
  phase_elapsed_s_ = 0.0;
  latched_fault_ = kFaultNone;  // "activation bit must be set prior to action" clears here
  target_mode_ = static_cast<GripperMode>((out_[kActionRequest] >> 1) & 3);
  fingers_start_ = fingers_;
  scissor_start_ = scissor_;
  finger_axis_ = {Axis::kMoving, Axis::kMoving, Axis::kMoving};
  scissor_axis_ = Axis::kMoving;
}

void RobotiqGripper::process_requests_locked() {
  const std::uint8_t action = out_[kActionRequest];
  const bool ract = action & 1;
  const auto rmod = static_cast<GripperMode>((action >> 1) & 3);
  const bool rgto = (action >> 3) & 1;
  const bool ratr = (action >> 4) & 1;
  const bool rics = (out_[kGripperOptions] >> 3) & 1;
  const bool rising = ract && !last_ract_;
  last_ract_ = ract;

  // Automatic release overrides everything; only a reset (rACT = 0, rATR = 0) ends it.
  if (ratr) {
    if (phase_ != Phase::kAutoRelease && phase_ != Phase::kAutoReleaseDone) {
      phase_ = Phase::kAutoRelease;
      phase_elapsed_s_ = 0.0;
      finger_axis_ = {Axis::kMoving, Axis::kMoving, Axis::kMoving};
    }
    return;
  }
  if ((phase_ == Phase::kAutoRelease || phase_ == Phase::kAutoReleaseDone) && ract) return;

  if (!ract) {
    if (phase_ != Phase::kReset) {
      phase_ = Phase::kReset;  // fingers hold where they are; status reads 0
      phase_elapsed_s_ = 0.0;
      latched_fault_ = kFaultNone;
    }
    if (rgto) latched_fault_ = kFaultNotActivated;
    return;
  }

  if (rising || phase_ == Phase::kReset) {
    start_activation_locked();
    return;
  }

  if (phase_ == Phase::kReady && rgto && !rics && rmod != mode_) {
    phase_ = Phase::kModeChange;
    phase_elapsed_s_ = 0.0;
    target_mode_ = rmod;
    fingers_start_ = fingers_;
    scissor_start_ = scissor_;
    finger_axis_ = {Axis::kMoving, Axis::kMoving, Axis::kMoving};
    scissor_axis_ = Axis::kMoving;
    return;
  }

  // A stopped gripper (rGTO = 0) keeps its axes' state (and any object) until it acts again.
  if (phase_ == Phase::kReady && rgto) refresh_axes_locked();
}

RobotiqGripper::Axis RobotiqGripper::move_axis(double& position, const Request& request,
                                               std::optional<double> contact, double dt) const {
  if (position < request.position) {  // closing
    const bool blocked = contact.has_value() && *contact < request.position;
    const double limit = blocked ? std::max(position, *contact) : request.position;
    position = std::min(position + request.speed * dt, limit);
    if (blocked && position >= limit) return Axis::kContactClosing;
    return position >= request.position ? Axis::kAtRequest : Axis::kMoving;
  }
  if (position > request.position) {  // opening: nothing is in the way (not modelled)
    position = std::max(position - request.speed * dt, request.position);
    return position <= request.position ? Axis::kAtRequest : Axis::kMoving;
  }
  return Axis::kAtRequest;
}

// Re-classifies the axes against the current request without moving them, so that a new
// request reads "moving" at once rather than after the next step. Contacts are taken from the
// fingers' current state: a finger already stopped on an object stays stopped if the request
// still closes past it.
void RobotiqGripper::refresh_axes_locked() {
  const bool scissor_mode = mode_ == GripperMode::kScissor && !((out_[kGripperOptions] >> 3) & 1);
  for (int i = 0; i < 3; ++i) {
    const auto f = static_cast<std::size_t>(i);
    if (scissor_mode) {
      finger_axis_[f] = Axis::kAtRequest;
      continue;
    }
    const Request r = finger_request_locked(i);
    std::optional<double> contact;
    if (finger_axis_[f] == Axis::kContactClosing) contact = fingers_[f];
    double p = fingers_[f];
    finger_axis_[f] = move_axis(p, r, contact, 0.0);
  }
  const Request s = scissor_request_locked();
  double p = scissor_;
  scissor_axis_ = move_axis(p, s, std::nullopt, 0.0);
}

void RobotiqGripper::step(double dt, const std::array<std::optional<double>, 3>& contact_at) {
  if (!std::isfinite(dt) || dt < 0.0) {
    throw std::invalid_argument("RobotiqGripper::step: dt must be finite and >= 0");
  }
  std::array<std::optional<double>, 3> contacts{};
  for (std::size_t i = 0; i < 3; ++i) {
    if (!contact_at[i]) continue;
    if (!std::isfinite(*contact_at[i])) {
      throw std::invalid_argument("RobotiqGripper::step: contact_at must be finite");
    }
    contacts[i] = std::clamp(*contact_at[i], 0.0, kMaxCount);
  }

  std::lock_guard lock(mutex_);
  if (injected_fault_ != kFaultNone) return;  // a faulted gripper holds still
  process_requests_locked();
  const auto before = fingers_;
  const double scissor_before = scissor_;
  const std::uint8_t action = out_[kActionRequest];
  const bool rgto = (action >> 3) & 1;

  switch (phase_) {
    case Phase::kReset:
    case Phase::kAutoReleaseDone:
      break;
    case Phase::kActivating:
    case Phase::kModeChange: {
      // Fingers open fully and the scissor goes to the (new) mode's position over the phase.
      const double duration =
          phase_ == Phase::kActivating ? options_.activation_time_s : options_.mode_change_time_s;
      phase_elapsed_s_ += dt;
      const bool done = phase_elapsed_s_ + kTimeEpsilon >= duration;
      const double frac = done ? 1.0 : phase_elapsed_s_ / duration;
      const bool rics = (out_[kGripperOptions] >> 3) & 1;
      const double scissor_target = rics && phase_ == Phase::kActivating
                                        ? scissor_start_
                                        : scissor_position_for(target_mode_);
      for (std::size_t i = 0; i < 3; ++i) fingers_[i] = fingers_start_[i] * (1.0 - frac);
      scissor_ = scissor_start_ + (scissor_target - scissor_start_) * frac;
      if (done) {
        // A mode requested meanwhile (rMOD changed during the phase) starts a mode change on
        // the next step, as any other.
        mode_ = target_mode_;
        phase_ = Phase::kReady;
        phase_elapsed_s_ = 0.0;
        refresh_axes_locked();
      }
      break;
    }
    case Phase::kReady: {
      if (!rgto) break;  // stopped: the fingers hold (and keep any object)
      const bool scissor_mode =
          mode_ == GripperMode::kScissor && !((out_[kGripperOptions] >> 3) & 1);
      for (int i = 0; i < 3; ++i) {
        const auto f = static_cast<std::size_t>(i);
        if (scissor_mode) {
          finger_axis_[f] = Axis::kAtRequest;  // the fingers hold; the scissor grips
          continue;
        }
        finger_axis_[f] = move_axis(fingers_[f], finger_request_locked(i), contacts[f], dt);
      }
      scissor_axis_ = move_axis(scissor_, scissor_request_locked(), std::nullopt, dt);
      break;
    }
    case Phase::kAutoRelease: {
      // Opens every finger slowly (minimum speed) to the fully open stop.
      bool all_open = true;
      for (std::size_t i = 0; i < 3; ++i) {
        fingers_[i] = std::max(0.0, fingers_[i] - options_.min_speed_counts_per_s * dt);
        finger_axis_[i] = fingers_[i] > 0.0 ? Axis::kMoving : Axis::kAtRequest;
        all_open = all_open && fingers_[i] <= 0.0;
      }
      if (all_open) phase_ = Phase::kAutoReleaseDone;
      break;
    }
  }

  for (std::size_t i = 0; i < 3; ++i) finger_moved_[i] = fingers_[i] != before[i];
  scissor_moved_ = scissor_ != scissor_before;
}

// ---------------------------------------------------------------------------------------------
// Status

bool RobotiqGripper::holding_locked() const {
  return std::count(finger_axis_.begin(), finger_axis_.end(), Axis::kContactClosing) >= 2;
}

std::array<std::uint8_t, RobotiqGripper::kByteCount> RobotiqGripper::input_bytes_locked() const {
  std::array<std::uint8_t, kByteCount> in{};
  const std::uint8_t action = out_[kActionRequest];
  const bool ract = action & 1;
  const int rmod = (action >> 1) & 3;
  const bool rgto = (action >> 3) & 1;
  const bool rics = (out_[kGripperOptions] >> 3) & 1;
  const bool ready = phase_ == Phase::kReady;
  const bool acting = ready && rgto;  // object and motion status are meaningful

  int imc = 0;
  switch (phase_) {
    case Phase::kReset:
    case Phase::kAutoRelease:
    case Phase::kAutoReleaseDone:
      imc = 0;
      break;
    case Phase::kActivating:
      imc = 1;
      break;
    case Phase::kModeChange:
      imc = 2;
      break;
    case Phase::kReady:
      imc = 3;
      break;
  }

  const auto detection = [&](Axis a) -> int {
    if (!acting) return 0;
    switch (a) {
      case Axis::kMoving:
        return 0;
      case Axis::kContactClosing:
        return 2;
      case Axis::kAtRequest:
        return 3;
    }
    return 0;
  };

  int sta = 0;
  if (acting) {
    const bool scissor_mode = mode_ == GripperMode::kScissor && !rics;
    if (scissor_mode) {
      sta = scissor_axis_ == Axis::kMoving ? 0 : (scissor_axis_ == Axis::kContactClosing ? 2 : 3);
    } else if (std::count(finger_axis_.begin(), finger_axis_.end(), Axis::kMoving) > 0) {
      sta = 0;
    } else {
      const auto early =
          std::count(finger_axis_.begin(), finger_axis_.end(), Axis::kContactClosing);
      sta = early == 0 ? 3 : (early == 3 ? 2 : 1);
    }
  }

  in[kGripperStatus] =
      static_cast<std::uint8_t>((ract ? 1 : 0) | ((ract ? rmod : 0) << 1) |
                                ((ready && rgto ? 1 : 0) << 3) | (imc << 4) | (sta << 6));
  in[kObjectStatus] = static_cast<std::uint8_t>(
      detection(finger_axis_[0]) | (detection(finger_axis_[1]) << 2) |
      (detection(finger_axis_[2]) << 4) | (detection(scissor_axis_) << 6));

  std::uint8_t fault = kFaultNone;
  if (injected_fault_ != kFaultNone) {
    fault = injected_fault_;
  } else if (phase_ == Phase::kAutoRelease) {
    fault = kFaultAutoReleaseInProgress;
  } else if (phase_ == Phase::kAutoReleaseDone) {
    fault = kFaultAutoReleaseCompleted;
  } else if (latched_fault_ != kFaultNone) {
    fault = latched_fault_;
  } else if (phase_ == Phase::kActivating && rgto) {
    fault = kFaultActivationDelayed;
  } else if (phase_ == Phase::kModeChange && rgto) {
    fault = kFaultModeChangeDelayed;
  }
  in[kFaultStatus] = fault;

  const auto current = [&](Axis a, bool moved, std::uint8_t rfr) -> std::uint8_t {
    if (moved && a == Axis::kMoving) return kMovingCurrent;  // still on its way
    if (acting && a == Axis::kContactClosing) {
      // Proportional to the grip force the finger applies.
      return static_cast<std::uint8_t>(
          std::lround(std::clamp(force_for(rfr) / options_.max_force_n, 0.0, 1.0) * kMaxCount));
    }
    return 0;
  };
  const bool individual = (out_[kGripperOptions] >> 2) & 1;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::size_t b = static_cast<std::size_t>(kFingerA) + 3 * i;
    const std::size_t force_byte = individual ? b + 2 : static_cast<std::size_t>(kFingerA + 2);
    in[b] = out_[b];  // gPRx: echo of rPRx as written (the manual's examples echo rPRB, rPRC)
    in[b + 1] = to_count_byte(fingers_[i]);
    in[b + 2] = current(finger_axis_[i], finger_moved_[i], out_[force_byte]);
  }
  const std::size_t s = kScissor;
  const std::size_t scissor_force_byte = rics ? s + 2 : static_cast<std::size_t>(kFingerA + 2);
  in[s] = out_[s];
  in[s + 1] = to_count_byte(scissor_);
  in[s + 2] = current(scissor_axis_, scissor_moved_, out_[scissor_force_byte]);
  in[15] = 0;  // reserved
  return in;
}

bool RobotiqGripper::activated() const {
  std::lock_guard lock(mutex_);
  return (out_[kActionRequest] & 1) && phase_ == Phase::kReady;
}

GripperMode RobotiqGripper::mode() const {
  std::lock_guard lock(mutex_);
  return mode_;
}

std::array<double, 3> RobotiqGripper::finger_positions() const {
  std::lock_guard lock(mutex_);
  return fingers_;
}

double RobotiqGripper::scissor_position() const {
  std::lock_guard lock(mutex_);
  return scissor_;
}

std::array<int, 3> RobotiqGripper::object_status() const {
  std::lock_guard lock(mutex_);
  const std::uint8_t b = input_bytes_locked()[kObjectStatus];
  return {b & 3, (b >> 2) & 3, (b >> 4) & 3};
}

bool RobotiqGripper::holding_object() const {
  std::lock_guard lock(mutex_);
  return holding_locked();
}

double RobotiqGripper::grip_force_n() const {
  std::lock_guard lock(mutex_);
  return holding_locked() ? force_for(out_[kFingerA + 2]) : 0.0;
}

std::uint8_t RobotiqGripper::fault() const {
  std::lock_guard lock(mutex_);
  return input_bytes_locked()[kFaultStatus];
}

void RobotiqGripper::inject_fault(std::uint8_t code) {
  std::lock_guard lock(mutex_);
  injected_fault_ = code;
}

void RobotiqGripper::release_object() {
  std::lock_guard lock(mutex_);
  fingers_ = {0.0, 0.0, 0.0};
  finger_moved_ = {false, false, false};
  for (auto& a : finger_axis_) {
    if (a == Axis::kContactClosing) a = Axis::kMoving;
  }
  if (phase_ == Phase::kReady) refresh_axes_locked();
}

}  // namespace drawerbench::sim
