#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/robot/ft300_protocol.hpp"
#include "tests/support/hex.hpp"

using namespace drawerbench::robot;
using drawerbench::test::from_hex;

namespace {

// Values that print exactly with 6 decimals, so what is parsed back equals what was sent.
const FtWrench kWrench{1.5, -2.25, 3.0, 0.125, -0.5, 0.0625};

std::vector<std::uint8_t> bytes_of(const std::array<std::uint8_t, ft300::kFrameSize>& frame) {
  return {frame.begin(), frame.end()};
}

std::vector<std::uint8_t> concat(std::initializer_list<std::vector<std::uint8_t>> parts) {
  std::vector<std::uint8_t> out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Format and parsing

TEST(FtStreamFormat, MatchesTheUrcapTupleLayout) {
  EXPECT_EQ(format_ft_stream_tuple(kWrench),
            "(1.500000 , -2.250000 , 3.000000 , 0.125000 , -0.500000 , 0.062500)");
  EXPECT_EQ(format_ft_stream_tuple({-0.496107, 2.77567, 3.597977, 0.129794, 0.073098, -0.097744}),
            "(-0.496107 , 2.775670 , 3.597977 , 0.129794 , 0.073098 , -0.097744)");
  EXPECT_EQ(format_ft_stream_tuple({0, 0, 0, 0, 0, 0}),
            "(0.000000 , 0.000000 , 0.000000 , 0.000000 , 0.000000 , 0.000000)");
  EXPECT_EQ(format_ft_stream_tuple({1234.5678901, 0, 0, 0, 0, 1e-7}),
            "(1234.567890 , 0.000000 , 0.000000 , 0.000000 , 0.000000 , 0.000000)");
}

TEST(FtStreamFormat, RefusesNonFiniteValues) {
  EXPECT_THROW(format_ft_stream_tuple({std::nan(""), 0, 0, 0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(format_ft_stream_tuple({0, 0, 0, 0, 0, HUGE_VAL}), std::invalid_argument);
}

TEST(FtStreamFormat, ParsesWhatItFormats) {
  const auto parsed = parse_ft_stream_tuple(format_ft_stream_tuple(kWrench));
  ASSERT_TRUE(parsed);
  EXPECT_EQ(*parsed, kWrench);
  const FtWrench lab{-0.496107, 2.77567, 3.597977, 0.129794, 0.073098, -0.097744};
  const auto back = parse_ft_stream_tuple(format_ft_stream_tuple(lab));
  ASSERT_TRUE(back);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR((*back)[i], lab[i], 5e-7);
}

TEST(FtStreamFormat, ToleratesSpacingVariants) {
  for (const char* text : {"(1,2,3,4,5,6)", "( 1 , 2 , 3 , 4 , 5 , 6 )", "(1 ,2, 3,\t4 , 5,6)",
                           "  (1,2,3,4,5,6)\r\n", "(1.0 , 2.00 , 3e0 , 4. , .5e1 , 6)"}) {
    const auto t = parse_ft_stream_tuple(text);
    ASSERT_TRUE(t) << text;
    EXPECT_EQ(*t, (FtWrench{1, 2, 3, 4, 5, 6})) << text;
  }
  const auto negative = parse_ft_stream_tuple("(-1.25 , -0.000000 , -3 , 0 , 0 , 0)");
  ASSERT_TRUE(negative);
  EXPECT_EQ((*negative)[0], -1.25);
}

TEST(FtStreamFormat, RejectsMalformedTuples) {
  for (const char* text : {"",
                           "()",
                           "(1,2,3,4,5)",
                           "(1,2,3,4,5,6,7)",
                           "(1,,3,4,5,6)",
                           "(1,2,3,4,5,)",
                           "(1,2,3,4,5,6",
                           "1,2,3,4,5,6)",
                           "1,2,3,4,5,6",
                           "(a,2,3,4,5,6)",
                           "(1x,2,3,4,5,6)",
                           "(1 2,3,4,5,6,7)",
                           "(nan,2,3,4,5,6)",
                           "(1,2,3,inf,5,6)",
                           "(+1,2,3,4,5,6)",
                           "(0x10,2,3,4,5,6)",
                           "(1e999,2,3,4,5,6)",
                           "(1,2,3,4,5,6)x",
                           "x(1,2,3,4,5,6)",
                           "(1,2,3,4,5,6)(1,2,3,4,5,6)",
                           "((1,2,3,4,5,6))",
                           "(1;2;3;4;5;6)",
                           "(1,2,3\n,4,5,6)"}) {
    EXPECT_FALSE(parse_ft_stream_tuple(text)) << "accepted: " << text;
  }
}

TEST(FtStreamParser, ReassemblesTuplesSplitAnywhere) {
  const std::string one = format_ft_stream_tuple(kWrench);
  const std::string stream = one + one + one;
  FtStreamParser parser;
  std::vector<FtWrench> got;
  for (const char c : stream) {
    for (const auto& t : parser.feed(std::string_view(&c, 1))) got.push_back(t);
  }
  ASSERT_EQ(got.size(), 3u);
  for (const auto& t : got) EXPECT_EQ(t, kWrench);
  EXPECT_EQ(parser.malformed_count(), 0u);
  EXPECT_EQ(parser.tuple_count(), 3u);
  // All at once, with line ends between tuples.
  FtStreamParser whole;
  EXPECT_EQ(whole.feed(one + "\r\n" + one + "\n").size(), 2u);
  EXPECT_EQ(whole.malformed_count(), 0u);
}

TEST(FtStreamParser, SkipsAndCountsMalformedInput) {
  FtStreamParser parser(64);
  const std::string good = "(1,2,3,4,5,6)";
  std::vector<FtWrench> got;
  const auto feed = [&](const std::string& s) {
    for (const auto& t : parser.feed(s)) got.push_back(t);
  };
  feed("3 , 4 , 5)");  // joined mid-tuple: junk up to the next '('
  feed(good);
  EXPECT_EQ(parser.malformed_count(), 1u);
  feed("(1,2,3)");  // too few values
  EXPECT_EQ(parser.malformed_count(), 2u);
  feed("(1,2,3" + good);  // never closed, then a good one
  EXPECT_EQ(parser.malformed_count(), 3u);
  feed("(" + std::string(100, '1') + ")" + good);  // longer than 64: dropped
  EXPECT_EQ(parser.malformed_count(), 4u);
  feed("garbage between" + good);
  EXPECT_EQ(parser.malformed_count(), 5u);
  ASSERT_EQ(got.size(), 4u);
  for (const auto& t : got) EXPECT_EQ(t, (FtWrench{1, 2, 3, 4, 5, 6}));
  parser.reset();
  EXPECT_EQ(parser.malformed_count(), 0u);
  EXPECT_EQ(parser.feed("4,5,6)").size(), 0u);
}

// ---------------------------------------------------------------------------------------------
// Serial: CRC, Modbus RTU requests

TEST(Ft300Serial, CrcReproducesTheManualsCheckFrame) {
  // robot-protocols.md: "Check frame: 09 03 00 B4 00 06 84 A6 (read 6 registers from 180)".
  const auto check = from_hex("090300b4000684a6");
  EXPECT_EQ(crc16_modbus(std::span(check).first(6)), 0xA684);
  EXPECT_EQ(ft300_read_wrench_request(), check);
  EXPECT_EQ(modbus_rtu_read_holding_registers(9, 180, 6), check);
  // The CRC of a message with its CRC appended (low byte first) is 0: the receiver's check.
  EXPECT_EQ(crc16_modbus(check), 0);
  // The standard CRC-16/MODBUS check value ("123456789" -> 0x4B37).
  const std::string digits = "123456789";
  EXPECT_EQ(
      crc16_modbus(std::span(reinterpret_cast<const std::uint8_t*>(digits.data()), digits.size())),
      0x4B37);
}

TEST(Ft300Serial, StartStreamRequestWritesRegister410) {
  // FC16, slave 9, register 410 = 0x019A, one register, 2 bytes, value 0x0200, CRC low first.
  EXPECT_EQ(ft300_start_stream_request(), from_hex("0910019a0001020200cdca"));
  EXPECT_EQ(crc16_modbus(ft300_start_stream_request()), 0);
  const auto reply = modbus_rtu_write_registers_reply(9, 410, 1);
  ASSERT_EQ(reply.size(), 8u);
  EXPECT_EQ(std::vector<std::uint8_t>(reply.begin(), reply.begin() + 6), from_hex("0910019a0001"));
  EXPECT_EQ(crc16_modbus(reply), 0);
}

TEST(Ft300Serial, RequestBuildersCheckTheirCounts) {
  EXPECT_THROW(modbus_rtu_read_holding_registers(9, 0, 0), std::invalid_argument);
  EXPECT_THROW(modbus_rtu_read_holding_registers(9, 0, 126), std::invalid_argument);
  EXPECT_THROW(modbus_rtu_write_registers(9, 0, std::vector<std::uint16_t>{}),
               std::invalid_argument);
  EXPECT_THROW(modbus_rtu_write_registers(9, 0, std::vector<std::uint16_t>(124, 0)),
               std::invalid_argument);
  // Two registers: byte count 4, values big-endian, then the CRC (which checks to 0).
  const auto request = modbus_rtu_write_registers(1, 0x0102, std::vector<std::uint16_t>{0xA1B2, 3});
  ASSERT_EQ(request.size(), 13u);
  EXPECT_EQ(std::vector<std::uint8_t>(request.begin(), request.begin() + 11),
            from_hex("01100102000204a1b20003"));
  EXPECT_EQ(crc16_modbus(request), 0);
}

// ---------------------------------------------------------------------------------------------
// Serial: stream frames

TEST(Ft300Frame, EncodesHeaderLittleEndianValuesAndCrc) {
  // Fx 1.5 N = 150 = 0x0096, Fy -2.25 N = -225 = 0xFF1F, Fz 3 N = 300 = 0x012C,
  // Mx 0.125 Nm = 125 = 0x007D, My -0.5 Nm = -500 = 0xFE0C, Mz 0.0625 Nm -> 63 (rounded) = 0x003F.
  const auto frame = encode_ft300_stream_frame(kWrench);
  const auto head = from_hex(
      "204e"
      "9600"
      "1fff"
      "2c01"
      "7d00"
      "0cfe"
      "3f00");
  ASSERT_EQ(head.size(), 14u);
  EXPECT_EQ(std::vector<std::uint8_t>(frame.begin(), frame.begin() + 14), head);
  const std::uint16_t crc = crc16_modbus(head);
  EXPECT_EQ(frame[14], crc & 0xFF);
  EXPECT_EQ(frame[15], crc >> 8);
}

TEST(Ft300Frame, DecodesWithTheSensorsScaling) {
  const auto decoded = decode_ft300_stream_frame(encode_ft300_stream_frame(kWrench));
  ASSERT_TRUE(decoded);
  const FtWrench expected{1.5, -2.25, 3.0, 0.125, -0.5, 0.063};  // Mz quantised to 1/1000 Nm
  for (std::size_t i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ((*decoded)[i], expected[i]) << i;
  // The extremes of the int16 range.
  const FtWrench extremes{327.67, -327.68, 0.01, 32.767, -32.768, -0.001};
  const auto back = decode_ft300_stream_frame(encode_ft300_stream_frame(extremes));
  ASSERT_TRUE(back);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ((*back)[i], extremes[i]) << i;
}

TEST(Ft300Frame, RejectsBadFramesAndValues) {
  auto frame = bytes_of(encode_ft300_stream_frame(kWrench));
  EXPECT_TRUE(decode_ft300_stream_frame(frame));
  for (std::size_t i = 0; i < frame.size(); ++i) {
    auto bad = frame;
    bad[i] ^= 0x01;  // any single-bit error: wrong header or wrong CRC
    EXPECT_FALSE(decode_ft300_stream_frame(bad)) << "byte " << i;
  }
  EXPECT_FALSE(decode_ft300_stream_frame(std::span(frame).first(15)));
  EXPECT_THROW(encode_ft300_stream_frame({327.68, 0, 0, 0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(encode_ft300_stream_frame({0, 0, 0, 0, 0, 32.768}), std::invalid_argument);
  EXPECT_THROW(encode_ft300_stream_frame({0, std::nan(""), 0, 0, 0, 0}), std::invalid_argument);
}

TEST(Ft300FrameParser, ReassemblesFramesSplitAnywhere) {
  const auto a = bytes_of(encode_ft300_stream_frame(kWrench));
  const auto b = bytes_of(encode_ft300_stream_frame({-1, 2, -3, 0.004, -0.005, 0.006}));
  const auto stream = concat({a, b, a});
  Ft300FrameParser parser;
  std::vector<FtWrench> got;
  for (const std::uint8_t byte : stream) {
    for (const auto& w : parser.feed(std::span(&byte, 1))) got.push_back(w);
  }
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[1], (FtWrench{-1, 2, -3, 0.004, -0.005, 0.006}));
  EXPECT_EQ(got[0], got[2]);
  EXPECT_EQ(parser.frame_count(), 3u);
  EXPECT_EQ(parser.malformed_count(), 0u);
  EXPECT_EQ(parser.skipped_bytes(), 0u);
}

TEST(Ft300FrameParser, ResynchronisesAfterGarbageAndBadCrc) {
  const auto good = bytes_of(encode_ft300_stream_frame(kWrench));
  auto corrupt = good;
  corrupt[7] ^= 0x40;  // a data byte: the header is fine, the CRC is not
  Ft300FrameParser parser;
  std::vector<FtWrench> got;
  const auto feed = [&](const std::vector<std::uint8_t>& bytes) {
    for (const auto& w : parser.feed(bytes)) got.push_back(w);
  };
  // Joining mid-frame: the tail of a frame, then a good one.
  feed(concat({std::vector<std::uint8_t>(good.begin() + 5, good.end()), good}));
  EXPECT_EQ(got.size(), 1u);
  EXPECT_EQ(parser.garbage_run_count(), 1u);
  EXPECT_EQ(parser.crc_error_count(), 0u);
  // A corrupted frame, then a good one: one CRC error, the good one kept.
  feed(concat({corrupt, good}));
  EXPECT_EQ(got.size(), 2u);
  EXPECT_EQ(parser.crc_error_count(), 1u);
  EXPECT_EQ(parser.garbage_run_count(), 1u);
  // A truncated frame (its last 6 bytes lost), then a good one: the bad candidate spans into
  // the good frame; resynchronising one byte at a time finds the good one.
  feed(concat({std::vector<std::uint8_t>(good.begin(), good.begin() + 10), good}));
  EXPECT_EQ(got.size(), 3u);
  EXPECT_EQ(parser.crc_error_count(), 2u);
  // Garbage that contains a lone header byte and a false header.
  feed(concat({from_hex("ff20ff204e0102"), good, good}));
  EXPECT_EQ(got.size(), 5u);
  EXPECT_EQ(parser.frame_count(), 5u);
  // The false header's 16 bytes fail the CRC (1 more), what came before it is one run.
  EXPECT_EQ(parser.crc_error_count(), 3u);
  EXPECT_EQ(parser.garbage_run_count(), 2u);
  EXPECT_EQ(parser.malformed_count(), 5u);
  for (const auto& w : got) {
    EXPECT_DOUBLE_EQ(w[0], 1.5);
    EXPECT_DOUBLE_EQ(w[4], -0.5);
  }
  parser.reset();
  EXPECT_EQ(parser.malformed_count(), 0u);
  EXPECT_EQ(parser.frame_count(), 0u);
  EXPECT_TRUE(parser.feed(std::span(good).first(15)).empty());
  EXPECT_EQ(parser.feed(std::span(good).last(1)).size(), 1u);
}
