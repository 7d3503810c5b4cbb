#include "core/robot/ft300_protocol.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

namespace drawerbench::robot {

namespace {

constexpr int kDecimals = 6;

bool is_blank(char c) { return c == ' ' || c == '\t'; }
bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

std::string_view trim(std::string_view s, bool (*pred)(char)) {
  while (!s.empty() && pred(s.front())) s.remove_prefix(1);
  while (!s.empty() && pred(s.back())) s.remove_suffix(1);
  return s;
}

std::optional<double> parse_number(std::string_view field) {
  field = trim(field, is_blank);
  if (field.empty()) return std::nullopt;
  double value = 0.0;
  const char* first = field.data();
  const char* last = field.data() + field.size();
  const auto [end, ec] = std::from_chars(first, last, value, std::chars_format::general);
  if (ec != std::errc() || end != last || !std::isfinite(value)) return std::nullopt;
  return value;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// URCap stream: format and parser

std::string format_ft_stream_tuple(const FtWrench& wrench) {
  std::string out = "(";
  for (std::size_t i = 0; i < wrench.size(); ++i) {
    if (!std::isfinite(wrench[i])) {
      throw std::invalid_argument("format_ft_stream_tuple: values must be finite");
    }
    if (i > 0) out += " , ";
    std::array<char, 400> buf{};  // enough for any finite double in fixed notation
    const auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), wrench[i],
                                         std::chars_format::fixed, kDecimals);
    if (ec != std::errc()) throw std::invalid_argument("format_ft_stream_tuple: value too long");
    out.append(buf.data(), end);
  }
  out += ")";
  return out;
}

std::optional<FtWrench> parse_ft_stream_tuple(std::string_view text) {
  text = trim(text, is_space);
  if (text.size() < 2 || text.front() != '(' || text.back() != ')') return std::nullopt;
  std::string_view body = text.substr(1, text.size() - 2);
  FtWrench wrench{};
  for (std::size_t i = 0; i < wrench.size(); ++i) {
    const std::size_t comma = body.find(',');
    const bool last = i + 1 == wrench.size();
    if (last != (comma == std::string_view::npos)) return std::nullopt;  // too few or too many
    const auto value = parse_number(body.substr(0, comma));
    if (!value) return std::nullopt;
    wrench[i] = *value;
    if (!last) body.remove_prefix(comma + 1);
  }
  return wrench;
}

FtStreamParser::FtStreamParser(std::size_t max_tuple_length) : max_length_(max_tuple_length) {}

void FtStreamParser::reset() {
  pending_.clear();
  in_tuple_ = false;
  in_junk_ = false;
  malformed_ = 0;
  tuples_ = 0;
}

void FtStreamParser::reject() {
  ++malformed_;
  pending_.clear();
  in_tuple_ = false;
}

std::vector<FtWrench> FtStreamParser::feed(std::string_view bytes) {
  std::vector<FtWrench> out;
  for (const char c : bytes) {
    if (!in_tuple_) {
      if (c == '(') {
        in_tuple_ = true;
        in_junk_ = false;
        pending_ = "(";
      } else if (!is_space(c) && !in_junk_) {
        in_junk_ = true;  // bytes outside a tuple: one malformed run up to the next '('
        ++malformed_;
      }
      continue;
    }
    if (c == '(') {  // the previous tuple never closed: drop it, start again here
      ++malformed_;
      pending_ = "(";
      continue;
    }
    pending_ += c;
    if (c == ')') {
      if (auto t = parse_ft_stream_tuple(pending_)) {
        out.push_back(*t);
        ++tuples_;
        pending_.clear();
        in_tuple_ = false;
      } else {
        reject();
      }
      continue;
    }
    if (pending_.size() > max_length_) {
      reject();
      in_junk_ = true;  // the rest of it, up to the next '(', is part of this malformed run
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Serial: Modbus RTU requests and the 16-byte stream frames

namespace {

void append_u16_be(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v >> 8));
  out.push_back(static_cast<std::uint8_t>(v & 0xFF));
}

// Modbus RTU sends the CRC low byte first, unlike every other 16-bit field.
void append_crc(std::vector<std::uint8_t>& out) {
  const std::uint16_t crc = crc16_modbus(out);
  out.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  out.push_back(static_cast<std::uint8_t>(crc >> 8));
}

std::int16_t to_counts(double value, double scale, const char* name) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument(std::string("encode_ft300_stream_frame: ") + name +
                                " is not finite");
  }
  const double counts = std::round(value * scale);
  if (counts < -32768.0 || counts > 32767.0) {
    throw std::invalid_argument(std::string("encode_ft300_stream_frame: ") + name +
                                " is outside the frame's int16 range");
  }
  return static_cast<std::int16_t>(counts);
}

constexpr std::array<const char*, 6> kAxisNames{"Fx", "Fy", "Fz", "Mx", "My", "Mz"};

}  // namespace

std::uint16_t crc16_modbus(std::span<const std::uint8_t> bytes) {
  std::uint16_t crc = 0xFFFF;
  for (const std::uint8_t b : bytes) {
    crc ^= b;
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 1) != 0 ? static_cast<std::uint16_t>((crc >> 1) ^ 0xA001)
                           : static_cast<std::uint16_t>(crc >> 1);
    }
  }
  return crc;
}

std::vector<std::uint8_t> modbus_rtu_read_holding_registers(std::uint8_t slave, std::uint16_t start,
                                                            std::uint16_t count) {
  if (count < 1 || count > 125) {
    throw std::invalid_argument("modbus_rtu_read_holding_registers: count must be in 1..125");
  }
  std::vector<std::uint8_t> out{slave, 0x03};
  append_u16_be(out, start);
  append_u16_be(out, count);
  append_crc(out);
  return out;
}

std::vector<std::uint8_t> modbus_rtu_write_registers(std::uint8_t slave, std::uint16_t start,
                                                     std::span<const std::uint16_t> values) {
  if (values.empty() || values.size() > 123) {
    throw std::invalid_argument("modbus_rtu_write_registers: 1..123 values are required");
  }
  std::vector<std::uint8_t> out{slave, 0x10};
  append_u16_be(out, start);
  append_u16_be(out, static_cast<std::uint16_t>(values.size()));
  out.push_back(static_cast<std::uint8_t>(2 * values.size()));
  for (const std::uint16_t v : values) append_u16_be(out, v);
  append_crc(out);
  return out;
}

std::vector<std::uint8_t> modbus_rtu_write_registers_reply(std::uint8_t slave, std::uint16_t start,
                                                           std::uint16_t count) {
  std::vector<std::uint8_t> out{slave, 0x10};
  append_u16_be(out, start);
  append_u16_be(out, count);
  append_crc(out);
  return out;
}

std::vector<std::uint8_t> ft300_start_stream_request(std::uint8_t slave) {
  const std::array<std::uint16_t, 1> value{ft300::kStartStreamValue};
  return modbus_rtu_write_registers(slave, ft300::kStreamRegister, value);
}

std::vector<std::uint8_t> ft300_read_wrench_request(std::uint8_t slave) {
  return modbus_rtu_read_holding_registers(slave, ft300::kForceRegister, 6);
}

std::array<std::uint8_t, ft300::kFrameSize> encode_ft300_stream_frame(const FtWrench& wrench) {
  std::array<std::uint8_t, ft300::kFrameSize> frame{};
  frame[0] = ft300::kFrameHeader0;
  frame[1] = ft300::kFrameHeader1;
  for (std::size_t i = 0; i < 6; ++i) {
    const double scale = i < 3 ? ft300::kForceScale : ft300::kMomentScale;
    const auto counts = static_cast<std::uint16_t>(to_counts(wrench[i], scale, kAxisNames[i]));
    frame[2 + 2 * i] = static_cast<std::uint8_t>(counts & 0xFF);  // little-endian
    frame[3 + 2 * i] = static_cast<std::uint8_t>(counts >> 8);
  }
  const std::uint16_t crc = crc16_modbus(std::span(frame).first(14));
  frame[14] = static_cast<std::uint8_t>(crc & 0xFF);
  frame[15] = static_cast<std::uint8_t>(crc >> 8);
  return frame;
}

std::optional<FtWrench> decode_ft300_stream_frame(std::span<const std::uint8_t> frame) {
  if (frame.size() != ft300::kFrameSize || frame[0] != ft300::kFrameHeader0 ||
      frame[1] != ft300::kFrameHeader1) {
    return std::nullopt;
  }
  const std::uint16_t crc = crc16_modbus(frame.first(14));
  if (frame[14] != (crc & 0xFF) || frame[15] != (crc >> 8)) return std::nullopt;
  FtWrench wrench{};
  for (std::size_t i = 0; i < 6; ++i) {
    const auto raw = static_cast<std::uint16_t>(frame[2 + 2 * i] | (frame[3 + 2 * i] << 8));
    const auto counts = static_cast<std::int16_t>(raw);
    wrench[i] = counts / (i < 3 ? ft300::kForceScale : ft300::kMomentScale);
  }
  return wrench;
}

void Ft300FrameParser::reset() { *this = Ft300FrameParser{}; }

std::vector<FtWrench> Ft300FrameParser::feed(std::span<const std::uint8_t> bytes) {
  pending_.insert(pending_.end(), bytes.begin(), bytes.end());
  std::vector<FtWrench> out;
  std::size_t pos = 0;  // consumed prefix of pending_, erased once at the end
  const auto skip_one = [&] {
    ++pos;
    ++skipped_bytes_;
    if (rejected_left_ > 0) {
      --rejected_left_;
    } else if (!in_garbage_) {
      in_garbage_ = true;
      ++garbage_runs_;
    }
  };
  while (pos < pending_.size()) {
    const std::size_t left = pending_.size() - pos;
    const bool header_start = pending_[pos] == ft300::kFrameHeader0;
    if (!header_start || (left >= 2 && pending_[pos + 1] != ft300::kFrameHeader1)) {
      skip_one();
      continue;
    }
    if (left < ft300::kFrameSize) break;  // a header: wait for the rest of its frame
    const auto frame = std::span(pending_).subspan(pos, ft300::kFrameSize);
    if (auto wrench = decode_ft300_stream_frame(frame)) {
      out.push_back(*wrench);
      ++frames_;
      pos += ft300::kFrameSize;
      rejected_left_ = 0;
      in_garbage_ = false;
      continue;
    }
    if (rejected_left_ == 0) {
      ++crc_errors_;
      rejected_left_ = ft300::kFrameSize;
      in_garbage_ = false;
    }
    skip_one();
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(pos));
  return out;
}

}  // namespace drawerbench::robot
