#include "core/sim/devices/ft_stream_server.hpp"

#include <asio.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "core/sim/tcp_server.hpp"

namespace drawerbench::sim {

using asio::ip::tcp;
using Clock = std::chrono::steady_clock;

namespace {

// Bytes a client may have waiting in its queue (beyond the kernel's send buffer) before new
// samples are skipped for it; only whole tuples are ever queued, so the stream stays parseable.
constexpr std::size_t kMaxQueuedBytes = 4096;
// How long a connection thread waits for the next sample before it looks at its socket again.
constexpr auto kClientWait = std::chrono::milliseconds(10);
constexpr double kMaxRateHz = 10000.0;

}  // namespace

// ---------------------------------------------------------------------------------------------
// Server

struct FtStreamServer::Impl {
  Source source;
  FtStreamServerOptions options;
  std::unique_ptr<TcpServer> tcp;

  std::mutex mutex;
  std::condition_variable sample_cv;  // a new sample is out
  std::condition_variable clock_cv;   // the clock must stop
  std::uint64_t sequence = 0;
  std::string latest;
  bool clock_stopping = false;
  std::thread clock;

  std::atomic<std::uint64_t> published{0};
  std::atomic<std::uint64_t> dropped{0};

  Impl(Source s, FtStreamServerOptions o) : source(std::move(s)), options(std::move(o)) {}
  void run_clock();
  void serve(tcp::socket& socket, const std::atomic<bool>& stopping);
  void stop_clock();
};

void FtStreamServer::Impl::run_clock() {
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(1.0 / options.rate_hz));
  auto next = Clock::now();
  std::unique_lock lock(mutex);
  while (!clock_stopping) {
    next += period;  // absolute deadlines: no drift from the time each tick takes
    if (clock_cv.wait_until(lock, next, [this] { return clock_stopping; })) break;
    const auto now = Clock::now();
    if (now - next > 10 * period) next = now;  // far behind (suspended, overloaded): re-anchor
    if (tcp->client_count() == 0) continue;
    lock.unlock();
    std::optional<std::string> tuple;
    try {
      tuple = format_ft_stream_tuple(source());
    } catch (const std::exception&) {
      // A failing source or a non-finite value: this tick sends nothing (never a bad tuple).
    }
    lock.lock();
    if (tuple) {
      latest = std::move(*tuple);
      ++sequence;
      ++published;
      sample_cv.notify_all();
    }
  }
}

void FtStreamServer::Impl::stop_clock() {
  {
    std::lock_guard lock(mutex);
    clock_stopping = true;
  }
  clock_cv.notify_all();
  if (clock.joinable()) clock.join();
}

void FtStreamServer::Impl::serve(tcp::socket& socket, const std::atomic<bool>& stopping) {
  asio::error_code ec;
  socket.non_blocking(true, ec);
  if (ec) return;
  if (options.socket_send_buffer_bytes > 0) {
    socket.set_option(asio::socket_base::send_buffer_size(options.socket_send_buffer_bytes), ec);
  }
  std::uint64_t seen = 0;
  {
    std::lock_guard lock(mutex);
    seen = sequence;  // start with the next sample
  }
  std::string outbox;
  std::optional<Clock::time_point> stalled_since;
  std::array<char, 512> in{};
  while (!stopping.load()) {
    std::string sample;
    {
      std::unique_lock lock(mutex);
      sample_cv.wait_for(lock, kClientWait, [&] { return sequence != seen; });
      if (sequence != seen) {
        seen = sequence;
        sample = latest;
      }
    }
    // Whatever the client sends is read and ignored; EOF or an error ends the connection.
    while (true) {
      socket.read_some(asio::buffer(in), ec);
      if (ec == asio::error::would_block || ec == asio::error::try_again) {
        ec.clear();
        break;
      }
      if (ec) return;
    }
    if (!sample.empty() && outbox.size() < kMaxQueuedBytes) outbox += sample;
    while (!outbox.empty()) {
      const std::size_t n = socket.write_some(asio::buffer(outbox), ec);
      if (ec == asio::error::would_block || ec == asio::error::try_again) {
        ec.clear();
        break;
      }
      if (ec) return;
      outbox.erase(0, n);
      stalled_since.reset();  // progress
    }
    if (outbox.empty()) {
      stalled_since.reset();
      continue;
    }
    const auto now = Clock::now();
    if (!stalled_since) {
      stalled_since = now;
    } else if (std::chrono::duration<double>(now - *stalled_since).count() >
               options.slow_client_timeout_s) {
      ++dropped;  // its send buffer stayed full: drop it rather than queue without end
      return;
    }
  }
}

FtStreamServer::FtStreamServer(Source source, FtStreamServerOptions options)
    : impl_(std::make_unique<Impl>(std::move(source), std::move(options))) {
  if (!impl_->source) throw std::invalid_argument("FtStreamServer: source is empty");
  const double rate = impl_->options.rate_hz;
  if (!std::isfinite(rate) || rate <= 0.0 || rate > kMaxRateHz) {
    throw std::invalid_argument("FtStreamServerOptions: rate_hz must be in (0, 10000]");
  }
  const double timeout = impl_->options.slow_client_timeout_s;
  if (!std::isfinite(timeout) || timeout < 0.0) {
    throw std::invalid_argument("FtStreamServerOptions: slow_client_timeout_s must be >= 0");
  }
  Impl* impl = impl_.get();
  impl_->tcp =
      std::make_unique<TcpServer>(impl_->options.bind_address, impl_->options.port,
                                  [impl](tcp::socket& socket, const std::atomic<bool>& stopping) {
                                    impl->serve(socket, stopping);
                                  });
  port_ = impl_->tcp->port();
  impl_->clock = std::thread([impl] { impl->run_clock(); });
}

FtStreamServer::~FtStreamServer() { stop(); }

void FtStreamServer::stop() {
  impl_->tcp->stop();
  impl_->stop_clock();
}

std::size_t FtStreamServer::client_count() const { return impl_->tcp->client_count(); }

std::uint64_t FtStreamServer::samples_published() const { return impl_->published.load(); }

std::uint64_t FtStreamServer::dropped_slow_clients() const { return impl_->dropped.load(); }

}  // namespace drawerbench::sim
