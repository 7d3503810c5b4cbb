#include "core/robot/ft300_serial_source.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "core/robot/ft300_protocol.hpp"

namespace drawerbench::robot {

using Clock = std::chrono::steady_clock;
using Millis = std::chrono::milliseconds;

namespace {

// How long one poll() waits before the reader looks at the clock (silence) and stop() again.
constexpr int kReadSliceMs = 20;
constexpr Millis kWriteTimeout{1000};

double seconds_since_epoch() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// Writes every byte to the non-blocking fd within `timeout`; false if it could not.
bool write_all(int fd, const std::uint8_t* data, std::size_t n, Millis timeout) {
  const auto deadline = Clock::now() + timeout;
  std::size_t sent = 0;
  while (sent < n) {
    const ssize_t w = ::write(fd, data + sent, n - sent);
    if (w > 0) {
      sent += static_cast<std::size_t>(w);
      continue;
    }
    if (w < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return false;
    const auto left = std::chrono::duration_cast<Millis>(deadline - Clock::now()).count();
    if (left <= 0) return false;
    pollfd p{fd, POLLOUT, 0};
    ::poll(&p, 1, static_cast<int>(left));
  }
  return true;
}

}  // namespace

std::string describe_serial_open_error(const std::string& device, int error_number) {
  const std::string where = "FT 300 serial device " + device;
  switch (error_number) {
    case ENOENT:
    case ENODEV:
    case ENXIO:
      return where +
             " does not exist; is the sensor's USB cable plugged in? (ls /dev/ttyUSB* "
             "/dev/serial/by-id/)";
    case EACCES:
    case EPERM:
      return where +
             ": permission denied; add yourself to the dialout group (sudo usermod -aG "
             "dialout $USER, then log out and in again)";
    case EBUSY:
      return where + " is busy; is another program (a ROS driver, a terminal) using it?";
    case ENOTTY:
      return where + " is not a serial device; give the sensor's tty (e.g. /dev/ttyUSB0)";
    default:
      return where + ": cannot open it (" + std::strerror(error_number) + ")";
  }
}

Ft300SerialSource::Ft300SerialSource(Ft300SerialSourceOptions options)
    : options_(std::move(options)), buffer_(options_.buffer_capacity) {
  if (options_.device.empty()) {
    throw std::invalid_argument("Ft300SerialSourceOptions: device is empty (e.g. /dev/ttyUSB0)");
  }
  if (options_.silence_timeout.count() <= 0 || options_.stop_stream_duration.count() < 0) {
    throw std::invalid_argument(
        "Ft300SerialSourceOptions: silence_timeout must be positive, stop_stream_duration not "
        "negative");
  }
}

Ft300SerialSource::~Ft300SerialSource() { stop(); }

void Ft300SerialSource::start() {
  {
    std::lock_guard lock(mutex_);
    if (running_) return;
  }
  const int fd = ::open(options_.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(describe_serial_open_error(options_.device, errno));
  const auto fail = [&](const std::string& message) {
    ::close(fd);
    throw std::runtime_error(message);
  };
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) fail(describe_serial_open_error(options_.device, errno));
  // Raw bytes: no line editing, no echo, no CR/LF translation, no flow control; 8N1.
  ::cfmakeraw(&tio);
  tio.c_cflag &= ~static_cast<tcflag_t>(PARENB | CSTOPB | CSIZE | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, B19200);
  ::cfsetospeed(&tio, B19200);
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) {
    fail("FT 300 serial device " + options_.device + ": cannot set 19200 8N1 raw mode (" +
         std::strerror(errno) + ")");
  }
  ::tcflush(fd, TCIOFLUSH);  // stale bytes from before (e.g. a previous stream) are not ours
  const auto request = ft300_start_stream_request(options_.slave_id);
  if (!write_all(fd, request.data(), request.size(), kWriteTimeout)) {
    fail("FT 300 serial device " + options_.device + ": cannot send the start-streaming request (" +
         std::strerror(errno) + ")");
  }
  std::lock_guard lock(mutex_);
  fd_ = fd;
  stopping_ = false;
  link_lost_ = false;
  running_ = true;
  started_ = Clock::now();
  buffer_.reopen();
  reader_ = std::thread([this] { run(); });
}

void Ft300SerialSource::stop() {
  {
    std::lock_guard lock(mutex_);
    if (!running_) return;
  }
  stopping_ = true;
  if (reader_.joinable()) reader_.join();
  send_stop_bytes();
  ::close(fd_);
  fd_ = -1;
  std::lock_guard lock(mutex_);
  running_ = false;
  buffer_.close();  // wait_next() returns at once from now on
}

void Ft300SerialSource::send_stop_bytes() {
  // 19200 baud carries about 19 bytes per 10 ms: a steady run of 0xFF for the whole duration.
  std::array<std::uint8_t, 19> ff{};
  ff.fill(0xFF);
  const auto deadline = Clock::now() + options_.stop_stream_duration;
  while (Clock::now() < deadline) {
    if (!write_all(fd_, ff.data(), ff.size(), Millis(100))) {
      set_error(name() + ": could not send the stop bytes (" + std::strerror(errno) +
                "); the sensor may still be streaming");
      return;
    }
    std::this_thread::sleep_for(Millis(10));
  }
}

std::vector<ForceSample> Ft300SerialSource::take() { return buffer_.take_all(); }

std::optional<ForceSample> Ft300SerialSource::wait_next(Millis timeout) {
  return buffer_.pop(timeout);
}

ForceSourceStats Ft300SerialSource::stats() const {
  std::lock_guard lock(mutex_);
  ForceSourceStats s;
  s.received = received_;
  s.dropped = buffer_.dropped();
  s.malformed = malformed_;
  s.connected = running_ && !stopping_.load() && !link_lost_;
  s.last_error = last_error_;
  return s;
}

void Ft300SerialSource::set_error(std::string message) {
  std::lock_guard lock(mutex_);
  last_error_ = std::move(message);
}

void Ft300SerialSource::lose_link(std::string message) {
  std::lock_guard lock(mutex_);
  last_error_ = std::move(message);
  link_lost_ = true;
}

void Ft300SerialSource::run() {
  Ft300FrameParser parser;
  std::size_t malformed_seen = 0;
  // The sensor first answers the start request (an FC16 reply); those bytes are not frames.
  const auto reply = modbus_rtu_write_registers_reply(options_.slave_id, ft300::kStreamRegister, 1);
  std::size_t reply_matched = 0;
  bool reply_done = false;
  auto last_frame = Clock::now();
  bool silence_reported = false;
  std::array<std::uint8_t, 1024> buf{};
  while (!stopping_.load()) {
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, kReadSliceMs);
    std::size_t n = 0;
    if (r > 0 && (p.revents & (POLLERR | POLLNVAL)) != 0) {
      lose_link(name() + ": the device reported an error (unplugged?)");
      return;
    }
    if (r > 0) {
      const ssize_t k = ::read(fd_, buf.data(), buf.size());
      const bool hung_up = (p.revents & POLLHUP) != 0;
      if (k > 0) {
        n = static_cast<std::size_t>(k);
      } else if (k < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        lose_link(name() + ": read failed (" + std::strerror(errno) + "; unplugged?)");
        return;
      } else if (hung_up) {
        // Nothing to read and the line hung up: the adapter is gone, waiting cannot help.
        lose_link(name() + ": the line hung up (unplugged?)");
        return;
      }
    }
    const auto now = Clock::now();
    std::size_t frames = 0;
    if (n > 0) {
      std::vector<std::uint8_t> bytes(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
      if (!reply_done) {
        std::size_t i = 0;
        while (i < bytes.size() && reply_matched < reply.size() &&
               bytes[i] == reply[reply_matched]) {
          ++i;
          ++reply_matched;
        }
        if (reply_matched == reply.size()) {
          reply_done = true;
          bytes.erase(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(i));
        } else if (i < bytes.size()) {
          // Not the reply after all: what matched so far is stream data like the rest.
          reply_done = true;
          bytes.erase(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(i));
          bytes.insert(bytes.begin(), reply.begin(),
                       reply.begin() + static_cast<std::ptrdiff_t>(reply_matched));
        } else {
          bytes.clear();  // the reply so far; the rest comes with the next read
        }
      }
      const auto wrenches = parser.feed(bytes);
      const double host_time = seconds_since_epoch();
      const double source_time = std::chrono::duration<double>(now - started_).count();
      for (const auto& w : wrenches)
        buffer_.push(ForceSample{host_time, source_time, w, std::nullopt});
      frames = wrenches.size();
      std::lock_guard lock(mutex_);
      received_ += frames;
      malformed_ += parser.malformed_count() - malformed_seen;
      malformed_seen = parser.malformed_count();
    }
    if (frames > 0) {
      last_frame = now;
      silence_reported = false;
    } else if (!silence_reported && now - last_frame >= options_.silence_timeout) {
      silence_reported = true;
      set_error(name() + ": no frame for " + std::to_string(options_.silence_timeout.count()) +
                " ms; is the sensor powered, and is this its device?");
    }
  }
}

}  // namespace drawerbench::robot
