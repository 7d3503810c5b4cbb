#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

#include "core/robot/force_source.hpp"
#include "core/robot/ring_buffer.hpp"

namespace drawerbench::robot {

struct Ft300SerialSourceOptions {
  std::string device;         // e.g. /dev/ttyUSB0 or /dev/serial/by-id/usb-FTDI_...
  std::uint8_t slave_id = 9;  // the sensor's Modbus RTU address
  // The sensor leaves streaming mode when it receives 0xFF bytes for about 0.5 s; stop() sends
  // them this long (tests shorten it).
  std::chrono::milliseconds stop_stream_duration{500};
  // No frame for this long is reported in stats().last_error (the sensor streams at 100 Hz).
  std::chrono::milliseconds silence_timeout{500};
  std::size_t buffer_capacity = 4096;  // samples kept for take(); the oldest are dropped
};

// Why opening a serial device failed, naming the path and the fix (e.g. EACCES: "add yourself
// to the dialout group").
std::string describe_serial_open_error(const std::string& device, int error_number);

// The FT 300-S over its own USB serial link, as a ForceSource in the sensor frame: the device is
// opened raw at 19200 8N1, the start-streaming request (register 410 = 0x0200, FC16) is sent,
// and a reader thread parses the 16-byte frames (Ft300FrameParser: CRC checked, resynchronised
// on the 0x20 0x4E header) into a drop-oldest ring buffer. The sensor's answer to the start
// request is recognised and skipped, not counted as malformed. stop() joins the reader, sends
// 0xFF for stop_stream_duration so the sensor leaves streaming mode, and closes the device.
class Ft300SerialSource final : public ForceSource {
 public:
  explicit Ft300SerialSource(Ft300SerialSourceOptions options);
  ~Ft300SerialSource() override;
  Ft300SerialSource(const Ft300SerialSource&) = delete;
  Ft300SerialSource& operator=(const Ft300SerialSource&) = delete;

  std::string name() const override { return "FT 300 serial at " + options_.device; }
  WrenchFrame frame() const override { return WrenchFrame::kSensor; }
  // Throws std::runtime_error naming the device (missing, permission, not a serial device) or a
  // failed write of the start request.
  void start() override;
  void stop() override;
  std::vector<ForceSample> take() override;
  std::optional<ForceSample> wait_next(std::chrono::milliseconds timeout) override;
  ForceSourceStats stats() const override;

 private:
  void run();
  void send_stop_bytes();
  void set_error(std::string message);
  void lose_link(std::string message);

  Ft300SerialSourceOptions options_;
  RingBuffer<ForceSample> buffer_;
  std::thread reader_;
  std::atomic<bool> stopping_{false};
  int fd_ = -1;
  std::chrono::steady_clock::time_point started_{};

  mutable std::mutex mutex_;  // guards what follows
  bool running_ = false;
  bool link_lost_ = false;  // the reader ended on a device error (unplugged, ...)
  std::uint64_t received_ = 0;
  std::uint64_t malformed_ = 0;
  std::string last_error_;
};

}  // namespace drawerbench::robot
