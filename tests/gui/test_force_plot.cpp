// ForcePlot: live 500 Hz data from a worker thread, pause, markers and limits, real FT 300
// recordings, exports and screenshots, checked by plot state and by pixels.
#include <qcustomplot.h>

#include <QApplication>
#include <QFile>
#include <QImage>
#include <QPalette>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QWheelEvent>
#include <QXmlStreamReader>
#include <QtTest>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <thread>
#include <vector>

#include "core/robot/force_log.hpp"
#include "widgets/force_plot.hpp"

using drawerbench::robot::ForceLogSample;
using drawerbench::widgets::ForcePlot;
using Channel = ForcePlot::Channel;

namespace {

constexpr double kRateHz = 500.0;
constexpr double kEpoch = 1714564800.0;  // host clock of sample 0

// Sample i of a deterministic 500 Hz stream: slow sines on every channel, a task-frame wrench
// when `task`, and the phase given.
ForceLogSample sample_at(int i, bool task = true, const char* phase = "open") {
  const double t = i / kRateHz;
  ForceLogSample s;
  s.host_time_s = kEpoch + t;
  s.source_time_s = t;
  s.phase = phase;
  s.wrench_sensor = {5.0 * std::sin(2.0 * std::numbers::pi * 0.5 * t),
                     3.0 * std::cos(2.0 * std::numbers::pi * 0.3 * t),
                     -12.0 + 2.0 * std::sin(2.0 * std::numbers::pi * 1.1 * t),
                     0.2 * std::sin(2.0 * std::numbers::pi * 0.4 * t),
                     0.1 * std::cos(2.0 * std::numbers::pi * 0.7 * t),
                     0.05 * std::sin(2.0 * std::numbers::pi * 0.2 * t)};
  if (task) {
    s.wrench_task = drawerbench::robot::Wrench{-8.0 + std::sin(2.0 * std::numbers::pi * 0.5 * t),
                                               3.0 * std::sin(2.0 * std::numbers::pi * 0.3 * t),
                                               4.0,
                                               0.1,
                                               -0.2,
                                               0.05};
  }
  return s;
}

std::vector<ForceLogSample> samples(int first, int count, bool task = true,
                                    const char* phase = "open") {
  std::vector<ForceLogSample> out;
  for (int i = first; i < first + count; ++i) out.push_back(sample_at(i, task, phase));
  return out;
}

// Plot times come from host clock values near 1.7e9 s, good to about 1e-7 s.
bool near(double a, double b) { return std::abs(a - b) < 1e-6; }

void save_screenshot(const QImage& image, const QString& name) {
  const QString dir = qEnvironmentVariable("DRAWERBENCH_SCREENSHOT_DIR");
  if (!dir.isEmpty()) QVERIFY(image.save(dir + "/" + name));
}

QString real_logs_dir() {
  const std::filesystem::path dir =
      std::filesystem::path(DRAWERBENCH_SOURCE_DIR) / ".." / "shared" / "data" / "real-ft300-logs";
  return std::filesystem::is_directory(dir) ? QString::fromStdString(dir.string()) : QString();
}

QByteArray head(const QString& path, int bytes) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly)) return {};
  return f.read(bytes);
}

// Share of the pixels of `image` inside `area` whose colour is not `background`.
double share_not_background(const QImage& image, const QRect& area, QColor background) {
  int differing = 0;
  int total = 0;
  for (int y = area.top(); y <= area.bottom(); ++y) {
    for (int x = area.left(); x <= area.right(); ++x) {
      const QColor c = image.pixelColor(x, y);
      ++total;
      if (std::abs(c.red() - background.red()) + std::abs(c.green() - background.green()) +
              std::abs(c.blue() - background.blue()) >
          30)
        ++differing;
    }
  }
  return total ? static_cast<double>(differing) / total : 0.0;
}

// Pixels close to a graph's pen colour inside `area`.
int pixels_like(const QImage& image, const QRect& area, QColor colour) {
  int n = 0;
  for (int y = area.top(); y <= area.bottom(); ++y) {
    for (int x = area.left(); x <= area.right(); ++x) {
      const QColor c = image.pixelColor(x, y);
      if (std::abs(c.red() - colour.red()) + std::abs(c.green() - colour.green()) +
              std::abs(c.blue() - colour.blue()) <
          60)
        ++n;
    }
  }
  return n;
}

// The axis rect's data area in the widget's (grab()'s) coordinates.
QRect data_area(const ForcePlot& plot, QCPAxisRect* rect) {
  const QPoint offset = plot.customPlot()->mapTo(&plot, QPoint(0, 0));
  return rect->rect().translated(offset).adjusted(2, 2, -2, -2);
}

std::vector<QCPItemStraightLine*> dashed_visible_lines(QCustomPlot* plot) {
  std::vector<QCPItemStraightLine*> out;
  for (int i = 0; i < plot->itemCount(); ++i) {
    auto* line = qobject_cast<QCPItemStraightLine*>(plot->item(i));
    if (line && line->visible() && line->pen().style() == Qt::DashLine) out.push_back(line);
  }
  return out;
}

QStringList visible_texts(QCustomPlot* plot) {
  QStringList out;
  for (int i = 0; i < plot->itemCount(); ++i) {
    auto* text = qobject_cast<QCPItemText*>(plot->item(i));
    if (text && text->visible()) out << text->text();
  }
  return out;
}

}  // namespace

class TestForcePlot : public QObject {
  Q_OBJECT

 private slots:
  void opensWithTwoPanelsAndALegend();
  void workerThreadAt500HzIsHeldWithinTheWindow();
  void memoryStaysBoundedOverALongStream();
  void pauseFreezesTheViewWhileSamplesArrive();
  void phaseMarkersAndLimitLines();
  void taskFrameShowsLateralAndAxialForce();
  void loadsARealFt300Recording();
  void badFilesGiveAnErrorNamingThem();
  void exportsPngPdfAndSvg();
  void screenshotsInLightAndDarkPalettes();
  void onlyQt6BuildsAreLoaded();
};

void TestForcePlot::opensWithTwoPanelsAndALegend() {
  ForcePlot plot;
  plot.resize(900, 560);
  plot.show();
  QVERIFY(QTest::qWaitForWindowExposed(&plot));
  QCOMPARE(plot.customPlot()->axisRectCount(), 2);
  QCOMPARE(plot.frame(), ForcePlot::Frame::kSensor);
  QCOMPARE(plot.windowSeconds(), 10.0);
  QVERIFY(plot.forceRect()->axis(QCPAxis::atLeft)->label().contains("[N]"));
  QVERIFY(plot.momentRect()->axis(QCPAxis::atLeft)->label().contains("[N·m]"));
  QVERIFY(plot.momentRect()->axis(QCPAxis::atBottom)->label().contains("[s]"));
  // Sensor frame: Fx Fy Fz above, Mx My Mz below, each in its panel's legend.
  QCOMPARE(plot.customPlot()->legend->itemCount(), 3);
  for (Channel c : {Channel::kFx, Channel::kFy, Channel::kFz})
    QVERIFY(plot.graph(c)->visible() && plot.graph(c)->keyAxis()->axisRect() == plot.forceRect());
  for (Channel c : {Channel::kMx, Channel::kMy, Channel::kMz})
    QVERIFY(plot.graph(c)->visible() && plot.graph(c)->keyAxis()->axisRect() == plot.momentRect());
  QVERIFY(!plot.graph(Channel::kLateral)->visible());
  QVERIFY(visible_texts(plot.customPlot()).join(" ").contains("waiting for samples"));
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, plot.setWindowSeconds(0.0));
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, plot.setLimits(-1.0, 80.0));
}

void TestForcePlot::workerThreadAt500HzIsHeldWithinTheWindow() {
  ForcePlot plot;
  plot.setWindowSeconds(1.0);
  plot.resize(900, 560);
  plot.show();
  QVERIFY(QTest::qWaitForWindowExposed(&plot));
  QSignalSpy replots(plot.customPlot(), &QCustomPlot::afterReplot);

  // A worker at 500 Hz for 2 s, paced by the clock, pushing one sample at a time.
  constexpr int kCount = 1000;
  std::shared_ptr<ForcePlot::Feed> feed = plot.feed();
  const auto started = std::chrono::steady_clock::now();
  std::thread worker([feed] {
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < kCount; ++i) {
      std::this_thread::sleep_until(start + std::chrono::microseconds(2000 * i));
      feed->push(sample_at(i));
    }
  });
  QTRY_COMPARE_WITH_TIMEOUT(plot.receivedSamples(), static_cast<std::uint64_t>(kCount), 20000);
  worker.join();
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  plot.updateNow();

  QCOMPARE(plot.droppedFromFeed(), std::uint64_t{0});
  const double latest = (kCount - 1) / kRateHz;
  QVERIFY(near(plot.latestTime(), latest));
  // Held: the 1 s window plus the quarter-window margin, older samples dropped.
  const int held = plot.graph(Channel::kFx)->dataCount();
  QVERIFY2(held >= 500 && held <= 640, qPrintable(QString("%1 points held").arg(held)));
  QCOMPARE(static_cast<int>(plot.heldSamples()), held);
  QCOMPARE(plot.graph(Channel::kMz)->dataCount(), held);
  bool found = false;
  const QCPRange keys = plot.graph(Channel::kFx)->getKeyRange(found);
  QVERIFY(found);
  QVERIFY2(keys.lower >= latest - 1.25 - 1e-6, qPrintable(QString::number(keys.lower)));
  QVERIFY(near(keys.upper, latest));
  // The view follows the newest sample with the window's length.
  const QCPRange x = plot.forceRect()->axis(QCPAxis::atBottom)->range();
  QVERIFY(near(x.upper, latest) && near(x.size(), 1.0));
  QCOMPARE(plot.momentRect()->axis(QCPAxis::atBottom)->range(), x);
  // Values: the newest Fx is the newest sample's.
  QCOMPARE((plot.graph(Channel::kFx)->data()->constEnd() - 1)->value,
           sample_at(kCount - 1).wrench_sensor[0]);
  // Redrawn while streaming, never faster than 30 frames per second.
  QVERIFY2(replots.count() >= 2, qPrintable(QString("%1 replots").arg(replots.count())));
  QVERIFY2(replots.count() <= 30.0 * elapsed_s + 5.0,
           qPrintable(QString("%1 replots in %2 s").arg(replots.count()).arg(elapsed_s)));
  QVERIFY(plot.statusText().contains("live"));
}

void TestForcePlot::memoryStaysBoundedOverALongStream() {
  ForcePlot plot;  // the default 10 s window
  plot.resize(900, 560);
  plot.show();
  QVERIFY(QTest::qWaitForWindowExposed(&plot));
  // Two minutes of 500 Hz data in 1 s batches, drawn after each.
  std::size_t most_held = 0;
  for (int second = 0; second < 120; ++second) {
    plot.append(samples(second * 500, 500, true, second < 60 ? "open" : "close"));
    plot.updateNow();
    most_held = std::max(most_held, plot.heldSamples());
  }
  QCOMPARE(plot.receivedSamples(), std::uint64_t{60000});
  QVERIFY2(most_held <= 12.5 * kRateHz + 500, qPrintable(QString::number(most_held)));
  for (Channel c : {Channel::kFx, Channel::kMz, Channel::kLateral, Channel::kMzTask})
    QVERIFY(plot.graph(c)->dataCount() <= static_cast<int>(12.5 * kRateHz) + 500);
  // The markers of phases that scrolled out are gone too ("open" at 0 s, "close" at 60 s).
  QCOMPARE(plot.phaseMarkerCount(), 0);
}

void TestForcePlot::pauseFreezesTheViewWhileSamplesArrive() {
  ForcePlot plot;
  plot.setWindowSeconds(2.0);
  plot.resize(900, 560);
  plot.show();
  QVERIFY(QTest::qWaitForWindowExposed(&plot));
  QCOMPARE(plot.customPlot()->interactions(), QCP::Interactions());  // live: no mouse
  plot.append(samples(0, 1000));
  plot.updateNow();

  QSignalSpy paused(&plot, &ForcePlot::pausedChanged);
  plot.pause();
  QVERIFY(plot.isPaused());
  QCOMPARE(paused.count(), 1);
  QVERIFY(plot.customPlot()->interactions().testFlag(QCP::iRangeDrag));
  QVERIFY(plot.customPlot()->interactions().testFlag(QCP::iRangeZoom));
  const QCPRange x = plot.forceRect()->axis(QCPAxis::atBottom)->range();
  const QCPRange y = plot.forceRect()->axis(QCPAxis::atLeft)->range();
  const int points = plot.graph(Channel::kFx)->dataCount();

  // Another 2 s from the worker's side: collected, not shown.
  for (const ForceLogSample& s : samples(1000, 1000)) plot.feed()->push(s);
  QTRY_COMPARE(plot.receivedSamples(), std::uint64_t{2000});
  plot.updateNow();
  QTest::qWait(100);
  QCOMPARE(plot.forceRect()->axis(QCPAxis::atBottom)->range(), x);
  QCOMPARE(plot.forceRect()->axis(QCPAxis::atLeft)->range(), y);
  QCOMPARE(plot.graph(Channel::kFx)->dataCount(), points);
  QVERIFY(near(plot.latestTime(), 1999 / kRateHz));
  QVERIFY(plot.statusText().contains("paused"));

  // The mouse wheel zooms the frozen view.
  QWidget* canvas = plot.customPlot();
  const QPoint centre = plot.forceRect()->rect().center();
  QWheelEvent wheel(QPointF(centre), QPointF(canvas->mapToGlobal(centre)), QPoint(), QPoint(0, 120),
                    Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase, false);
  QApplication::sendEvent(canvas, &wheel);
  const QCPRange zoomed = plot.forceRect()->axis(QCPAxis::atBottom)->range();
  QVERIFY2(zoomed.size() < x.size() - 1e-6, qPrintable(QString::number(zoomed.size())));
  plot.resetView();
  QVERIFY(near(plot.forceRect()->axis(QCPAxis::atBottom)->range().size(), 2.0));

  // Resume: back to the live end, with what arrived meanwhile.
  plot.resume();
  plot.updateNow();
  QCOMPARE(paused.count(), 2);
  QCOMPARE(plot.customPlot()->interactions(), QCP::Interactions());
  QVERIFY(near(plot.forceRect()->axis(QCPAxis::atBottom)->range().upper, 1999 / kRateHz));
  bool found = false;
  QVERIFY(near(plot.graph(Channel::kFx)->getKeyRange(found).upper, 1999 / kRateHz));
}

void TestForcePlot::phaseMarkersAndLimitLines() {
  ForcePlot plot;
  plot.resize(900, 560);
  plot.show();
  QVERIFY(QTest::qWaitForWindowExposed(&plot));
  // Phase changes in the samples become markers by themselves.
  plot.append(samples(0, 500, true, "approach"));
  plot.append(samples(500, 500, true, "grasp"));
  plot.append(samples(1000, 1000, true, "open"));
  QCOMPARE(plot.phaseMarkerCount(), 3);
  plot.addPhaseMarker(kEpoch + 3.5, "verify open");
  QCOMPARE(plot.phaseMarkerCount(), 4);
  plot.updateNow();
  const QStringList texts = visible_texts(plot.customPlot());
  for (const char* label : {"approach", "grasp", "open", "verify open"})
    QVERIFY2(texts.contains(label), qPrintable(texts.join(", ")));
  // The explicit marker sits at 3.5 s on the plot's clock, in both panels.
  int lines_at_3_5 = 0;
  for (int i = 0; i < plot.customPlot()->itemCount(); ++i) {
    auto* line = qobject_cast<QCPItemStraightLine*>(plot.customPlot()->item(i));
    if (line && line->point1->coords().x() == 3.5 && line->point2->coords().x() == 3.5)
      ++lines_at_3_5;
  }
  QCOMPARE(lines_at_3_5, 2);

  // Limits: dashed lines at ±lateral and ±axial, in the task frame (where they apply).
  plot.setLimits(40.0, 80.0);
  QVERIFY(dashed_visible_lines(plot.customPlot()).empty());
  plot.setFrame(ForcePlot::Frame::kTask);
  plot.updateNow();
  std::vector<double> levels;
  for (QCPItemStraightLine* line : dashed_visible_lines(plot.customPlot())) {
    QCOMPARE(line->point1->coords().y(), line->point2->coords().y());  // horizontal
    QCOMPARE(line->clipAxisRect(), plot.forceRect());
    levels.push_back(line->point1->coords().y());
  }
  std::sort(levels.begin(), levels.end());
  QCOMPARE(levels, (std::vector<double>{-80.0, -40.0, 40.0, 80.0}));
  // The limits are in view.
  const QCPRange y = plot.forceRect()->axis(QCPAxis::atLeft)->range();
  QVERIFY(y.lower < -80.0 && y.upper > 80.0);
  QVERIFY(visible_texts(plot.customPlot()).join(" ").contains("lateral limit ±40 N"));
  plot.setLimits(40.0, 0.0);  // 0 hides one
  QCOMPARE(dashed_visible_lines(plot.customPlot()).size(), std::size_t{2});
  save_screenshot(plot.grab().toImage(), "force_plot_task_frame.png");
}

void TestForcePlot::taskFrameShowsLateralAndAxialForce() {
  ForcePlot plot;
  QSignalSpy changed(&plot, &ForcePlot::frameChanged);
  plot.setFrame(ForcePlot::Frame::kTask);
  QCOMPARE(changed.count(), 1);
  std::vector<ForceLogSample> batch = samples(0, 10);
  batch[5].wrench_task.reset();  // a sample without a task frame: a gap, not a value
  plot.append(batch);
  plot.updateNow();
  QCOMPARE(plot.customPlot()->legend->itemCount(), 2);
  QVERIFY(plot.graph(Channel::kLateral)->visible() && plot.graph(Channel::kAxial)->visible());
  QVERIFY(!plot.graph(Channel::kFx)->visible());
  const auto lateral = plot.graph(Channel::kLateral)->data();
  const auto axial = plot.graph(Channel::kAxial)->data();
  const auto& w = *batch[3].wrench_task;
  QCOMPARE(lateral->at(3)->value, std::hypot(w[1], w[2]));
  QCOMPARE(axial->at(3)->value, w[0]);
  QVERIFY(std::isnan(lateral->at(5)->value));
  QCOMPARE(lateral->size(), 10);
  QCOMPARE(plot.graph(Channel::kMyTask)->data()->at(3)->value, w[4]);
}

void TestForcePlot::loadsARealFt300Recording() {
  const QString dir = real_logs_dir();
  if (dir.isEmpty())
    QSKIP("../shared/data/real-ft300-logs is not here (a clone without ../shared)");
  const QString path = dir + "/successful_0.csv";
  QFile file(path);
  QVERIFY(file.open(QIODevice::ReadOnly));
  const int rows = static_cast<int>(file.readAll().count('\n')) - 1;

  ForcePlot plot;
  plot.resize(1000, 600);
  plot.show();
  QVERIFY(QTest::qWaitForWindowExposed(&plot));
  plot.setLimits(40.0, 80.0);
  const QString error = plot.loadForceLog(path);
  QVERIFY2(error.isEmpty(), qPrintable(error));
  QVERIFY(plot.isShowingLog());
  QCOMPARE(plot.graph(Channel::kFx)->dataCount(), rows);
  QCOMPARE(plot.graph(Channel::kFx)->data()->at(0)->value, -0.496107);
  QCOMPARE(plot.graph(Channel::kMz)->data()->at(0)->value, -0.097744);
  // No time column: 100 Hz assumed, all of it in view, the mouse works.
  const QCPRange x = plot.forceRect()->axis(QCPAxis::atBottom)->range();
  QCOMPARE(x.lower, 0.0);
  QCOMPARE(x.upper, (rows - 1) / 100.0);
  QVERIFY(plot.customPlot()->interactions().testFlag(QCP::iRangeDrag));
  QVERIFY(plot.statusText().contains("FT 300 recording"));
  QVERIFY(plot.statusText().contains("assumed"));
  // The peak Fz is in view.
  double fz_max = -1e9;
  double fz_min = 1e9;
  for (auto it = plot.graph(Channel::kFz)->data()->constBegin();
       it != plot.graph(Channel::kFz)->data()->constEnd(); ++it) {
    fz_max = std::max(fz_max, it->value);
    fz_min = std::min(fz_min, it->value);
  }
  const QCPRange y = plot.forceRect()->axis(QCPAxis::atLeft)->range();
  QVERIFY(y.lower <= fz_min && y.upper >= fz_max);
  plot.updateNow();
  save_screenshot(plot.grab().toImage(), "force_plot_ft300_recording.png");

  // Live samples do not disturb a shown log.
  plot.append(samples(0, 100));
  plot.updateNow();
  QCOMPARE(plot.graph(Channel::kFx)->dataCount(), rows);
  // The task frame: nothing there, and the plot says why.
  plot.setFrame(ForcePlot::Frame::kTask);
  plot.updateNow();
  QVERIFY(visible_texts(plot.customPlot()).join(" ").contains("no task-frame columns"));
  // clear() goes live again.
  plot.clear();
  QVERIFY(!plot.isShowingLog());
  QCOMPARE(plot.graph(Channel::kFx)->dataCount(), 0);
}

void TestForcePlot::badFilesGiveAnErrorNamingThem() {
  QTemporaryDir dir;
  QVERIFY(dir.isValid());
  ForcePlot plot;
  plot.append(samples(0, 50));
  plot.updateNow();

  const QString missing = dir.filePath("no_such_log.csv");
  QString error = plot.loadForceLog(missing);
  QVERIFY2(error.contains(missing), qPrintable(error));

  const QString bad = dir.filePath("not_a_force_log.csv");
  QFile file(bad);
  QVERIFY(file.open(QIODevice::WriteOnly));
  file.write("time,value\n1,2\n");
  file.close();
  error = plot.loadForceLog(bad);
  QVERIFY2(error.contains(bad), qPrintable(error));
  QVERIFY2(error.contains("x,y,z,Mx,My,Mz") || error.contains("header"), qPrintable(error));

  // The view is as it was.
  QVERIFY(!plot.isShowingLog());
  QCOMPARE(plot.graph(Channel::kFx)->dataCount(), 50);
}

void TestForcePlot::exportsPngPdfAndSvg() {
  QTemporaryDir dir;
  QVERIFY(dir.isValid());
  ForcePlot plot;
  plot.resize(900, 560);
  plot.show();
  QVERIFY(QTest::qWaitForWindowExposed(&plot));
  plot.append(samples(0, 2500, true, "open"));
  plot.setLimits(40.0, 80.0);

  const QString png = dir.filePath("plot.png");
  QString error = plot.exportImage(png, 1200, 700);
  QVERIFY2(error.isEmpty(), qPrintable(error));
  QCOMPARE(head(png, 8), QByteArray("\x89PNG\r\n\x1a\n", 8));
  const QImage image(png);
  QCOMPARE(image.size(), QSize(1200, 700));
  QVERIFY(share_not_background(image, image.rect(), plot.palette().color(QPalette::Base)) > 0.01);

  const QString pdf = dir.filePath("plot.pdf");
  error = plot.exportImage(pdf);
  QVERIFY2(error.isEmpty(), qPrintable(error));
  QCOMPARE(head(pdf, 5), QByteArray("%PDF-"));
  QVERIFY(QFileInfo(pdf).size() > 2000);

  const QString svg = dir.filePath("plot.svg");
  error = plot.exportImage(svg);
  QVERIFY2(error.isEmpty(), qPrintable(error));
  QFile svg_file(svg);
  QVERIFY(svg_file.open(QIODevice::ReadOnly));
  const QByteArray svg_text = svg_file.readAll();
  QVERIFY(svg_text.startsWith("<?xml"));
  QXmlStreamReader xml(svg_text);
  bool has_svg_root = false;
  int paths = 0;
  while (!xml.atEnd()) {
    if (xml.readNext() == QXmlStreamReader::StartElement) {
      if (xml.name() == QStringLiteral("svg")) has_svg_root = true;
      if (xml.name() == QStringLiteral("path") || xml.name() == QStringLiteral("polyline")) ++paths;
    }
  }
  QVERIFY2(!xml.hasError(), qPrintable(xml.errorString()));
  QVERIFY(has_svg_root);
  QVERIFY(paths > 5);

  // Errors name the file.
  const QString gif = dir.filePath("plot.gif");
  error = plot.exportImage(gif);
  QVERIFY2(error.contains(gif) && error.contains(".png"), qPrintable(error));
  const QString nowhere = dir.filePath("no/such/dir/plot.png");
  error = plot.exportImage(nowhere);
  QVERIFY2(error.contains(nowhere) && error.contains("does not exist"), qPrintable(error));
}

void TestForcePlot::screenshotsInLightAndDarkPalettes() {
  ForcePlot plot;
  plot.resize(1000, 600);
  plot.show();
  QVERIFY(QTest::qWaitForWindowExposed(&plot));
  plot.append(samples(0, 1500, true, "approach"));
  plot.append(samples(1500, 1000, true, "grasp"));
  plot.append(samples(2500, 3000, true, "open"));
  plot.setLimits(40.0, 80.0);
  plot.updateNow();

  QImage image = plot.grab().toImage();
  save_screenshot(image, "force_plot_live.png");
  const QRect forces = data_area(plot, plot.forceRect());
  const QColor base = plot.palette().color(QPalette::Base);
  QVERIFY(share_not_background(image, forces, base) > 0.005);
  // The curves are drawn in their colours.
  for (Channel c : {Channel::kFx, Channel::kFy, Channel::kFz}) {
    const int n = pixels_like(image, forces, plot.graph(c)->pen().color());
    QVERIFY2(n > 100, qPrintable(QString("channel %1: %2 pixels").arg(int(c)).arg(n)));
  }
  // The background is the palette's base colour.
  QVERIFY(pixels_like(image, forces, base) > forces.width() * forces.height() / 2);

  // Dark palette: dark background, lighter curve colours.
  QPalette dark = plot.palette();
  dark.setColor(QPalette::Base, QColor(30, 30, 34));
  dark.setColor(QPalette::Window, QColor(40, 40, 44));
  dark.setColor(QPalette::Text, QColor(225, 225, 225));
  dark.setColor(QPalette::WindowText, QColor(225, 225, 225));
  dark.setColor(QPalette::ButtonText, QColor(225, 225, 225));
  dark.setColor(QPalette::Button, QColor(50, 50, 56));
  plot.setPalette(dark);
  plot.updateNow();
  plot.customPlot()->replot(QCustomPlot::rpImmediateRefresh);
  image = plot.grab().toImage();
  save_screenshot(image, "force_plot_dark.png");
  QVERIFY(pixels_like(image, forces, QColor(30, 30, 34)) > forces.width() * forces.height() / 2);
  QVERIFY(plot.graph(Channel::kFx)->pen().color().lightness() > 128);
  QVERIFY(pixels_like(image, forces, plot.graph(Channel::kFx)->pen().color()) > 100);
}

void TestForcePlot::onlyQt6BuildsAreLoaded() {
  // Debian ships QCustomPlot for Qt5 too (libqcustomplot2.1); the Qt6 build must be the one.
  QFile maps("/proc/self/maps");
  QVERIFY(maps.open(QIODevice::ReadOnly));
  const QByteArray text = maps.readAll();
  QVERIFY2(!text.contains("libQt5"), "a Qt5 library is mapped into a Qt6 process");
  QVERIFY(text.contains("libQCustomPlotQt6"));
}

int main(int argc, char** argv) {
  QApplication app(argc, argv);
  TestForcePlot test;
  return QTest::qExec(&test, argc, argv);
}

#include "test_force_plot.moc"
