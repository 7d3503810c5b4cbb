#include "core/robot/ft_stream_source.hpp"

#include <array>
#include <stdexcept>

#include "core/robot/ft300_protocol.hpp"

namespace drawerbench::robot {

using Clock = std::chrono::steady_clock;

namespace {

// How long one read waits before the reader looks at the clock (silence) and stop() again;
// stop() does not depend on it (it shuts the socket down).
constexpr Millis kReadSlice{50};

double seconds_since_epoch() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

FtStreamSource::FtStreamSource(FtStreamSourceOptions options)
    : options_(std::move(options)), buffer_(options_.buffer_capacity) {
  if (options_.host.empty()) {
    throw std::invalid_argument(
        "FtStreamSourceOptions: host is empty (give the robot controller's address)");
  }
  if (options_.connect_timeout.count() <= 0 || options_.silence_timeout.count() <= 0 ||
      options_.retry_period.count() < 0) {
    throw std::invalid_argument(
        "FtStreamSourceOptions: connect_timeout and silence_timeout must be positive, "
        "retry_period not negative");
  }
}

FtStreamSource::~FtStreamSource() { stop(); }

std::string FtStreamSource::name() const {
  return "FT 300 URCap stream at " + options_.host + ":" + std::to_string(options_.port);
}

void FtStreamSource::start() {
  {
    std::lock_guard lock(mutex_);
    if (running_) return;
  }
  // Connecting on the caller's thread: a wrong address fails here, with the ConnectionError's
  // message (host:port and what to check), not later in stats().
  auto connection = TcpConnection::connect(options_.host, options_.port, options_.connect_timeout,
                                           "FT 300 URCap stream");
  std::lock_guard lock(mutex_);
  connection_ = std::move(connection);
  connected_ = true;
  stopping_ = false;
  running_ = true;
  started_ = Clock::now();
  buffer_.reopen();
  reader_ = std::thread([this] { run(); });
}

void FtStreamSource::stop() {
  {
    std::lock_guard lock(mutex_);
    if (!running_) return;
    stopping_ = true;
    if (connection_) connection_->shutdown();
  }
  stop_cv_.notify_all();
  if (reader_.joinable()) reader_.join();
  std::lock_guard lock(mutex_);
  connection_.reset();
  connected_ = false;
  running_ = false;
  buffer_.close();  // wait_next() returns at once from now on
}

std::vector<ForceSample> FtStreamSource::take() { return buffer_.take_all(); }

std::optional<ForceSample> FtStreamSource::wait_next(Millis timeout) {
  return buffer_.pop(timeout);
}

ForceSourceStats FtStreamSource::stats() const {
  std::lock_guard lock(mutex_);
  ForceSourceStats s;
  s.received = received_;
  s.dropped = buffer_.dropped();
  s.malformed = malformed_;
  s.reconnects = reconnects_;
  s.connected = connected_;
  s.last_error = last_error_;
  return s;
}

void FtStreamSource::set_error(std::string message) {
  std::lock_guard lock(mutex_);
  last_error_ = std::move(message);
}

void FtStreamSource::run() {
  TcpConnection* connection = nullptr;
  {
    std::lock_guard lock(mutex_);
    connection = connection_.get();
  }
  for (;;) {
    const std::string failure = read_connection(*connection);
    {
      std::lock_guard lock(mutex_);
      connected_ = false;
      if (stopping_) return;
      last_error_ = failure;
    }
    if (!options_.auto_reconnect) return;
    std::unique_ptr<TcpConnection> next;
    while (!next) {
      next = reconnect();
      std::lock_guard lock(mutex_);
      if (stopping_) return;
    }
    std::lock_guard lock(mutex_);
    if (stopping_) return;          // stop() shut the old one down; this one closes here
    connection_ = std::move(next);  // the old one is no longer read: safe to destroy
    connection = connection_.get();
    connected_ = true;
    ++reconnects_;
  }
}

std::unique_ptr<TcpConnection> FtStreamSource::reconnect() {
  {
    std::unique_lock lock(mutex_);
    stop_cv_.wait_for(lock, options_.retry_period, [this] { return stopping_; });
    if (stopping_) return nullptr;
  }
  try {
    return TcpConnection::connect(options_.host, options_.port, options_.connect_timeout,
                                  "FT 300 URCap stream");
  } catch (const ConnectionError& e) {
    set_error(std::string(e.what()) + " (reconnecting every " +
              std::to_string(options_.retry_period.count()) + " ms)");
    return nullptr;
  }
}

std::string FtStreamSource::read_connection(TcpConnection& connection) {
  FtStreamParser parser;  // per connection: a half tuple never joins the next connection's
  std::size_t malformed_seen = 0;
  auto last_tuple = Clock::now();
  bool silence_reported = false;
  std::array<std::uint8_t, 4096> buf{};
  for (;;) {
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return {};
    }
    std::size_t n = 0;
    try {
      n = connection.read_some(buf.data(), buf.size(),
                               std::min(kReadSlice, options_.silence_timeout));
    } catch (const ConnectionError& e) {
      return std::string(e.what()) + (options_.auto_reconnect ? "; reconnecting" : "");
    }
    const auto now = Clock::now();
    std::size_t tuples = 0;
    if (n > 0) {
      const auto wrenches =
          parser.feed(std::string_view(reinterpret_cast<const char*>(buf.data()), n));
      const double host_time = seconds_since_epoch();
      const double source_time = std::chrono::duration<double>(now - started_).count();
      for (const auto& w : wrenches)
        buffer_.push(ForceSample{host_time, source_time, w, std::nullopt});
      tuples = wrenches.size();
      std::lock_guard lock(mutex_);
      received_ += tuples;
      malformed_ += parser.malformed_count() - malformed_seen;
      malformed_seen = parser.malformed_count();
    }
    if (tuples > 0) {
      last_tuple = now;
      silence_reported = false;
    } else if (!silence_reported && now - last_tuple >= options_.silence_timeout) {
      silence_reported = true;
      set_error(name() + ": connected, but no tuple for " +
                std::to_string(options_.silence_timeout.count()) +
                " ms; is the Robotiq URCap running and the sensor plugged in?");
    }
  }
}

}  // namespace drawerbench::robot
