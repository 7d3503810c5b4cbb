#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace drawerbench::sim {

class RobotiqGripper;

struct RobotiqModbusServerOptions {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 502;  // 0 = free port (502 needs privileges on Linux)
  int unit_id = 2;           // the gripper's unit id (0..255)
  // A request to another unit id: true answers it with exception 0x0B (gateway target device
  // failed to respond), false leaves it unanswered (the connection stays open). libmodbus's
  // TCP server itself would answer every unit id; the check is this server's.
  bool answer_other_units_with_exception = true;
};

// The Robotiq 3-Finger gripper's Modbus TCP interface for a RobotiqGripper, on loopback by
// default: FC16 / FC06 write the 8 output registers, FC04 reads the 8 input (status) registers,
// FC03 reads the output registers back (FC23 and FC22 work on the output registers too). Other
// function codes get "illegal function", addresses outside 0..7 "illegal data address". One
// libmodbus context per client connection; several clients at once. See README.md.
class RobotiqModbusServer {
 public:
  explicit RobotiqModbusServer(RobotiqGripper& gripper, RobotiqModbusServerOptions options = {});
  ~RobotiqModbusServer();
  RobotiqModbusServer(const RobotiqModbusServer&) = delete;
  RobotiqModbusServer& operator=(const RobotiqModbusServer&) = delete;

  std::uint16_t port() const { return port_; }
  std::size_t client_count() const;
  // Stops accepting, closes every connection and joins the threads. Idempotent.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::uint16_t port_ = 0;
};

}  // namespace drawerbench::sim
