// libFuzzer entry for the primary/secondary interface parser: any byte stream must frame and
// decode or fail with rtde::ProtocolError -- never crash, read out of bounds or hang.
#include <cstddef>
#include <cstdint>

#include "core/robot/primary_protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace primary = drawerbench::robot::primary;
  primary::MessageFramer framer;
  // Fed in two pieces: a client sees messages split across reads.
  const std::size_t half = size / 2;
  try {
    framer.append(data, half);
    while (auto m = framer.next()) (void)m;
    framer.append(data + half, size - half);
    while (auto m = framer.next()) {
      if (m->type == primary::MessageType::kRobotState) {
        (void)primary::decode_robot_state(m->body);
      } else if (m->type == primary::MessageType::kRobotMessage) {
        (void)primary::decode_robot_message(m->body);
      }
    }
  } catch (const drawerbench::robot::rtde::ProtocolError&) {
  }
  // Each sub-package decoder straight on the raw bytes as a body, too.
  try {
    (void)primary::decode_robot_state({data, size});
  } catch (const drawerbench::robot::rtde::ProtocolError&) {
  }
  try {
    (void)primary::decode_robot_message({data, size});
  } catch (const drawerbench::robot::rtde::ProtocolError&) {
  }
  return 0;
}
