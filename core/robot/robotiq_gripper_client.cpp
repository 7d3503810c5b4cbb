#include "core/robot/robotiq_gripper_client.hpp"

#include <modbus.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <thread>

namespace drawerbench::robot {

using Clock = std::chrono::steady_clock;
using Millis = std::chrono::milliseconds;

namespace {

constexpr int kRegisters = 8;

// Output byte 0 (action request) bits.
constexpr std::uint8_t kRact = 0x01;
constexpr std::uint8_t kRgto = 0x08;
constexpr int kRmodShift = 1;

std::string hex_byte(std::uint8_t v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02X", v);
  return buf;
}

std::string ms_text(Millis t) { return std::to_string(t.count()) + " ms"; }

const char* imc_text(int imc) {
  switch (imc) {
    case 0:
      return "reset or automatic release";
    case 1:
      return "activating";
    case 2:
      return "mode change";
    default:
      return "done";
  }
}

const char* sta_text(int sta) {
  switch (sta) {
    case 0:
      return "moving";
    case 1:
      return "one or two fingers stopped early";
    case 2:
      return "all fingers stopped early";
    default:
      return "all at request";
  }
}

void check_byte_argument(const char* name, int value) {
  if (value < 0 || value > 255) {
    throw std::invalid_argument("RobotiqGripperClient::move: " + std::string(name) + " " +
                                std::to_string(value) + " is outside 0..255");
  }
}

// libmodbus takes its timeouts as seconds + microseconds.
void set_response_timeout(modbus_t* ctx, Millis t) {
  const auto ms = std::max<long long>(t.count(), 1);
  modbus_set_response_timeout(ctx, static_cast<std::uint32_t>(ms / 1000),
                              static_cast<std::uint32_t>((ms % 1000) * 1000));
  modbus_set_byte_timeout(ctx, static_cast<std::uint32_t>(ms / 1000),
                          static_cast<std::uint32_t>((ms % 1000) * 1000));
}

bool is_modbus_exception(int err) { return err > MODBUS_ENOBASE && err <= EMBXGTAR; }

}  // namespace

std::string to_string(GraspMode mode) {
  switch (mode) {
    case GraspMode::kBasic:
      return "basic";
    case GraspMode::kPinch:
      return "pinch";
    case GraspMode::kWide:
      return "wide";
    case GraspMode::kScissor:
      return "scissor";
  }
  return "unknown";
}

std::string robotiq_fault_text(std::uint8_t code) {
  const std::string prefix = hex_byte(code);
  switch (code) {
    case 0x00:
      return prefix + ": no fault";
    case 0x05:
      return prefix + " (priority fault): action delayed, the activation must complete first";
    case 0x06:
      return prefix + " (priority fault): action delayed, the mode change must complete first";
    case 0x07:
      return prefix +
             " (priority fault): the activation bit must be set prior to action; call "
             "activate()";
    case 0x09:
      return prefix + " (minor fault): the communication chip is not ready (may be booting)";
    case 0x0A:
      return prefix +
             " (minor fault): mode change fault, interference on the scissor axis for "
             "less than 20 s";
    case 0x0B:
      return prefix + " (minor fault): automatic release in progress";
    case 0x0D:
      return prefix +
             " (major fault): activation fault; check for interference or another "
             "error, then reset and activate again";
    case 0x0E:
      return prefix +
             " (major fault): mode change fault, interference on the scissor axis for "
             "more than 20 s; reset and activate again";
    case 0x0F:
      return prefix + " (major fault): automatic release completed; reset and activate again";
    default:
      return prefix + ": fault code not listed in the Robotiq 3-Finger manual";
  }
}

bool robotiq_fault_is_major(std::uint8_t code) { return code >= 0x0C && code <= 0x0F; }

GripperStatus GripperStatus::decode(const std::array<std::uint8_t, 16>& in) {
  GripperStatus s;
  s.raw = in;
  s.activated = (in[0] & 0x01) != 0;
  s.mode = static_cast<GraspMode>((in[0] >> 1) & 0x03);
  s.go_to = (in[0] & 0x08) != 0;
  s.init_status = (in[0] >> 4) & 0x03;
  s.motion_status = (in[0] >> 6) & 0x03;
  s.fault = in[2];
  for (std::size_t i = 0; i < 3; ++i) {
    s.fingers[i] = AxisStatus{in[3 + 3 * i], in[4 + 3 * i], in[5 + 3 * i],
                              static_cast<AxisObject>((in[1] >> (2 * i)) & 0x03)};
  }
  s.scissor = AxisStatus{in[12], in[13], in[14], static_cast<AxisObject>((in[1] >> 6) & 0x03)};
  return s;
}

std::string GripperStatus::describe() const {
  const auto obj = [](const AxisStatus& a) { return std::to_string(static_cast<int>(a.object)); };
  const auto pos = [](const AxisStatus& a) { return std::to_string(a.position); };
  return "gACT " + std::to_string(activated ? 1 : 0) + ", gMOD " + to_string(mode) + ", gGTO " +
         std::to_string(go_to ? 1 : 0) + ", gIMC " + std::to_string(init_status) + " (" +
         imc_text(init_status) + "), gSTA " + std::to_string(motion_status) + " (" +
         sta_text(motion_status) + "), gDT A/B/C/S " + obj(fingers[0]) + "/" + obj(fingers[1]) +
         "/" + obj(fingers[2]) + "/" + obj(scissor) + ", positions A/B/C/S " + pos(fingers[0]) +
         "/" + pos(fingers[1]) + "/" + pos(fingers[2]) + "/" + pos(scissor) + ", gFLT " +
         robotiq_fault_text(fault);
}

// ---------------------------------------------------------------------------------------------
// Client

struct RobotiqGripperClient::Impl {
  modbus_t* ctx = nullptr;
  void close() {
    if (ctx == nullptr) return;
    modbus_close(ctx);
    modbus_free(ctx);
    ctx = nullptr;
  }
  ~Impl() { close(); }
};

RobotiqGripperClient::RobotiqGripperClient(RobotiqGripperClientOptions options)
    : options_(std::move(options)), impl_(std::make_unique<Impl>()) {
  if (options_.host.empty()) {
    throw std::invalid_argument("RobotiqGripperClientOptions: host is empty");
  }
  if (options_.unit_id < 0 || options_.unit_id > 255) {
    throw std::invalid_argument("RobotiqGripperClientOptions: unit_id must be in 0..255");
  }
  if (options_.response_timeout.count() <= 0 || options_.connect_timeout.count() <= 0) {
    throw std::invalid_argument("RobotiqGripperClientOptions: timeouts must be positive");
  }
  if (options_.command_interval.count() < 0 || options_.poll_interval.count() < 0) {
    throw std::invalid_argument("RobotiqGripperClientOptions: intervals must not be negative");
  }
  endpoint_ = options_.host + ":" + std::to_string(options_.port);
}

RobotiqGripperClient::~RobotiqGripperClient() = default;

bool RobotiqGripperClient::connected() const {
  std::lock_guard lock(mutex_);
  return impl_->ctx != nullptr;
}

GraspMode RobotiqGripperClient::mode() const {
  std::lock_guard lock(mutex_);
  return mode_;
}

void RobotiqGripperClient::disconnect() {
  std::lock_guard lock(mutex_);
  impl_->close();
}

void RobotiqGripperClient::connect() {
  std::lock_guard lock(mutex_);
  impl_->close();
  const std::string where = "Robotiq gripper at " + endpoint_;
  const std::string service = std::to_string(options_.port);
  modbus_t* ctx = modbus_new_tcp_pi(options_.host.c_str(), service.c_str());
  if (ctx == nullptr) {
    throw GripperError(GripperError::Kind::kConnect,
                       where + ": cannot create a Modbus TCP context (" + modbus_strerror(errno) +
                           "); check the host name");
  }
  modbus_set_slave(ctx, options_.unit_id);
  // libmodbus bounds its non-blocking connect with the response timeout.
  set_response_timeout(ctx, options_.connect_timeout);
  if (modbus_connect(ctx) == -1) {
    const int err = errno;
    modbus_free(ctx);
    const std::string cause = err == ETIMEDOUT
                                  ? "no answer within " + ms_text(options_.connect_timeout)
                                  : std::string(modbus_strerror(err));
    throw GripperError(GripperError::Kind::kConnect,
                       where + ": connection failed (" + cause +
                           "); is the gripper powered and on this network, and are the address "
                           "and port right (the gripper's default is 192.168.1.11:502)?");
  }
  set_response_timeout(ctx, options_.response_timeout);
  impl_->ctx = ctx;
  // A first reading proves the peer speaks Modbus as a gripper, and seeds the output bytes from
  // what the gripper is doing, so the first command does not reset an activated gripper.
  const GripperStatus s = read_status_locked();
  out_ = {};
  if (s.activated) {
    out_[0] = static_cast<std::uint8_t>(kRact | (static_cast<int>(s.mode) << kRmodShift) |
                                        (s.go_to ? kRgto : 0));
    mode_ = s.mode;
    for (int f = 0; f < 3; ++f) out_[3 + 3 * f] = s.fingers[0].requested;
  }
}

void RobotiqGripperClient::ensure_connected_locked() const {
  if (impl_->ctx == nullptr) {
    throw GripperError(GripperError::Kind::kNotConnected,
                       "Robotiq gripper client for " + endpoint_ +
                           " is not connected; call connect() first (a transport error closes "
                           "the connection)");
  }
}

void RobotiqGripperClient::pace_locked() {
  const auto next = last_request_ + options_.command_interval;
  if (Clock::now() < next) std::this_thread::sleep_until(next);
}

void RobotiqGripperClient::fail_transport_locked(const std::string& what, int err) {
  const std::string where = "Robotiq gripper at " + endpoint_ + ": " + what;
  if (is_modbus_exception(err)) {
    // The peer answered in step: the connection stays usable.
    std::string hint = "; is unit id " + std::to_string(options_.unit_id) + " right (gripper: 2)?";
    throw GripperError(
        GripperError::Kind::kProtocol,
        where + " was refused with a Modbus exception (" + modbus_strerror(err) + ")" + hint);
  }
  impl_->close();  // a late or garbled answer would otherwise be taken for the next one
  if (err == ETIMEDOUT) {
    throw GripperError(GripperError::Kind::kTimeout,
                       where + ": no answer within " + ms_text(options_.response_timeout) +
                           "; is this the gripper's Modbus TCP port with unit id " +
                           std::to_string(options_.unit_id) +
                           "? (connection closed; call connect() again)");
  }
  if (err == EMBBADDATA || err == EMBBADCRC || err == EMBBADEXC || err == EMBMDATA ||
      err == EMBBADSLAVE || err == EMBUNKEXC) {
    throw GripperError(GripperError::Kind::kProtocol,
                       where + ": the answer is not a valid Modbus reply (" + modbus_strerror(err) +
                           "); is this the gripper's Modbus TCP port? (connection closed)");
  }
  throw GripperError(GripperError::Kind::kConnect,
                     where + ": connection lost (" + modbus_strerror(err) +
                         "); is the gripper still powered and reachable? (connection closed; "
                         "call connect() again)");
}

void RobotiqGripperClient::write_outputs_locked() {
  ensure_connected_locked();
  std::array<std::uint16_t, kRegisters> regs{};
  for (int r = 0; r < kRegisters; ++r) {
    regs[r] = static_cast<std::uint16_t>((out_[2 * r] << 8) | out_[2 * r + 1]);
  }
  pace_locked();
  const int rc = modbus_write_registers(impl_->ctx, 0, kRegisters, regs.data());
  last_request_ = Clock::now();
  if (rc != kRegisters) fail_transport_locked("writing the output registers", errno);
}

GripperStatus RobotiqGripperClient::read_status_locked() {
  ensure_connected_locked();
  std::array<std::uint16_t, kRegisters> regs{};
  pace_locked();
  const int rc = modbus_read_input_registers(impl_->ctx, 0, kRegisters, regs.data());
  last_request_ = Clock::now();
  if (rc != kRegisters) fail_transport_locked("reading the status registers", errno);
  std::array<std::uint8_t, 16> in{};
  for (int r = 0; r < kRegisters; ++r) {
    in[2 * r] = static_cast<std::uint8_t>(regs[r] >> 8);
    in[2 * r + 1] = static_cast<std::uint8_t>(regs[r] & 0xFF);
  }
  return GripperStatus::decode(in);
}

template <typename Done>
GripperStatus RobotiqGripperClient::wait_locked(Millis timeout, const std::string& what,
                                                Done done) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    const GripperStatus s = read_status_locked();
    if (done(s)) return s;
    if (Clock::now() >= deadline) {
      throw GripperError(GripperError::Kind::kTimeout, "Robotiq gripper at " + endpoint_ + ": " +
                                                           what + " did not finish within " +
                                                           ms_text(timeout) +
                                                           "; last status: " + s.describe());
    }
    std::this_thread::sleep_for(
        std::min<Clock::duration>(options_.poll_interval, deadline - Clock::now()));
  }
}

GripperStatus RobotiqGripperClient::status() {
  std::lock_guard lock(mutex_);
  return read_status_locked();
}

void RobotiqGripperClient::activate(Millis timeout) {
  std::lock_guard lock(mutex_);
  const std::string where = "Robotiq gripper at " + endpoint_;
  const GripperStatus first = read_status_locked();
  const bool faulted = robotiq_fault_is_major(first.fault) || first.fault == 0x0B;
  if (first.ready() && !faulted) {
    mode_ = first.mode;
    return;
  }
  if (first.activated || faulted) {
    // rACT must fall before it rises again: a major fault or an automatic release clears only
    // with a reset followed by an activation.
    out_ = {};
    write_outputs_locked();
    wait_locked(timeout, "the reset before activation",
                [](const GripperStatus& s) { return !s.activated && s.init_status == 0; });
  }
  out_ = {};
  out_[0] = static_cast<std::uint8_t>(kRact | (static_cast<int>(mode_) << kRmodShift));
  write_outputs_locked();
  const GraspMode mode = mode_;
  wait_locked(timeout, "the activation", [&](const GripperStatus& s) {
    if (robotiq_fault_is_major(s.fault)) {
      throw GripperError(GripperError::Kind::kFault,
                         where + ": activation failed: " + robotiq_fault_text(s.fault) +
                             "; status: " + s.describe(),
                         s.fault);
    }
    return s.ready() && s.mode == mode;
  });
}

void RobotiqGripperClient::reset() {
  std::lock_guard lock(mutex_);
  out_ = {};
  write_outputs_locked();
}

void RobotiqGripperClient::set_mode(GraspMode mode, Millis timeout) {
  std::lock_guard lock(mutex_);
  const std::string where = "Robotiq gripper at " + endpoint_;
  const GripperStatus first = read_status_locked();
  if (!first.ready()) {
    throw GripperError(GripperError::Kind::kFault,
                       where + ": set_mode(" + to_string(mode) +
                           ") needs an activated gripper; call activate() first (status: " +
                           first.describe() + ")",
                       first.fault);
  }
  if (first.mode == mode) {  // gIMC = 3 with this mode: nothing to change
    mode_ = mode;
    return;
  }
  // A mode change happens on rGTO = 1: the fingers open, the scissor moves, then the fingers go
  // to the position request again.
  mode_ = mode;
  out_[0] = static_cast<std::uint8_t>(kRact | (static_cast<int>(mode) << kRmodShift) | kRgto);
  write_outputs_locked();
  const std::uint8_t requested = out_[3];
  wait_locked(timeout, "the change to " + to_string(mode) + " mode", [&](const GripperStatus& s) {
    if (s.fault != 0 && s.fault != 0x06 && s.fault != 0x05) {
      throw GripperError(GripperError::Kind::kFault,
                         where + ": mode change failed: " + robotiq_fault_text(s.fault) +
                             "; status: " + s.describe(),
                         s.fault);
    }
    return s.ready() && s.mode == mode && s.go_to && s.motion_status != 0 &&
           s.fingers[0].requested == requested;
  });
}

void RobotiqGripperClient::move(int position, int speed, int force) {
  check_byte_argument("position", position);
  check_byte_argument("speed", speed);
  check_byte_argument("force", force);
  std::lock_guard lock(mutex_);
  ensure_connected_locked();
  // rACT as last written: a move before activate() reaches the gripper, which answers with
  // fault 0x07 (wait_until_stopped() reports it) rather than being guessed at here.
  const std::uint8_t ract = out_[0] & kRact;
  out_[0] = static_cast<std::uint8_t>(ract | (static_cast<int>(mode_) << kRmodShift) | kRgto);
  out_[1] = 0;  // no individual finger or scissor control: every finger follows finger A
  for (int f = 0; f < 3; ++f) {
    out_[3 + 3 * f] = static_cast<std::uint8_t>(position);
    out_[4 + 3 * f] = static_cast<std::uint8_t>(speed);
    out_[5 + 3 * f] = static_cast<std::uint8_t>(force);
  }
  write_outputs_locked();
}

void RobotiqGripperClient::stop() {
  std::lock_guard lock(mutex_);
  out_[0] = static_cast<std::uint8_t>(out_[0] & ~kRgto);
  write_outputs_locked();
}

GripResult RobotiqGripperClient::wait_until_stopped(Millis timeout) {
  std::lock_guard lock(mutex_);
  const std::string where = "Robotiq gripper at " + endpoint_;
  const bool acting = (out_[0] & kRgto) != 0;
  const std::uint8_t requested = out_[3];
  const auto check_fault = [&](const GripperStatus& s) {
    // 0x05 and 0x06 only delay the action; anything else means it will not happen.
    if (s.fault != 0 && s.fault != 0x05 && s.fault != 0x06) {
      throw GripperError(GripperError::Kind::kFault,
                         where + ": the motion failed: " + robotiq_fault_text(s.fault) +
                             "; status: " + s.describe(),
                         s.fault);
    }
  };
  const GripperStatus s = acting ? wait_locked(timeout, "the motion",
                                               [&](const GripperStatus& st) {
                                                 check_fault(st);
                                                 // The request echo proves the reading is newer
                                                 // than the command.
                                                 return st.go_to && st.motion_status != 0 &&
                                                        st.fingers[0].requested == requested;
                                               })
                                 : read_status_locked();  // stopped (rGTO = 0): nothing moves
  if (!acting) check_fault(s);
  GripResult result;
  result.status = s;
  int closing_contacts = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    const AxisObject o = s.fingers[i].object;
    result.stopped_on_object[i] =
        o == AxisObject::kContactClosing || o == AxisObject::kContactOpening;
    if (o == AxisObject::kContactClosing) ++closing_contacts;
    result.positions[i] = s.fingers[i].position;
  }
  result.object_held = closing_contacts >= 2;
  return result;
}

}  // namespace drawerbench::robot
