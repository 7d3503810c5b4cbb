#include "core/robot/rtde_force_source.hpp"

namespace drawerbench::robot {

RtdeForceSource::RtdeForceSource(RtdeClientOptions options, double frequency_hz)
    : options_(std::move(options)), frequency_hz_(frequency_hz) {}

RtdeForceSource::~RtdeForceSource() { stop(); }

std::string RtdeForceSource::name() const {
  return "RTDE actual_TCP_force at " + options_.host + ":" + std::to_string(options_.port);
}

void RtdeForceSource::start() {
  stop();
  client_ = std::make_unique<RtdeClient>(options_);
  client_->connect();
  recipe_ =
      client_->setup_outputs({"timestamp", "actual_TCP_force", "actual_TCP_pose"}, frequency_hz_);
  client_->start();
}

void RtdeForceSource::stop() {
  if (client_) client_->disconnect();
  client_.reset();
}

ForceSample RtdeForceSource::convert(const DataPackage& p) const {
  ForceSample s;
  s.host_time_s = p.host_time_s;
  s.source_time_s = std::get<double>(p.values.at(0));
  s.wrench = std::get<std::array<double, 6>>(p.values.at(1));
  s.tcp_pose = std::get<std::array<double, 6>>(p.values.at(2));
  return s;
}

std::vector<ForceSample> RtdeForceSource::take() {
  std::vector<ForceSample> out;
  if (!client_) return out;
  for (const DataPackage& p : client_->take_all()) {
    if (p.recipe == recipe_.id) out.push_back(convert(p));
  }
  return out;
}

std::optional<ForceSample> RtdeForceSource::wait_next(std::chrono::milliseconds timeout) {
  if (!client_) return std::nullopt;
  const auto end = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto left = std::chrono::duration_cast<Millis>(end - std::chrono::steady_clock::now());
    if (left.count() <= 0) return std::nullopt;
    auto p = client_->wait_next(left);
    if (!p) return std::nullopt;
    if (p->recipe == recipe_.id) return convert(*p);
  }
}

ForceSourceStats RtdeForceSource::stats() const {
  ForceSourceStats s;
  if (!client_) return s;
  const RtdeClientStats r = client_->stats();
  s.received = r.packages;
  s.dropped = r.dropped + r.controller_gaps;
  s.malformed = r.malformed;
  s.reconnects = r.reconnects;
  s.connected = r.connected;
  s.last_error = r.last_error;
  return s;
}

}  // namespace drawerbench::robot
