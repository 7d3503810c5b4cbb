#include "core/sim/devices/robotiq_modbus_server.hpp"

#include <modbus.h>
#include <poll.h>
#include <sys/select.h>
#include <sys/socket.h>

#include <array>
#include <asio.hpp>
#include <cerrno>
#include <stdexcept>
#include <vector>

#include "core/sim/devices/robotiq_gripper.hpp"
#include "core/sim/tcp_server.hpp"

namespace drawerbench::sim {

using asio::ip::tcp;

namespace {

// How often a connection thread looks at its `stopping` flag while the client is idle.
constexpr int kPollIntervalMs = 20;
// A request that has started must arrive whole within this time (between two chunks).
constexpr int kByteTimeoutUs = 500000;

// MBAP header (7 bytes) then the PDU.
constexpr int kMbapLength = 7;
constexpr int kUnitOffset = 6;
constexpr int kFunctionOffset = 7;

struct ContextDeleter {
  // modbus_free releases the context only; the socket belongs to asio and is not closed here.
  void operator()(modbus_t* ctx) const { modbus_free(ctx); }
};
struct MappingDeleter {
  void operator()(modbus_mapping_t* m) const { modbus_mapping_free(m); }
};

int u16(const std::uint8_t* p) { return (p[0] << 8) | p[1]; }

// Reads and discards exactly `count` bytes (the rest of a request whose MBAP length is longer
// than what libmodbus read for its function code). False on timeout or a closed connection.
bool drain(int fd, int count) {
  std::array<std::uint8_t, MODBUS_TCP_MAX_ADU_LENGTH> scratch{};
  while (count > 0) {
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, kByteTimeoutUs / 1000);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    const ssize_t n = ::recv(fd, scratch.data(), static_cast<std::size_t>(count), 0);
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) continue;
    if (n <= 0) return false;
    count -= static_cast<int>(n);
  }
  return true;
}

}  // namespace

struct RobotiqModbusServer::Impl {
  RobotiqGripper& gripper;
  RobotiqModbusServerOptions options;
  std::unique_ptr<TcpServer> tcp;

  Impl(RobotiqGripper& g, RobotiqModbusServerOptions o) : gripper(g), options(std::move(o)) {}

  void serve(tcp::socket& socket, const std::atomic<bool>& stopping);
  // Handles one request (n bytes as libmodbus framed it). False: close the connection.
  bool handle(modbus_t* ctx, modbus_mapping_t* mapping, int fd, const std::uint8_t* req, int n);
  // Applies a valid register write (FC06, FC16, FC22, FC23) to the gripper before the reply.
  void apply_write(const std::uint8_t* req, int n);
};

void RobotiqModbusServer::Impl::serve(tcp::socket& socket, const std::atomic<bool>& stopping) {
  asio::error_code ec;
  socket.non_blocking(true, ec);
  const int fd = socket.native_handle();
  if (ec || fd < 0 || fd >= FD_SETSIZE) return;  // libmodbus waits with select()

  // The address is not used: the context never connects, it is given the accepted socket.
  std::unique_ptr<modbus_t, ContextDeleter> ctx(modbus_new_tcp("127.0.0.1", 0));
  std::unique_ptr<modbus_mapping_t, MappingDeleter> mapping(modbus_mapping_new_start_address(
      0, 0, 0, 0, 0, RobotiqGripper::kRegisterCount, 0, RobotiqGripper::kRegisterCount));
  if (!ctx || !mapping) return;
  modbus_set_socket(ctx.get(), fd);
  modbus_set_byte_timeout(ctx.get(), 0, kByteTimeoutUs);
  modbus_set_indication_timeout(ctx.get(), 0, kByteTimeoutUs);
  // libmodbus sleeps this long before flushing after an "illegal data value" request.
  modbus_set_response_timeout(ctx.get(), 0, 20000);

  std::array<std::uint8_t, MODBUS_TCP_MAX_ADU_LENGTH> req{};
  while (!stopping.load()) {
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, kPollIntervalMs);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return;
    if (r == 0) continue;
    if (p.revents & (POLLERR | POLLNVAL)) return;
    // Closed by the client, a broken frame or a request that stopped halfway: -1.
    const int n = modbus_receive(ctx.get(), req.data());
    if (n <= 0) return;
    if (!handle(ctx.get(), mapping.get(), fd, req.data(), n)) return;
  }
}

bool RobotiqModbusServer::Impl::handle(modbus_t* ctx, modbus_mapping_t* mapping, int fd,
                                       const std::uint8_t* req, int n) {
  if (n < kMbapLength + 1) return false;
  if (u16(req + 2) != 0) return false;  // protocol identifier: not Modbus
  const int length = u16(req + 4);      // unit id + PDU
  const int expected = 6 + length;
  if (length < 2 || expected > MODBUS_TCP_MAX_ADU_LENGTH) return false;
  if (n > expected) return false;  // framing disagrees with the header: out of step
  if (n < expected && !drain(fd, expected - n)) return false;

  const int unit = req[kUnitOffset];
  const int function = req[kFunctionOffset];
  if (unit != options.unit_id) {
    if (!options.answer_other_units_with_exception) return true;
    return modbus_reply_exception(ctx, req, MODBUS_EXCEPTION_GATEWAY_TARGET) >= 0;
  }
  switch (function) {
    case MODBUS_FC_READ_HOLDING_REGISTERS:
    case MODBUS_FC_READ_INPUT_REGISTERS:
    case MODBUS_FC_WRITE_SINGLE_REGISTER:
    case MODBUS_FC_WRITE_MULTIPLE_REGISTERS:
    case MODBUS_FC_MASK_WRITE_REGISTER:
    case MODBUS_FC_WRITE_AND_READ_REGISTERS:
      break;
    default:  // no coils, discrete inputs, diagnostics or identification on this device
      return modbus_reply_exception(ctx, req, MODBUS_EXCEPTION_ILLEGAL_FUNCTION) >= 0;
  }

  apply_write(req, n);
  // The reply is built from the gripper's registers as they are now (after the write).
  const auto outputs = gripper.output_registers();
  const auto inputs = gripper.input_registers();
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    mapping->tab_registers[i] = outputs[i];
    mapping->tab_input_registers[i] = inputs[i];
  }
  return modbus_reply(ctx, req, n, mapping) >= 0;
}

void RobotiqModbusServer::Impl::apply_write(const std::uint8_t* req, int n) {
  constexpr int kRegs = RobotiqGripper::kRegisterCount;
  const std::uint8_t* pdu = req + kFunctionOffset;  // function code, then its fields
  const int available = n - kFunctionOffset;
  switch (pdu[0]) {
    case MODBUS_FC_WRITE_SINGLE_REGISTER: {
      if (available < 5) return;
      const int address = u16(pdu + 1);
      if (address >= kRegs) return;  // libmodbus answers "illegal data address"
      const auto value = static_cast<std::uint16_t>(u16(pdu + 3));
      gripper.write_output_registers(address, &value, 1);
      return;
    }
    case MODBUS_FC_WRITE_MULTIPLE_REGISTERS: {
      if (available < 6) return;
      const int address = u16(pdu + 1);
      const int count = u16(pdu + 3);
      const int bytes = pdu[5];
      if (count < 1 || count > MODBUS_MAX_WRITE_REGISTERS || bytes != 2 * count) return;
      if (address + count > kRegs || available < 6 + bytes) return;
      std::vector<std::uint16_t> values(static_cast<std::size_t>(count));
      for (int i = 0; i < count; ++i) {
        values[static_cast<std::size_t>(i)] = static_cast<std::uint16_t>(u16(pdu + 6 + 2 * i));
      }
      gripper.write_output_registers(address, values.data(), count);
      return;
    }
    case MODBUS_FC_MASK_WRITE_REGISTER: {
      if (available < 7) return;
      const int address = u16(pdu + 1);
      if (address >= kRegs) return;
      const auto and_mask = static_cast<std::uint16_t>(u16(pdu + 3));
      const auto or_mask = static_cast<std::uint16_t>(u16(pdu + 5));
      const std::uint16_t current = gripper.output_registers()[static_cast<std::size_t>(address)];
      const auto value = static_cast<std::uint16_t>((current & and_mask) | (or_mask & ~and_mask));
      gripper.write_output_registers(address, &value, 1);
      return;
    }
    case MODBUS_FC_WRITE_AND_READ_REGISTERS: {
      if (available < 10) return;
      const int read_address = u16(pdu + 1);
      const int read_count = u16(pdu + 3);
      const int address = u16(pdu + 5);
      const int count = u16(pdu + 7);
      const int bytes = pdu[9];
      if (count < 1 || count > MODBUS_MAX_WR_WRITE_REGISTERS || read_count < 1 ||
          read_count > MODBUS_MAX_WR_READ_REGISTERS || bytes != 2 * count) {
        return;
      }
      if (read_address + read_count > kRegs || address + count > kRegs) return;
      if (available < 10 + bytes) return;
      std::vector<std::uint16_t> values(static_cast<std::size_t>(count));
      for (int i = 0; i < count; ++i) {
        values[static_cast<std::size_t>(i)] = static_cast<std::uint16_t>(u16(pdu + 10 + 2 * i));
      }
      gripper.write_output_registers(address, values.data(), count);
      return;
    }
    default:
      return;
  }
}

RobotiqModbusServer::RobotiqModbusServer(RobotiqGripper& gripper,
                                         RobotiqModbusServerOptions options)
    : impl_(std::make_unique<Impl>(gripper, std::move(options))) {
  if (impl_->options.unit_id < 0 || impl_->options.unit_id > 255) {
    throw std::invalid_argument("RobotiqModbusServerOptions: unit_id must be in 0..255");
  }
  Impl* impl = impl_.get();
  impl_->tcp =
      std::make_unique<TcpServer>(impl_->options.bind_address, impl_->options.port,
                                  [impl](tcp::socket& socket, const std::atomic<bool>& stopping) {
                                    impl->serve(socket, stopping);
                                  });
  port_ = impl_->tcp->port();
}

RobotiqModbusServer::~RobotiqModbusServer() { stop(); }

void RobotiqModbusServer::stop() { impl_->tcp->stop(); }

std::size_t RobotiqModbusServer::client_count() const { return impl_->tcp->client_count(); }

}  // namespace drawerbench::sim
