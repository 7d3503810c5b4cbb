#include "core/robot/tcp_connection.hpp"

#include <poll.h>
#include <sys/socket.h>

#include <asio/connect.hpp>
#include <asio/io_context.hpp>
#include <asio/ip/tcp.hpp>
#include <atomic>
#include <cerrno>
#include <cstring>

namespace drawerbench::robot {

using asio::ip::tcp;
using Clock = std::chrono::steady_clock;

struct TcpConnection::Impl {
  asio::io_context io;
  tcp::socket socket{io};
  int fd = -1;
  std::atomic<bool> shut{false};
};

namespace {

// Waits for `events` on fd until the deadline. Returns false on a timeout. EINTR restarts.
bool wait_for(int fd, short events, Clock::time_point deadline) {
  for (;;) {
    const auto left = std::chrono::duration_cast<Millis>(deadline - Clock::now()).count();
    pollfd p{fd, events, 0};
    const int r = ::poll(&p, 1, static_cast<int>(std::max<long long>(left, 0)));
    if (r > 0) return true;
    if (r == 0) return false;
    if (errno != EINTR) return true;  // let the following call report the error
  }
}

std::string ms_text(Millis t) { return std::to_string(t.count()) + " ms"; }

}  // namespace

TcpConnection::TcpConnection(std::unique_ptr<Impl> impl, std::string endpoint, std::string what)
    : impl_(std::move(impl)), endpoint_(std::move(endpoint)), what_(std::move(what)) {}

TcpConnection::~TcpConnection() {
  asio::error_code ec;
  impl_->socket.close(ec);
}

std::string TcpConnection::describe() const {
  return (what_.empty() ? std::string("connection") : what_ + " connection") + " to " + endpoint_;
}

std::unique_ptr<TcpConnection> TcpConnection::connect(const std::string& host, std::uint16_t port,
                                                      Millis timeout, std::string_view what) {
  const std::string endpoint = host + ":" + std::to_string(port);
  const std::string label =
      (what.empty() ? std::string("connect") : std::string(what)) + " to " + endpoint;
  auto impl = std::make_unique<Impl>();
  const auto deadline = Clock::now() + timeout;
  asio::error_code ec;
  tcp::resolver resolver(impl->io);
  const auto results =
      resolver.resolve(host, std::to_string(port), asio::ip::resolver_base::numeric_service, ec);
  if (ec || results.empty()) {
    throw ConnectionError(ConnectionError::Kind::kConnect,
                          label + ": cannot resolve host '" + host + "' (" + ec.message() +
                              "); give an IP address or a name this machine can resolve");
  }
  std::string last_error = "no address";
  for (const auto& entry : results) {
    tcp::socket socket(impl->io);
    socket.open(entry.endpoint().protocol(), ec);
    if (ec) {
      last_error = ec.message();
      continue;
    }
    socket.non_blocking(true, ec);
    socket.connect(entry.endpoint(), ec);
    if (ec == asio::error::would_block || ec == asio::error::in_progress ||
        ec == asio::error::try_again) {
      if (!wait_for(socket.native_handle(), POLLOUT, deadline)) {
        throw ConnectionError(ConnectionError::Kind::kTimeout,
                              label + ": no answer within " + ms_text(timeout) +
                                  "; is the controller on, on this network, and is the address "
                                  "right?");
      }
      int err = 0;
      socklen_t len = sizeof err;
      ::getsockopt(socket.native_handle(), SOL_SOCKET, SO_ERROR, &err, &len);
      ec = err == 0 ? asio::error_code{} : asio::error_code(err, asio::system_category());
    }
    if (ec) {
      last_error = ec.message();
      continue;
    }
    socket.set_option(tcp::no_delay(true), ec);
    impl->socket = std::move(socket);
    impl->fd = impl->socket.native_handle();
    return std::unique_ptr<TcpConnection>(
        new TcpConnection(std::move(impl), endpoint, std::string(what)));
  }
  throw ConnectionError(ConnectionError::Kind::kConnect,
                        label + " failed: " + last_error +
                            "; is the controller (or `drawerctl sim serve`) running there, and "
                            "is the port right?");
}

void TcpConnection::write_all(std::span<const std::uint8_t> bytes, Millis timeout) {
  const auto deadline = Clock::now() + timeout;
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    if (impl_->shut.load()) {
      throw ConnectionError(ConnectionError::Kind::kClosed, describe() + " is shut down");
    }
    const ssize_t n =
        ::send(impl_->fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) {
      if (!wait_for(impl_->fd, POLLOUT, deadline)) {
        throw ConnectionError(ConnectionError::Kind::kTimeout,
                              describe() + ": the peer took " + std::to_string(sent) + " of " +
                                  std::to_string(bytes.size()) + " bytes within " +
                                  ms_text(timeout));
      }
      continue;
    }
    if (n < 0 && (errno == EPIPE || errno == ECONNRESET)) {
      throw ConnectionError(ConnectionError::Kind::kClosed,
                            describe() + " was closed by the peer while sending");
    }
    throw ConnectionError(ConnectionError::Kind::kIo,
                          describe() + ": send failed: " + std::strerror(errno));
  }
}

void TcpConnection::write_all(std::string_view text, Millis timeout) {
  write_all(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()),
                                          text.size()),
            timeout);
}

std::size_t TcpConnection::read_some(std::uint8_t* out, std::size_t n, Millis timeout) {
  if (n == 0) return 0;
  if (!line_buffer_.empty()) {
    const std::size_t k = std::min(n, line_buffer_.size());
    std::memcpy(out, line_buffer_.data(), k);
    line_buffer_.erase(0, k);
    return k;
  }
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    if (impl_->shut.load()) {
      throw ConnectionError(ConnectionError::Kind::kClosed, describe() + " is shut down");
    }
    const ssize_t r = ::recv(impl_->fd, out, n, MSG_DONTWAIT);
    if (r > 0) return static_cast<std::size_t>(r);
    if (r == 0) {
      throw ConnectionError(ConnectionError::Kind::kClosed,
                            impl_->shut.load() ? describe() + " is shut down"
                                               : describe() + " was closed by the peer");
    }
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) {
      if (!wait_for(impl_->fd, POLLIN, deadline)) return 0;
      continue;
    }
    if (errno == ECONNRESET) {
      throw ConnectionError(ConnectionError::Kind::kClosed, describe() + " was reset by the peer");
    }
    throw ConnectionError(ConnectionError::Kind::kIo,
                          describe() + ": receive failed: " + std::strerror(errno));
  }
}

void TcpConnection::read_exact(std::uint8_t* out, std::size_t n, Millis timeout) {
  const auto deadline = Clock::now() + timeout;
  std::size_t got = 0;
  while (got < n) {
    const auto left = std::chrono::duration_cast<Millis>(deadline - Clock::now());
    const std::size_t k = left.count() > 0 ? read_some(out + got, n - got, left) : 0;
    if (k == 0 && Clock::now() >= deadline) {
      throw ConnectionError(ConnectionError::Kind::kTimeout,
                            describe() + ": " + std::to_string(got) + " of " + std::to_string(n) +
                                " bytes arrived within " + ms_text(timeout));
    }
    got += k;
  }
}

std::string TcpConnection::read_line(Millis timeout, std::size_t max_length) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    const auto end = line_buffer_.find('\n');
    if (end != std::string::npos) {
      std::string line = line_buffer_.substr(0, end);
      line_buffer_.erase(0, end + 1);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      return line;
    }
    if (line_buffer_.size() > max_length) {
      throw ConnectionError(ConnectionError::Kind::kProtocol,
                            describe() + ": more than " + std::to_string(max_length) +
                                " bytes without a line end; is this the right port?");
    }
    const auto left = std::chrono::duration_cast<Millis>(deadline - Clock::now());
    if (left.count() <= 0) {
      throw ConnectionError(ConnectionError::Kind::kTimeout,
                            describe() + ": no complete line within " + ms_text(timeout));
    }
    std::uint8_t buf[1024];
    std::string saved;
    saved.swap(line_buffer_);  // read_some must not hand back the buffered bytes
    std::size_t k = 0;
    try {
      k = read_some(buf, sizeof buf, left);
    } catch (...) {
      line_buffer_.swap(saved);
      throw;
    }
    line_buffer_.swap(saved);
    line_buffer_.append(reinterpret_cast<const char*>(buf), k);
  }
}

void TcpConnection::shutdown() {
  if (!impl_->shut.exchange(true)) ::shutdown(impl_->fd, SHUT_RDWR);
}

bool TcpConnection::is_shut_down() const { return impl_->shut.load(); }

int TcpConnection::native_handle() const { return impl_->fd; }

}  // namespace drawerbench::robot
