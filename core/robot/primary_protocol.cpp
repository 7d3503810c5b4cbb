#include "core/robot/primary_protocol.hpp"

namespace drawerbench::robot::primary {

using rtde::ProtocolError;
using rtde::Reader;
using rtde::Writer;

namespace {

constexpr std::int8_t kSourceController = -2;

std::vector<std::uint8_t> frame(MessageType type, const std::vector<std::uint8_t>& body) {
  Writer w;
  w.u32(static_cast<std::uint32_t>(body.size() + 5));
  w.u8(static_cast<std::uint8_t>(type));
  std::vector<std::uint8_t> out = w.bytes();
  out.insert(out.end(), body.begin(), body.end());
  return out;
}

void sub_package(Writer& out, SubPackage type, const Writer& content) {
  out.u32(static_cast<std::uint32_t>(content.bytes().size() + 5));
  out.u8(static_cast<std::uint8_t>(type));
  for (std::uint8_t b : content.bytes()) out.u8(b);
}

std::vector<std::uint8_t> robot_message(std::uint64_t ts, RobotMessageType type,
                                        const Writer& rest) {
  Writer w;
  w.u64(ts);
  w.u8(static_cast<std::uint8_t>(kSourceController));
  w.u8(static_cast<std::uint8_t>(type));
  for (std::uint8_t b : rest.bytes()) w.u8(b);
  return frame(MessageType::kRobotMessage, w.bytes());
}

}  // namespace

std::vector<std::uint8_t> encode_robot_state(const RobotModeData& m, const JointData& j,
                                             const CartesianInfo& c, const KinematicsInfo& k) {
  Writer body;
  {
    Writer s;  // 3.5+ / 5.x layout: 47 bytes with its header
    s.u64(m.timestamp_us);
    for (bool b :
         {m.real_robot_connected, m.real_robot_enabled, m.robot_power_on, m.emergency_stopped,
          m.protective_stopped, m.program_running, m.program_paused}) {
      s.u8(b ? 1 : 0);
    }
    s.u8(m.robot_mode);
    s.u8(m.control_mode);
    s.f64(m.target_speed_fraction);
    s.f64(m.speed_scaling);
    s.f64(m.target_speed_fraction_limit);
    s.u8(0);  // reserved
    sub_package(body, SubPackage::kRobotModeData, s);
  }
  {
    Writer s;
    for (int i = 0; i < 6; ++i) {
      s.f64(j.q_actual[i]);
      s.f64(j.q_target[i]);
      s.f64(j.qd_actual[i]);
      for (int f = 0; f < 4; ++f) s.u32(0);  // current, voltage, motor and micro temperature
      s.u8(j.joint_mode);
    }
    sub_package(body, SubPackage::kJointData, s);
  }
  {
    Writer s;
    for (double v : c.tcp_pose) s.f64(v);
    for (double v : c.tcp_offset) s.f64(v);
    sub_package(body, SubPackage::kCartesianInfo, s);
  }
  {
    Writer s;
    for (int i = 0; i < 6; ++i) s.u32(0);  // checksums
    for (const auto* arr : {&k.theta, &k.a, &k.d, &k.alpha}) {
      for (double v : *arr) s.f64(v);
    }
    s.u32(0);  // calibration status
    sub_package(body, SubPackage::kKinematicsInfo, s);
  }
  return frame(MessageType::kRobotState, body.bytes());
}

std::vector<std::uint8_t> encode_version_message(std::uint64_t ts, const std::string& project,
                                                 std::uint8_t major, std::uint8_t minor,
                                                 std::int32_t bugfix, std::int32_t build,
                                                 const std::string& date) {
  Writer w;
  w.u8(static_cast<std::uint8_t>(project.size()));
  w.text(project);
  w.u8(major);
  w.u8(minor);
  w.i32(bugfix);
  w.i32(build);
  w.text(date);
  return robot_message(ts, RobotMessageType::kVersion, w);
}

std::vector<std::uint8_t> encode_text_message(std::uint64_t ts, const std::string& text) {
  Writer w;
  w.text(text);
  return robot_message(ts, RobotMessageType::kText, w);
}

std::vector<std::uint8_t> encode_key_message(std::uint64_t ts, std::int32_t code,
                                             const std::string& title, const std::string& text) {
  Writer w;
  w.i32(code);
  w.i32(0);  // argument
  w.u8(static_cast<std::uint8_t>(title.size()));
  w.text(title);
  w.text(text);
  return robot_message(ts, RobotMessageType::kKey, w);
}

std::vector<std::uint8_t> encode_runtime_exception(std::uint64_t ts, std::int32_t line,
                                                   std::int32_t column, const std::string& text) {
  Writer w;
  w.i32(line);
  w.i32(column);
  w.text(text);
  return robot_message(ts, RobotMessageType::kRuntimeException, w);
}

std::optional<Message> MessageFramer::next() {
  if (buf_.size() < 5) return std::nullopt;
  Reader r(std::span<const std::uint8_t>(buf_.data(), 5));
  const std::uint32_t size = r.u32();
  if (size < 5) throw ProtocolError("primary message size " + std::to_string(size) + " below 5");
  // Real messages are a few kilobytes; a size this large means the stream is not (or no longer)
  // the primary interface, and waiting for that many bytes would never end.
  if (size > kMaxMessageSize) {
    throw ProtocolError("primary message size " + std::to_string(size) + " above " +
                        std::to_string(kMaxMessageSize));
  }
  if (buf_.size() < size) return std::nullopt;
  Message m{static_cast<MessageType>(buf_[4]),
            std::vector<std::uint8_t>(buf_.begin() + 5,
                                      buf_.begin() + static_cast<std::ptrdiff_t>(size))};
  buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(size));
  return m;
}

RobotState decode_robot_state(std::span<const std::uint8_t> body) {
  RobotState out;
  std::size_t pos = 0;
  while (pos < body.size()) {
    if (body.size() - pos < 5) throw ProtocolError("truncated sub-package header");
    Reader h(body.subspan(pos, 5));
    const std::uint32_t len = h.u32();
    const std::uint8_t type = h.u8();
    if (len < 5 || len > body.size() - pos) {
      throw ProtocolError("sub-package length " + std::to_string(len) + " does not fit");
    }
    Reader r(body.subspan(pos + 5, len - 5));
    switch (static_cast<SubPackage>(type)) {
      case SubPackage::kRobotModeData: {
        RobotModeData m;
        m.timestamp_us = r.u64();
        m.real_robot_connected = r.u8() != 0;
        m.real_robot_enabled = r.u8() != 0;
        m.robot_power_on = r.u8() != 0;
        m.emergency_stopped = r.u8() != 0;
        m.protective_stopped = r.u8() != 0;
        m.program_running = r.u8() != 0;
        m.program_paused = r.u8() != 0;
        m.robot_mode = r.u8();
        m.control_mode = r.u8();
        m.target_speed_fraction = r.f64();
        // Older versions (3.0: 38 bytes, 3.2: 46) end earlier: read what is there.
        if (r.remaining() >= 8) m.speed_scaling = r.f64();
        if (r.remaining() >= 8) m.target_speed_fraction_limit = r.f64();
        out.mode = m;
        break;
      }
      case SubPackage::kJointData: {
        JointData j;
        for (int i = 0; i < 6; ++i) {
          j.q_actual[i] = r.f64();
          j.q_target[i] = r.f64();
          j.qd_actual[i] = r.f64();
          for (int f = 0; f < 4; ++f) r.u32();
          j.joint_mode = r.u8();
        }
        out.joints = j;
        break;
      }
      case SubPackage::kCartesianInfo: {
        CartesianInfo c;
        for (double& v : c.tcp_pose) v = r.f64();
        if (r.remaining() >= 48) {
          for (double& v : c.tcp_offset) v = r.f64();
        }
        out.cartesian = c;
        break;
      }
      case SubPackage::kKinematicsInfo: {
        KinematicsInfo k;
        for (int i = 0; i < 6; ++i) r.u32();
        for (auto* arr : {&k.theta, &k.a, &k.d, &k.alpha}) {
          for (double& v : *arr) v = r.f64();
        }
        out.kinematics = k;
        break;
      }
      default:
        out.unknown_subpackages.push_back(type);
        break;
    }
    pos += len;
  }
  return out;
}

RobotMessage decode_robot_message(std::span<const std::uint8_t> body) {
  Reader r(body);
  RobotMessage m;
  m.timestamp_us = r.u64();
  m.source = static_cast<std::int8_t>(r.u8());
  m.type = static_cast<RobotMessageType>(r.u8());
  switch (m.type) {
    case RobotMessageType::kVersion: {
      const std::uint8_t n = r.u8();
      for (std::uint8_t i = 0; i < n; ++i) m.text += static_cast<char>(r.u8());
      m.major = r.u8();
      m.minor = r.u8();
      m.bugfix = r.i32();
      m.build = r.i32();
      m.title = r.rest();  // build date
      break;
    }
    case RobotMessageType::kKey: {
      m.code = r.i32();
      r.i32();
      const std::uint8_t n = r.u8();
      for (std::uint8_t i = 0; i < n; ++i) m.title += static_cast<char>(r.u8());
      m.text = r.rest();
      break;
    }
    case RobotMessageType::kRuntimeException:
      m.line = r.i32();
      m.column = r.i32();
      m.text = r.rest();
      break;
    default:
      m.text = r.rest();
      break;
  }
  return m;
}

}  // namespace drawerbench::robot::primary
