#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace drawerbench::robot {

// One FT 300 sample: Fx, Fy, Fz (N), Mx, My, Mz (Nm), sensor frame.
using FtWrench = std::array<double, 6>;

// ---------------------------------------------------------------------------------------------
// The Robotiq URCap's ASCII stream (TCP port 63351 of the controller)

// One tuple "(Fx , Fy , Fz , Mx , My , Mz)" per sample, each value fixed-point with 6 decimals,
// the values separated by " , ", no line end between tuples. Where the format comes from:
// core/sim/devices/README.md. Throws std::invalid_argument for a non-finite value.
std::string format_ft_stream_tuple(const FtWrench& wrench);

// Parses exactly one tuple (surrounding whitespace allowed): '(' then six finite decimal numbers
// separated by ',' (spaces or tabs around them allowed) then ')'. Anything else - a missing or
// extra value, an empty field, text, a '+' sign, nan/inf, trailing characters - gives nullopt.
std::optional<FtWrench> parse_ft_stream_tuple(std::string_view text);

// Incremental parser for the stream: feed the bytes as they arrive (any split), get the tuples
// they complete. Whitespace between tuples is skipped; a malformed tuple, or bytes outside
// parentheses, are counted and skipped (parsing resumes at the next '(').
class FtStreamParser {
 public:
  explicit FtStreamParser(std::size_t max_tuple_length = 256);
  std::vector<FtWrench> feed(std::string_view bytes);
  std::size_t malformed_count() const { return malformed_; }
  std::size_t tuple_count() const { return tuples_; }
  void reset();

 private:
  void reject();
  std::size_t max_length_;
  std::string pending_;  // the tuple being read, from its '('
  bool in_tuple_ = false;
  bool in_junk_ = false;  // inside a run of bytes outside any tuple (counted once)
  std::size_t malformed_ = 0;
  std::size_t tuples_ = 0;
};

// ---------------------------------------------------------------------------------------------
// The sensor's own serial interface (USB, Modbus RTU 19200 8N1, slave 9)

namespace ft300 {
inline constexpr std::uint8_t kSlaveId = 9;
inline constexpr std::uint16_t kForceRegister = 180;  // 180..185: Fx, Fy, Fz, Mx, My, Mz
inline constexpr std::uint16_t kStreamRegister = 410;
inline constexpr std::uint16_t kStartStreamValue = 0x0200;
inline constexpr std::size_t kFrameSize = 16;
inline constexpr std::uint8_t kFrameHeader0 = 0x20;
inline constexpr std::uint8_t kFrameHeader1 = 0x4E;
inline constexpr double kForceScale = 100.0;    // counts per N
inline constexpr double kMomentScale = 1000.0;  // counts per Nm
// Streaming stops when the sensor receives 0xFF bytes for about this long.
inline constexpr int kStopStreamMs = 500;
}  // namespace ft300

// CRC-16/Modbus: init 0xFFFF, polynomial 0xA001 (0x8005 reflected), no final xor. On the wire
// the low byte goes first.
std::uint16_t crc16_modbus(std::span<const std::uint8_t> bytes);

// Modbus RTU requests with their CRC appended. FC03: read `count` holding registers from
// `start`; FC16: write `values` from `start`. Throw std::invalid_argument for a count outside
// 1..125 (FC03) or 1..123 (FC16), the protocol's limits.
std::vector<std::uint8_t> modbus_rtu_read_holding_registers(std::uint8_t slave, std::uint16_t start,
                                                            std::uint16_t count);
std::vector<std::uint8_t> modbus_rtu_write_registers(std::uint8_t slave, std::uint16_t start,
                                                     std::span<const std::uint16_t> values);
// What a slave answers to a successful FC16 write: slave, 0x10, start, count, CRC (8 bytes).
std::vector<std::uint8_t> modbus_rtu_write_registers_reply(std::uint8_t slave, std::uint16_t start,
                                                           std::uint16_t count);

// Write 0x0200 to register 410: the sensor then streams 16-byte frames at 100 Hz.
std::vector<std::uint8_t> ft300_start_stream_request(std::uint8_t slave = ft300::kSlaveId);
// Read the six force registers 180..185 (09 03 00 B4 00 06 84 A6 for slave 9).
std::vector<std::uint8_t> ft300_read_wrench_request(std::uint8_t slave = ft300::kSlaveId);

// One stream frame: 0x20 0x4E, six int16 little-endian (Fx, Fy, Fz in 1/100 N; Mx, My, Mz in
// 1/1000 Nm), CRC-16/Modbus over the first 14 bytes, low byte first. Values are rounded to the
// nearest count; throws std::invalid_argument for a non-finite value or one outside int16 range
// (±327.67 N, ±32.767 Nm). For tests and emulators.
std::array<std::uint8_t, ft300::kFrameSize> encode_ft300_stream_frame(const FtWrench& wrench);
// Decodes exactly one frame; nullopt for a wrong size, header or CRC.
std::optional<FtWrench> decode_ft300_stream_frame(std::span<const std::uint8_t> frame);

// Incremental parser for the serial stream: feed bytes as they arrive (any split), get the
// wrenches of the frames they complete. It looks for the 0x20 0x4E header; a header whose
// 16-byte frame fails the CRC is counted once (crc_error_count) and parsing resumes one byte
// later, so a truncated frame followed by a good one loses only the bad one. Bytes before a
// header that are not part of a rejected frame are skipped, each run counted once
// (garbage_run_count). malformed_count() is the sum of both.
class Ft300FrameParser {
 public:
  std::vector<FtWrench> feed(std::span<const std::uint8_t> bytes);
  std::size_t frame_count() const { return frames_; }
  std::size_t crc_error_count() const { return crc_errors_; }
  std::size_t garbage_run_count() const { return garbage_runs_; }
  std::size_t skipped_bytes() const { return skipped_bytes_; }
  std::size_t malformed_count() const { return crc_errors_ + garbage_runs_; }
  void reset();

 private:
  std::vector<std::uint8_t> pending_;
  // Bytes still to skip that belong to a frame already counted as a CRC error: false headers
  // inside it are not counted again.
  std::size_t rejected_left_ = 0;
  bool in_garbage_ = false;
  std::size_t frames_ = 0;
  std::size_t crc_errors_ = 0;
  std::size_t garbage_runs_ = 0;
  std::size_t skipped_bytes_ = 0;
};

}  // namespace drawerbench::robot
