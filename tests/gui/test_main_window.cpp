// The drawerbench main window on the built-in simulated cell: every panel opens, a whole trial
// is driven by clicking Next, STOP ends a trial safely with its log kept, the 3D view shows the
// cloud, the boxes and the robot, the force plot receives the 500 Hz samples, and every export
// writes a valid file (or says why not). Screenshots go to DRAWERBENCH_SCREENSHOT_DIR.
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFile>
#include <QImage>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLineEdit>
#include <QListWidget>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QRadioButton>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QtTest>
#include <filesystem>
#include <fstream>

#include "app/drawerbench/capture_preview.hpp"
#include "app/drawerbench/image_view.hpp"
#include "app/drawerbench/main_window.hpp"
#include "app/drawerbench/palette.hpp"
#include "app/drawerbench/panels.hpp"
#include "app/drawerbench/trial_worker.hpp"
#include "app/session/sim_cell.hpp"
#include "core/calibration/calibration_file.hpp"
#include "core/geometry/rotation.hpp"
#include "core/recording/demonstration.hpp"
#include "core/robot/force_log.hpp"
#include "core/sim/scenario.hpp"
#include "core/sim/sim_camera.hpp"
#include "core/vision/model_json.hpp"
#include "widgets/force_plot.hpp"
#include "widgets/model_view.hpp"

using namespace drawerbench;
using drawerbench::app::MainWindow;
using drawerbench::app::TrialWorker;

namespace {

void save_screenshot(const QImage& image, const QString& name) {
  const QString dir = qEnvironmentVariable("DRAWERBENCH_SCREENSHOT_DIR");
  if (!dir.isEmpty()) image.save(dir + "/" + name);
}

QString file_start(const QString& path, int n) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly)) return {};
  return QString::fromLatin1(f.read(n));
}

int count_near(const QImage& img, const widgets::Rgb& c, int tol) {
  int n = 0;
  for (int y = 0; y < img.height(); ++y) {
    for (int x = 0; x < img.width(); ++x) {
      const QRgb p = img.pixel(x, y);
      if (std::abs(qRed(p) - c[0]) <= tol && std::abs(qGreen(p) - c[1]) <= tol &&
          std::abs(qBlue(p) - c[2]) <= tol)
        ++n;
    }
  }
  return n;
}

QString step_state(const MainWindow& w, const QString& step) {
  const int i = TrialWorker::stepIndex(step);
  return w.sidebar()->item(i)->data(Qt::UserRole).toString();
}

}  // namespace

class TestMainWindow : public QObject {
  Q_OBJECT

 private:
  QTemporaryDir dir_;

 private Q_SLOTS:
  void initTestCase() {
    QStandardPaths::setTestModeEnabled(true);  // QSettings away from the user's own
    QApplication::setOrganizationName("DrawerBenchTest");
    QApplication::setApplicationName("drawerbench-test");
    QVERIFY(dir_.isValid());
  }

  void everyPanelOpens() {
    MainWindow w(dir_.filePath("ws-open"));
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    for (const char* name :
         {"workflowDock", "executionDock", "captureDock", "calibrationDock", "tcpGripperDock",
          "modelDock", "trajectoryDock", "forceDock", "logDock"}) {
      auto* d = w.findChild<QDockWidget*>(name);
      QVERIFY2(d != nullptr, name);
      QVERIFY2(d->widget() != nullptr, name);
    }
    QCOMPARE(w.sidebar()->count(), TrialWorker::stepNames().size());
    QCOMPARE(TrialWorker::stepNames().size(), 18);
    for (int i = 0; i < w.sidebar()->count(); ++i)
      QCOMPARE(w.sidebar()->item(i)->data(Qt::UserRole).toString(), QString("pending"));
    // STOP: always enabled, on Escape, on the safety tool bar.
    QVERIFY(w.executionPanel()->stopButton()->isEnabled());
    auto* stop = w.findChild<QAction*>("stopAction");
    QVERIFY(stop != nullptr);
    QCOMPARE(stop->shortcut(), QKeySequence(Qt::Key_Escape));
    QVERIFY(!w.executionPanel()->nextButton()->isEnabled());  // nothing to step yet
    w.activateWindow();
    QVERIFY(QTest::qWaitForWindowActive(&w));
    QSignalSpy stops(stop, &QAction::triggered);
    QTest::keyClick(&w, Qt::Key_Escape);
    QCOMPARE(stops.count(), 1);  // Escape reaches STOP (with no trial, it only logs)
    QVERIFY(w.statusText().contains("simulated cell"));
    QVERIFY(w.capturePanel()->part()->count() >= 2);  // the thesis cabinet's drawers
    save_screenshot(w.grab().toImage(), "main_window_open.png");

    // Bad input: clear messages naming what is wrong, nothing changes.
    QVERIFY(w.exportForceLog(dir_.filePath("x.csv")).contains("no trial"));
    QVERIFY(w.exportReport(dir_.filePath("x.pdf")).contains("no finished trial"));
    const QString missing = dir_.filePath("no-such-log.csv");
    QVERIFY(w.openForceLog(missing).contains("no-such-log.csv"));
    QVERIFY(w.openDemonstration(dir_.filePath("no-such-demo")).contains("no-such-demo"));
    QVERIFY(!QFile::exists(dir_.filePath("x.csv")));
  }

  void previewsTheWristCameraLive() {
    MainWindow w(dir_.filePath("ws-preview"));
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    app::CapturePanel* c = w.capturePanel();
    QCOMPARE(c->previewSource()->currentData().toString(), QString("simulator"));
    QTest::mouseClick(c->previewButton(), Qt::LeftButton);
    QVERIFY(c->previewButton()->isChecked());
    // Frames arrive from the preview's thread while the GUI stays free.
    QTRY_VERIFY_WITH_TIMEOUT(c->previewFrames() >= 3, 20000);
    QVERIFY2(c->previewStatus().contains("fps"), qPrintable(c->previewStatus()));
    const QImage shown = c->previewPixmap().toImage();
    QCOMPARE(shown.width(), app::CapturePreview::kPreviewWidth);
    // The cabinet in view: many distinct colours, not a blank picture.
    QSet<QRgb> colours;
    for (int y = 0; y < shown.height(); y += 3)
      for (int x = 0; x < shown.width(); x += 3) colours.insert(shown.pixel(x, y) & 0xF0F0F0);
    QVERIFY2(colours.size() > 20, qPrintable(QString::number(colours.size())));
    save_screenshot(w.grab().toImage(), "main_window_preview.png");
    // Record while previewing, stopped with Space as in the thesis: a new demonstration in the
    // workspace, with the simulated robot's capture pose, opened in the views.
    QSignalSpy recorded(&w, &MainWindow::recordingEnded);
    QVERIFY(c->recordButton()->isEnabled());
    QTest::mouseClick(c->recordButton(), Qt::LeftButton);
    const qint64 at = c->previewFrames();
    QTRY_VERIFY_WITH_TIMEOUT(c->previewFrames() >= at + 8, 20000);
    w.activateWindow();
    QVERIFY(QTest::qWaitForWindowActive(&w));
    QTest::keyClick(&w, Qt::Key_Space);
    QTRY_COMPARE_WITH_TIMEOUT(recorded.count(), 1, 10000);
    const QString rec = recorded.at(0).at(0).toString();
    QVERIFY(rec.startsWith(w.workspace() + "/demonstrations/"));
    const qint64 frames = recorded.at(0).at(1).toLongLong();
    QVERIFY2(frames >= 3, qPrintable(QString::number(frames)));
    const auto meta = recording::read_demonstration_meta(rec.toStdString());
    QCOMPARE(static_cast<qint64>(meta.frames.size()), frames);
    QVERIFY(std::abs(meta.frames[0].tcp_pose[2]) > 0.05);  // the robot's pose, not zeros
    QCOMPARE(w.openDemonstrationDir(), rec);
    QVERIFY(!c->recordButton()->isChecked());
    QVERIFY(!w.trialRunning());  // Space recorded; it did not start a trial
    QTest::mouseClick(c->previewButton(), Qt::LeftButton);  // stop
    QTRY_VERIFY_WITH_TIMEOUT(c->previewStatus().startsWith("preview ended after"), 10000);
    QVERIFY(!c->previewButton()->isChecked());

    // The import source without a recording there: the failure names the path.
    c->previewSource()->setCurrentIndex(1);
    c->sourceKind()->setCurrentText("tum");
    c->sourcePath()->setText(dir_.filePath("no-such-tum"));
    QTest::mouseClick(c->previewButton(), Qt::LeftButton);
    QTRY_VERIFY_WITH_TIMEOUT(c->previewStatus().startsWith("preview failed"), 10000);
    QVERIFY2(c->previewStatus().contains("no-such-tum"), qPrintable(c->previewStatus()));
    QVERIFY(!c->previewButton()->isChecked());
  }

  void followsADarkPalette() {
    // The state and verdict colours read at least 4.5:1 on a light and on a dark base.
    QPalette light;
    light.setColor(QPalette::Window, QColor(239, 239, 239));
    light.setColor(QPalette::Base, Qt::white);
    QPalette dark;
    dark.setColor(QPalette::Window, QColor(45, 45, 48));
    dark.setColor(QPalette::Base, QColor(30, 30, 32));
    dark.setColor(QPalette::WindowText, QColor(230, 230, 230));
    dark.setColor(QPalette::Text, QColor(230, 230, 230));
    dark.setColor(QPalette::Button, QColor(55, 55, 60));
    dark.setColor(QPalette::ButtonText, QColor(230, 230, 230));
    QVERIFY(!app::is_dark(light));
    QVERIFY(app::is_dark(dark));
    for (app::Tone t : {app::Tone::kGood, app::Tone::kBad, app::Tone::kBusy, app::Tone::kWaiting}) {
      for (const QPalette* p : {&light, &dark}) {
        const double ratio = app::contrast_ratio(app::tone_colour(t, *p), p->color(QPalette::Base));
        QVERIFY2(ratio >= 4.5, qPrintable(QString("tone %1: contrast %2 on %3")
                                              .arg(static_cast<int>(t))
                                              .arg(ratio)
                                              .arg(p->color(QPalette::Base).name())));
      }
    }
    QVERIFY(app::tone_style(app::Tone::kBad, dark, true).contains("font-weight: bold"));

    // The window under a dark desktop palette, and switching back: the sidebar's colours follow.
    const QPalette before = QApplication::palette();
    QApplication::setPalette(dark);
    {
      MainWindow w(dir_.filePath("ws-dark"));
      w.resize(1400, 900);
      w.show();
      QVERIFY(QTest::qWaitForWindowExposed(&w));
      // As the worker reports steps (its signals, delivered here directly).
      Q_EMIT w.worker()->stepFinished(0, true, "done");
      Q_EMIT w.worker()->stepFinished(1, false, "a reason");
      Q_EMIT w.worker()->stepWaiting(2);
      QCOMPARE(w.sidebar()->item(1)->data(Qt::UserRole).toString(), QString("failed"));
      const QColor base = w.sidebar()->palette().color(QPalette::Base);
      QVERIFY(app::is_dark(w.sidebar()->palette()));
      for (int i = 0; i < 3; ++i) {
        const QColor fg = w.sidebar()->item(i)->foreground().color();
        QVERIFY2(app::contrast_ratio(fg, base) >= 4.5, qPrintable(fg.name()));
      }
      save_screenshot(w.grab().toImage(), "main_window_dark.png");
      QApplication::setPalette(before);
      QCoreApplication::processEvents();
      QCOMPARE(w.sidebar()->item(0)->foreground().color(),
               app::tone_colour(app::Tone::kGood, w.sidebar()->palette()));
      QVERIFY(!app::is_dark(w.sidebar()->palette()) || app::is_dark(before));
    }
    QApplication::setPalette(before);
  }

  void tcpToGripperPanelComputesTheTransform() {
    app::TcpGripperPanel p;
    p.directMode()->setChecked(true);
    for (int i = 0; i < 6; ++i) p.spin(i)->setValue(0.0);
    p.spin(5)->setValue(0.28);
    const Eigen::Isometry3d T = p.current();
    QVERIFY(T.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
    QVERIFY((T.translation() - Eigen::Vector3d(0, 0, 0.28)).norm() < 1e-12);
    QVERIFY(!p.override().has_value());  // not used until ticked
    p.useForTrials()->setChecked(true);
    QVERIFY(p.override().has_value());
    p.spin(2)->setValue(90.0);  // yaw
    QVERIFY(p.current().linear().col(0).isApprox(Eigen::Vector3d::UnitY(), 1e-9));
    QVERIFY(p.matrixText().contains("0.280"));
  }

  void importsATumRecordingAndDetectsOnIt() {
    namespace fs = std::filesystem;
    // A simulated demonstration rewritten in the TUM layout (the same PNGs, listed in rgb.txt
    // and depth.txt); TUM depth is 5000 units per metre.
    const fs::path root = dir_.filePath("tum-import").toStdString();
    sim::DemoOptions d;
    d.part = "cabinet/lower";
    d.frames = 12;
    d.opening = 0.2;
    sim::write_demonstration(sim::builtin_scenario("thesis_two_drawers", 1), d, root / "demo");
    const auto meta = recording::read_demonstration_meta(root / "demo");
    const fs::path tum = root / "rgbd_dataset_sim";
    fs::create_directories(tum / "rgb");
    fs::create_directories(tum / "depth");
    std::ofstream rgb(tum / "rgb.txt"), depth(tum / "depth.txt");
    for (const auto& f : meta.frames) {
      const std::string name = std::to_string(f.index) + ".png";
      fs::copy_file(root / "demo" / f.color, tum / "rgb" / name);
      fs::copy_file(root / "demo" / f.depth, tum / "depth" / name);
      rgb << std::fixed << 100.0 + f.timestamp_s << " rgb/" << name << "\n";
      depth << std::fixed << 100.003 + f.timestamp_s << " depth/" << name << "\n";
    }
    rgb.close();
    depth.close();

    MainWindow w(dir_.filePath("ws-import"));
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy ended(&w, &MainWindow::importEnded);
    const QString meta_json = QString::fromStdString((root / "demo" / "meta.json").string());
    const QString out =
        w.importRecording("tum", QString::fromStdString(tum.string()), meta_json, 0);
    QTRY_COMPARE_WITH_TIMEOUT(ended.count(), 1, 30000);
    QVERIFY2(ended.at(0).at(0).toBool(), qPrintable(ended.at(0).at(1).toString()));
    QVERIFY(QFile::exists(out + "/meta.json"));
    QCOMPARE(w.openDemonstrationDir(), out);
    QCOMPARE(w.modelView()->frameCount(), 12);
    QVERIFY(w.modelView()->pointCount() > 100000);
    QVERIFY(w.capturePanel()->demonstrations()->count() >= 1);
    w.detectOpenDemonstration();
    QTRY_COMPARE_WITH_TIMEOUT(ended.count(), 2, 30000);
    QVERIFY(ended.at(1).at(0).toBool());
    QVERIFY2(w.modelPanel()->summary().startsWith("drawer"), qPrintable(w.modelPanel()->summary()));
    QVERIFY(w.modelView()->hypothesisCount() >= 1);

    // A folder that is not a TUM sequence: the error names what is missing, nothing is opened.
    w.importRecording("tum", dir_.filePath("no-such-sequence"), "fr1", 0);
    QTRY_COMPARE_WITH_TIMEOUT(ended.count(), 3, 30000);
    QVERIFY(!ended.at(2).at(0).toBool());
    QVERIFY2(ended.at(2).at(1).toString().contains("no-such-sequence"),
             qPrintable(ended.at(2).at(1).toString()));
    QCOMPARE(w.openDemonstrationDir(), out);
  }

  // The GUI's real-robot mode against the simulator served on loopback as if it were a robot:
  // the open demonstration, the model detected on it and a calibration file plan the trial;
  // RTDE, the primary interface and the gripper's Modbus execute it.
  void runsATrialOnARobotAtAnAddress() {
    namespace fs = std::filesystem;
    const fs::path root = dir_.filePath("robot").toStdString();
    sim::Scenario scenario = sim::builtin_scenario("thesis_two_drawers", 1);
    scenario.initial_q = scenario.recording_q;
    sim::DemoOptions d;
    d.part = "cabinet/lower";
    d.frames = 20;
    d.opening = 0.25;
    d.close_again = true;
    sim::write_demonstration(scenario, d, root / "demo");
    double et = 0, er = 0;
    calibration::CalibrationFile cal =
        session::simulated_calibration("thesis_two_drawers", 1, 10.0, &et, &er);
    cal.tcp_to_gripper =
        calibration::CalibrationFile::TcpToGripper{scenario.tool.gripper_mount, "measured"};
    calibration::write_calibration(cal, root / "calibration.json");
    session::SimCellServers cell(scenario, 5.0, true);

    MainWindow w(dir_.filePath("ws-robot"));
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    app::ConnectionSettings c;
    c.simulated = false;
    c.host = "127.0.0.1";
    c.rtde_port = cell.rtde->port();
    c.primary_port = cell.primary->primary_port();
    c.gripper_port = cell.gripper->port();
    w.setConnection(c);
    QVERIFY(w.statusText().contains("127.0.0.1"));
    // Without a demonstration, a model and a calibration: it says what is missing.
    QSignalSpy ended(&w, &MainWindow::trialEnded);
    w.newTrial();
    QVERIFY(!w.trialRunning());
    QVERIFY2(w.executionPanel()->resultText().contains("needs a demonstration"),
             qPrintable(w.executionPanel()->resultText()));
    // TCP-to-gripper from the robot's TCP pose (thesis 5.3.2), read over RTDE.
    QSignalSpy tcp_read(&w, &MainWindow::tcpPoseEnded);
    QTest::mouseClick(w.tcpGripperPanel()->readTcpButton(), Qt::LeftButton);
    QTRY_COMPARE_WITH_TIMEOUT(tcp_read.count(), 1, 10000);
    QVERIFY2(tcp_read.at(0).at(0).toBool(), qPrintable(tcp_read.at(0).at(1).toString()));
    {
      const auto p = cell.controller->state().actual_tcp_pose.to_array();
      const geometry::Rpy rpy = geometry::rotvec_to_rpy(Eigen::Vector3d(p[3], p[4], p[5]));
      QVERIFY(std::abs(w.tcpGripperPanel()->spin(0)->value() - rpy.roll * 180.0 / M_PI) < 0.01);
      QVERIFY(std::abs(w.tcpGripperPanel()->spin(2)->value() - rpy.yaw * 180.0 / M_PI) < 0.01);
    }
    // Imported with the robot connected: each frame's capture pose is the robot's.
    QSignalSpy imported(&w, &MainWindow::importEnded);
    const QString demo_in =
        w.importRecording("demonstration", QString::fromStdString((root / "demo").string()), "", 0);
    QTRY_COMPARE_WITH_TIMEOUT(imported.count(), 1, 30000);
    QVERIFY2(imported.at(0).at(0).toBool(), qPrintable(imported.at(0).at(1).toString()));
    QCOMPARE(w.openDemonstrationDir(), demo_in);
    const auto meta_in = recording::read_demonstration_meta(demo_in.toStdString());
    const auto tcp = cell.controller->state().actual_tcp_pose.to_array();
    for (std::size_t i = 0; i < 6; ++i)
      QVERIFY(std::abs(meta_in.frames[5].tcp_pose[i] - tcp[i]) < 1e-6);
    QCOMPARE(w.calibrationPanel()->loadFile(
                 QString::fromStdString((root / "calibration.json").string())),
             QString());
    QSignalSpy detected(&w, &MainWindow::importEnded);
    w.detectOpenDemonstration();
    QTRY_COMPARE_WITH_TIMEOUT(detected.count(), 1, 30000);
    QVERIFY(w.modelPanel()->summary().startsWith("drawer"));
    w.executionPanel()->stepMode()->setChecked(false);
    QTest::mouseClick(w.executionPanel()->newTrialButton(), Qt::LeftButton);
    QTRY_COMPARE_WITH_TIMEOUT(ended.count(), 1, 150000);
    const QJsonObject o = QJsonDocument::fromJson(w.lastSummary().toUtf8()).object();
    QVERIFY2(o["completed"].toBool(), qPrintable(w.lastSummary()));
    QVERIFY(o["opening_achieved_m"].toDouble() > 0.15);
    QCOMPARE(step_state(w, "retreat"), QString("done"));
    w.forcePlot()->updateNow();
    QVERIFY(w.forcePlot()->receivedSamples() > 1000);
    QCOMPARE(w.modelView()->robotPointCount(), std::size_t{9});
  }

  void calibratesInTheSimulatedCellFromThePanel() {
    MainWindow w(dir_.filePath("ws-cal"));
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy ended(&w, &MainWindow::calibrationEnded);
    QTest::mouseClick(w.calibrationPanel()->calibrateButton(), Qt::LeftButton);
    QVERIFY(!w.calibrationPanel()->calibrateButton()->isEnabled());  // busy
    QTRY_COMPARE_WITH_TIMEOUT(ended.count(), 1, 120000);
    QVERIFY2(ended.at(0).at(0).toBool(), qPrintable(ended.at(0).at(1).toString()));
    const QString file = ended.at(0).at(1).toString();
    QVERIFY(file.startsWith(w.workspace() + "/calibration/"));
    QCOMPARE(w.calibrationPanel()->loadedFile(), file);
    // The file is a usable calibration with T_T_G; the panel shows the solve and the error.
    const auto f = calibration::read_calibration(file.toStdString());
    QVERIFY(f.hand_eye.has_value() && f.tcp_to_gripper.has_value());
    QVERIFY(calibration::calibration_problems(&f, {}).empty());
    QVERIFY(w.calibrationPanel()->summary().contains("usable for planning"));
    QVERIFY(w.calibrationPanel()->summary().contains("simulator's truth"));
    QVERIFY2(w.calibrationPanel()->progressText().contains("solved in"),
             qPrintable(w.calibrationPanel()->progressText()));
    QVERIFY(w.calibrationPanel()->calibrateButton()->isEnabled());
    // The live detection overlay: every image taken, the last with its corners circled green.
    QVERIFY(w.calibrationPanel()->boardImages() >= 8);
    QVERIFY(w.calibrationPanel()->boardCorners() >= 6);
    const QImage overlay = w.calibrationPanel()->boardPixmap().toImage();
    QVERIFY(!overlay.isNull());
    QVERIFY2(count_near(overlay, {40, 230, 90}, 60) > 20,
             qPrintable(QString::number(count_near(overlay, {40, 230, 90}, 60))));
    save_screenshot(overlay, "calibration_board_overlay.png");
    w.findChild<QDockWidget*>("calibrationDock")->raise();
    QTest::qWait(50);
    save_screenshot(w.grab().toImage(), "main_window_calibration.png");
  }

  void clickingNextDrivesAWholeTrial() {
    const QString ws = dir_.filePath("ws-next");
    MainWindow w(ws);
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy ended(&w, &MainWindow::trialEnded);
    QSignalSpy waiting(w.worker(), &TrialWorker::stepWaiting);
    QVERIFY(w.executionPanel()->stepMode()->isChecked());
    QTest::mouseClick(w.executionPanel()->newTrialButton(), Qt::LeftButton);
    int clicks = 0;
    int accepted = -1;
    QElapsedTimer t;
    t.start();
    while (ended.isEmpty() && t.elapsed() < 200000) {
      if (waiting.count() > clicks) {
        // Each step waits: the sidebar says so and nothing happens until Next.
        const int index = waiting.at(clicks).at(0).toInt();
        QTRY_COMPARE_WITH_TIMEOUT(w.sidebar()->item(index)->data(Qt::UserRole).toString(),
                                  QString("waiting"), 5000);
        QVERIFY(w.executionPanel()->nextButton()->isEnabled());
        if (index == TrialWorker::stepIndex("plan")) {
          // Edited while the trial waits before planning: the plan takes them.
          w.trajectoryPanel()->openingSpin()->setValue(0.15);
          w.trajectoryPanel()->stepSpin()->setValue(0.03);
          // The operator accepts a hypothesis (here the detector's own choice): Accept is
          // only offered for drawers and doors, and the plan step plans for the accepted one.
          QTableWidget* table = w.modelPanel()->table();
          int chosen = -1;
          for (int r = 0; r < table->rowCount(); ++r) {
            if (table->item(r, 5)->text() == "chosen") chosen = r;
            if (table->item(r, 0)->text() == "unknown") {
              table->selectRow(r);
              QVERIFY(!w.modelPanel()->acceptButton()->isEnabled());
            }
          }
          QVERIFY(chosen >= 0);
          table->selectRow(chosen);
          QVERIFY(w.modelPanel()->acceptButton()->isEnabled());
          QTest::mouseClick(w.modelPanel()->acceptButton(), Qt::LeftButton);
          QVERIFY2(w.modelPanel()->summary().contains("accepted by the operator"),
                   qPrintable(w.modelPanel()->summary()));
          QVERIFY(w.logConsole()->toPlainText().contains(
              QString("accepted hypothesis #%1").arg(chosen)));
          accepted = chosen;
        }
        QTest::mouseClick(w.executionPanel()->nextButton(), Qt::LeftButton);
        ++clicks;
      }
      QTest::qWait(20);
    }
    QCOMPARE(ended.count(), 1);
    QCOMPARE(clicks, 16);  // every step but the report waited for Next
    const QJsonObject o = QJsonDocument::fromJson(w.lastSummary().toUtf8()).object();
    QVERIFY2(o["success"].toBool(), qPrintable(w.lastSummary()));
    QCOMPARE(ended.at(0).at(0).toBool(), true);
    for (const QString& step : TrialWorker::stepNames())
      QVERIFY2(step_state(w, step) == "done", qPrintable(step + ": " + step_state(w, step)));
    QVERIFY(w.executionPanel()->resultText().startsWith("SUCCESS"));
    QCOMPARE(o["opening_planned_m"].toDouble(), 0.15);
    // The trial planned for the accepted hypothesis, and its model file says so.
    const QString trial_dir = QFileInfo(o["force_log"].toString()).absolutePath();
    const auto planned = vision::read_model((trial_dir + "/model.json").toStdString());
    QCOMPARE(planned.accepted_hypothesis, accepted);
    QVERIFY(planned.reason.find("accepted by the operator") != std::string::npos);
    QVERIFY(o["opening_achieved_m"].toDouble() > 0.13);
    QVERIFY2(w.statusText().contains("robot mode: running"), qPrintable(w.statusText()));
    QVERIFY(w.executionPanel()->bannerText().isEmpty());

    // What the panels show.
    QVERIFY(w.calibrationPanel()->summary().contains("Hand-eye"));
    QVERIFY(w.calibrationPanel()->summary().contains("usable for planning"));
    QVERIFY(w.calibrationPanel()->summary().contains("simulator's truth"));
    QVERIFY(w.modelPanel()->table()->rowCount() >= 1);
    QVERIFY(w.modelPanel()->summary().startsWith("drawer"));
    // Pre-grasp, grasp, 5 opening waypoints of 3 cm, the closing ones, retreat.
    QVERIFY2(w.trajectoryPanel()->table()->rowCount() >= 12,
             qPrintable(QString::number(w.trajectoryPanel()->table()->rowCount())));
    QVERIFY(w.trajectoryPanel()->feasibilityText().startsWith("Feasible"));
    QVERIFY(w.capturePanel()->demonstrations()->count() >= 1);
    QVERIFY(w.logConsole()->toPlainText().contains("open: done"));

    // The force plot got the 500 Hz samples (several seconds of them).
    w.forcePlot()->updateNow();
    QVERIFY2(w.forcePlot()->receivedSamples() > 1000,
             qPrintable(QString::number(w.forcePlot()->receivedSamples())));
    QVERIFY(w.forcePlot()->phaseMarkerCount() >= 3);

    // The 3D view: the cloud, the hypotheses and the chosen box, the robot, the plan.
    widgets::ModelView* v = w.modelView();
    QVERIFY(v->pointCount() > 100000);
    QVERIFY(v->hypothesisCount() >= 1);
    QCOMPARE(v->robotPointCount(), std::size_t{9});  // base, 7 joint frames, fingertips
    // The tool as bodies: flange and sensor, gripper body (2), the camera's holder, the
    // fingertips, and the camera.
    QCOMPARE(v->toolBodyCount(), std::size_t{6});
    const QImage shot = v->grabFramebuffer();
    save_screenshot(shot, "main_window_trial_3d.png");
    save_screenshot(w.grab().toImage(), "main_window_trial.png");
    v->setViewPreset(widgets::ViewPreset::kSide);  // the robot and its tool beside the cabinet
    save_screenshot(v->grabFramebuffer(), "main_window_trial_side.png");
    v->setViewPreset(widgets::ViewPreset::kCamera);
    QVERIFY(count_near(shot, widgets::kChosenBoxColour, 40) > 50);
    // Not blank: the cloud's colours spread over many distinct values.
    QSet<QRgb> colours;
    for (int y = 0; y < shot.height(); y += 4)
      for (int x = 0; x < shot.width(); x += 4) colours.insert(shot.pixel(x, y) & 0xF0F0F0);
    QVERIFY2(colours.size() > 100, qPrintable(QString::number(colours.size())));
    // The image view: the frame with the front's box drawn over it.
    w.showCentralTab(1);  // decoded when shown
    QTRY_VERIFY(!w.imageView()->image().isNull());
    save_screenshot(w.imageView()->image(), "main_window_image.png");
    QVERIFY(count_near(w.imageView()->image(), {0, 230, 255}, 30) > 200);  // the front's box
    w.showCentralTab(0);

    // Exports.
    const QString csv = dir_.filePath("force.csv");
    QCOMPARE(w.exportForceLog(csv), QString());
    const robot::ForceLog log = robot::read_force_log(csv.toStdString());
    QVERIFY(log.samples.size() > 1000);
    QCOMPARE(w.openForceLog(csv), QString());  // a log opens in the force view
    QVERIFY(w.forcePlot()->isShowingLog());
    for (const char* ext : {"png", "pdf", "svg"}) {
      const QString f = dir_.filePath(QString("plot.") + ext);
      QCOMPARE(w.exportPlot(f), QString());
      QVERIFY(QFileInfo(f).size() > 1000);
    }
    QVERIFY(!QImage(dir_.filePath("plot.png")).isNull());
    QVERIFY(file_start(dir_.filePath("plot.pdf"), 5) == "%PDF-");
    QVERIFY(file_start(dir_.filePath("plot.svg"), 400).contains("<svg"));
    const QString report = dir_.filePath("report.pdf");
    QCOMPARE(w.exportReport(report), QString());
    QVERIFY(file_start(report, 5) == "%PDF-");
    QVERIFY(QFileInfo(report).size() > 20000);  // text and the embedded force plot
    const QString table = dir_.filePath("campaign.csv");
    QCOMPARE(w.exportCampaignTable(table), QString());
    QFile tf(table);
    QVERIFY(tf.open(QIODevice::ReadOnly));
    const QStringList lines = QString::fromUtf8(tf.readAll()).split('\n', Qt::SkipEmptyParts);
    QCOMPARE(lines.size(), 3);  // header, the trial, the totals
    QVERIFY(lines[0].startsWith("id,created_utc,folder"));
    QVERIFY(lines[1].contains(",yes,yes,yes,yes,"));
    QVERIFY(lines[2].contains("full success 1 (100.0 %)"));
    // An export into a folder that does not exist names the file and writes nothing.
    const QString bad = dir_.filePath("missing-folder/report.pdf");
    QVERIFY(w.exportReport(bad).contains("missing-folder/report.pdf"));
    QVERIFY(!QFile::exists(bad));
  }

  void stopEndsATrialSafelyAndKeepsTheLog() {
    MainWindow w(dir_.filePath("ws-stop"));
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy ended(&w, &MainWindow::trialEnded);
    QSignalSpy started(w.worker(), &TrialWorker::stepStarted);
    w.executionPanel()->stepMode()->setChecked(false);  // auto: Run to end from the start
    w.capturePanel()->speedup()->setValue(1.0);         // the real clock: the opening takes seconds
    QTest::mouseClick(w.executionPanel()->newTrialButton(), Qt::LeftButton);
    const int open = TrialWorker::stepIndex("open");
    QTRY_VERIFY_WITH_TIMEOUT(
        [&] {
          for (const auto& args : started)
            if (args.at(0).toInt() == open) return true;
          return false;
        }(),
        150000);
    QTest::qWait(200);  // into the opening, in force mode
    QTest::mouseClick(w.executionPanel()->stopButton(), Qt::LeftButton);
    QTRY_COMPARE_WITH_TIMEOUT(ended.count(), 1, 30000);
    QCOMPARE(ended.at(0).at(0).toBool(), false);
    const QJsonObject o = QJsonDocument::fromJson(w.lastSummary().toUtf8()).object();
    QVERIFY2(o["comment"].toString().contains("stopped by the operator"),
             qPrintable(w.lastSummary()));
    QCOMPARE(step_state(w, "open"), QString("failed"));
    QCOMPARE(step_state(w, "close"), QString("pending"));
    // Every sample up to the stop is in the log.
    const robot::ForceLog log = robot::read_force_log(o["force_log"].toString().toStdString());
    QVERIFY(log.samples.size() > 100);
    QVERIFY(w.executionPanel()->newTrialButton()->isEnabled());  // ready for the next one
  }
};

QTEST_MAIN(TestMainWindow)
#include "test_main_window.moc"
