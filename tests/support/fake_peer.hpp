#pragma once

// A loopback TCP listener whose connections run a test's script on the raw socket: for peers
// that misbehave (silence, garbage, wrong greetings, dropped connections) in client tests.
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace drawerbench::test {

class FakePeer {
 public:
  // session(fd, stopping) runs once per accepted connection, on the accept thread; it should
  // return when `stopping` turns true. The fd is closed after it returns.
  using Session = std::function<void(int fd, const std::atomic<bool>& stopping)>;

  explicit FakePeer(Session session) : session_(std::move(session)) {
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (listen_fd_ < 0) throw std::runtime_error("FakePeer: socket failed");
    const int one = 1;
    ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
        ::listen(listen_fd_, 8) != 0) {
      throw std::runtime_error("FakePeer: bind/listen failed");
    }
    socklen_t len = sizeof addr;
    ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
    thread_ = std::thread([this] { run(); });
  }
  ~FakePeer() {
    stopping_ = true;
    thread_.join();
    ::close(listen_fd_);
  }
  FakePeer(const FakePeer&) = delete;
  FakePeer& operator=(const FakePeer&) = delete;

  std::uint16_t port() const { return port_; }
  int accepted() const { return accepted_.load(); }

  // Helpers for scripts.
  static void send_all(int fd, const std::vector<std::uint8_t>& bytes) {
    std::size_t sent = 0;
    while (sent < bytes.size()) {
      const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return;
      sent += static_cast<std::size_t>(n);
    }
  }
  static void send_text(int fd, const std::string& text) {
    send_all(fd, std::vector<std::uint8_t>(text.begin(), text.end()));
  }
  // Reads what is there within timeout_ms (empty on timeout or close; *closed tells which).
  static std::vector<std::uint8_t> receive(int fd, int timeout_ms, bool* closed = nullptr) {
    pollfd p{fd, POLLIN, 0};
    std::vector<std::uint8_t> out;
    if (closed != nullptr) *closed = false;
    if (::poll(&p, 1, timeout_ms) <= 0) return out;
    std::uint8_t buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n > 0) {
      out.assign(buf, buf + n);
    } else if (closed != nullptr) {
      *closed = true;
    }
    return out;
  }
  // Idles until stopping (a silent peer).
  static void idle(const std::atomic<bool>& stopping) {
    while (!stopping) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }

 private:
  void run() {
    while (!stopping_) {
      pollfd p{listen_fd_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      const int fd = ::accept(listen_fd_, nullptr, nullptr);
      if (fd < 0) continue;
      ++accepted_;
      session_(fd, stopping_);
      ::close(fd);
    }
  }

  Session session_;
  int listen_fd_ = -1;
  std::uint16_t port_ = 0;
  std::atomic<bool> stopping_{false};
  std::atomic<int> accepted_{0};
  std::thread thread_;
};

}  // namespace drawerbench::test
