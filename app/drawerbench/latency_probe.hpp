#pragma once
// Event-loop latency of the GUI thread: a 5 ms timer measures how late each tick comes; the
// lateness is filed under the workflow step running at the time (detection, execution...).

#include <QElapsedTimer>
#include <QObject>
#include <QString>
#include <QTimer>
#include <map>
#include <vector>

namespace drawerbench::app {

class LatencyProbe : public QObject {
  Q_OBJECT
 public:
  explicit LatencyProbe(QObject* parent = nullptr);
  void start();
  void stop();
  void setPhase(const QString& phase) { phase_ = phase; }
  // {"phases": {name: {"count", "p50_ms", "p99_ms", "max_ms"}}, "all": {...}}
  QString json() const;
  std::size_t count(const QString& phase) const;
  double percentileMs(const QString& phase, double p) const;

 private:
  QTimer timer_;
  QElapsedTimer clock_;
  qint64 last_ns_ = 0;
  QString phase_ = QStringLiteral("idle");
  std::map<QString, std::vector<double>> lateness_ms_;
};

}  // namespace drawerbench::app
