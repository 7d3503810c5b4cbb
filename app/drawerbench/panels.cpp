#include "app/drawerbench/panels.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QDirIterator>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QPixmap>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QRadioButton>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QTableWidget>
#include <QTimer>
#include <QVBoxLayout>
#include <cmath>
#include <nlohmann/json.hpp>

#include "app/drawerbench/palette.hpp"
#include "app/session/simulated_trial.hpp"
#include "core/calibration/calibration_file.hpp"
#include "core/camera/source_factory.hpp"
#include "core/geometry/rotation.hpp"
#include "core/planning/tcp_to_gripper.hpp"
#include "core/sim/scenario.hpp"

namespace drawerbench::app {

namespace {

constexpr double kDeg = M_PI / 180.0;

QString q(const std::string& s) { return QString::fromStdString(s); }

QString matrix_text(const Eigen::Matrix4d& T, int decimals = 4) {
  QString out;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out += QString("%1 ").arg(T(r, c), 9, 'f', decimals);
    out += "\n";
  }
  return out;
}

QTableWidgetItem* cell(const QString& text) {
  auto* item = new QTableWidgetItem(text);
  item->setFlags(item->flags() & ~Qt::ItemIsEditable);
  return item;
}

}  // namespace

// ---------------------------------------------------------------- ExecutionPanel

ExecutionPanel::ExecutionPanel(QWidget* parent) : QWidget(parent) {
  auto* v = new QVBoxLayout(this);
  stop_ = new QPushButton(tr("STOP  (Esc)"));
  stop_->setObjectName("stopButton");
  stop_->setMinimumHeight(48);
  stop_->setStyleSheet(
      "QPushButton { background: #c62828; color: white; font-weight: bold; font-size: 16px; }");
  stop_->setToolTip(tr("Stop the robot now: the program and force mode end, the log is kept"));
  v->addWidget(stop_);
  banner_ = new QLabel;
  banner_->setObjectName("protectiveStopBanner");
  banner_->setWordWrap(true);
  banner_->setStyleSheet("QLabel { background: #ffcc80; color: black; padding: 6px; }");
  banner_->hide();
  v->addWidget(banner_);
  step_mode_ = new QCheckBox(tr("Step through (each step waits for Next)"));
  step_mode_->setChecked(true);
  v->addWidget(step_mode_);
  auto* row1 = new QHBoxLayout;
  new_trial_ = new QPushButton(tr("New trial"));
  new_trial_->setObjectName("newTrialButton");
  next_ = new QPushButton(tr("Next step"));
  next_->setObjectName("nextButton");
  next_->setToolTip(tr("Run the waiting step (N)"));
  row1->addWidget(new_trial_);
  row1->addWidget(next_);
  v->addLayout(row1);
  auto* row2 = new QHBoxLayout;
  run_ = new QPushButton(tr("Run to end"));
  run_->setObjectName("runButton");
  pause_ = new QPushButton(tr("Pause"));
  pause_->setObjectName("pauseButton");
  pause_->setToolTip(tr("Hold before the next step (the robot stays compliant)"));
  abort_ = new QPushButton(tr("Abort"));
  abort_->setObjectName("abortButton");
  abort_->setToolTip(tr("End the trial at the next step boundary"));
  row2->addWidget(run_);
  row2->addWidget(pause_);
  row2->addWidget(abort_);
  v->addLayout(row2);
  current_ = new QLabel(tr("No trial running."));
  current_->setWordWrap(true);
  v->addWidget(current_);
  result_ = new QLabel;
  result_->setObjectName("resultLabel");
  result_->setWordWrap(true);
  result_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  v->addWidget(result_);
  v->addStretch();
  setRunning(false);
}

void ExecutionPanel::setRunning(bool running) {
  new_trial_->setEnabled(!running);
  next_->setEnabled(running);
  run_->setEnabled(running);
  pause_->setEnabled(running);
  abort_->setEnabled(running);
  stop_->setEnabled(true);  // always: a STOP that cannot be pressed is no STOP
}

void ExecutionPanel::setCurrent(const QString& text) { current_->setText(text); }

void ExecutionPanel::setResult(const QString& text, bool success) {
  result_->setText(text);
  result_->setStyleSheet(tone_style(success ? Tone::kGood : Tone::kBad, palette(), true));
}

void ExecutionPanel::showBanner(const QString& text) {
  banner_->setText(text);
  banner_->setVisible(!text.isEmpty());
}

QString ExecutionPanel::bannerText() const { return banner_->isVisible() ? banner_->text() : ""; }
QString ExecutionPanel::resultText() const { return result_->text(); }

// ---------------------------------------------------------------- CapturePanel

CapturePanel::CapturePanel(QWidget* parent) : QWidget(parent) {
  auto* v = new QVBoxLayout(this);
  auto* form = new QFormLayout;
  scenario_ = new QComboBox;
  scenario_->setObjectName("scenarioCombo");
  for (const auto& n : sim::builtin_scenario_names()) scenario_->addItem(q(n));
  scenario_->setCurrentText("thesis_two_drawers");
  part_ = new QComboBox;
  part_->setObjectName("partCombo");
  seed_ = new QSpinBox;
  seed_->setRange(0, 1000000);
  seed_->setValue(1);
  fault_ = new QComboBox;
  for (const auto& f : session::simulated_faults()) fault_->addItem(q(f));
  fault_->setToolTip(tr("Inject a fault (safety drills and training)"));
  frames_ = new QSpinBox;
  frames_->setRange(5, 200);
  frames_->setValue(20);
  opening_ = new QDoubleSpinBox;
  opening_->setRange(0.05, 1.5);
  opening_->setDecimals(2);
  opening_->setSingleStep(0.05);
  opening_->setValue(0.25);
  opening_->setToolTip(tr("What the person opens: m for a drawer, rad for a door"));
  speedup_ = new QDoubleSpinBox;
  speedup_->setRange(1.0, 20.0);
  speedup_->setValue(5.0);
  form->addRow(tr("Scenario"), scenario_);
  form->addRow(tr("Part"), part_);
  form->addRow(tr("Seed"), seed_);
  form->addRow(tr("Fault"), fault_);
  form->addRow(tr("Frames (10 fps)"), frames_);
  form->addRow(tr("Opening shown"), opening_);
  form->addRow(tr("Clock speed-up"), speedup_);
  v->addLayout(form);
  pose_ = new QLabel(tr("Capture pose: -"));
  pose_->setWordWrap(true);
  pose_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  v->addWidget(pose_);
  // The live preview: the simulated wrist camera, or the source picked below.
  auto* pbox = new QGroupBox(tr("Live preview"));
  auto* pv = new QVBoxLayout(pbox);
  auto* prow = new QHBoxLayout;
  preview_source_ = new QComboBox;
  preview_source_->setObjectName("previewSource");
  preview_source_->addItem(tr("simulated wrist camera"), QStringLiteral("simulator"));
  preview_source_->addItem(tr("the import source below"), QStringLiteral("import"));
  preview_source_->setToolTip(
      tr("The simulated wrist camera looks from the scenario's recording pose; the import "
         "source plays a recording or streams live ROS topics"));
  preview_ = new QPushButton(tr("Start preview"));
  preview_->setObjectName("previewButton");
  preview_->setCheckable(true);
  record_ = new QPushButton(tr("Record"));
  record_->setObjectName("recordButton");
  record_->setCheckable(true);
  record_->setEnabled(false);
  record_->setToolTip(
      tr("Record the previewed frames into a new demonstration in the "
         "workspace (Space starts and stops it while previewing)"));
  prow->addWidget(preview_source_, 1);
  prow->addWidget(preview_);
  prow->addWidget(record_);
  pv->addLayout(prow);
  preview_image_ = new QLabel;
  preview_image_->setObjectName("previewImage");
  preview_image_->setAlignment(Qt::AlignCenter);
  preview_image_->setMinimumHeight(60);
  preview_image_->setVisible(false);
  pv->addWidget(preview_image_);
  preview_status_ = new QLabel(tr("not previewing"));
  preview_status_->setObjectName("previewStatus");
  preview_status_->setWordWrap(true);
  pv->addWidget(preview_status_);
  v->addWidget(pbox);
  connect(record_, &QPushButton::toggled, this, [this](bool on) {
    record_->setText(on ? tr("Stop recording") : tr("Record"));
    Q_EMIT recordToggled(on);
  });
  connect(preview_, &QPushButton::toggled, this, [this](bool on) {
    preview_->setText(on ? tr("Stop preview") : tr("Start preview"));
    record_->setEnabled(on);
    if (!on) {
      Q_EMIT previewStopRequested();
      return;
    }
    preview_status_->setText(tr("starting..."));
    if (preview_source_->currentData().toString() == "simulator") {
      Q_EMIT previewRequested("simulator", {}, {});
    } else {
      Q_EMIT previewRequested(source_kind_->currentText(), source_path_->text().trimmed(),
                              source_camera_->text().trimmed());
    }
  });
  // Recorded data from elsewhere: our demonstrations, TUM RGB-D, ROS bags and live topics.
  auto* box = new QGroupBox(tr("Import a recording"));
  auto* bf = new QFormLayout(box);
  source_kind_ = new QComboBox;
  source_kind_->setObjectName("sourceKind");
  for (const auto& k : camera::source_kinds()) source_kind_->addItem(q(k));
  source_kind_->setCurrentText("tum");
  auto* path_row = new QHBoxLayout;
  source_path_ = new QLineEdit;
  source_path_->setPlaceholderText(tr("folder or .bag file (not for live topics)"));
  auto* browse = new QPushButton(tr("..."));
  path_row->addWidget(source_path_, 1);
  path_row->addWidget(browse);
  source_camera_ = new QLineEdit("fr1");
  source_camera_->setToolTip(tr("TUM: camera name (fr1, fr2, fr3, ros) or an intrinsics .json"));
  source_frames_ = new QSpinBox;
  source_frames_->setRange(0, 10000);
  source_frames_->setToolTip(tr("0: every frame of a recording (live topics: 30)"));
  bf->addRow(tr("Source"), source_kind_);
  bf->addRow(tr("Path"), path_row);
  bf->addRow(tr("TUM camera"), source_camera_);
  bf->addRow(tr("Frames"), source_frames_);
  auto* brow = new QHBoxLayout;
  import_ = new QPushButton(tr("Import"));
  import_->setObjectName("importButton");
  detect_ = new QPushButton(tr("Detect on the open demonstration"));
  detect_->setObjectName("detectButton");
  brow->addWidget(import_);
  brow->addWidget(detect_);
  bf->addRow(brow);
  v->addWidget(box);
  connect(browse, &QPushButton::clicked, this, [this] {
    const QString kind = source_kind_->currentText();
    const QString p =
        kind == "rosbag" ? QFileDialog::getOpenFileName(this, tr("ROS bag"), {}, "ROS bags (*.bag)")
                         : QFileDialog::getExistingDirectory(this, tr("Recording folder"));
    if (!p.isEmpty()) source_path_->setText(p);
  });
  connect(import_, &QPushButton::clicked, this, [this] {
    Q_EMIT importRequested(source_kind_->currentText(), source_path_->text().trimmed(),
                           source_camera_->text().trimmed(), source_frames_->value());
  });
  connect(detect_, &QPushButton::clicked, this, &CapturePanel::detectRequested);
  v->addWidget(new QLabel(tr("Demonstrations in the workspace (double-click to open):")));
  list_ = new QListWidget;
  list_->setObjectName("demonstrationList");
  v->addWidget(list_, 1);
  auto* refresh = new QPushButton(tr("Refresh"));
  v->addWidget(refresh);
  connect(refresh, &QPushButton::clicked, this, &CapturePanel::refresh);
  connect(list_, &QListWidget::itemDoubleClicked, this, [this](QListWidgetItem* item) {
    Q_EMIT openDemonstration(item->data(Qt::UserRole).toString());
  });
  connect(scenario_, &QComboBox::currentTextChanged, this, [this] { fillParts(); });
  fillParts();
}

void CapturePanel::showPreviewFrame(const QImage& image, qint64 count, double rate_hz) {
  preview_frames_ = count;
  if (!image.isNull()) {
    preview_image_->setPixmap(QPixmap::fromImage(image));
    preview_image_->setVisible(true);
  }
  preview_status_->setText(tr("frame %1 · %2 fps · %3 x %4 shown")
                               .arg(count)
                               .arg(rate_hz, 0, 'f', 1)
                               .arg(image.width())
                               .arg(image.height()));
}

void CapturePanel::previewEnded(const QString& message) {
  const QSignalBlocker block(preview_);
  preview_->setChecked(false);
  preview_->setText(tr("Start preview"));
  preview_status_->setText(message);
  recordingEnded();
  record_->setEnabled(false);
}

void CapturePanel::recordingEnded() {
  const QSignalBlocker block(record_);
  record_->setChecked(false);
  record_->setText(tr("Record"));
}

void CapturePanel::setRecordingStatus(const QString& text) { preview_status_->setText(text); }

QString CapturePanel::previewStatus() const { return preview_status_->text(); }

QPixmap CapturePanel::previewPixmap() const { return preview_image_->pixmap(); }

void CapturePanel::fillParts() {
  part_->clear();
  try {
    const sim::Scenario s = sim::builtin_scenario(scenario_->currentText().toStdString(), 1);
    for (const auto& cab : s.cabinets) {
      for (const auto& d : cab.drawers) part_->addItem(q(cab.name + "/" + d.name));
      for (const auto& d : cab.doors) part_->addItem(q(cab.name + "/" + d.name) + " (door)");
    }
  } catch (const std::exception& e) {
    part_->addItem(q(e.what()));
  }
  if (part_->findText("cabinet/lower") >= 0) part_->setCurrentText("cabinet/lower");
}

void CapturePanel::fill(TrialSettings& s) const {
  s.scenario = scenario_->currentText();
  QString part = part_->currentText();
  const bool door = part.endsWith(" (door)");
  if (door) part.chop(7);
  s.part = part;
  s.seed = seed_->value();
  s.fault = fault_->currentText();
  s.frames = frames_->value();
  s.opening = opening_->value();
  s.speedup = speedup_->value();
  if (door && s.opening < 0.5) {
    // A door needs an angle: the person swings it by about 69 degrees, over enough frames that
    // it turns less than the detector's 9 degrees a frame (as drawerctl demo does).
    s.opening = 1.2;
    s.frames = std::max(s.frames, 40);
  }
}

void CapturePanel::setCapturePose(const QString& text) {
  pose_->setText(tr("Capture pose: ") + text);
}

void CapturePanel::setWorkspace(const QString& folder) {
  workspace_ = folder;
  refresh();
}

void CapturePanel::refresh() {
  list_->clear();
  if (workspace_.isEmpty()) return;
  QDirIterator it(workspace_, {"meta.json"}, QDir::Files, QDirIterator::Subdirectories);
  QStringList dirs;
  while (it.hasNext()) dirs << QFileInfo(it.next()).absolutePath();
  dirs.sort();
  for (const QString& d : dirs) {
    auto* item = new QListWidgetItem(QDir(workspace_).relativeFilePath(d));
    item->setData(Qt::UserRole, d);
    list_->addItem(item);
  }
}

// ---------------------------------------------------------------- CalibrationPanel

CalibrationPanel::CalibrationPanel(QWidget* parent) : QWidget(parent) {
  auto* v = new QVBoxLayout(this);
  text_ = new QPlainTextEdit;
  text_->setObjectName("calibrationText");
  text_->setReadOnly(true);
  text_->setPlainText(
      tr("No calibration yet. A trial on the simulated cell calibrates first: automatic "
         "viewpoints around a ChArUco board, OpenCV's hand-eye methods and a joint refinement "
         "(drawerctl calibrate handeye --sim does the same from the command line)."));
  v->addWidget(text_, 1);
  // The wizard on the simulated cell: automatic viewpoints planned around the board (IK,
  // limits, collisions), the robot driven through them, OpenCV's methods and the refinement.
  auto* row = new QHBoxLayout;
  calibrate_ = new QPushButton(tr("Calibrate in the simulated cell"));
  calibrate_->setObjectName("calibrateButton");
  samples_ = new QSpinBox;
  samples_->setRange(8, 40);
  samples_->setValue(15);
  samples_->setSuffix(tr(" samples"));
  row->addWidget(calibrate_, 1);
  row->addWidget(samples_);
  v->addLayout(row);
  progress_ = new QPlainTextEdit;
  progress_->setObjectName("calibrationProgress");
  progress_->setReadOnly(true);
  progress_->setMaximumBlockCount(500);
  progress_->setPlaceholderText(tr("Viewpoints, accepted and rejected samples, the solve."));
  v->addWidget(progress_, 1);
  // The live board detection: the wizard's latest image with the corners it found.
  board_image_ = new QLabel;
  board_image_->setObjectName("boardOverlay");
  board_image_->setAlignment(Qt::AlignCenter);
  board_image_->setVisible(false);
  v->addWidget(board_image_);
  connect(calibrate_, &QPushButton::clicked, this, [this] {
    progress_->clear();
    Q_EMIT calibrateRequested(samples_->value());
  });
  load_ = new QPushButton(tr("Load calibration file..."));
  v->addWidget(load_);
  connect(load_, &QPushButton::clicked, this, [this] {
    const QString f =
        QFileDialog::getOpenFileName(this, tr("Calibration file"), {}, "JSON (*.json)");
    if (f.isEmpty()) return;
    const QString err = loadFile(f);
    if (!err.isEmpty()) text_->setPlainText(err);
  });
}

void CalibrationPanel::showCalibration(const QString& calibration_json, double error_mm,
                                       double error_deg) {
  try {
    const auto file = calibration::calibration_from_json(
        nlohmann::json::parse(calibration_json.toStdString()), "the trial's calibration");
    QString t;
    if (file.hand_eye) {
      const auto& h = *file.hand_eye;
      t += tr("Hand-eye (camera on the tool): %1 (initial %2)\n")
               .arg(q(h.method), q(h.initial_method));
      t += tr("  %1 samples, %2 outliers, reprojection %3 px\n")
               .arg(h.samples)
               .arg(h.outliers)
               .arg(h.reprojection_px, 0, 'f', 3);
      t += tr("  sigma %1 mm / %2 deg, pose diversity %3 deg\n")
               .arg(h.sigma_translation_m * 1000.0, 0, 'f', 3)
               .arg(h.sigma_rotation_deg, 0, 'f', 3)
               .arg(h.max_rotation_deg, 0, 'f', 1);
      t += tr("T_T_C:\n") + matrix_text(h.T_T_C.matrix());
    }
    if (error_mm >= 0.0) {
      t += tr("Against the simulator's truth: %1 mm, %2 deg\n")
               .arg(error_mm, 0, 'f', 3)
               .arg(error_deg, 0, 'f', 4);
    }
    const auto problems = calibration::calibration_problems(&file, {.need_tcp_to_gripper = false});
    t += problems.empty() ? tr("Quality gate: usable for planning\n")
                          : tr("Quality gate: NOT usable:\n");
    for (const auto& p : problems) t += "  - " + q(p) + "\n";
    text_->setPlainText(t);
  } catch (const std::exception& e) {
    text_->setPlainText(q(e.what()));
  }
}

QString CalibrationPanel::loadFile(const QString& path) {
  try {
    const auto file = calibration::read_calibration(path.toStdString());
    showCalibration(q(calibration::calibration_to_json(file).dump()), -1.0, 0.0);
    loaded_file_ = path;
    loaded_T_T_C_.reset();
    if (file.hand_eye) loaded_T_T_C_ = file.hand_eye->T_T_C;
    text_->appendPlainText(tr("Loaded from %1; a robot at an address plans with it.").arg(path));
    return {};
  } catch (const std::exception& e) {
    return q(e.what());
  }
}

QString CalibrationPanel::summary() const { return text_->toPlainText(); }
void CalibrationPanel::appendProgress(const QString& line) { progress_->appendPlainText(line); }
void CalibrationPanel::showBoardImage(const QImage& overlay, int corners, bool accepted) {
  if (overlay.isNull()) return;
  board_corners_ = corners;
  board_accepted_ = accepted;
  ++board_images_;
  board_image_->setPixmap(QPixmap::fromImage(
      overlay.scaledToWidth(std::min(overlay.width(), 320), Qt::SmoothTransformation)));
  board_image_->setVisible(true);
}

QPixmap CalibrationPanel::boardPixmap() const { return board_image_->pixmap(); }

QString CalibrationPanel::progressText() const { return progress_->toPlainText(); }
void CalibrationPanel::setCalibrating(bool busy) {
  calibrate_->setEnabled(!busy);
  calibrate_->setText(busy ? tr("Calibrating...") : tr("Calibrate in the simulated cell"));
}

// ---------------------------------------------------------------- TcpGripperPanel

TcpGripperPanel::TcpGripperPanel(QWidget* parent) : QWidget(parent) {
  auto* v = new QVBoxLayout(this);
  measured_ = new QRadioButton(tr("From the TCP pose (gripper held as wanted, thesis 5.3.2)"));
  direct_ = new QRadioButton(tr("Entered: gripper RPY and offset in the TCP frame"));
  measured_->setChecked(true);
  v->addWidget(measured_);
  v->addWidget(direct_);
  auto* form = new QFormLayout;
  const char* names[6] = {"roll (deg)", "pitch (deg)", "yaw (deg)", "x (m)", "y (m)", "z (m)"};
  for (int i = 0; i < 6; ++i) {
    spins_[i] = new QDoubleSpinBox;
    spins_[i]->setDecimals(i < 3 ? 2 : 4);
    spins_[i]->setRange(i < 3 ? -360.0 : -1.0, i < 3 ? 360.0 : 1.0);
    spins_[i]->setSingleStep(i < 3 ? 1.0 : 0.005);
    form->addRow(tr(names[i]), spins_[i]);
    connect(spins_[i], &QDoubleSpinBox::valueChanged, this, [this] { recompute(); });
  }
  // The thesis's measurement: TCP RPY as read on the pendant, fingertips 0.28 m along z_T.
  spins_[0]->setValue(-90.0);
  spins_[5]->setValue(0.28);
  v->addLayout(form);
  read_tcp_ = new QPushButton(tr("Read the TCP pose from the robot"));
  read_tcp_->setObjectName("readTcpButton");
  read_tcp_->setToolTip(tr("Hold the gripper in the wanted orientation (freedrive), then read"));
  v->addWidget(read_tcp_);
  connect(read_tcp_, &QPushButton::clicked, this, &TcpGripperPanel::readTcpRequested);
  use_ = new QCheckBox(tr("Use for the next trials (default: measured in the cell)"));
  v->addWidget(use_);
  matrix_ = new QLabel;
  matrix_->setObjectName("tcpGripperMatrix");
  matrix_->setFont(QFont("monospace"));
  matrix_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  v->addWidget(new QLabel(tr("T_T_G:")));
  v->addWidget(matrix_);
  error_ = new QLabel;
  error_->setStyleSheet(tone_style(Tone::kBad, palette()));
  error_->setWordWrap(true);
  v->addWidget(error_);
  v->addStretch();
  connect(measured_, &QRadioButton::toggled, this, [this] { recompute(); });
  recompute();
}

void TcpGripperPanel::recompute() {
  if (matrix_ == nullptr || error_ == nullptr) return;
  const geometry::Rpy rpy{spins_[0]->value() * kDeg, spins_[1]->value() * kDeg,
                          spins_[2]->value() * kDeg};
  const Eigen::Vector3d offset(spins_[3]->value(), spins_[4]->value(), spins_[5]->value());
  try {
    if (measured_->isChecked()) {
      // The TCP's orientation from the pendant; the offset's z is the fingertip distance b.
      T_T_G_ = planning::tcp_to_gripper_from_tcp_rpy(rpy, planning::thesis_R_B_G(), offset.z())
                   .isometry();
    } else {
      T_T_G_ = planning::tcp_to_gripper_direct(rpy, offset).isometry();
    }
    valid_ = true;
    error_->clear();
    matrix_->setText(matrix_text(T_T_G_.matrix(), 3));
  } catch (const std::exception& e) {
    valid_ = false;
    error_->setText(q(e.what()));
  }
}

void TcpGripperPanel::setMeasuredTcpRpy(double roll, double pitch, double yaw) {
  measured_->setChecked(true);
  spins_[0]->setValue(roll / kDeg);
  spins_[1]->setValue(pitch / kDeg);
  spins_[2]->setValue(yaw / kDeg);
  recompute();
}

std::optional<Eigen::Isometry3d> TcpGripperPanel::override() const {
  if (!use_->isChecked() || !valid_) return std::nullopt;
  return T_T_G_;
}

Eigen::Isometry3d TcpGripperPanel::current() const { return T_T_G_; }
QString TcpGripperPanel::matrixText() const { return matrix_->text(); }

// ---------------------------------------------------------------- ModelPanel

ModelPanel::ModelPanel(QWidget* parent) : QWidget(parent) {
  auto* v = new QVBoxLayout(this);
  summary_ = new QLabel(tr("No detection yet."));
  summary_->setWordWrap(true);
  summary_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  v->addWidget(summary_);
  table_ = new QTableWidget(0, 6);
  table_->setObjectName("hypothesesTable");
  table_->setHorizontalHeaderLabels({tr("class"), tr("score"), tr("size (m)"), tr("state range"),
                                     tr("moving pts"), tr("verdict")});
  table_->horizontalHeader()->setStretchLastSection(true);
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setSelectionMode(QAbstractItemView::SingleSelection);
  v->addWidget(table_, 1);
  auto* buttons = new QHBoxLayout;
  accept_ = new QPushButton(tr("Accept selected"));
  accept_->setObjectName("acceptHypothesis");
  accept_->setToolTip(
      tr("Use the selected drawer or door hypothesis as the model instead of the detector's "
         "choice: the plan step (or Run on robot) plans for it"));
  accept_->setEnabled(false);
  buttons->addWidget(accept_);
  ply_ = new QPushButton(tr("Export PLY..."));
  buttons->addWidget(ply_);
  v->addLayout(buttons);
  connect(ply_, &QPushButton::clicked, this, &ModelPanel::exportPlyRequested);
  connect(accept_, &QPushButton::clicked, this, [this] {
    const auto rows = table_->selectionModel()->selectedRows();
    if (!rows.isEmpty()) Q_EMIT acceptRequested(rows.front().row());
  });
  connect(table_, &QTableWidget::itemSelectionChanged, this, [this] {
    const auto rows = table_->selectionModel()->selectedRows();
    const int row = rows.isEmpty() ? -1 : rows.front().row();
    accept_->setEnabled(row >= 0 && static_cast<std::size_t>(row) < acceptable_.size() &&
                        acceptable_[static_cast<std::size_t>(row)]);
    if (row >= 0) Q_EMIT hypothesisSelected(row);
  });
}

void ModelPanel::showDetection(const vision::DetectionResult& m) {
  QString s = tr("%1, confidence %2").arg(q(vision::to_string(m.cls))).arg(m.confidence, 0, 'f', 2);
  if (m.cls != vision::ArticulationClass::kUnknown) {
    s += tr("; front %1 x %2 m").arg(m.width_m, 0, 'f', 3).arg(m.height_m, 0, 'f', 3);
    if (!m.states_m.empty()) {
      s += tr(", opened up to %1 m")
               .arg(*std::max_element(m.states_m.begin(), m.states_m.end()), 0, 'f', 3);
    }
    if (!m.states_rad.empty()) {
      s += tr(", opened up to %1 deg")
               .arg(*std::max_element(m.states_rad.begin(), m.states_rad.end()) / kDeg, 0, 'f', 1);
    }
    s += m.handle_C ? tr("; handle found") : tr("; no handle seen");
  }
  if (!m.reason.empty()) s += " (" + q(m.reason) + ")";
  summary_->setText(s);
  acceptable_.clear();
  for (const auto& h : m.hypotheses) {
    acceptable_.push_back(h.cls != vision::ArticulationClass::kUnknown && !h.states.empty());
  }
  accept_->setEnabled(false);
  table_->clearSelection();
  table_->setRowCount(static_cast<int>(m.hypotheses.size()));
  for (int i = 0; i < static_cast<int>(m.hypotheses.size()); ++i) {
    const auto& h = m.hypotheses[static_cast<std::size_t>(i)];
    table_->setItem(i, 0, cell(q(vision::to_string(h.cls))));
    table_->setItem(i, 1, cell(QString::number(h.score, 'f', 3)));
    table_->setItem(i, 2,
                    cell(QString("%1 x %2").arg(h.width_m, 0, 'f', 3).arg(h.height_m, 0, 'f', 3)));
    table_->setItem(i, 3,
                    cell(h.cls == vision::ArticulationClass::kDoor
                             ? QString("0..%1 deg").arg(h.angle_rad / kDeg, 0, 'f', 1)
                             : QString("0..%1 m").arg(h.travel_m, 0, 'f', 3)));
    table_->setItem(i, 4, cell(QString::number(h.moving_points)));
    table_->setItem(i, 5, cell(q(h.verdict)));
  }
  table_->resizeColumnsToContents();
}

void ModelPanel::selectRow(int row) {
  if (row >= 0 && row < table_->rowCount()) table_->selectRow(row);
}

QString ModelPanel::summary() const { return summary_->text(); }

// ---------------------------------------------------------------- TrajectoryPanel

TrajectoryPanel::TrajectoryPanel(QWidget* parent) : QWidget(parent) {
  auto* v = new QVBoxLayout(this);
  // The plan's settings, read when the plan step runs (edit them while the trial waits there).
  auto* form = new QFormLayout;
  const auto spin = [this](double lo, double hi, double value, int decimals, double step,
                           const QString& suffix, const QString& tip) {
    auto* b = new QDoubleSpinBox;
    b->setRange(lo, hi);
    b->setDecimals(decimals);
    b->setSingleStep(step);
    b->setValue(value);
    b->setSuffix(suffix);
    b->setToolTip(tip);
    connect(b, &QDoubleSpinBox::valueChanged, this, &TrajectoryPanel::adjustmentsChanged);
    return b;
  };
  opening_ = spin(0.0, 0.6, 0.0, 3, 0.01, " m", tr("0: what the demonstration showed, minus 3 cm"));
  opening_->setSpecialValueText(tr("from the demonstration"));
  step_ =
      spin(0.01, 0.2, 0.05, 3, 0.01, " m", tr("waypoints at most this far apart (thesis: 5 cm)"));
  door_angle_ = spin(0.0, 90.0, 0.0, 1, 5.0, " deg",
                     tr("0: the demonstration's largest angle minus 5 deg, at most 60"));
  door_angle_->setSpecialValueText(tr("from the demonstration"));
  door_step_ = spin(1.0, 10.0, 5.0, 1, 1.0, " deg", tr("arc waypoints at most this far apart"));
  speed_ = spin(0.01, 0.5, 0.2, 2, 0.05, " m/s",
                tr("between the waypoints, in force mode (thesis: a = 1.4, v = 0.2); used from "
                   "the next trial"));
  form->addRow(tr("Opening length"), opening_);
  form->addRow(tr("Step"), step_);
  form->addRow(tr("Door angle"), door_angle_);
  form->addRow(tr("Door step"), door_step_);
  form->addRow(tr("Speed"), speed_);
  v->addLayout(form);
  params_ = new QLabel(tr("No plan yet."));
  params_->setWordWrap(true);
  v->addWidget(params_);
  feasibility_ = new QLabel;
  feasibility_->setObjectName("feasibilityLabel");
  feasibility_->setWordWrap(true);
  feasibility_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  v->addWidget(feasibility_);
  table_ = new QTableWidget(0, 6);
  table_->setObjectName("waypointTable");
  table_->setHorizontalHeaderLabels(
      {tr("pose"), tr("x (m)"), tr("y (m)"), tr("z (m)"), tr("opening"), tr("joints (deg)")});
  table_->horizontalHeader()->setStretchLastSection(true);
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  v->addWidget(table_, 1);
  animate_ = new QPushButton(tr("Animate ghost robot"));
  animate_->setObjectName("animateButton");
  animate_->setEnabled(false);
  v->addWidget(animate_);
  timer_ = new QTimer(this);
  timer_->setInterval(33);
  connect(timer_, &QTimer::timeout, this, [this] {
    if (next_pose_ >= poses_.size()) {
      timer_->stop();
      animate_->setText(tr("Animate ghost robot"));
      return;
    }
    Q_EMIT animateFrame(poses_[next_pose_++]);
  });
  connect(animate_, &QPushButton::clicked, this, [this] {
    if (timer_->isActive()) {
      timer_->stop();
      animate_->setText(tr("Animate ghost robot"));
      return;
    }
    next_pose_ = 0;
    timer_->start();
    animate_->setText(tr("Stop animation"));
  });
  connect(table_, &QTableWidget::itemSelectionChanged, this, [this] {
    const auto rows = table_->selectionModel()->selectedRows();
    if (!rows.isEmpty()) Q_EMIT rowSelected(rows.front().row());
  });
}

void TrajectoryPanel::showPlan(const PlanView& view) {
  const planning::TrialPlan& p = view.plan;
  if (p.door) {
    params_->setText(tr("Door: opening %1 deg in steps of %2 deg about the hinge")
                         .arg(p.opening_rad / kDeg, 0, 'f', 1)
                         .arg(p.step_rad / kDeg, 0, 'f', 1));
  } else {
    params_->setText(tr("Drawer: opening %1 m in steps of %2 m along -x_A (thesis: a = 1.4, "
                        "v = 0.2 between waypoints, force mode sideways)")
                         .arg(p.opening_m, 0, 'f', 3)
                         .arg(p.step_m, 0, 'f', 3));
  }
  QString f =
      p.feasible ? tr("Feasible: ") : tr("REFUSED: %1 at %2\n").arg(q(p.failure), q(p.failed_pose));
  for (const auto& c : p.checks) f += q(c) + "; ";
  feasibility_->setText(f);
  feasibility_->setStyleSheet(tone_style(p.feasible ? Tone::kGood : Tone::kBad, palette()));
  std::vector<const planning::PlannedPose*> all = {&p.pregrasp, &p.grasp};
  for (const auto& w : p.opening) all.push_back(&w);
  for (const auto& w : p.closing) all.push_back(&w);
  all.push_back(&p.retreat);
  table_->setRowCount(static_cast<int>(all.size()));
  poses_.clear();
  for (int i = 0; i < static_cast<int>(all.size()); ++i) {
    const planning::PlannedPose& w = *all[static_cast<std::size_t>(i)];
    const Eigen::Vector3d t = w.T_B_T.translation();
    table_->setItem(i, 0, cell(q(w.name)));
    for (int k = 0; k < 3; ++k) table_->setItem(i, 1 + k, cell(QString::number(t[k], 'f', 4)));
    table_->setItem(i, 4,
                    cell(p.door ? QString("%1 deg").arg(w.angle_rad / kDeg, 0, 'f', 1)
                                : QString("%1 m").arg(w.opening_m, 0, 'f', 3)));
    QString joints;
    for (double a : w.q) joints += QString::number(a / kDeg, 'f', 1) + " ";
    table_->setItem(i, 5,
                    cell(p.feasible ? joints : joints + tr("(not checked past the failure)")));
    // The animation: 10 interpolated joint poses between successive waypoints.
    if (p.feasible && !poses_.empty()) {
      const kinematics::Joints a = poses_.back();
      for (int k = 1; k <= 10; ++k) {
        kinematics::Joints m{};
        for (std::size_t j = 0; j < 6; ++j) m[j] = a[j] + (w.q[j] - a[j]) * k / 10.0;
        poses_.push_back(m);
      }
    } else if (p.feasible) {
      poses_.push_back(w.q);
    }
  }
  table_->resizeColumnsToContents();
  animate_->setEnabled(p.feasible && !poses_.empty());
}

QString TrajectoryPanel::feasibilityText() const { return feasibility_->text(); }

}  // namespace drawerbench::app
