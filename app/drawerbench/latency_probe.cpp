#include "app/drawerbench/latency_probe.hpp"

#include <QJsonDocument>
#include <QJsonObject>
#include <algorithm>
#include <cmath>

#include "core/common/statistics.hpp"

namespace drawerbench::app {

namespace {
constexpr int kTickMs = 5;
}  // namespace

LatencyProbe::LatencyProbe(QObject* parent) : QObject(parent) {
  timer_.setTimerType(Qt::PreciseTimer);
  timer_.setInterval(kTickMs);
  connect(&timer_, &QTimer::timeout, this, [this] {
    const qint64 now = clock_.nsecsElapsed();
    const double late = (now - last_ns_) / 1e6 - kTickMs;
    last_ns_ = now;
    lateness_ms_[phase_].push_back(std::max(0.0, late));
  });
}

void LatencyProbe::start() {
  clock_.start();
  last_ns_ = clock_.nsecsElapsed();
  timer_.start();
}

void LatencyProbe::stop() { timer_.stop(); }

std::size_t LatencyProbe::count(const QString& phase) const {
  const auto it = lateness_ms_.find(phase);
  return it == lateness_ms_.end() ? 0 : it->second.size();
}

double LatencyProbe::percentileMs(const QString& phase, double p) const {
  const auto it = lateness_ms_.find(phase);
  return it == lateness_ms_.end() ? 0.0 : percentile(it->second, p);
}

QString LatencyProbe::json() const {
  QJsonObject phases;
  std::vector<double> all;
  const auto stats = [](const std::vector<double>& v) {
    QJsonObject o;
    o["count"] = static_cast<qint64>(v.size());
    o["p50_ms"] = percentile(v, 0.5);
    o["p99_ms"] = percentile(v, 0.99);
    o["max_ms"] = v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
    return o;
  };
  for (const auto& [name, v] : lateness_ms_) {
    phases[name] = stats(v);
    all.insert(all.end(), v.begin(), v.end());
  }
  QJsonObject root;
  root["tick_ms"] = kTickMs;
  root["phases"] = phases;
  root["all"] = stats(all);
  return QString::fromUtf8(QJsonDocument(root).toJson());
}

}  // namespace drawerbench::app
