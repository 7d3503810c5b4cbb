#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

namespace drawerbench::robot {

// Grasping modes (rMOD / gMOD).
enum class GraspMode : int { kBasic = 0, kPinch = 1, kWide = 2, kScissor = 3 };
std::string to_string(GraspMode mode);

// gDTA/B/C/S: what an axis is doing (meaningful while gGTO = 1).
enum class AxisObject : int {
  kMoving = 0,
  kContactOpening = 1,  // stopped on an object while opening
  kContactClosing = 2,  // stopped on an object while closing
  kAtRequest = 3,       // reached the requested position, no object
};

// The gripper's fault code (gFLT) as the Robotiq 3-Finger manual describes it, e.g.
// "0x07 (priority fault): the activation bit must be set prior to action; call activate()".
std::string robotiq_fault_text(std::uint8_t code);
// Major faults (0x0D..0x0F) need a reset and a new activation; priority faults (0x05..0x07)
// only mean the action waits or was refused.
bool robotiq_fault_is_major(std::uint8_t code);

struct AxisStatus {
  std::uint8_t requested = 0;  // echo of the position request (gPR*)
  std::uint8_t position = 0;   // gPO*, 0 open .. 255 closed
  std::uint8_t current = 0;    // gCU*, about 10 mA per count
  AxisObject object = AxisObject::kMoving;
};

// The 16 input bytes, decoded.
struct GripperStatus {
  std::array<std::uint8_t, 16> raw{};
  bool activated = false;  // gACT
  GraspMode mode = GraspMode::kBasic;
  bool go_to = false;      // gGTO: an action is in progress or held
  int init_status = 0;     // gIMC: 0 reset / automatic release, 1 activating, 2 mode change, 3 done
  int motion_status = 0;   // gSTA: 0 moving, 1 one or two fingers stopped early, 2 all stopped
                           // early, 3 all at request
  std::uint8_t fault = 0;  // gFLT
  std::array<AxisStatus, 3> fingers{};  // A, B, C
  AxisStatus scissor{};

  // gACT = 1 and gIMC = 3: activated, no mode change under way.
  bool ready() const { return activated && init_status == 3; }
  // One line for error messages and logs: "gACT 1 gMOD pinch gGTO 1 gIMC 3 gSTA 3 ...".
  std::string describe() const;
  static GripperStatus decode(const std::array<std::uint8_t, 16>& input_bytes);
};

struct GripResult {
  std::array<bool, 3> stopped_on_object{};  // fingers A, B, C (gDT = 1 or 2)
  bool object_held = false;                 // at least two fingers stopped while closing
  std::array<std::uint8_t, 3> positions{};  // final gPOA, gPOB, gPOC
  GripperStatus status;                     // the reading the wait ended on
};

// A gripper operation failed: connection, timeout, a fault the gripper reported, or a peer that
// does not answer as a Robotiq gripper would. The message names host:port, what was seen and the
// fix.
class GripperError : public std::runtime_error {
 public:
  enum class Kind { kConnect, kTimeout, kProtocol, kFault, kNotConnected };
  GripperError(Kind kind, const std::string& message, std::uint8_t fault = 0)
      : std::runtime_error(message), kind_(kind), fault_(fault) {}
  Kind kind() const noexcept { return kind_; }
  std::uint8_t fault() const noexcept { return fault_; }  // gFLT for kFault, else 0

 private:
  Kind kind_;
  std::uint8_t fault_;
};

struct RobotiqGripperClientOptions {
  std::string host = "192.168.1.11";  // the gripper's default address
  std::uint16_t port = 502;
  int unit_id = 2;  // the gripper's Modbus unit id (0..255)
  // How long a Modbus request may wait for its answer (libmodbus response timeout).
  std::chrono::milliseconds response_timeout{500};
  std::chrono::milliseconds connect_timeout{2000};
  // The gripper refreshes its registers at 100 Hz: requests closer together than this are
  // delayed (never dropped), so every command is seen and every status read is fresh.
  std::chrono::milliseconds command_interval{10};
  // How often the waits poll the status (at least command_interval).
  std::chrono::milliseconds poll_interval{20};
};

// The Robotiq 3-Finger Adaptive gripper over Modbus TCP (libmodbus): FC16 writes the 8 output
// registers from 0, FC04 reads the 8 input registers from 0. The client keeps the 16 output bytes
// it last wrote and always writes all of them. Every call has a deadline: libmodbus's response
// timeout for each request, an explicit timeout for each wait. After a transport error (timeout,
// reset, garbage) the connection is closed and the next call throws kNotConnected until
// connect() succeeds; a Modbus exception reply keeps it.
//
// Thread-safe (one mutex around each call); the waits hold it, so other calls wait for them.
class RobotiqGripperClient {
 public:
  explicit RobotiqGripperClient(RobotiqGripperClientOptions options = {});
  ~RobotiqGripperClient();
  RobotiqGripperClient(const RobotiqGripperClient&) = delete;
  RobotiqGripperClient& operator=(const RobotiqGripperClient&) = delete;

  // Connects (kConnect naming host:port and what to check) and reads the status once, so a peer
  // that is not a gripper fails here (kTimeout / kProtocol) rather than on the first command.
  void connect();
  void disconnect();
  bool connected() const;
  const std::string& endpoint() const { return endpoint_; }

  GripperStatus status();

  // Activates in the current mode (basic at first) and waits for gIMC = 3: a reset first if the
  // gripper is in a major fault or an automatic release; nothing if it is already ready. Throws
  // kFault on a major fault, kTimeout with the last status seen.
  void activate(std::chrono::milliseconds timeout = std::chrono::seconds(20));
  // rACT = 0: the gripper stops and must be activated again.
  void reset();
  // Changes the grasping mode and waits until the gripper reports it with the fingers at rest
  // (a mode change opens the fingers). Requires activation (kFault 0x07 otherwise).
  void set_mode(GraspMode mode, std::chrono::milliseconds timeout = std::chrono::seconds(10));
  GraspMode mode() const;  // the mode requested last

  // Moves every finger (A's bytes; no individual control) to `position` (0 open .. 255 closed)
  // with `speed` and `force` (0..255 each). Does not wait: see wait_until_stopped(). Throws
  // std::invalid_argument naming the argument for a value outside 0..255.
  void move(int position, int speed, int force);
  void open(int speed = 255, int force = 128) { move(0, speed, force); }
  void close(int speed = 255, int force = 128) { move(255, speed, force); }
  // rGTO = 0: the fingers stop where they are.
  void stop();

  // Waits until the motion requested last has ended (gGTO = 1 and gSTA != 0) and reports which
  // fingers stopped on an object. Throws kFault for a fault other than the transient 0x05/0x06
  // (e.g. 0x07 after a move before activation), kTimeout with the last status seen.
  GripResult wait_until_stopped(std::chrono::milliseconds timeout = std::chrono::seconds(10));

 private:
  struct Impl;
  void write_outputs_locked();
  GripperStatus read_status_locked();
  void pace_locked();
  void ensure_connected_locked() const;
  [[noreturn]] void fail_transport_locked(const std::string& what, int err);
  template <typename Done>
  GripperStatus wait_locked(std::chrono::milliseconds timeout, const std::string& what, Done done);

  RobotiqGripperClientOptions options_;
  std::string endpoint_;
  std::unique_ptr<Impl> impl_;
  mutable std::mutex mutex_;
  std::array<std::uint8_t, 16> out_{};
  GraspMode mode_ = GraspMode::kBasic;
  std::chrono::steady_clock::time_point last_request_{};
};

}  // namespace drawerbench::robot
