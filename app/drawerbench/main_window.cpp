#include "app/drawerbench/main_window.hpp"

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QCloseEvent>
#include <QComboBox>
#include <QDateTime>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDir>
#include <QDockWidget>
#include <QFile>
#include <QFileDialog>
#include <QFormLayout>
#include <QJsonDocument>
#include <QJsonObject>
#include <QKeySequence>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMenuBar>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QRadioButton>
#include <QSettings>
#include <QSlider>
#include <QSpinBox>
#include <QStatusBar>
#include <QTabWidget>
#include <QTextStream>
#include <QToolBar>
#include <QVBoxLayout>
#include <cmath>
#include <filesystem>

#include "app/drawerbench/capture_preview.hpp"
#include "app/drawerbench/image_view.hpp"
#include "app/drawerbench/palette.hpp"
#include "app/drawerbench/panels.hpp"
#include "app/drawerbench/report.hpp"
#include "core/camera/source_factory.hpp"
#include "core/geometry/rotation.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "core/planning/trial_plan.hpp"
#include "core/vision/ply_export.hpp"
#include "core/workflow/workspace.hpp"
#include "widgets/force_plot.hpp"
#include "widgets/model_view.hpp"

namespace drawerbench::app {

namespace {

QString q(const std::string& s) { return QString::fromStdString(s); }

const char* kStatePending = "pending";

// Readable on the sidebar's palette, light or dark (app/drawerbench/palette.hpp).
QColor state_colour(const QString& state, const QPalette& palette) {
  if (state == "done") return tone_colour(Tone::kGood, palette);
  if (state == "failed") return tone_colour(Tone::kBad, palette);
  if (state == "running") return tone_colour(Tone::kBusy, palette);
  if (state == "waiting") return tone_colour(Tone::kWaiting, palette);
  return palette.color(QPalette::Disabled, QPalette::Text);
}

QString state_mark(const QString& state) {
  if (state == "done") return QString::fromUtf8("\u2714");
  if (state == "failed") return QString::fromUtf8("\u2718");
  if (state == "running") return QString::fromUtf8("\u25B6");
  if (state == "waiting") return QString::fromUtf8("\u2016");
  return QString::fromUtf8("\u25CB");
}

Eigen::Isometry3d from_columns(const QVector<double>& m) {
  Eigen::Isometry3d T;
  T.matrix() = Eigen::Map<const Eigen::Matrix4d>(m.data());
  return T;
}

}  // namespace

MainWindow::MainWindow(const QString& workspace, QWidget* parent) : QMainWindow(parent) {
  setObjectName("drawerbenchMainWindow");
  setWindowTitle(tr("DrawerBench"));
  qRegisterMetaType<TrialSettings>();
  qRegisterMetaType<PlanView>();
  qRegisterMetaType<vision::DetectionResult>();
  qRegisterMetaType<std::shared_ptr<const widgets::PreparedDemonstration>>();
  step_names_ = TrialWorker::stepNames();
  step_timers_.resize(step_names_.size());

  // Centre: the 3D view with its frame slider, and the image view.
  centre_ = new QTabWidget;
  auto* view_page = new QWidget;
  auto* vl = new QVBoxLayout(view_page);
  vl->setContentsMargins(0, 0, 0, 0);
  view_ = new widgets::ModelView;
  view_->setObjectName("modelView");
  vl->addWidget(view_, 1);
  auto* sl = new QHBoxLayout;
  sl->addWidget(new QLabel(tr("Frame")));
  frame_slider_ = new QSlider(Qt::Horizontal);
  frame_slider_->setObjectName("frameSlider");
  frame_slider_->setEnabled(false);
  sl->addWidget(frame_slider_, 1);
  for (const auto& [name, preset] : {std::pair{tr("Camera"), widgets::ViewPreset::kCamera},
                                     std::pair{tr("Front"), widgets::ViewPreset::kFront},
                                     std::pair{tr("Top"), widgets::ViewPreset::kTop},
                                     std::pair{tr("Side"), widgets::ViewPreset::kSide}}) {
    auto* b = new QPushButton(name);
    const widgets::ViewPreset p = preset;
    connect(b, &QPushButton::clicked, this, [this, p] { view_->setViewPreset(p); });
    sl->addWidget(b);
  }
  vl->addLayout(sl);
  centre_->addTab(view_page, tr("3D view"));
  image_ = new ImageView;
  centre_->addTab(image_, tr("Image"));
  setCentralWidget(centre_);
  connect(frame_slider_, &QSlider::valueChanged, this, [this](int i) {
    view_->setFrame(i);
    image_->setFrame(i);
  });
  connect(view_, &widgets::ModelView::hypothesisPicked, this,
          [this](int i) { model_panel_->selectRow(i); });

  preview_ = new CapturePreview(this);  // before the panels connect to it
  buildDocks();
  buildActions();
  robot_timer_ = new QTimer(this);
  robot_timer_->setInterval(100);  // 10 Hz
  connect(robot_timer_, &QTimer::timeout, this, &MainWindow::drawRobot);
  robot_timer_->start();

  // Status bar: connections, modes, the live RTDE rate.
  auto* sb = statusBar();
  for (QLabel** l : {&robot_label_, &gripper_label_, &sensor_label_, &camera_label_,
                     &robot_mode_label_, &mode_label_, &rate_label_}) {
    *l = new QLabel;
    (*l)->setFrameShape(QFrame::StyledPanel);
    sb->addPermanentWidget(*l);
  }

  feed_ = plot_->feed();  // the worker pushes 500 Hz samples; the plot drains at 30 fps
  worker_ = new TrialWorker(feed_);
  worker_->moveToThread(&thread_);
  connect(&thread_, &QThread::finished, worker_, &QObject::deleteLater);
  thread_.start();
  connectWorker();

  restoreSettings();
  if (!workspace.isEmpty()) workspace_ = workspace;
  if (workspace_.isEmpty()) workspace_ = QDir::current().absoluteFilePath("drawerbench-workspace");
  capture_->setWorkspace(workspace_);
  for (int i = 0; i < step_names_.size(); ++i) setStepState(i, kStatePending);
  setConnection(connection_);
  updateRobot({}, 0, 0.0);
  appendLog(tr("DrawerBench ready; workspace %1. New trial (Ctrl+N) runs on the %2.")
                .arg(workspace_, connection_.simulated ? tr("built-in simulated cell")
                                                       : tr("robot at ") + connection_.host));
}

MainWindow::~MainWindow() {
  preview_->stop();
  worker_->stop();
  thread_.quit();
  thread_.wait();
}

void MainWindow::buildDocks() {
  setDockNestingEnabled(true);
  const auto dock = [this](QWidget* w, const QString& title, const char* name,
                           Qt::DockWidgetArea area) {
    auto* d = new QDockWidget(title, this);
    d->setObjectName(name);
    d->setWidget(w);
    addDockWidget(area, d);
    return d;
  };
  sidebar_ = new QListWidget;
  sidebar_->setObjectName("workflowSidebar");
  sidebar_->setMinimumWidth(190);  // the longest step name and its time
  dock(sidebar_, tr("Workflow"), "workflowDock", Qt::LeftDockWidgetArea);

  execution_ = new ExecutionPanel;
  capture_ = new CapturePanel;
  calibration_ = new CalibrationPanel;
  tcp_gripper_ = new TcpGripperPanel;
  model_panel_ = new ModelPanel;
  trajectory_ = new TrajectoryPanel;
  dock(execution_, tr("Execution"), "executionDock", Qt::RightDockWidgetArea);
  auto* dc = dock(capture_, tr("Capture"), "captureDock", Qt::RightDockWidgetArea);
  auto* dk = dock(calibration_, tr("Calibration"), "calibrationDock", Qt::RightDockWidgetArea);
  auto* dg = dock(tcp_gripper_, tr("TCP to gripper"), "tcpGripperDock", Qt::RightDockWidgetArea);
  auto* dm = dock(model_panel_, tr("Model"), "modelDock", Qt::RightDockWidgetArea);
  auto* dt = dock(trajectory_, tr("Trajectory"), "trajectoryDock", Qt::RightDockWidgetArea);
  tabifyDockWidget(dc, dk);
  tabifyDockWidget(dk, dg);
  tabifyDockWidget(dg, dm);
  tabifyDockWidget(dm, dt);
  dc->raise();

  plot_ = new widgets::ForcePlot;
  plot_->setObjectName("forcePlot");
  log_ = new QPlainTextEdit;
  log_->setObjectName("logConsole");
  log_->setReadOnly(true);
  log_->setMaximumBlockCount(5000);
  auto* dp = dock(plot_, tr("Force"), "forceDock", Qt::BottomDockWidgetArea);
  auto* dl = dock(log_, tr("Log"), "logDock", Qt::BottomDockWidgetArea);
  tabifyDockWidget(dp, dl);
  dp->raise();

  connect(execution_->newTrialButton(), &QPushButton::clicked, this, &MainWindow::newTrial);
  connect(execution_->nextButton(), &QPushButton::clicked, this, &MainWindow::nextStep);
  connect(execution_->runButton(), &QPushButton::clicked, this, &MainWindow::runToEnd);
  connect(execution_->pauseButton(), &QPushButton::clicked, this, &MainWindow::pauseTrial);
  connect(execution_->abortButton(), &QPushButton::clicked, this, &MainWindow::abortTrial);
  connect(execution_->stopButton(), &QPushButton::clicked, this, &MainWindow::stopNow);
  connect(capture_, &CapturePanel::openDemonstration, this, [this](const QString& d) {
    const QString err = openDemonstration(d);
    if (!err.isEmpty()) appendLog(err);
  });
  connect(capture_, &CapturePanel::importRequested, this,
          [this](const QString& kind, const QString& path, const QString& cam, int frames) {
            importRecording(kind, path, cam, frames);
          });
  connect(capture_, &CapturePanel::detectRequested, this, &MainWindow::detectOpenDemonstration);
  // The live preview: the source read on the preview's own thread, frames shown in the panel.
  connect(capture_, &CapturePanel::previewRequested, this,
          [this](const QString& kind, const QString& path, const QString& cam) {
            TrialSettings s;
            capture_->fill(s);
            preview_->start(kind, path, cam, s.scenario, s.seed);
          });
  connect(capture_, &CapturePanel::previewStopRequested, this, [this] { preview_->stop(); });
  // Recording while previewing: a new demonstration in the workspace, the robot's poses when
  // connected to one.
  connect(capture_, &CapturePanel::recordToggled, this, [this](bool on) {
    if (!on) return preview_->stopRecording();
    const QString out =
        QDir(workspace_)
            .filePath("demonstrations/" +
                      QDateTime::currentDateTimeUtc().toString("yyyy-MM-ddTHH-mm-ssZ") + "-live");
    QDir().mkpath(QFileInfo(out).absolutePath());
    preview_->startRecording(out, connection_.simulated ? QString() : connection_.host,
                             connection_.rtde_port);
  });
  connect(preview_, &CapturePreview::recordingStarted, this,
          [this](const QString& dir) { appendLog(tr("recording the preview into %1").arg(dir)); });
  connect(preview_, &CapturePreview::recordingFailed, this, [this](const QString& message) {
    appendLog(tr("recording: %1").arg(message));
    capture_->recordingEnded();
    capture_->setRecordingStatus(tr("recording failed: %1").arg(message));
  });
  connect(preview_, &CapturePreview::recordingFinished, this,
          [this](const QString& dir, qint64 frames) {
            capture_->recordingEnded();
            appendLog(tr("recorded %1 frames into %2").arg(frames).arg(dir));
            capture_->refresh();
            if (frames == 0) return;
            const QString err = openDemonstration(dir);
            if (!err.isEmpty()) appendLog(err);
            Q_EMIT recordingEnded(dir, frames);
          });
  connect(preview_, &CapturePreview::frameReady, capture_, &CapturePanel::showPreviewFrame);
  connect(preview_, &CapturePreview::failed, this, [this](const QString& message) {
    appendLog(tr("preview: %1").arg(message));
    preview_error_ = message;
  });
  connect(preview_, &CapturePreview::ended, this, [this](qint64 frames) {
    capture_->previewEnded(preview_error_.isEmpty()
                               ? tr("preview ended after %1 frames").arg(frames)
                               : tr("preview failed: %1").arg(preview_error_));
    preview_error_.clear();
  });
  connect(tcp_gripper_, &TcpGripperPanel::readTcpRequested, this, [this] {
    if (connection_.simulated) {
      appendLog(
          tr("TCP pose: connect to a robot first (Robot > Connection); on the simulated "
             "cell the gripper is measured in the cell"));
      return;
    }
    QMetaObject::invokeMethod(worker_, [w = worker_, h = connection_.host,
                                        p = connection_.rtde_port] { w->readTcpPose(h, p); });
  });
  connect(calibration_, &CalibrationPanel::calibrateRequested, this,
          [this](int n) { calibrateInCell(n); });
  connect(model_panel_, &ModelPanel::hypothesisSelected, this,
          [this](int i) { view_->setSelectedHypothesis(i); });
  connect(model_panel_, &ModelPanel::acceptRequested, this, &MainWindow::acceptHypothesis);
  connect(model_panel_, &ModelPanel::exportPlyRequested, this, [this] {
    if (demo_dir_.isEmpty()) return appendLog(tr("Export PLY: no demonstration is open"));
    const QString out = QFileDialog::getExistingDirectory(this, tr("PLY folder"));
    if (out.isEmpty()) return;
    try {
      const int n = vision::export_ply(demo_dir_.toStdString(), out.toStdString());
      appendLog(tr("wrote %1 PLY files to %2").arg(n).arg(out));
    } catch (const std::exception& e) {
      appendLog(q(e.what()));
    }
  });
  connect(trajectory_, &TrajectoryPanel::adjustmentsChanged, this, [this] {
    worker_->setPlanAdjustments(
        trajectory_->openingSpin()->value(), trajectory_->stepSpin()->value(),
        trajectory_->doorAngleSpin()->value(), trajectory_->doorStepSpin()->value());
  });
  connect(trajectory_, &TrajectoryPanel::animateFrame, this, [this](const kinematics::Joints& j) {
    updateRobot(QVector<double>(j.begin(), j.end()), -1, -1.0);
  });
}

void MainWindow::acceptHypothesis(int index) {
  if (!last_model_) return appendLog(tr("Accept: there is no detection yet"));
  vision::DetectionResult accepted;
  try {
    accepted = vision::accept_hypothesis(*last_model_, index);
  } catch (const std::invalid_argument& e) {
    return appendLog(tr("Accept: %1").arg(q(e.what())));
  }
  last_model_ = accepted;
  view_->setDetection(accepted);
  image_->setDetection(accepted);
  model_panel_->showDetection(accepted);
  worker_->setAcceptedHypothesis(index);
  appendLog(tr("accepted hypothesis #%1 (%2, %3 x %4 m) as the model: a trial waiting before "
               "its plan step plans for it, and Run on robot uses it (a new trial detects "
               "anew)")
                .arg(index)
                .arg(q(vision::to_string(accepted.cls)))
                .arg(accepted.width_m, 0, 'f', 3)
                .arg(accepted.height_m, 0, 'f', 3));
}

void MainWindow::buildActions() {
  auto* file = menuBar()->addMenu(tr("&File"));
  auto* robot = menuBar()->addMenu(tr("&Robot"));
  auto* view = menuBar()->addMenu(tr("&View"));
  const auto action = [this](QMenu* menu, const QString& text, const QKeySequence& key, auto slot) {
    auto* a = new QAction(text, this);
    if (!key.isEmpty()) a->setShortcut(key);
    a->setShortcutContext(Qt::ApplicationShortcut);
    connect(a, &QAction::triggered, this, slot);
    menu->addAction(a);
    addAction(a);
    return a;
  };
  // Every export asks for a file, then logs what it wrote or why not.
  const auto ask_save = [this](const QString& title, const QString& filter, auto fn) {
    return [this, title, filter, fn] {
      const QString f = QFileDialog::getSaveFileName(this, title, workspace_, filter);
      if (f.isEmpty()) return;
      const QString err = (this->*fn)(f);
      appendLog(err.isEmpty() ? tr("wrote %1").arg(f) : err);
    };
  };
  action(file, tr("Open demonstration..."), QKeySequence::Open, [this] {
    const QString d =
        QFileDialog::getExistingDirectory(this, tr("Demonstration folder"), workspace_);
    if (d.isEmpty()) return;
    const QString err = openDemonstration(d);
    if (!err.isEmpty()) QMessageBox::warning(this, tr("Open demonstration"), err);
  });
  action(file, tr("Open force log..."), QKeySequence(), [this] {
    const QString f =
        QFileDialog::getOpenFileName(this, tr("Force log or FT 300 recording"), workspace_,
                                     tr("Force logs (*.csv *.txt *.log);;All (*)"));
    if (f.isEmpty()) return;
    const QString err = openForceLog(f);
    if (!err.isEmpty()) QMessageBox::warning(this, tr("Open force log"), err);
  });
  file->addSeparator();
  action(file, tr("Export force log CSV..."), QKeySequence(),
         ask_save(tr("Force log"), "CSV (*.csv)", &MainWindow::exportForceLog));
  action(
      file, tr("Export force plot (PNG, PDF, SVG)..."), QKeySequence(),
      ask_save(tr("Force plot"), "PNG (*.png);;PDF (*.pdf);;SVG (*.svg)", &MainWindow::exportPlot));
  action(file, tr("Export trial report PDF..."), QKeySequence(tr("Ctrl+P")),
         ask_save(tr("Trial report"), "PDF (*.pdf)", &MainWindow::exportReport));
  action(file, tr("Export campaign table CSV..."), QKeySequence(),
         ask_save(tr("Campaign table"), "CSV (*.csv)", &MainWindow::exportCampaignTable));
  file->addSeparator();
  action(file, tr("Quit"), QKeySequence::Quit, [this] { close(); });

  action(robot, tr("Connection..."), QKeySequence(tr("Ctrl+K")),
         [this] { showConnectionDialog(); });
  robot->addSeparator();
  action(robot, tr("New trial"), QKeySequence::New, [this] { newTrial(); });
  // Space starts the recording as in the thesis: a new trial when idle, else the waiting step.
  action(robot, tr("Record / next step"), QKeySequence(Qt::Key_Space), [this] {
    if (preview_->running() && !trialRunning()) {
      // Previewing: Space starts and stops the recording, as in the thesis.
      capture_->recordButton()->toggle();
    } else if (trialRunning()) {
      nextStep();
    } else {
      newTrial();
    }
  });
  action(robot, tr("Next step"), QKeySequence(Qt::Key_N), [this] { nextStep(); });
  action(robot, tr("Run to end"), QKeySequence(Qt::Key_F5), [this] { runToEnd(); });
  action(robot, tr("Pause"), QKeySequence(Qt::Key_F6), [this] { pauseTrial(); });
  action(robot, tr("Abort"), QKeySequence(Qt::Key_F7), [this] { abortTrial(); });
  robot->addSeparator();
  stop_action_ = action(robot, tr("STOP"), QKeySequence(Qt::Key_Escape), [this] { stopNow(); });
  stop_action_->setObjectName("stopAction");

  // The STOP action stays visible on its own tool bar, whatever the docks do.
  auto* tb = addToolBar(tr("Safety"));
  tb->setObjectName("safetyToolBar");
  tb->setMovable(false);
  tb->addAction(stop_action_);
  if (QWidget* w = tb->widgetForAction(stop_action_)) {
    w->setStyleSheet("background: #c62828; color: white; font-weight: bold; padding: 4px 16px;");
  }
  tb->addSeparator();
  for (QAction* a : robot->actions()) {
    if (a->text() == tr("New trial") || a->text() == tr("Next step") ||
        a->text() == tr("Run to end"))
      tb->addAction(a);
  }

  for (QDockWidget* d : findChildren<QDockWidget*>()) view->addAction(d->toggleViewAction());
}

void MainWindow::connectWorker() {
  TrialWorker* w = worker_;
  connect(w, &TrialWorker::trialStarted, this, [this](const QString& folder) {
    trial_folder_ = folder;
    execution_->setCurrent(tr("Trial in %1").arg(folder));
  });
  connect(w, &TrialWorker::stepWaiting, this, [this](int i) {
    setStepState(i, "waiting");
    execution_->setCurrent(
        tr("Waiting: %1 - press Next step (N) or Run to end (F5)").arg(step_names_[i]));
  });
  connect(w, &TrialWorker::stepStarted, this, [this](int i) {
    step_timers_[i].start();
    setStepState(i, "running");
    execution_->setCurrent(tr("Running: %1").arg(step_names_[i]));
  });
  connect(w, &TrialWorker::stepFinished, this, [this](int i, bool ok, const QString& detail) {
    setStepState(i, ok ? "done" : "failed", detail);
  });
  connect(w, &TrialWorker::logLine, this, &MainWindow::appendLog);
  connect(w, &TrialWorker::calibrationReady, calibration_, &CalibrationPanel::showCalibration);
  connect(w, &TrialWorker::demonstrationReady, this,
          [this](const QString& dir,
                 const std::shared_ptr<const widgets::PreparedDemonstration>& prepared) {
            // Read and deprojected on the worker: only the upload happens on this thread.
            const QString err = prepared ? openDemonstration(*prepared) : openDemonstration(dir);
            if (!err.isEmpty()) appendLog(err);
            if (!trialRunning()) {
              capture_->refresh();
              Q_EMIT importEnded(err.isEmpty(), err.isEmpty() ? dir : err);
            }
          });
  connect(w, &TrialWorker::detectionReady, this, [this](const vision::DetectionResult& m) {
    view_->setDetection(m);
    image_->setDetection(m);
    model_panel_->showDetection(m);
    last_model_ = m;
    if (!trialRunning()) Q_EMIT importEnded(true, q(vision::to_string(m.cls)));
  });
  connect(w, &TrialWorker::cameraPose, this,
          [this](const QString& robot, const QVector<double>& c, const QVector<double>& g,
                 const QVector<double>& m) {
            T_C_B_ = from_columns(c);
            T_T_G_ = from_columns(g);
            T_T_C_ = from_columns(m);
            have_camera_frame_ = true;
            try {
              robot_model_ = &kinematics::builtin_robot_model(robot.toStdString());
            } catch (const std::exception&) {
              robot_model_ = &kinematics::builtin_robot_model("ur5");
            }
          });
  connect(w, &TrialWorker::planReady, this, [this](const PlanView& p) {
    plan_ = p;
    trajectory_->showPlan(p);
    std::vector<Eigen::Matrix4d> poses;
    std::vector<Eigen::Vector3d> path;
    const auto add = [&](const planning::PlannedPose& pp) {
      const Eigen::Isometry3d T = p.T_C_B * pp.T_B_T * T_T_G_;
      poses.push_back(T.matrix());
      path.push_back(T.translation());
    };
    add(p.plan.pregrasp);
    add(p.plan.grasp);
    for (const auto& x : p.plan.opening) add(x);
    for (const auto& x : p.plan.closing) add(x);
    add(p.plan.retreat);
    if (p.plan.feasible) {
      view_->setPoses(poses);
      view_->setPath(path);
      view_->setMarkers({});
    } else {
      // The refused plan: where it failed (the named pose when known), in red.
      std::vector<Eigen::Vector3d> marks;
      for (std::size_t i = 0; i < poses.size(); ++i) {
        const std::string& n = i == 0   ? p.plan.pregrasp.name
                               : i == 1 ? p.plan.grasp.name
                                        : std::string();
        if (!n.empty() && n == p.plan.failed_pose) marks.push_back(path[i]);
      }
      if (marks.empty() && !path.empty()) marks.push_back(path[1 < path.size() ? 1 : 0]);
      view_->setPoses({});
      view_->setPath({});
      view_->setMarkers(marks);
    }
  });
  connect(w, &TrialWorker::robotState, this, &MainWindow::updateRobot);
  connect(w, &TrialWorker::connectionChanged, this, [this](bool r, bool g, bool s, bool c) {
    const auto set = [](QLabel* l, const QString& name, bool on) {
      l->setText(name + (on ? QStringLiteral(": connected") : QStringLiteral(": -")));
    };
    set(robot_label_, tr("robot"), r);
    set(gripper_label_, tr("gripper"), g);
    set(sensor_label_, tr("F/T"), s);
    set(camera_label_, tr("camera"), c);
  });
  connect(w, &TrialWorker::trialFinished, this, [this](const QString& json) {
    summary_ = json;
    const QJsonObject o = QJsonDocument::fromJson(json.toUtf8()).object();
    const QJsonObject ph = o["phases"].toObject();
    const bool ok = o["success"].toBool();
    const auto yn = [](bool b) { return b ? QStringLiteral("yes") : QStringLiteral("no"); };
    execution_->setResult(
        tr("%1 - detection %2, robot protection %3, opening/closing %4; peak lateral %5 N, RMS "
           "%6 N\n%7")
            .arg(ok ? tr("SUCCESS") : tr("FAILED"), yn(ph["detection"].toBool()),
                 yn(ph["robot_protection"].toBool()), yn(ph["open_close"].toBool()))
            .arg(o["peak_lateral_n"].toDouble(), 0, 'f', 2)
            .arg(o["rms_lateral_n"].toDouble(), 0, 'f', 2)
            .arg(o["comment"].toString()),
        ok);
    const QString comment = o["comment"].toString();
    if (comment.contains("protective stop")) {
      execution_->showBanner(
          tr("Protective stop. Recovery: 1. look at what the tool touched (3D view, log); 2. clear "
             "the stop on the pendant or with the dashboard (unlock protective stop, after 5 s); "
             "3. move the robot clear in freedrive; 4. start a new trial."));
    }
    execution_->setRunning(false);
    execution_->setCurrent(tr("Trial finished: logs in %1").arg(trial_folder_));
    capture_->refresh();
    Q_EMIT trialEnded(ok);
  });
  connect(w, &TrialWorker::tcpPoseRead, this, [this](const QVector<double>& p) {
    const geometry::Rpy rpy = geometry::rotvec_to_rpy(Eigen::Vector3d(p[3], p[4], p[5]));
    tcp_gripper_->setMeasuredTcpRpy(rpy.roll, rpy.pitch, rpy.yaw);
    appendLog(tr("TCP pose read: [%1, %2, %3, %4, %5, %6]")
                  .arg(p[0], 0, 'f', 4)
                  .arg(p[1], 0, 'f', 4)
                  .arg(p[2], 0, 'f', 4)
                  .arg(p[3], 0, 'f', 4)
                  .arg(p[4], 0, 'f', 4)
                  .arg(p[5], 0, 'f', 4));
    Q_EMIT tcpPoseEnded(true, {});
  });
  connect(w, &TrialWorker::tcpPoseFailed, this, [this](const QString& m) {
    appendLog(tr("TCP pose: %1").arg(m));
    Q_EMIT tcpPoseEnded(false, m);
  });
  connect(w, &TrialWorker::calibrationProgress, calibration_, &CalibrationPanel::appendProgress);
  connect(w, &TrialWorker::calibrationImage, calibration_, &CalibrationPanel::showBoardImage);
  connect(
      w, &TrialWorker::calibrationSaved, this, [this](const QString& file, const QString& hint) {
        calibration_->setCalibrating(false);
        const QString err = calibration_->loadFile(file);
        if (!hint.isEmpty()) calibration_->appendProgress(tr("diversity hint: %1").arg(hint));
        calibration_->appendProgress(tr("written to %1; loaded for trials on a robot").arg(file));
        appendLog(err.isEmpty() ? tr("calibration written to %1 and loaded").arg(file) : err);
        Q_EMIT calibrationEnded(err.isEmpty(), err.isEmpty() ? file : err);
      });
  connect(w, &TrialWorker::calibrationFailed, this, [this](const QString& message) {
    calibration_->setCalibrating(false);
    calibration_->appendProgress(tr("failed: %1").arg(message));
    appendLog(tr("calibration failed: %1").arg(message));
    Q_EMIT calibrationEnded(false, message);
  });
  connect(w, &TrialWorker::importFailed, this, [this](const QString& message) {
    appendLog(tr("import/detect: %1").arg(message));
    Q_EMIT importEnded(false, message);
  });
  connect(w, &TrialWorker::trialFailed, this, [this](const QString& message) {
    execution_->setResult(tr("FAILED - %1").arg(message), false);
    execution_->setRunning(false);
    execution_->setCurrent(tr("Trial ended"));
    appendLog(tr("trial ended: %1").arg(message));
    capture_->refresh();
    Q_EMIT trialEnded(false);
  });
}

bool MainWindow::trialRunning() const { return worker_->running(); }

void MainWindow::resetForTrial(double lateral_limit_n, double axial_limit_n, bool clear_detection) {
  for (int i = 0; i < step_names_.size(); ++i) setStepState(i, kStatePending);
  plan_.reset();
  have_camera_frame_ = false;
  view_->clearOverlays();
  view_->setRobot({});
  view_->setTool({}, {});
  // A robot trial plans on the model shown; a simulated one records and detects anew.
  if (clear_detection) view_->clearDetection();
  execution_->showBanner({});
  execution_->setResult({}, true);
  execution_->setRunning(true);
  plot_->clear();
  plot_->setLimits(lateral_limit_n, axial_limit_n);
  summary_.clear();
}

void MainWindow::newTrial() {
  if (trialRunning()) return;
  if (!connection_.simulated) {
    // A robot at an address: the open demonstration, the model shown and a calibration file.
    QStringList missing;
    if (demo_dir_.isEmpty())
      missing << tr("a demonstration (File > Open demonstration, or import one)");
    if (!last_model_)
      missing << tr("a detected model (Capture > Detect on the open demonstration)");
    if (calibration_->loadedFile().isEmpty())
      missing << tr("a calibration file with T_T_C and T_T_G (Calibration > Load)");
    if (!missing.isEmpty()) {
      const QString msg = tr("A trial on the robot at %1 needs ").arg(connection_.host) +
                          missing.join(tr("; ")) + ".";
      execution_->setResult(msg, false);
      appendLog(msg);
      return;
    }
    RobotRunSettings r;
    r.host = connection_.host;
    r.rtde_port = connection_.rtde_port;
    r.primary_port = connection_.primary_port;
    r.gripper_port = connection_.gripper_port;
    r.robot = connection_.robot;
    r.calibration_file = calibration_->loadedFile();
    r.demo_dir = demo_dir_;
    r.model = *last_model_;
    r.step_mode = execution_->stepMode()->isChecked();
    r.workspace = workspace_;
    r.waypoint_speed_m_s = trajectory_->speedSpin()->value();
    resetForTrial(r.lateral_limit_n, r.axial_limit_n, false);
    last_settings_ = TrialSettings{};
    last_settings_.scenario = tr("robot at %1").arg(r.host);
    appendLog(tr("new trial on the robot at %1 (%2), %3")
                  .arg(r.host, r.robot, r.step_mode ? tr("step through") : tr("auto")));
    QMetaObject::invokeMethod(worker_, [w = worker_, r] { w->runOnRobot(r); });
    return;
  }
  TrialSettings s;
  capture_->fill(s);
  s.step_mode = execution_->stepMode()->isChecked();
  s.workspace = workspace_;
  s.tcp_to_gripper = tcp_gripper_->override();
  s.waypoint_speed_m_s = trajectory_->speedSpin()->value();
  last_settings_ = s;
  resetForTrial(s.lateral_limit_n, s.axial_limit_n, true);
  appendLog(tr("new trial: %1, %2, seed %3, fault %4, %5")
                .arg(s.scenario, s.part)
                .arg(s.seed)
                .arg(s.fault, s.step_mode ? tr("step through") : tr("auto")));
  QMetaObject::invokeMethod(worker_, "runTrial", Qt::QueuedConnection,
                            Q_ARG(drawerbench::app::TrialSettings, s));
}

void MainWindow::nextStep() { worker_->next(); }
void MainWindow::runToEnd() { worker_->runToEnd(); }
void MainWindow::pauseTrial() {
  worker_->pause();
  appendLog(tr("pause: the trial holds before the next step (the robot stays compliant)"));
}
void MainWindow::abortTrial() {
  worker_->abort();
  appendLog(tr("abort: the trial ends at the next step boundary"));
}
void MainWindow::stopNow() {
  worker_->stop();
  appendLog(tr("STOP pressed: the robot stops now, force mode ends, the log is kept"));
}

void MainWindow::setStepState(int index, const QString& state, const QString& detail) {
  if (index < 0 || index >= step_names_.size()) return;
  while (sidebar_->count() < step_names_.size()) sidebar_->addItem(QString());
  QListWidgetItem* item = sidebar_->item(index);
  QString text = state_mark(state) + "  " + step_names_[index];
  if ((state == "done" || state == "failed") && step_timers_[index].isValid()) {
    text += QString("  (%1 s)").arg(step_timers_[index].elapsed() / 1000.0, 0, 'f', 1);
  }
  item->setText(text);
  item->setData(Qt::UserRole, state);
  item->setForeground(state_colour(state, sidebar_->palette()));
  item->setToolTip(detail.isEmpty() ? state : state + ": " + detail);
  if (state == "running" || state == "waiting") sidebar_->scrollToItem(item);
}

void MainWindow::appendLog(const QString& line) {
  log_->appendPlainText(QDateTime::currentDateTime().toString("HH:mm:ss.zzz") + "  " + line);
}

void MainWindow::updateRobot(const QVector<double>& qv, int safety_mode, double rate,
                             int robot_mode) {
  if (robot_mode >= -1 && robot_mode <= 8 && safety_mode >= 0) {
    static const char* robot_modes[] = {
        "no controller", "disconnected", "confirm safety", "booting", "power off",
        "power on",      "idle",         "backdrive",      "running", "updating firmware"};
    const QString text = tr("robot mode: %1").arg(robot_modes[robot_mode + 1]);
    if (robot_mode_label_->text() != text) robot_mode_label_->setText(text);
  }
  if (safety_mode >= 0) {
    static const char* modes[] = {"?",
                                  "normal",
                                  "reduced",
                                  "protective stop",
                                  "recovery",
                                  "safeguard stop",
                                  "system emergency stop",
                                  "robot emergency stop",
                                  "violation",
                                  "fault"};
    // 30 updates a second: touch the labels only when their text changes (each change
    // repaints the status bar, and a style sheet change re-polishes it).
    const QString text =
        tr("safety: %1").arg(safety_mode >= 1 && safety_mode <= 9 ? modes[safety_mode] : "-");
    if (mode_label_->text() != text) {
      mode_label_->setText(text);
      mode_label_->setStyleSheet(
          safety_mode == 3 ? QStringLiteral("QLabel { background: #ffcc80; color: black; }")
                           : QString());
    }
  }
  if (rate >= 0.0) {
    // Rounded to 10 Hz so that jitter does not repaint the label every update.
    const QString text =
        rate > 0 ? tr("RTDE %1 Hz").arg(std::round(rate / 10.0) * 10.0, 0, 'f', 0) : tr("RTDE -");
    if (rate_label_->text() != text) rate_label_->setText(text);
  }
  if (qv.size() != 6) return;
  for (int i = 0; i < 6; ++i) robot_q_[static_cast<std::size_t>(i)] = qv[i];
  robot_q_new_ = true;
  if (safety_mode < 0) drawRobot();  // the plan's animation: at its own pace
}

void MainWindow::drawRobot() {
  if (!robot_q_new_ || !have_camera_frame_ || robot_model_ == nullptr) return;
  robot_q_new_ = false;
  // Unchanged joints (the robot standing) or a hidden view: no repaint.
  double moved = 0.0;
  for (std::size_t i = 0; i < 6; ++i) moved = std::max(moved, std::abs(robot_q_[i] - drawn_q_[i]));
  if (moved < 1e-4 || !view_->isVisible()) return;
  drawn_q_ = robot_q_;
  const kinematics::Joints& j = robot_q_;
  const auto frames = kinematics::joint_frames(*robot_model_, j);
  std::vector<Eigen::Vector3d> chain;
  chain.push_back(T_C_B_.translation());
  for (const auto& f : frames) chain.push_back(T_C_B_ * f.translation());
  chain.push_back(T_C_B_ * (frames.back() * T_T_G_).translation());  // the fingertips
  view_->setRobot(chain);
  // The tool as the planner checks it (planning::thesis_body_spheres: flange and F/T sensor,
  // gripper body, the camera's holder; the fingertips) and the camera (an L515: 61 mm across,
  // 26 mm deep along its optical axis) at the hand-eye pose.
  const Eigen::Isometry3d T_C_T = T_C_B_ * frames.back();
  const auto body = planning::thesis_body_spheres(T_T_C_);
  const std::array<widgets::Rgb, 4> colours{widgets::Rgb{150, 156, 166}, widgets::Rgb{92, 98, 110},
                                            widgets::Rgb{92, 98, 110}, widgets::Rgb{225, 140, 40}};
  std::vector<widgets::ModelView::ToolSphere> spheres;
  for (std::size_t i = 0; i + 1 < body.size() && i < colours.size(); ++i)
    spheres.push_back({T_C_T * body[i].first, body[i].second, colours[i]});
  for (const auto& [centre, radius] : planning::thesis_fingertip_spheres())
    spheres.push_back({T_C_T * centre, radius, widgets::Rgb{70, 74, 82}});
  const widgets::ModelView::ToolBox camera{
      (T_C_T * T_T_C_).matrix(), Eigen::Vector3d(0.061, 0.061, 0.026), widgets::Rgb{35, 36, 40}};
  view_->setTool(spheres, {camera});
}

QString MainWindow::statusText() const {
  QStringList parts;
  for (QLabel* l : {robot_label_, gripper_label_, sensor_label_, camera_label_, robot_mode_label_,
                    mode_label_, rate_label_})
    parts << l->text();
  return parts.join(" | ");
}

void MainWindow::setConnection(const ConnectionSettings& c) {
  connection_ = c;
  robot_label_->setText(
      c.simulated
          ? tr("robot: simulated cell (127.0.0.1)")
          : tr("robot: %1 (RTDE %2, primary %3)").arg(c.host).arg(c.rtde_port).arg(c.primary_port));
  gripper_label_->setText(tr("gripper: -"));
  sensor_label_->setText(tr("F/T: -"));
  camera_label_->setText(tr("camera: %1").arg(c.camera));
}

void MainWindow::showConnectionDialog() {
  QDialog d(this);
  d.setWindowTitle(tr("Connection"));
  auto* form = new QFormLayout(&d);
  auto* sim = new QRadioButton(tr("Built-in simulated cell (127.0.0.1)"));
  auto* real = new QRadioButton(tr("Robot at this address"));
  (connection_.simulated ? sim : real)->setChecked(true);
  auto* host = new QLineEdit(connection_.host);
  auto port = [](int v) {
    auto* s = new QSpinBox;
    s->setRange(1, 65535);
    s->setValue(v);
    return s;
  };
  auto* rtde = port(connection_.rtde_port);
  auto* primary = port(connection_.primary_port);
  auto* dashboard = port(connection_.dashboard_port);
  auto* gripper = port(connection_.gripper_port);
  auto* robot_model = new QComboBox;
  robot_model->addItems({"ur5", "ur5e"});
  robot_model->setCurrentText(connection_.robot);
  auto* camera = new QComboBox;
  camera->addItem(tr("simulated wrist camera"));
  for (const auto& k : camera::source_kinds()) camera->addItem(q(k));
  camera->setCurrentText(connection_.camera);
  form->addRow(sim);
  form->addRow(real);
  form->addRow(tr("Host"), host);
  form->addRow(tr("RTDE port"), rtde);
  form->addRow(tr("Primary port"), primary);
  form->addRow(tr("Dashboard port"), dashboard);
  form->addRow(tr("Gripper Modbus port"), gripper);
  form->addRow(tr("Robot model"), robot_model);
  form->addRow(tr("Camera source"), camera);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel);
  form->addRow(buttons);
  connect(buttons, &QDialogButtonBox::accepted, &d, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, &d, &QDialog::reject);
  if (d.exec() != QDialog::Accepted) return;
  ConnectionSettings c;
  c.simulated = sim->isChecked();
  c.host = host->text().trimmed();
  c.rtde_port = rtde->value();
  c.primary_port = primary->value();
  c.dashboard_port = dashboard->value();
  c.gripper_port = gripper->value();
  c.camera = camera->currentText();
  c.robot = robot_model->currentText();
  // A recorded source is what the Capture panel imports from.
  if (c.camera != tr("simulated wrist camera")) capture_->sourceKind()->setCurrentText(c.camera);
  setConnection(c);
  saveSettings();
}

void MainWindow::showCentralTab(int index) { centre_->setCurrentIndex(index); }

// ---------------------------------------------------------------- files

QString MainWindow::openDemonstration(const QString& dir) {
  try {
    // Read here (File > Open): the user asked for it and waits for it.
    return openDemonstration(widgets::prepare_demonstration(dir.toStdString()));
  } catch (const std::exception& e) {
    return q(e.what());
  }
}

QString MainWindow::openDemonstration(widgets::PreparedDemonstration prepared) {
  const QString dir = QString::fromStdString(prepared.dir.string());
  const auto& p = prepared.meta.frames.front().tcp_pose;
  capture_->setCapturePose(QString("[%1, %2, %3, %4, %5, %6] (%7 frames)")
                               .arg(p[0], 0, 'f', 4)
                               .arg(p[1], 0, 'f', 4)
                               .arg(p[2], 0, 'f', 4)
                               .arg(p[3], 0, 'f', 4)
                               .arg(p[4], 0, 'f', 4)
                               .arg(p[5], 0, 'f', 4)
                               .arg(prepared.meta.frames.size()));
  image_->setDemonstration(dir, prepared.meta, prepared.first);
  view_->setDemonstration(std::move(prepared));
  demo_dir_ = dir;
  frame_slider_->setRange(0, std::max(0, view_->frameCount() - 1));
  frame_slider_->setValue(0);
  frame_slider_->setEnabled(view_->frameCount() > 1);
  appendLog(tr("demonstration %1: %2 frames").arg(dir).arg(view_->frameCount()));
  return {};
}

QString MainWindow::openForceLog(const QString& path) { return plot_->loadForceLog(path); }

QString MainWindow::importRecording(const QString& kind, const QString& path, const QString& camera,
                                    int frames) {
  const QString out =
      QDir(workspace_)
          .filePath("demonstrations/" +
                    QDateTime::currentDateTimeUtc().toString("yyyy-MM-ddTHH-mm-ssZ") + "-" + kind);
  QDir().mkpath(QFileInfo(out).absolutePath());
  appendLog(tr("import: %1 %2 into %3").arg(kind, path, out));
  // Connected to a robot: each frame's capture pose is the robot's, as it records.
  const QString host = connection_.simulated ? QString() : connection_.host;
  const int port = connection_.rtde_port;
  QMetaObject::invokeMethod(worker_, [w = worker_, kind, path, out, camera, frames, host, port] {
    w->importRecording(kind, path, out, camera, frames, host, port);
  });
  return out;
}

QString MainWindow::calibrateInCell(int samples) {
  TrialSettings s;
  capture_->fill(s);
  const QString out =
      QDir(workspace_)
          .filePath("calibration/" +
                    QDateTime::currentDateTimeUtc().toString("yyyy-MM-ddTHH-mm-ssZ") + "-sim.json");
  QDir().mkpath(QFileInfo(out).absolutePath());
  calibration_->setCalibrating(true);
  appendLog(tr("calibrating in the simulated cell (%1, seed %2, %3 samples)")
                .arg(s.scenario)
                .arg(s.seed)
                .arg(samples));
  QMetaObject::invokeMethod(worker_, [w = worker_, sc = s.scenario, seed = s.seed, samples, out] {
    w->calibrateInCell(sc, seed, samples, out);
  });
  return out;
}

void MainWindow::detectOpenDemonstration() {
  if (demo_dir_.isEmpty()) {
    appendLog(tr("detect: no demonstration is open (File > Open demonstration, or import one)"));
    Q_EMIT importEnded(false, tr("no demonstration is open"));
    return;
  }
  QVector<double> T_T_C;
  if (const auto T = calibration_->loadedT_T_C()) {
    T_T_C.resize(16);
    Eigen::Map<Eigen::Matrix4d>(T_T_C.data()) = T->matrix();
  }
  QMetaObject::invokeMethod(
      worker_, [w = worker_, d = demo_dir_, T_T_C] { w->detectDemonstration(d, T_T_C); });
}

QString MainWindow::exportForceLog(const QString& path) const {
  if (trial_folder_.isEmpty()) return tr("Export force log: no trial has run yet");
  const QString src = QDir(trial_folder_).filePath("force.csv");
  if (!QFile::exists(src))
    return tr("%1: the trial wrote no force log (it ended before the approach)").arg(src);
  if (QFile::exists(path) && !QFile::remove(path))
    return tr("%1: cannot replace the file").arg(path);
  if (!QFile::copy(src, path)) return tr("%1: cannot write the file (check the folder)").arg(path);
  return {};
}

QString MainWindow::exportPlot(const QString& path) const { return plot_->exportImage(path); }

QString MainWindow::exportReport(const QString& path) {
  if (summary_.isEmpty()) return tr("Trial report: no finished trial to report");
  TrialReport r;
  r.summary_json = summary_;
  r.settings = last_settings_;
  r.model = model_panel_->summary();
  r.calibration = calibration_->summary();
  r.tcp_to_gripper =
      tcp_gripper_->override() ? tcp_gripper_->matrixText() : tr("measured in the cell");
  if (plan_) r.plan = *plan_;
  r.trial_folder = trial_folder_;
  r.plot = plot_;
  return write_trial_report(path, r);
}

QString MainWindow::exportCampaignTable(const QString& path) const {
  try {
    workflow::Workspace ws(workspace_.toStdString());
    return write_campaign_table(path, ws.trials());
  } catch (const std::exception& e) {
    return q(e.what());
  }
}

// ---------------------------------------------------------------- settings

void MainWindow::restoreSettings() {
  QSettings s;
  restoreGeometry(s.value("window/geometry").toByteArray());
  restoreState(s.value("window/state").toByteArray());
  workspace_ = s.value("workspace/folder").toString();
  connection_.simulated = s.value("connection/simulated", true).toBool();
  connection_.host = s.value("connection/host", connection_.host).toString();
  connection_.rtde_port = s.value("connection/rtde_port", connection_.rtde_port).toInt();
  connection_.primary_port = s.value("connection/primary_port", connection_.primary_port).toInt();
  connection_.dashboard_port =
      s.value("connection/dashboard_port", connection_.dashboard_port).toInt();
  connection_.gripper_port = s.value("connection/gripper_port", connection_.gripper_port).toInt();
  connection_.camera = s.value("connection/camera", connection_.camera).toString();
  connection_.robot = s.value("connection/robot", connection_.robot).toString();
}

void MainWindow::saveSettings() const {
  QSettings s;
  s.setValue("window/geometry", saveGeometry());
  s.setValue("window/state", saveState());
  s.setValue("workspace/folder", workspace_);
  s.setValue("connection/simulated", connection_.simulated);
  s.setValue("connection/host", connection_.host);
  s.setValue("connection/rtde_port", connection_.rtde_port);
  s.setValue("connection/primary_port", connection_.primary_port);
  s.setValue("connection/dashboard_port", connection_.dashboard_port);
  s.setValue("connection/gripper_port", connection_.gripper_port);
  s.setValue("connection/camera", connection_.camera);
  s.setValue("connection/robot", connection_.robot);
}

void MainWindow::changeEvent(QEvent* event) {
  QMainWindow::changeEvent(event);
  if (event->type() != QEvent::PaletteChange || sidebar_ == nullptr) return;
  for (int i = 0; i < sidebar_->count(); ++i) {
    QListWidgetItem* item = sidebar_->item(i);
    // The window's palette is the new one here; the sidebar's may not be resolved yet.
    item->setForeground(state_colour(item->data(Qt::UserRole).toString(), palette()));
  }
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (trialRunning()) {
    // Closing during a trial stops the robot first; the logs stay.
    worker_->stop();
  }
  saveSettings();
  event->accept();
}

}  // namespace drawerbench::app
