#include <gtest/gtest.h>

#include <asio.hpp>
#include <chrono>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include "core/sim/devices/robotiq_gripper.hpp"
#include "core/sim/devices/robotiq_modbus_server.hpp"

using namespace drawerbench::sim;
using Bytes = std::vector<std::uint8_t>;

namespace {

// Generous: only a broken server ever waits this long (no test asserts on time).
constexpr auto kDeadline = std::chrono::seconds(10);

RobotiqModbusServerOptions free_port(RobotiqModbusServerOptions o = {}) {
  o.port = 0;
  return o;
}

RobotiqGripperOptions fast() {
  RobotiqGripperOptions o;
  o.activation_time_s = 0.1;
  return o;
}

struct Client {
  asio::io_context io;
  asio::ip::tcp::socket socket{io};

  explicit Client(std::uint16_t port) {
    socket.connect({asio::ip::make_address("127.0.0.1"), port});
    socket.set_option(asio::ip::tcp::no_delay(true));
    socket.non_blocking(true);
  }

  void send(const Bytes& bytes) {
    socket.non_blocking(false);
    asio::write(socket, asio::buffer(bytes));
    socket.non_blocking(true);
  }

  // Exactly n bytes, or nullopt if the connection closed or nothing came before the deadline.
  std::optional<Bytes> read_exact(std::size_t n) {
    Bytes out(n);
    std::size_t got = 0;
    const auto deadline = std::chrono::steady_clock::now() + kDeadline;
    while (got < n) {
      asio::error_code ec;
      const std::size_t k = socket.read_some(asio::buffer(out.data() + got, n - got), ec);
      if (ec == asio::error::would_block || ec == asio::error::try_again) {
        if (std::chrono::steady_clock::now() > deadline) return std::nullopt;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      if (ec) return std::nullopt;
      got += k;
    }
    return out;
  }

  // One Modbus TCP ADU: the 6-byte MBAP prefix, then as many bytes as its length field says.
  std::optional<Bytes> read_adu() {
    auto head = read_exact(6);
    if (!head) return std::nullopt;
    const std::size_t length = static_cast<std::size_t>(((*head)[4] << 8) | (*head)[5]);
    auto rest = read_exact(length);
    if (!rest) return std::nullopt;
    head->insert(head->end(), rest->begin(), rest->end());
    return head;
  }

  Bytes request(const Bytes& bytes) {
    send(bytes);
    auto reply = read_adu();
    EXPECT_TRUE(reply.has_value()) << "no reply";
    return reply.value_or(Bytes{});
  }

  // True when the server closed the connection (EOF) before the deadline.
  bool closed_by_server() {
    const auto deadline = std::chrono::steady_clock::now() + kDeadline;
    std::array<std::uint8_t, 64> buf{};
    while (std::chrono::steady_clock::now() < deadline) {
      asio::error_code ec;
      socket.read_some(asio::buffer(buf), ec);
      if (ec == asio::error::would_block || ec == asio::error::try_again) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      if (ec) return true;  // eof or reset
    }
    return false;
  }
};

// An FC04 / FC03 read request.
Bytes read_request(std::uint16_t tid, std::uint8_t unit, std::uint8_t fc, std::uint16_t start,
                   std::uint16_t count) {
  return {static_cast<std::uint8_t>(tid >> 8),
          static_cast<std::uint8_t>(tid & 0xFF),
          0,
          0,
          0,
          6,
          unit,
          fc,
          static_cast<std::uint8_t>(start >> 8),
          static_cast<std::uint8_t>(start & 0xFF),
          static_cast<std::uint8_t>(count >> 8),
          static_cast<std::uint8_t>(count & 0xFF)};
}

void wait_for(const std::function<bool()>& condition) {
  const auto deadline = std::chrono::steady_clock::now() + kDeadline;
  while (!condition() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

}  // namespace

TEST(RobotiqModbusServer, AnswersTheManualsActivationExampleByteForByte) {
  RobotiqGripper gripper(fast());
  RobotiqModbusServer server(gripper, free_port());
  ASSERT_NE(server.port(), 0);
  Client c(server.port());
  const Bytes request{0x33, 0x9A, 0x00, 0x00, 0x00, 0x0D, 0x02, 0x10, 0x00, 0x00,
                      0x00, 0x03, 0x06, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00};
  const Bytes expected{0x33, 0x9A, 0x00, 0x00, 0x00, 0x06, 0x02, 0x10, 0x00, 0x00, 0x00, 0x03};
  EXPECT_EQ(c.request(request), expected);
  // The write reached the gripper before the reply: activation has started.
  EXPECT_EQ(gripper.output_bytes()[0], 0x01);
  EXPECT_EQ(gripper.input_bytes()[0], 0x11);
}

TEST(RobotiqModbusServer, Fc04ReadsTheStatusRegisters) {
  RobotiqGripper gripper(fast());
  RobotiqModbusServer server(gripper, free_port());
  Client c(server.port());
  const std::uint16_t activate = 0x0100;
  gripper.write_output_registers(0, &activate, 1);
  // The manual's step 2 (read 1 register from 0), as FC04: activation not completed yet.
  EXPECT_EQ(c.request(read_request(0x4533, 2, 0x04, 0, 1)),
            (Bytes{0x45, 0x33, 0x00, 0x00, 0x00, 0x05, 0x02, 0x04, 0x02, 0x11, 0x00}));
  for (int i = 0; i < 10; ++i) gripper.step(0.01, {});
  ASSERT_TRUE(gripper.activated());
  EXPECT_EQ(c.request(read_request(0x4534, 2, 0x04, 0, 1)),
            (Bytes{0x45, 0x34, 0x00, 0x00, 0x00, 0x05, 0x02, 0x04, 0x02, 0x31, 0x00}));
  // All 8 registers: the gripper's 16 input bytes.
  const Bytes reply = c.request(read_request(7, 2, 0x04, 0, 8));
  ASSERT_EQ(reply.size(), 9u + 16u);
  EXPECT_EQ(reply[5], 3 + 16);  // MBAP length: unit, fc, byte count, data
  EXPECT_EQ(reply[7], 0x04);
  EXPECT_EQ(reply[8], 16);
  const auto in = gripper.input_bytes();
  EXPECT_TRUE(std::equal(in.begin(), in.end(), reply.begin() + 9));
  // A window in the middle.
  const Bytes part = c.request(read_request(8, 2, 0x04, 6, 2));
  ASSERT_EQ(part.size(), 9u + 4u);
  EXPECT_EQ(part[9], in[12]);
  EXPECT_EQ(part[12], in[15]);
}

TEST(RobotiqModbusServer, Fc16ThenFc03ReadsTheOutputRegistersBack) {
  RobotiqGripper gripper(fast());
  RobotiqModbusServer server(gripper, free_port());
  Client c(server.port());
  // Close at full speed and force (the manual's TCP example at register 0).
  const Bytes write{0x71, 0xEE, 0x00, 0x00, 0x00, 0x0D, 0x02, 0x10, 0x00, 0x00,
                    0x00, 0x03, 0x06, 0x09, 0x00, 0x00, 0xFF, 0xFF, 0xFF};
  EXPECT_EQ(c.request(write),
            (Bytes{0x71, 0xEE, 0x00, 0x00, 0x00, 0x06, 0x02, 0x10, 0x00, 0x00, 0x00, 0x03}));
  EXPECT_EQ(c.request(read_request(9, 2, 0x03, 0, 3)),
            (Bytes{0x00, 0x09, 0x00, 0x00, 0x00, 0x09, 0x02, 0x03, 0x06, 0x09, 0x00, 0x00, 0xFF,
                   0xFF, 0xFF}));
  EXPECT_EQ(gripper.output_bytes()[3], 0xFF);
}

TEST(RobotiqModbusServer, Fc06WritesOneRegister) {
  RobotiqGripper gripper(fast());
  RobotiqModbusServer server(gripper, free_port());
  Client c(server.port());
  const Bytes write{0x00, 0x05, 0x00, 0x00, 0x00, 0x06, 0x02, 0x06, 0x00, 0x01, 0x00, 0xC8};
  EXPECT_EQ(c.request(write), write);  // FC06 echoes the request
  EXPECT_EQ(gripper.output_bytes()[2], 0x00);
  EXPECT_EQ(gripper.output_bytes()[3], 0xC8);
}

TEST(RobotiqModbusServer, AddressesOutsideTheEightRegistersAreIllegal) {
  RobotiqGripper gripper(fast());
  RobotiqModbusServer server(gripper, free_port());
  Client c(server.port());
  const Bytes nine = c.request(read_request(1, 2, 0x04, 0, 9));
  EXPECT_EQ(nine, (Bytes{0x00, 0x01, 0x00, 0x00, 0x00, 0x03, 0x02, 0x84, 0x02}));
  EXPECT_EQ(c.request(read_request(2, 2, 0x04, 8, 1)),
            (Bytes{0x00, 0x02, 0x00, 0x00, 0x00, 0x03, 0x02, 0x84, 0x02}));
  EXPECT_EQ(c.request(read_request(3, 2, 0x03, 7, 2)),
            (Bytes{0x00, 0x03, 0x00, 0x00, 0x00, 0x03, 0x02, 0x83, 0x02}));
  // FC16 of registers 7 and 8: refused, and the gripper is not touched.
  const Bytes write{0x00, 0x04, 0x00, 0x00, 0x00, 0x0B, 0x02, 0x10, 0x00,
                    0x07, 0x00, 0x02, 0x04, 0x12, 0x34, 0x56, 0x78};
  EXPECT_EQ(c.request(write), (Bytes{0x00, 0x04, 0x00, 0x00, 0x00, 0x03, 0x02, 0x90, 0x02}));
  EXPECT_EQ(gripper.output_registers()[7], 0);
  const Bytes single{0x00, 0x05, 0x00, 0x00, 0x00, 0x06, 0x02, 0x06, 0x00, 0x08, 0x12, 0x34};
  EXPECT_EQ(c.request(single), (Bytes{0x00, 0x05, 0x00, 0x00, 0x00, 0x03, 0x02, 0x86, 0x02}));
  // The connection still works.
  EXPECT_EQ(c.request(read_request(6, 2, 0x04, 0, 1)).size(), 11u);
}

TEST(RobotiqModbusServer, OtherFunctionsAreIllegal) {
  RobotiqGripper gripper(fast());
  RobotiqModbusServer server(gripper, free_port());
  Client c(server.port());
  EXPECT_EQ(c.request(read_request(1, 2, 0x01, 0, 1)),  // read coils
            (Bytes{0x00, 0x01, 0x00, 0x00, 0x00, 0x03, 0x02, 0x81, 0x01}));
  // FC43 (device identification), whose body libmodbus does not frame: the server reads the
  // rest of it by the MBAP length and stays in step.
  const Bytes mei{0x00, 0x02, 0x00, 0x00, 0x00, 0x05, 0x02, 0x2B, 0x0E, 0x01, 0x00};
  EXPECT_EQ(c.request(mei), (Bytes{0x00, 0x02, 0x00, 0x00, 0x00, 0x03, 0x02, 0xAB, 0x01}));
  EXPECT_EQ(c.request(read_request(3, 2, 0x04, 0, 1)).size(), 11u);
}

TEST(RobotiqModbusServer, OtherUnitIdsGetAGatewayException) {
  RobotiqGripper gripper(fast());
  RobotiqModbusServer server(gripper, free_port());
  Client c(server.port());
  const Bytes write{0x00, 0x01, 0x00, 0x00, 0x00, 0x09, 0x05, 0x10,
                    0x00, 0x00, 0x00, 0x01, 0x02, 0x09, 0x00};
  EXPECT_EQ(c.request(write), (Bytes{0x00, 0x01, 0x00, 0x00, 0x00, 0x03, 0x05, 0x90, 0x0B}));
  EXPECT_EQ(gripper.output_registers()[0], 0);  // not written
  EXPECT_EQ(c.request(read_request(2, 0xFF, 0x04, 0, 1)),
            (Bytes{0x00, 0x02, 0x00, 0x00, 0x00, 0x03, 0xFF, 0x84, 0x0B}));
}

TEST(RobotiqModbusServer, OtherUnitIdsCanBeLeftUnanswered) {
  RobotiqGripper gripper(fast());
  RobotiqModbusServerOptions o;
  o.answer_other_units_with_exception = false;
  o.unit_id = 9;
  RobotiqModbusServer server(gripper, free_port(o));
  Client c(server.port());
  c.send(read_request(1, 2, 0x04, 0, 1));  // unit 2 is not this server's
  // The next reply is the one to transaction 2: transaction 1 got none.
  const Bytes reply = c.request(read_request(2, 9, 0x04, 0, 1));
  ASSERT_EQ(reply.size(), 11u);
  EXPECT_EQ(reply[1], 0x02);
  EXPECT_EQ(reply[6], 9);
}

TEST(RobotiqModbusServer, ARequestSplitAcrossSegmentsIsReassembled) {
  RobotiqGripper gripper(fast());
  RobotiqModbusServer server(gripper, free_port());
  Client c(server.port());
  const Bytes request{0x33, 0x9A, 0x00, 0x00, 0x00, 0x0D, 0x02, 0x10, 0x00, 0x00,
                      0x00, 0x03, 0x06, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00};
  c.send(Bytes(request.begin(), request.begin() + 5));
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  c.send(Bytes(request.begin() + 5, request.begin() + 13));
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  c.send(Bytes(request.begin() + 13, request.end()));
  const auto reply = c.read_adu();
  ASSERT_TRUE(reply);
  EXPECT_EQ(*reply,
            (Bytes{0x33, 0x9A, 0x00, 0x00, 0x00, 0x06, 0x02, 0x10, 0x00, 0x00, 0x00, 0x03}));
  // Two requests in one segment get two replies, in order.
  Bytes both = read_request(10, 2, 0x04, 0, 1);
  const Bytes second = read_request(11, 2, 0x03, 0, 1);
  both.insert(both.end(), second.begin(), second.end());
  c.send(both);
  const auto r1 = c.read_adu();
  const auto r2 = c.read_adu();
  ASSERT_TRUE(r1 && r2);
  EXPECT_EQ((*r1)[1], 10);
  EXPECT_EQ((*r1)[7], 0x04);
  EXPECT_EQ((*r2)[1], 11);
  EXPECT_EQ((*r2)[7], 0x03);
  EXPECT_EQ((*r2)[9], 0x01);  // rACT from the first write
}

TEST(RobotiqModbusServer, ServesSeveralClientsAtOnce) {
  RobotiqGripper gripper(fast());
  RobotiqModbusServer server(gripper, free_port());
  std::vector<std::unique_ptr<Client>> clients;
  for (int i = 0; i < 3; ++i) clients.push_back(std::make_unique<Client>(server.port()));
  wait_for([&] { return server.client_count() == 3; });
  EXPECT_EQ(server.client_count(), 3u);
  // One client writes, the others read what it wrote, interleaved.
  const Bytes write{0x00, 0x01, 0x00, 0x00, 0x00, 0x06, 0x02, 0x06, 0x00, 0x02, 0x00, 0x7F};
  EXPECT_EQ(clients[0]->request(write), write);
  for (int round = 0; round < 5; ++round) {
    for (std::size_t i = 0; i < clients.size(); ++i) {
      const auto tid = static_cast<std::uint16_t>(100 * i + round);
      const Bytes r = clients[i]->request(read_request(tid, 2, 0x03, 2, 1));
      ASSERT_EQ(r.size(), 11u);
      EXPECT_EQ(r[0], tid >> 8);
      EXPECT_EQ(r[1], tid & 0xFF);
      EXPECT_EQ(r[10], 0x7F);
    }
  }
  clients.pop_back();
  wait_for([&] { return server.client_count() == 2; });
  EXPECT_EQ(server.client_count(), 2u);
}

TEST(RobotiqModbusServer, ANonModbusFrameClosesTheConnection) {
  RobotiqGripper gripper(fast());
  RobotiqModbusServer server(gripper, free_port());
  Client c(server.port());
  Bytes bad = read_request(1, 2, 0x04, 0, 1);
  bad[3] = 0x01;  // protocol identifier 1
  c.send(bad);
  EXPECT_TRUE(c.closed_by_server());
  // Others can still connect.
  Client d(server.port());
  EXPECT_EQ(d.request(read_request(2, 2, 0x04, 0, 1)).size(), 11u);
}

TEST(RobotiqModbusServer, StopClosesConnections) {
  RobotiqGripper gripper(fast());
  RobotiqModbusServer server(gripper, free_port());
  Client c(server.port());
  EXPECT_EQ(c.request(read_request(1, 2, 0x04, 0, 1)).size(), 11u);
  server.stop();
  EXPECT_TRUE(c.closed_by_server());
  server.stop();  // idempotent
}

TEST(RobotiqModbusServer, RejectsAnInvalidUnitId) {
  RobotiqGripper gripper(fast());
  RobotiqModbusServerOptions o = free_port();
  o.unit_id = 256;
  EXPECT_THROW(RobotiqModbusServer(gripper, o), std::invalid_argument);
}
