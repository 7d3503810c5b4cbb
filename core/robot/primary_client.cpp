#include "core/robot/primary_client.hpp"

#include <condition_variable>
#include <sstream>

namespace drawerbench::robot {

using Clock = std::chrono::steady_clock;

namespace {

double unix_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

std::string PrimaryEvent::describe() const {
  std::ostringstream out;
  switch (kind) {
    case Kind::kRuntimeException:
      out << "line " << line << ", column " << column << ": " << text;
      break;
    case Kind::kProgramStarted:
      out << "program " << text << " started";
      break;
    case Kind::kProgramStopped:
      out << "program " << text << " stopped";
      break;
    case Kind::kKey:
      out << title << ": " << text;
      break;
    default:
      out << text;
      break;
  }
  return out.str();
}

std::string ProgramRun::summary() const {
  std::ostringstream out;
  out << "program " << (name.empty() ? "?" : name) << ": ";
  if (connection_lost) {
    out << "connection lost";
  } else if (!started) {
    out << (exceptions.empty() ? "did not start" : "rejected");
  } else if (!stopped) {
    out << "still running";
  } else {
    out << "ran " << duration_s << " s";
  }
  if (timed_out) out << " (timed out)";
  for (const auto& e : exceptions) out << "; " << e.describe();
  return out.str();
}

std::string check_program_layout(const std::string& script) {
  if (script.empty()) throw std::invalid_argument("URScript program is empty");
  if (script.back() != '\n') {
    throw std::invalid_argument(
        "URScript program does not end in a line end: the controller waits for \"\\n\" after "
        "`end`; add one");
  }
  std::vector<std::string> lines;
  std::istringstream in(script);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  std::size_t first = 0;
  while (first < lines.size() && lines[first].find_first_not_of(" \t\r") == std::string::npos) {
    ++first;
  }
  std::size_t last = lines.size();
  while (last > first && lines[last - 1].find_first_not_of(" \t\r") == std::string::npos) --last;
  if (first == last) throw std::invalid_argument("URScript program has no code");
  const std::string& head = lines[first];
  const bool def = head.rfind("def ", 0) == 0, sec = head.rfind("sec ", 0) == 0;
  const auto open = head.find('(');
  if ((!def && !sec) || open == std::string::npos || head.find("):") == std::string::npos) {
    throw std::invalid_argument("URScript line " + std::to_string(first + 1) + " is '" + head +
                                "': a program starts with `def name():` (or `sec name():`) in "
                                "column 1");
  }
  std::string tail = lines[last - 1];
  while (!tail.empty() && (tail.back() == '\r' || tail.back() == ' ' || tail.back() == '\t')) {
    tail.pop_back();
  }
  if (tail != "end") {
    throw std::invalid_argument("URScript line " + std::to_string(last) + " is '" +
                                lines[last - 1] +
                                "': a program ends with `end` in column 1 (the controller runs "
                                "nothing until it sees it)");
  }
  std::string name = head.substr(4, open - 4);
  while (!name.empty() && name.back() == ' ') name.pop_back();
  return name;
}

PrimaryClient::PrimaryClient(PrimaryClientOptions options)
    : options_(std::move(options)), events_(std::max<std::size_t>(options_.event_capacity, 1)) {}

PrimaryClient::~PrimaryClient() { disconnect(); }

void PrimaryClient::connect() {
  if (connected()) throw std::logic_error("primary client is already connected");
  disconnect();
  std::shared_ptr<TcpConnection> conn = TcpConnection::connect(
      options_.host, options_.port, options_.connect_timeout, "primary interface");
  {
    std::lock_guard lock(mutex_);
    conn_ = conn;
    version_.reset();
    latest_.reset();
    stats_.connected = true;
    stats_.last_error.clear();
  }
  events_.clear();
  events_.reopen();
  stopping_ = false;
  reader_ = std::thread([this] { reader_loop(); });
  std::unique_lock lock(mutex_);
  const bool got = state_changed_.wait_for(
      lock, options_.version_timeout, [&] { return version_.has_value() || !stats_.connected; });
  if (!got || !version_) {
    const std::string why = !stats_.connected ? stats_.last_error : std::string();
    lock.unlock();
    disconnect();
    throw ConnectionError(ConnectionError::Kind::kProtocol,
                          "primary interface at " + options_.host + ":" +
                              std::to_string(options_.port) + " sent no version message within " +
                              std::to_string(options_.version_timeout.count()) + " ms" +
                              (why.empty() ? "" : " (" + why + ")") +
                              "; is this port 30001 or 30002 of a UR controller?");
  }
}

void PrimaryClient::disconnect() {
  stopping_ = true;
  std::shared_ptr<TcpConnection> conn;
  {
    std::lock_guard lock(mutex_);
    conn = conn_;
  }
  if (conn) conn->shutdown();
  if (reader_.joinable()) reader_.join();
  events_.close();
  std::lock_guard lock(mutex_);
  conn_.reset();
  stats_.connected = false;
  state_changed_.notify_all();
}

bool PrimaryClient::connected() const {
  std::lock_guard lock(mutex_);
  return conn_ != nullptr && stats_.connected;
}

std::optional<primary::RobotMessage> PrimaryClient::version() const {
  std::lock_guard lock(mutex_);
  return version_;
}

std::optional<RobotStateSample> PrimaryClient::latest_state() const {
  std::lock_guard lock(mutex_);
  return latest_;
}

std::optional<RobotStateSample> PrimaryClient::wait_state(Millis timeout) const {
  std::unique_lock lock(mutex_);
  const std::uint64_t seen = state_serial_;
  if (!state_changed_.wait_for(lock, timeout,
                               [&] { return state_serial_ != seen || !stats_.connected; }) ||
      state_serial_ == seen) {
    return std::nullopt;
  }
  return latest_;
}

void PrimaryClient::send_script(const std::string& script) {
  std::shared_ptr<TcpConnection> conn;
  {
    std::lock_guard lock(mutex_);
    if (!conn_ || !stats_.connected) {
      throw ConnectionError(ConnectionError::Kind::kClosed,
                            "primary interface at " + options_.host + ":" +
                                std::to_string(options_.port) + " is not connected" +
                                (stats_.last_error.empty() ? "" : " (" + stats_.last_error + ")"));
    }
    conn = conn_;
  }
  std::lock_guard lock(write_mutex_);
  conn->write_all(script, options_.write_timeout);
}

ProgramRun PrimaryClient::run_program(const std::string& script, Millis start_timeout,
                                      Millis run_timeout) {
  ProgramRun run;
  run.name = check_program_layout(script);
  events_.take_all();  // what came before this program is not about it
  send_script(script);
  auto deadline = Clock::now() + start_timeout;
  Clock::time_point started_at;
  for (;;) {
    const auto left = std::chrono::duration_cast<Millis>(deadline - Clock::now());
    if (left.count() <= 0) {
      run.timed_out = true;
      return run;
    }
    auto e = events_.pop(left);
    if (!e) {
      if (!connected()) {
        run.connection_lost = true;
        return run;
      }
      continue;
    }
    switch (e->kind) {
      case PrimaryEvent::Kind::kProgramStarted:
        if (!run.started) {
          run.started = true;
          started_at = Clock::now();
          deadline = started_at + run_timeout;
        }
        break;
      case PrimaryEvent::Kind::kProgramStopped:
        if (run.started) {
          run.stopped = true;
          run.duration_s = std::chrono::duration<double>(Clock::now() - started_at).count();
          // Messages the controller sent just before stopping are already queued; collect them.
          for (auto& rest : events_.take_all()) {
            if (rest.kind == PrimaryEvent::Kind::kRuntimeException) run.exceptions.push_back(rest);
            if (rest.kind == PrimaryEvent::Kind::kText) run.texts.push_back(rest.text);
          }
          return run;
        }
        break;
      case PrimaryEvent::Kind::kRuntimeException:
        run.exceptions.push_back(*e);
        if (!run.started) return run;  // a compile error: the program never starts
        break;
      case PrimaryEvent::Kind::kText:
        run.texts.push_back(e->text);
        break;
      default:
        break;
    }
  }
}

std::vector<PrimaryEvent> PrimaryClient::take_events() { return events_.take_all(); }

std::optional<PrimaryEvent> PrimaryClient::wait_event(Millis timeout) {
  return events_.pop(timeout);
}

PrimaryClientStats PrimaryClient::stats() const {
  std::lock_guard lock(mutex_);
  PrimaryClientStats s = stats_;
  s.events_dropped = events_.dropped();
  return s;
}

void PrimaryClient::on_message(primary::Message m) {
  std::unique_lock lock(mutex_);
  ++stats_.messages;
  try {
    if (m.type == primary::MessageType::kRobotState) {
      RobotStateSample sample;
      sample.host_time_s = unix_now_s();
      sample.state = primary::decode_robot_state(m.body);
      ++stats_.robot_states;
      stats_.unknown_subpackages += sample.state.unknown_subpackages.size();
      latest_ = std::move(sample);
      ++state_serial_;
      lock.unlock();
      state_changed_.notify_all();
      return;
    }
    if (m.type != primary::MessageType::kRobotMessage) {
      ++stats_.other_messages;  // modbus info, HMC, safety setup, program state: skipped
      return;
    }
    const primary::RobotMessage rm = primary::decode_robot_message(m.body);
    ++stats_.robot_messages;
    if (rm.type == primary::RobotMessageType::kVersion) {
      version_ = rm;
      lock.unlock();
      state_changed_.notify_all();
      return;
    }
    lock.unlock();
    PrimaryEvent e;
    e.host_time_s = unix_now_s();
    e.timestamp_us = rm.timestamp_us;
    e.title = rm.title;
    e.text = rm.text;
    e.code = rm.code;
    e.line = rm.line;
    e.column = rm.column;
    using K = PrimaryEvent::Kind;
    switch (rm.type) {
      case primary::RobotMessageType::kKey:
        e.kind = rm.title == "PROGRAM_XXX_STARTED"   ? K::kProgramStarted
                 : rm.title == "PROGRAM_XXX_STOPPED" ? K::kProgramStopped
                                                     : K::kKey;
        break;
      case primary::RobotMessageType::kRuntimeException:
        e.kind = K::kRuntimeException;
        break;
      case primary::RobotMessageType::kText:
        e.kind = K::kText;
        break;
      case primary::RobotMessageType::kPopup:
        e.kind = K::kPopup;
        break;
      case primary::RobotMessageType::kSafetyMode:
        e.kind = K::kSafetyMode;
        break;
      case primary::RobotMessageType::kErrorCode:
        e.kind = K::kErrorCode;
        break;
      default:
        e.kind = K::kOther;
        break;
    }
    events_.push(std::move(e));
  } catch (const rtde::ProtocolError& err) {
    // The message is framed by its length, so the stream stays in step: skip just this one.
    if (!lock.owns_lock()) lock.lock();
    ++stats_.malformed;
    stats_.last_error = std::string("primary interface message of type ") +
                        std::to_string(static_cast<int>(m.type)) + " skipped: " + err.what();
  }
}

bool PrimaryClient::reconnect() {
  while (!stopping_) {
    const auto wake = Clock::now() + options_.reconnect_period;
    while (!stopping_ && Clock::now() < wake) std::this_thread::sleep_for(Millis(10));
    if (stopping_) return false;
    try {
      std::shared_ptr<TcpConnection> conn = TcpConnection::connect(
          options_.host, options_.port, options_.connect_timeout, "primary interface");
      std::lock_guard lock(mutex_);
      if (stopping_) return false;
      conn_ = conn;
      ++stats_.reconnects;
      stats_.connected = true;
      stats_.last_error = "reconnected after: " + stats_.last_error;
      return true;
    } catch (const ConnectionError& e) {
      std::lock_guard lock(mutex_);
      const auto at = stats_.last_error.find("; reconnect failed: ");
      stats_.last_error = stats_.last_error.substr(0, at) + "; reconnect failed: " + e.what();
    }
  }
  return false;
}

void PrimaryClient::reader_loop() {
  std::vector<std::uint8_t> buf(1 << 16);
  primary::MessageFramer framer;
  while (!stopping_) {
    std::shared_ptr<TcpConnection> conn;
    {
      std::lock_guard lock(mutex_);
      conn = conn_;
    }
    if (!conn) break;
    try {
      const std::size_t n = conn->read_some(buf.data(), buf.size(), Millis(100));
      if (n == 0) continue;
      framer.append(buf.data(), n);
      while (auto m = framer.next()) on_message(std::move(*m));
    } catch (const std::exception& e) {
      if (stopping_) break;
      const std::string reason = dynamic_cast<const rtde::ProtocolError*>(&e) != nullptr
                                     ? "primary interface stream from " + conn->endpoint() +
                                           " is out of step (" + e.what() +
                                           "); is this port 30001 or 30002?"
                                     : std::string(e.what());
      conn->shutdown();
      framer = primary::MessageFramer{};
      {
        std::lock_guard lock(mutex_);
        stats_.connected = false;
        stats_.last_error = reason;
      }
      state_changed_.notify_all();
      events_.close();  // wakes run_program() and other waiters at once
      if (!options_.auto_reconnect || !reconnect()) break;
      events_.reopen();
    }
  }
}

}  // namespace drawerbench::robot
