#include "core/robot/rtde_client.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

namespace drawerbench::robot {

using rtde::PacketType;
using Clock = std::chrono::steady_clock;

namespace {

double unix_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

double thread_cpu_s() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string packet_name(PacketType t) {
  switch (t) {
    case PacketType::kRequestProtocolVersion:
      return "request protocol version";
    case PacketType::kGetUrControlVersion:
      return "get URControl version";
    case PacketType::kTextMessage:
      return "text message";
    case PacketType::kDataPackage:
      return "data package";
    case PacketType::kSetupOutputs:
      return "setup outputs";
    case PacketType::kSetupInputs:
      return "setup inputs";
    case PacketType::kStart:
      return "start";
    case PacketType::kPause:
      return "pause";
  }
  return "packet " + std::to_string(static_cast<int>(t));
}

bool known_reply(PacketType t) {
  switch (t) {
    case PacketType::kRequestProtocolVersion:
    case PacketType::kGetUrControlVersion:
    case PacketType::kSetupOutputs:
    case PacketType::kSetupInputs:
    case PacketType::kStart:
    case PacketType::kPause:
      return true;
    default:
      return false;
  }
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

}  // namespace

bool ControllerVersion::has_external_registers() const {
  if (major >= 5) return major > 5 || minor >= 3;
  return major == 3 && minor >= 9;
}

std::string ControllerVersion::text() const {
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(bugfix) + "." +
         std::to_string(build);
}

std::size_t OutputRecipe::index_of(const std::string& name) const {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) {
    throw std::out_of_range("RTDE output recipe " + std::to_string(id) + " has no variable '" +
                            name + "' (it has: " + join(names) + ")");
  }
  return static_cast<std::size_t>(it - names.begin());
}

std::string RtdeTextMessage::level_name() const {
  switch (level) {
    case 0:
      return "exception";
    case 1:
      return "error";
    case 2:
      return "warning";
    default:
      return "info";
  }
}

// One TCP connection and what the controller knows of this client on it.
struct RtdeClient::Session {
  std::unique_ptr<TcpConnection> conn;
  std::uint16_t protocol = 1;
  rtde::PacketFramer framer;
  bool attached = false;  // the reader thread owns the socket's input (replies come by queue)
  std::mutex write_mutex;
  std::mutex reply_mutex;
  std::condition_variable reply_ready;
  std::deque<rtde::Packet> replies;
  bool dead = false;
  std::string dead_reason;
  std::map<std::uint8_t, std::size_t> output_by_server_id;  // -> index into outputs_
  std::map<std::uint8_t, std::uint8_t> input_server_id;     // our id -> controller's id
  std::map<std::size_t, double> last_timestamp;             // per output index
  Clock::time_point last_package = Clock::now();
  bool stalled = false;

  void kill(const std::string& reason) {
    {
      std::lock_guard lock(reply_mutex);
      if (!dead) dead_reason = reason;
      dead = true;
    }
    reply_ready.notify_all();
  }
};

RtdeClient::RtdeClient(RtdeClientOptions options)
    : options_(std::move(options)), packages_(std::max<std::size_t>(options_.buffer_capacity, 1)) {
  if (options_.max_protocol_version < 1 || options_.max_protocol_version > 2) {
    throw std::invalid_argument("RTDE max_protocol_version must be 1 or 2, not " +
                                std::to_string(options_.max_protocol_version));
  }
}

RtdeClient::~RtdeClient() { disconnect(); }

std::shared_ptr<RtdeClient::Session> RtdeClient::session() const {
  std::lock_guard lock(mutex_);
  return session_;
}

void RtdeClient::record_error(const std::string& message) {
  std::lock_guard lock(mutex_);
  stats_.last_error = message;
}

rtde::Packet RtdeClient::request(Session& s, PacketType type,
                                 const std::vector<std::uint8_t>& payload) {
  const auto bytes = rtde::encode(type, payload);
  {
    // A reply that came after its request timed out must not answer this one.
    std::lock_guard lock(s.reply_mutex);
    std::erase_if(s.replies, [type](const rtde::Packet& p) { return p.type == type; });
  }
  {
    std::lock_guard lock(s.write_mutex);
    s.conn->write_all(bytes, options_.reply_timeout);
  }
  const auto deadline = Clock::now() + options_.reply_timeout;
  const std::string where = "RTDE " + packet_name(type) + " to " + s.conn->endpoint();
  if (!s.attached) {
    // No reader thread on this socket yet (connect, or the reader's own reconnect): read here,
    // handing anything that is not the reply to on_packet.
    for (;;) {
      while (auto p = s.framer.next()) {
        if (p->type == type) return std::move(*p);
        on_packet(s, std::move(*p));
      }
      const auto left = std::chrono::duration_cast<Millis>(deadline - Clock::now());
      if (left.count() <= 0) {
        throw ConnectionError(ConnectionError::Kind::kTimeout,
                              where + ": no reply within " +
                                  std::to_string(options_.reply_timeout.count()) +
                                  " ms; is this an RTDE port (30004)?");
      }
      std::uint8_t buf[4096];
      const std::size_t n = s.conn->read_some(buf, sizeof buf, left);
      s.framer.append(buf, n);
    }
  }
  std::unique_lock lock(s.reply_mutex);
  for (;;) {
    for (auto it = s.replies.begin(); it != s.replies.end(); ++it) {
      if (it->type == type) {
        rtde::Packet p = std::move(*it);
        s.replies.erase(it);
        return p;
      }
    }
    if (s.dead) {
      throw RtdeError(RtdeError::Kind::kDisconnected, where + ": " + s.dead_reason);
    }
    if (s.reply_ready.wait_until(lock, deadline) == std::cv_status::timeout) {
      throw ConnectionError(
          ConnectionError::Kind::kTimeout,
          where + ": no reply within " + std::to_string(options_.reply_timeout.count()) + " ms");
    }
  }
}

void RtdeClient::handshake_locked(Session& s) {
  for (std::uint16_t v = options_.max_protocol_version; v >= 1; --v) {
    rtde::Writer w;
    w.u16(v);
    const rtde::Packet reply = request(s, PacketType::kRequestProtocolVersion, w.bytes());
    rtde::Reader r(reply.payload);
    if (r.u8() == 1) {
      s.protocol = v;
      break;
    }
    if (v == 1) {
      throw RtdeError(RtdeError::Kind::kRefused,
                      "RTDE at " + s.conn->endpoint() +
                          " accepts neither protocol version 2 nor 1; the controller's software "
                          "is too old for RTDE (needs CB3 3.3 or later)");
    }
  }
  const rtde::Packet reply = request(s, PacketType::kGetUrControlVersion, {});
  if (reply.payload.size() != 16) {
    throw RtdeError(RtdeError::Kind::kProtocol,
                    "RTDE controller version reply from " + s.conn->endpoint() + " has " +
                        std::to_string(reply.payload.size()) + " bytes, expected 16");
  }
  rtde::Reader r(reply.payload);
  ControllerVersion v;
  v.major = r.u32();
  v.minor = r.u32();
  v.bugfix = r.u32();
  v.build = r.u32();
  std::lock_guard lock(mutex_);
  version_ = v;
  protocol_ = s.protocol;
}

void RtdeClient::connect() {
  if (connected()) throw RtdeError(RtdeError::Kind::kState, "RTDE client is already connected");
  disconnect();  // joins a reader that ended after a drop
  auto s = std::make_shared<Session>();
  s->conn = TcpConnection::connect(options_.host, options_.port, options_.connect_timeout, "RTDE");
  handshake_locked(*s);
  s->attached = true;
  {
    std::lock_guard lock(mutex_);
    session_ = s;
    outputs_.clear();
    inputs_.clear();
    started_ = false;
    stats_.connected = true;
    stats_.started = false;
    stats_.last_error.clear();
    latest_.reset();
  }
  packages_.clear();
  packages_.reopen();
  stopping_ = false;
  reader_ = std::thread([this] { reader_loop(); });
}

void RtdeClient::disconnect() {
  std::shared_ptr<Session> s = session();
  if (s && reader_.joinable() && started()) {
    try {
      pause();
    } catch (const std::exception&) {
      // The connection is going away anyway; a controller that does not answer pause is fine.
    }
  }
  stopping_ = true;
  if (s) {
    s->conn->shutdown();
    s->kill("the client disconnected");
  }
  if (reader_.joinable()) reader_.join();
  packages_.close();
  std::lock_guard lock(mutex_);
  session_.reset();
  stats_.connected = false;
  stats_.started = false;
  started_ = false;
}

bool RtdeClient::connected() const {
  std::lock_guard lock(mutex_);
  return session_ != nullptr && stats_.connected;
}

std::uint16_t RtdeClient::protocol_version() const {
  std::lock_guard lock(mutex_);
  return protocol_;
}

ControllerVersion RtdeClient::controller_version() const {
  std::lock_guard lock(mutex_);
  return version_;
}

double RtdeClient::default_frequency_hz() const { return controller_version().max_frequency_hz(); }

bool RtdeClient::started() const {
  std::lock_guard lock(mutex_);
  return started_;
}

OutputRecipe RtdeClient::request_outputs(Session& s, const OutputRecipe& want, std::size_t index) {
  rtde::Writer w;
  const double base = controller_version().max_frequency_hz();
  if (s.protocol >= 2) w.f64(want.frequency_hz);
  w.text(rtde::join_names(want.names));
  const rtde::Packet reply = request(s, PacketType::kSetupOutputs, w.bytes());
  rtde::Reader r(reply.payload);
  std::uint8_t server_id = 0;
  if (s.protocol >= 2) server_id = r.u8();
  const auto type_names = rtde::split_names(r.rest());
  if (type_names.size() != want.names.size()) {
    throw RtdeError(RtdeError::Kind::kProtocol,
                    "RTDE setup outputs: the controller at " + s.conn->endpoint() + " answered " +
                        std::to_string(type_names.size()) + " types for " +
                        std::to_string(want.names.size()) + " variables");
  }
  OutputRecipe got = want;
  got.types.clear();
  std::vector<std::string> unknown;
  for (std::size_t i = 0; i < type_names.size(); ++i) {
    const auto t = rtde::parse_type_name(type_names[i]);
    if (!t) {
      unknown.push_back(want.names[i] + " (" + type_names[i] + ")");
      continue;
    }
    got.types.push_back(*t);
  }
  if (!unknown.empty()) {
    throw RtdeError(RtdeError::Kind::kNotFound,
                    "RTDE output variable(s) not available on controller " + version_.text() +
                        " at " + s.conn->endpoint() + ": " + join(unknown) +
                        "; check the spelling against UR's RTDE guide, and that the software "
                        "version has them");
  }
  if (s.protocol >= 2 && server_id == 0) {
    throw RtdeError(RtdeError::Kind::kRefused,
                    "RTDE setup outputs refused at " + s.conn->endpoint() + " (recipe id 0) for " +
                        std::to_string(want.frequency_hz) + " Hz; the controller accepts 1.." +
                        std::to_string(static_cast<int>(base)) +
                        " Hz and no new recipe while started");
  }
  got.rate_hz = s.protocol >= 2 ? base / std::floor(base / want.frequency_hz) : 125.0;
  if (s.protocol < 2) s.output_by_server_id.clear();
  s.output_by_server_id[server_id] = index;
  return got;
}

OutputRecipe RtdeClient::setup_outputs(const std::vector<std::string>& names, double frequency_hz) {
  std::lock_guard req(request_mutex_);
  auto s = session();
  if (!s) throw RtdeError(RtdeError::Kind::kState, "RTDE setup outputs: not connected");
  if (started()) {
    throw RtdeError(RtdeError::Kind::kState,
                    "RTDE setup outputs while started: pause() first (the controller refuses "
                    "new recipes while it streams)");
  }
  if (names.empty()) throw std::invalid_argument("RTDE setup outputs: no variable names given");
  const double base = controller_version().max_frequency_hz();
  if (frequency_hz == 0.0) frequency_hz = base;
  if (!(frequency_hz >= 1.0 && frequency_hz <= base)) {
    throw std::invalid_argument("RTDE output frequency " + std::to_string(frequency_hz) +
                                " Hz is outside 1.." + std::to_string(static_cast<int>(base)) +
                                " Hz for controller " + controller_version().text());
  }
  OutputRecipe want;
  want.names = names;
  want.frequency_hz = frequency_hz;
  std::size_t index = 0;
  {
    std::lock_guard lock(mutex_);
    index = s->protocol >= 2 ? outputs_.size() : 0;
  }
  want.id = static_cast<std::uint8_t>(index + 1);
  OutputRecipe got = request_outputs(*s, want, index);
  std::lock_guard lock(mutex_);
  if (s->protocol < 2) outputs_.clear();
  outputs_.push_back(got);
  return got;
}

std::uint8_t RtdeClient::request_inputs(Session& s, InputRecipe& want) {
  const rtde::Packet reply = request(s, PacketType::kSetupInputs, [&] {
    rtde::Writer w;
    w.text(rtde::join_names(want.names));
    return w.bytes();
  }());
  rtde::Reader r(reply.payload);
  const std::uint8_t server_id = r.u8();
  const auto type_names = rtde::split_names(r.rest());
  if (type_names.size() != want.names.size()) {
    throw RtdeError(RtdeError::Kind::kProtocol,
                    "RTDE setup inputs: the controller at " + s.conn->endpoint() + " answered " +
                        std::to_string(type_names.size()) + " types for " +
                        std::to_string(want.names.size()) + " variables");
  }
  std::vector<std::string> in_use, not_found;
  for (std::size_t i = 0; i < type_names.size(); ++i) {
    if (type_names[i] == "IN_USE") in_use.push_back(want.names[i]);
    if (type_names[i] == "NOT_FOUND") not_found.push_back(want.names[i]);
  }
  if (!in_use.empty()) {
    throw RtdeError(RtdeError::Kind::kInUse,
                    "RTDE input(s) already in use at " + s.conn->endpoint() + ": " + join(in_use) +
                        "; another RTDE client or a fieldbus (EtherNet/IP, PROFINET, Modbus) "
                        "owns them. Use registers 24-47, or disable the fieldbus adapter in "
                        "the installation");
  }
  if (!not_found.empty()) {
    throw RtdeError(RtdeError::Kind::kNotFound, "RTDE input variable(s) not available at " +
                                                    s.conn->endpoint() + ": " + join(not_found) +
                                                    "; check the spelling against UR's RTDE guide");
  }
  if (server_id == 0) {
    throw RtdeError(RtdeError::Kind::kRefused,
                    "RTDE setup inputs refused at " + s.conn->endpoint() + " (recipe id 0)");
  }
  want.types.clear();
  for (std::size_t i = 0; i < type_names.size(); ++i) {
    const auto t = rtde::parse_type_name(type_names[i]);
    if (!t) {
      throw RtdeError(RtdeError::Kind::kProtocol, "RTDE setup inputs: unknown type '" +
                                                      type_names[i] + "' for '" + want.names[i] +
                                                      "' from " + s.conn->endpoint());
    }
    want.types.push_back(*t);
  }
  return server_id;
}

InputRecipe RtdeClient::setup_inputs(const std::vector<std::string>& names) {
  std::lock_guard req(request_mutex_);
  auto s = session();
  if (!s) throw RtdeError(RtdeError::Kind::kState, "RTDE setup inputs: not connected");
  if (started()) {
    throw RtdeError(RtdeError::Kind::kState, "RTDE setup inputs while started: pause() first");
  }
  if (names.empty()) throw std::invalid_argument("RTDE setup inputs: no variable names given");
  InputRecipe want;
  want.names = names;
  {
    std::lock_guard lock(mutex_);
    want.id = static_cast<std::uint8_t>(inputs_.size() + 1);
  }
  const std::uint8_t server_id = request_inputs(*s, want);
  std::lock_guard lock(mutex_);
  s->input_server_id[want.id] = server_id;
  inputs_.push_back(want);
  return want;
}

void RtdeClient::request_start(Session& s) {
  const rtde::Packet reply = request(s, PacketType::kStart, {});
  rtde::Reader r(reply.payload);
  if (r.u8() != 1) {
    throw RtdeError(RtdeError::Kind::kRefused,
                    "RTDE start refused by " + s.conn->endpoint() +
                        "; set up at least one valid output or input recipe first");
  }
}

void RtdeClient::start() {
  std::lock_guard req(request_mutex_);
  auto s = session();
  if (!s) throw RtdeError(RtdeError::Kind::kState, "RTDE start: not connected");
  {
    std::lock_guard lock(mutex_);
    if (outputs_.empty() && inputs_.empty()) {
      throw RtdeError(RtdeError::Kind::kState,
                      "RTDE start with no recipe: call setup_outputs() or setup_inputs() first");
    }
  }
  request_start(*s);
  std::lock_guard lock(mutex_);
  started_ = true;
  stats_.started = true;
  s->last_package = Clock::now();
  s->stalled = false;
}

void RtdeClient::pause() {
  std::lock_guard req(request_mutex_);
  auto s = session();
  if (!s) throw RtdeError(RtdeError::Kind::kState, "RTDE pause: not connected");
  const rtde::Packet reply = request(*s, PacketType::kPause, {});
  rtde::Reader r(reply.payload);
  if (r.u8() != 1) {
    throw RtdeError(RtdeError::Kind::kRefused, "RTDE pause refused by " + s->conn->endpoint());
  }
  std::lock_guard lock(mutex_);
  started_ = false;
  stats_.started = false;
}

void RtdeClient::send(const InputRecipe& recipe, const std::vector<rtde::Value>& values) {
  auto s = session();
  if (!s) throw RtdeError(RtdeError::Kind::kState, "RTDE send: not connected");
  InputRecipe known;
  std::uint8_t server_id = 0;
  {
    std::lock_guard lock(mutex_);
    const auto it = std::find_if(inputs_.begin(), inputs_.end(),
                                 [&](const InputRecipe& r) { return r.id == recipe.id; });
    if (it == inputs_.end()) {
      throw std::invalid_argument("RTDE send: input recipe " + std::to_string(recipe.id) +
                                  " was not set up on this client");
    }
    known = *it;
    const auto sid = s->input_server_id.find(recipe.id);
    if (sid == s->input_server_id.end()) {
      throw RtdeError(RtdeError::Kind::kState,
                      "RTDE send: input recipe " + std::to_string(recipe.id) +
                          " is not set up on the current connection (reconnecting?)");
    }
    server_id = sid->second;
  }
  if (values.size() != known.names.size()) {
    throw std::invalid_argument("RTDE send: recipe " + std::to_string(recipe.id) + " has " +
                                std::to_string(known.names.size()) + " inputs (" +
                                join(known.names) + "), got " + std::to_string(values.size()) +
                                " values");
  }
  rtde::Writer w;
  w.u8(server_id);
  for (std::size_t i = 0; i < values.size(); ++i) {
    // Types follow the names: registers and the standard inputs have fixed types.
    const rtde::Value& v = values[i];
    const std::string& name = known.names[i];
    bool ok = false;
    for (const auto t : {rtde::DataType::kBool, rtde::DataType::kUint8, rtde::DataType::kUint32,
                         rtde::DataType::kUint64, rtde::DataType::kInt32, rtde::DataType::kDouble,
                         rtde::DataType::kVector3d, rtde::DataType::kVector6d,
                         rtde::DataType::kVector6Int32, rtde::DataType::kVector6Uint32}) {
      if (rtde::holds_type(v, t)) {
        if (!known.types.empty() && known.types[i] != t) {
          throw std::invalid_argument("RTDE send: '" + name + "' is " +
                                      std::string(rtde::type_name(known.types[i])) + ", got " +
                                      std::string(rtde::type_name(t)));
        }
        w.value(t, v);
        ok = true;
        break;
      }
    }
    if (!ok) throw std::invalid_argument("RTDE send: unsupported value for '" + name + "'");
  }
  const auto bytes = rtde::encode(PacketType::kDataPackage, w.bytes());
  std::lock_guard lock(s->write_mutex);
  s->conn->write_all(bytes, options_.reply_timeout);
}

void RtdeClient::on_packet(Session& s, rtde::Packet p) {
  switch (p.type) {
    case PacketType::kDataPackage: {
      DataPackage pkg;
      pkg.host_time_s = unix_now_s();
      try {
        rtde::Reader r(p.payload);
        std::size_t index = 0;
        if (s.protocol >= 2) {
          const std::uint8_t server_id = r.u8();
          const auto it = s.output_by_server_id.find(server_id);
          if (it == s.output_by_server_id.end()) {
            throw rtde::ProtocolError("data package for recipe " + std::to_string(server_id) +
                                      ", which this client did not set up");
          }
          index = it->second;
        }
        std::vector<rtde::DataType> types;
        double rate = 0.0;
        std::ptrdiff_t ts_index = -1;
        {
          std::lock_guard lock(mutex_);
          if (index >= outputs_.size()) {
            throw rtde::ProtocolError("data package before any output recipe");
          }
          const OutputRecipe& recipe = outputs_[index];
          types = recipe.types;
          rate = recipe.rate_hz;
          pkg.recipe = recipe.id;
          const auto t = std::find(recipe.names.begin(), recipe.names.end(), "timestamp");
          if (t != recipe.names.end()) ts_index = t - recipe.names.begin();
        }
        pkg.values.reserve(types.size());
        for (const auto t : types) pkg.values.push_back(r.value(t));
        if (r.remaining() != 0) {
          throw rtde::ProtocolError(std::to_string(r.remaining()) +
                                    " bytes left over after the recipe's fields");
        }
        std::uint64_t gaps = 0;
        if (ts_index >= 0) {
          const double ts = std::get<double>(pkg.values[static_cast<std::size_t>(ts_index)]);
          const auto last = s.last_timestamp.find(index);
          if (last != s.last_timestamp.end() && rate > 0.0) {
            const long long periods = std::llround((ts - last->second) * rate);
            if (periods > 1) gaps = static_cast<std::uint64_t>(periods - 1);
          }
          s.last_timestamp[index] = ts;
        }
        s.last_package = Clock::now();
        s.stalled = false;
        {
          std::lock_guard lock(mutex_);
          ++stats_.packages;
          stats_.controller_gaps += gaps;
          latest_ = pkg;
        }
        packages_.push(std::move(pkg));
      } catch (const rtde::ProtocolError& e) {
        std::lock_guard lock(mutex_);
        ++stats_.malformed;
        stats_.last_error =
            "RTDE data package from " + s.conn->endpoint() + " skipped: " + e.what();
      }
      return;
    }
    case PacketType::kTextMessage: {
      RtdeTextMessage m;
      try {
        rtde::Reader r(p.payload);
        if (s.protocol >= 2) {
          const std::uint8_t n = r.u8();
          for (std::uint8_t i = 0; i < n; ++i) m.text += static_cast<char>(r.u8());
          const std::uint8_t k = r.u8();
          for (std::uint8_t i = 0; i < k; ++i) m.source += static_cast<char>(r.u8());
          m.level = r.u8();
        } else {
          m.level = r.u8();
          m.text = r.rest();
        }
      } catch (const rtde::ProtocolError&) {
        std::lock_guard lock(mutex_);
        ++stats_.malformed;
        return;
      }
      if (m.level <= 1) {
        record_error("RTDE controller " + m.level_name() + " from " + s.conn->endpoint() + ": " +
                     m.text);
      }
      messages_.push(std::move(m));
      return;
    }
    default:
      if (known_reply(p.type)) {
        if (s.attached) {
          {
            std::lock_guard lock(s.reply_mutex);
            s.replies.push_back(std::move(p));
          }
          s.reply_ready.notify_all();
        }
        return;
      }
      {
        std::lock_guard lock(mutex_);
        ++stats_.malformed;
        stats_.last_error = "RTDE: unknown packet type " +
                            std::to_string(static_cast<int>(p.type)) + " from " +
                            s.conn->endpoint() + " skipped";
      }
      return;
  }
}

bool RtdeClient::reconnect() {
  while (!stopping_) {
    const auto wake = Clock::now() + options_.reconnect_period;
    while (!stopping_ && Clock::now() < wake) std::this_thread::sleep_for(Millis(10));
    if (stopping_) return false;
    try {
      auto s = std::make_shared<Session>();
      s->conn =
          TcpConnection::connect(options_.host, options_.port, options_.connect_timeout, "RTDE");
      {
        // disconnect() must be able to wake this attempt: publish the session before talking.
        std::lock_guard lock(mutex_);
        session_ = s;
      }
      if (stopping_) return false;
      handshake_locked(*s);
      std::vector<OutputRecipe> outputs;
      std::vector<InputRecipe> inputs;
      bool was_started = false;
      {
        std::lock_guard lock(mutex_);
        outputs = outputs_;
        inputs = inputs_;
        was_started = started_;
      }
      for (std::size_t i = 0; i < outputs.size(); ++i) {
        const OutputRecipe got = request_outputs(*s, outputs[i], i);
        if (got.types != outputs[i].types) {
          throw RtdeError(RtdeError::Kind::kProtocol,
                          "after reconnecting, the controller gives other types for recipe " +
                              std::to_string(outputs[i].id));
        }
      }
      for (InputRecipe& in : inputs) s->input_server_id[in.id] = request_inputs(*s, in);
      if (was_started) request_start(*s);
      s->attached = true;
      s->last_package = Clock::now();
      std::lock_guard lock(mutex_);
      ++stats_.reconnects;
      stats_.connected = true;
      stats_.last_error = "reconnected to " + s->conn->endpoint() + " after: " + stats_.last_error;
      return true;
    } catch (const std::exception& e) {
      if (stopping_) return false;
      std::lock_guard lock(mutex_);
      if (stats_.last_error.find("reconnect") == std::string::npos) {
        stats_.last_error = stats_.last_error + "; reconnect failed: " + e.what();
      } else {
        const auto at = stats_.last_error.find("; reconnect failed: ");
        stats_.last_error = stats_.last_error.substr(0, at) + "; reconnect failed: " + e.what();
      }
    }
  }
  return false;
}

void RtdeClient::reader_loop() {
  const double cpu0 = thread_cpu_s();
  std::vector<std::uint8_t> buf(1 << 16);
  while (!stopping_) {
    std::shared_ptr<Session> s = session();
    if (!s) break;
    try {
      const std::size_t n = s->conn->read_some(buf.data(), buf.size(), Millis(100));
      if (n > 0) {
        s->framer.append(buf.data(), n);
        while (auto p = s->framer.next()) on_packet(*s, std::move(*p));
      }
      bool stalled_now = false;
      {
        std::lock_guard lock(mutex_);
        stats_.bytes += n;
        if (started_ && !s->stalled && Clock::now() - s->last_package > options_.stall_timeout) {
          s->stalled = true;
          stalled_now = true;
          ++stats_.stalls;
        }
      }
      if (stalled_now) {
        record_error("RTDE: no data package from " + s->conn->endpoint() + " for " +
                     std::to_string(options_.stall_timeout.count()) +
                     " ms while started; the controller may be overloaded or the network down");
      }
    } catch (const std::exception& e) {
      // Lost connection (kClosed/kIo) or bytes that are not RTDE (a framing error): this session
      // is over; requests waiting on it fail at once.
      if (stopping_) break;
      const std::string reason =
          dynamic_cast<const rtde::ProtocolError*>(&e) != nullptr
              ? "RTDE stream from " + s->conn->endpoint() + " is not RTDE (" + e.what() + ")"
              : std::string(e.what());
      s->kill(reason);
      s->conn->shutdown();
      {
        std::lock_guard lock(mutex_);
        stats_.connected = false;
        stats_.last_error = reason;
      }
      if (!options_.auto_reconnect || !reconnect()) break;
    }
    reader_cpu_s_ = thread_cpu_s() - cpu0;
  }
  reader_cpu_s_ = thread_cpu_s() - cpu0;
}

std::vector<DataPackage> RtdeClient::take_all() { return packages_.take_all(); }

std::optional<DataPackage> RtdeClient::wait_next(Millis timeout) { return packages_.pop(timeout); }

std::optional<DataPackage> RtdeClient::latest() const {
  std::lock_guard lock(mutex_);
  return latest_;
}

std::vector<RtdeTextMessage> RtdeClient::take_messages() { return messages_.take_all(); }

RtdeClientStats RtdeClient::stats() const {
  std::lock_guard lock(mutex_);
  RtdeClientStats s = stats_;
  s.dropped = packages_.dropped();
  s.reader_cpu_s = reader_cpu_s_.load();
  return s;
}

std::vector<OutputRecipe> RtdeClient::output_recipes() const {
  std::lock_guard lock(mutex_);
  return outputs_;
}

}  // namespace drawerbench::robot
