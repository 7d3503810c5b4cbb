#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/robot/rtde_protocol.hpp"

namespace drawerbench::robot::primary {

// UR primary/secondary interface (30001/30002) wire format: int32 size (including the 5 header
// bytes) + uint8 type; robot state packages carry sub-packages (int32 length + uint8 type) that a
// parser skips by length when it does not know them. Big-endian throughout.
enum class MessageType : std::uint8_t { kRobotState = 16, kRobotMessage = 20 };

enum class SubPackage : std::uint8_t {
  kRobotModeData = 0,
  kJointData = 1,
  kToolData = 2,
  kMasterboardData = 3,
  kCartesianInfo = 4,
  kKinematicsInfo = 5,
  kConfigurationData = 6,
  kForceModeData = 7,
  kAdditionalInfo = 8
};

enum class RobotMessageType : std::uint8_t {
  kText = 0,
  kProgramLabel = 1,
  kPopup = 2,
  kVersion = 3,
  kSafetyMode = 5,
  kErrorCode = 6,
  kKey = 7,
  kRequestValue = 9,
  kRuntimeException = 10
};

struct RobotModeData {
  std::uint64_t timestamp_us = 0;
  bool real_robot_connected = false, robot_power_on = true, emergency_stopped = false,
       protective_stopped = false, program_running = false, program_paused = false;
  bool real_robot_enabled = true;
  std::uint8_t robot_mode = 7;
  std::uint8_t control_mode = 0;
  double target_speed_fraction = 1.0, speed_scaling = 1.0, target_speed_fraction_limit = 1.0;
};

struct JointData {
  std::array<double, 6> q_actual{}, q_target{}, qd_actual{};
  std::uint8_t joint_mode = 253;
};

struct CartesianInfo {
  std::array<double, 6> tcp_pose{};    // x, y, z, rx, ry, rz
  std::array<double, 6> tcp_offset{};  // the active TCP
};

struct KinematicsInfo {
  std::array<double, 6> theta{}, a{}, d{}, alpha{};
};

// Encoders (the simulated controller sends these).
std::vector<std::uint8_t> encode_robot_state(const RobotModeData& mode, const JointData& joints,
                                             const CartesianInfo& cartesian,
                                             const KinematicsInfo& kinematics);
std::vector<std::uint8_t> encode_version_message(std::uint64_t timestamp_us,
                                                 const std::string& project, std::uint8_t major,
                                                 std::uint8_t minor, std::int32_t bugfix,
                                                 std::int32_t build, const std::string& date);
std::vector<std::uint8_t> encode_text_message(std::uint64_t timestamp_us, const std::string& text);
// Key messages such as PROGRAM_XXX_STARTED / PROGRAM_XXX_STOPPED (title) with the program name.
std::vector<std::uint8_t> encode_key_message(std::uint64_t timestamp_us, std::int32_t code,
                                             const std::string& title, const std::string& text);
std::vector<std::uint8_t> encode_runtime_exception(std::uint64_t timestamp_us, std::int32_t line,
                                                   std::int32_t column, const std::string& text);

// Decoders (tests now; the robot client next).
struct Message {
  MessageType type;
  std::vector<std::uint8_t> body;  // after the 5-byte header
};
// Splits a byte stream into messages; throws rtde::ProtocolError on a size below 5 or above
// kMaxMessageSize.
class MessageFramer {
 public:
  static constexpr std::uint32_t kMaxMessageSize = 1U << 20;
  void append(const std::uint8_t* data, std::size_t n) { buf_.insert(buf_.end(), data, data + n); }
  std::optional<Message> next();

 private:
  std::vector<std::uint8_t> buf_;
};

struct RobotState {
  std::optional<RobotModeData> mode;
  std::optional<JointData> joints;
  std::optional<CartesianInfo> cartesian;
  std::optional<KinematicsInfo> kinematics;
  std::vector<std::uint8_t> unknown_subpackages;  // types seen and skipped
};
RobotState decode_robot_state(std::span<const std::uint8_t> body);

struct RobotMessage {
  std::uint64_t timestamp_us = 0;
  std::int8_t source = 0;
  RobotMessageType type = RobotMessageType::kText;
  std::string text;   // text, key message text, runtime exception text, version project name
  std::string title;  // key message title
  std::int32_t code = 0, line = 0, column = 0;
  std::uint8_t major = 0, minor = 0;
  std::int32_t bugfix = 0, build = 0;
};
RobotMessage decode_robot_message(std::span<const std::uint8_t> body);

}  // namespace drawerbench::robot::primary
