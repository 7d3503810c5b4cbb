// drawerbench: the workbench GUI. Opens on the built-in simulated cell; Robot > Connection
// switches to a real robot. --measure-latency runs one trial in auto mode and writes the GUI
// thread's event-loop latency (docs/benchmarks.md, "GUI latency").
#include <QApplication>
#include <QCommandLineParser>
#include <QFile>
#include <QTimer>
#include <iostream>

#include "app/drawerbench/latency_probe.hpp"
#include "app/drawerbench/main_window.hpp"
#include "app/drawerbench/panels.hpp"
#include "app/drawerbench/trial_worker.hpp"

#include <QCheckBox>

int main(int argc, char** argv) {
  QApplication app(argc, argv);
  QApplication::setOrganizationName("DrawerBench");
  QApplication::setApplicationName("drawerbench");
  QApplication::setApplicationVersion(DRAWERBENCH_VERSION);
  QCommandLineParser parser;
  parser.setApplicationDescription(
      "DrawerBench: teach a UR5 to open a drawer from one demonstration");
  parser.addHelpOption();
  parser.addVersionOption();
  const QCommandLineOption workspace("workspace", "workspace folder for trials", "DIR");
  const QCommandLineOption latency(
      "measure-latency",
      "run one simulated trial in auto mode and write the GUI's event-loop latency as JSON",
      "FILE");
  const QCommandLineOption image_tab("image-tab", "start with the image view in front");
  parser.addOption(workspace);
  parser.addOption(latency);
  parser.addOption(image_tab);
  parser.process(app);

  drawerbench::app::MainWindow window(parser.value(workspace));
  window.resize(1500, 950);
  window.show();
  if (parser.isSet(image_tab)) window.showCentralTab(1);
  if (!parser.isSet(latency)) return QApplication::exec();

  // The benchmark: a whole trial in auto mode while a 5 ms timer measures the GUI thread.
  drawerbench::app::LatencyProbe probe;
  const QStringList names = drawerbench::app::TrialWorker::stepNames();
  QObject::connect(
      window.worker(), &drawerbench::app::TrialWorker::stepStarted, &probe, [&probe, names](int i) {
        const QString n = names.value(i);
        probe.setPhase(n == "detect" ? "detection" : i >= 5 && i < 16 ? "execution" : n);
      });
  int rc = 0;
  QObject::connect(&window, &drawerbench::app::MainWindow::trialEnded, &app, [&](bool success) {
    probe.stop();
    QFile out(parser.value(latency));
    if (!out.open(QIODevice::WriteOnly)) {
      std::cerr << "drawerbench: cannot write " << parser.value(latency).toStdString() << "\n";
      rc = 2;
    } else {
      out.write(probe.json().toUtf8());
    }
    std::cout << probe.json().toStdString();
    if (!success) std::cerr << "drawerbench: the trial did not succeed (latency still measured)\n";
    QApplication::quit();
  });
  QTimer::singleShot(500, &window, [&] {
    window.executionPanel()->stepMode()->setChecked(false);
    probe.start();
    window.newTrial();
  });
  const int app_rc = QApplication::exec();
  return rc != 0 ? rc : app_rc;
}
