#include "app/drawerbench/trial_worker.hpp"

#include "app/drawerbench/capture_preview.hpp"

#include <QDir>
#include <QFont>
#include <QPainter>
#include <QPen>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/session/camera_sources.hpp"
#include "app/session/robot_trial.hpp"
#include "app/session/sim_cell.hpp"
#include "app/session/simulated_trial.hpp"
#include "core/calibration/calibration_file.hpp"
#include "core/calibration/hand_eye.hpp"
#include "core/camera/source_factory.hpp"
#include "core/common/input_error.hpp"
#include "core/geometry/ur_pose.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "core/sim/scenario.hpp"
#include "core/sim/sim_controller.hpp"
#include "core/workflow/workspace.hpp"

namespace drawerbench::app {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

// The demonstration's first frame read and deprojected here, off the GUI thread.
std::shared_ptr<const widgets::PreparedDemonstration> prepare(const fs::path& dir) {
  try {
    return std::make_shared<const widgets::PreparedDemonstration>(
        widgets::prepare_demonstration(dir));
  } catch (const std::exception&) {
    return nullptr;  // the window reads it itself and shows the error
  }
}

// The steps before execution (the second look's move among them), then the runner's
// (workflow::TrialStep order, approach .. retreat), then the report.
constexpr int kCalibrate = 0, kCapturePose = 1, kRecord = 2, kDetect = 3, kLookAgain = 4, kPlan = 5;
constexpr int kFirstRunnerStep = 6;
constexpr int kRunnerSteps = 11;
constexpr int kReport = kFirstRunnerStep + kRunnerSteps;

QString q(const std::string& s) { return QString::fromStdString(s); }

// The sidebar's index of a runner step.
int indexOf(workflow::TrialStep step) {
  if (step == workflow::TrialStep::kLookAgain) return kLookAgain;
  return kFirstRunnerStep + static_cast<int>(step) -
         static_cast<int>(workflow::TrialStep::kApproach);
}

}  // namespace

QStringList TrialWorker::stepNames() {
  QStringList names = {"calibrate",
                       "capture pose",
                       "record demonstration",
                       "detect",
                       q(workflow::to_string(workflow::TrialStep::kLookAgain)),
                       "plan"};
  for (int i = 0; i < kRunnerSteps; ++i) {
    names << q(workflow::to_string(
        static_cast<workflow::TrialStep>(static_cast<int>(workflow::TrialStep::kApproach) + i)));
  }
  names << "report";
  return names;
}

int TrialWorker::stepIndex(const QString& name) {
  static const QStringList names = stepNames();
  return static_cast<int>(names.indexOf(name));
}

TrialWorker::TrialWorker(std::shared_ptr<widgets::ForcePlot::Feed> feed, QObject* parent)
    : QObject(parent), feed_(std::move(feed)) {}

TrialWorker::~TrialWorker() = default;

void TrialWorker::next() {
  std::lock_guard lock(mutex_);
  go_ = true;
  cv_.notify_all();
}

void TrialWorker::runToEnd() {
  std::lock_guard lock(mutex_);
  step_mode_ = false;
  go_ = true;
  cv_.notify_all();
}

void TrialWorker::pause() {
  std::lock_guard lock(mutex_);
  step_mode_ = true;
}

void TrialWorker::abort() {
  std::lock_guard lock(mutex_);
  abort_ = true;
  cv_.notify_all();
}

void TrialWorker::setPlanAdjustments(double opening_m, double step_m, double door_angle_deg,
                                     double door_step_deg) {
  std::lock_guard lock(mutex_);
  adjust_.opening_m = opening_m > 0.0 ? std::optional<double>(opening_m) : std::nullopt;
  adjust_.step_m = step_m;
  adjust_.door_opening_rad =
      door_angle_deg > 0.0 ? std::optional<double>(door_angle_deg * M_PI / 180.0) : std::nullopt;
  adjust_.door_step_rad = door_step_deg * M_PI / 180.0;
}

void TrialWorker::setAcceptedHypothesis(int index) {
  std::lock_guard lock(mutex_);
  adjust_.accepted_hypothesis = index >= 0 ? std::optional<int>(index) : std::nullopt;
}

void TrialWorker::stop() {
  stop_ = true;
  std::lock_guard lock(mutex_);
  abort_ = true;
  cv_.notify_all();
}

std::optional<bool> TrialWorker::pollGo(int index) {
  std::unique_lock lock(mutex_);
  if (abort_ || stop_) return false;
  if (!step_mode_) return true;
  if (waiting_index_ != index) {
    waiting_index_ = index;
    go_ = false;
    lock.unlock();
    Q_EMIT stepWaiting(index);
    return std::nullopt;
  }
  if (go_) {
    go_ = false;
    waiting_index_ = -1;
    return true;
  }
  return std::nullopt;
}

bool TrialWorker::waitForGo(int index) {
  for (;;) {
    const std::optional<bool> d = pollGo(index);
    if (d) return *d;
    if (state_probe_) state_probe_();
    std::unique_lock lock(mutex_);
    cv_.wait_for(lock, 50ms, [this] { return go_ || abort_ || !step_mode_; });
  }
}

void TrialWorker::emitRobotState(const QVector<double>& joints, int safety_mode, double rate,
                                 int robot_mode) {
  Q_EMIT robotState(joints, safety_mode, rate, robot_mode);
}

session::TrialHooks TrialWorker::makeHooks(
    const std::shared_ptr<std::chrono::steady_clock::time_point>& last_emit) {
  session::TrialHooks hooks;
  hooks.step_through = true;  // the worker's own gate decides (step or auto)
  hooks.stop = &stop_;
  hooks.progress = [this](const std::string& line) {
    Q_EMIT logLine(q(line));
    // "<step>: done" / "<step>: failed (why)" from the runner's events.
    const auto colon = line.find(": ");
    if (colon == std::string::npos) return;
    const int index = stepIndex(q(line.substr(0, colon)));
    if (index < kFirstRunnerStep || index >= kReport) return;
    const std::string rest = line.substr(colon + 2);
    if (rest.rfind("done", 0) == 0) Q_EMIT stepFinished(index, true, QString());
    if (rest.rfind("failed", 0) == 0) Q_EMIT stepFinished(index, false, q(rest.substr(6)));
  };
  hooks.go_ready = [this](workflow::TrialStep step) { return pollGo(indexOf(step)); };
  hooks.step_started = [this](workflow::TrialStep step) { Q_EMIT stepStarted(indexOf(step)); };
  // 500 Hz samples: forces into the plot's feed (never blocks), joints at about 30 Hz.
  auto rate_count = std::make_shared<std::pair<int, double>>(0, 0.0);
  auto rate = std::make_shared<double>(0.0);
  hooks.on_sample = [this, last_emit, rate_count, rate](const workflow::RobotSample& rs,
                                                        const robot::ForceLogSample& row) {
    if (feed_) feed_->push(row);
    auto& [count, since] = *rate_count;
    if (count == 0) since = rs.host_time_s;
    ++count;
    if (rs.host_time_s - since >= 1.0) {
      *rate = (count - 1) / (rs.host_time_s - since);
      count = 0;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now - *last_emit < 33ms) return;
    *last_emit = now;
    emitRobotState(QVector<double>(rs.q.begin(), rs.q.end()), rs.safety_mode, *rate, rs.robot_mode);
  };
  return hooks;
}

void TrialWorker::startRun(bool step_mode) {
  running_ = true;
  stop_ = false;
  {
    std::lock_guard lock(mutex_);
    step_mode_ = step_mode;
    go_ = false;
    abort_ = false;
    waiting_index_ = -1;
    adjust_.accepted_hypothesis.reset();  // a new trial detects anew
  }
  state_probe_ = nullptr;
  current_step_ = -1;
}

void TrialWorker::beginStep(int index) {
  if (!waitForGo(index)) {
    throw std::runtime_error("aborted by the operator before " + stepNames()[index].toStdString());
  }
  current_step_ = index;
  Q_EMIT stepStarted(index);
}

void TrialWorker::endStep(int index, bool ok, const QString& detail) {
  Q_EMIT stepFinished(index, ok, detail);
  current_step_ = -1;
}

template <class Trial>
void TrialWorker::planStep(Trial& trial, const Eigen::Isometry3d& T_T_C) {
  beginStep(kPlan);
  {
    std::lock_guard lock(mutex_);
    trial.set_plan_adjustments(adjust_);
  }
  trial.plan();
  PlanView view;
  view.plan = *trial.trial_plan();
  view.T_C_B = (trial.capture_T_B_T() * T_T_C).inverse();
  view.refusal = q(trial.plan_refusal());
  Q_EMIT planReady(view);
  endStep(kPlan, view.plan.feasible, view.plan.feasible ? "feasible" : view.refusal);
}

template <class Trial>
void TrialWorker::executeAndReport(Trial& trial, workflow::Workspace& ws) {
  // The runner's own steps report themselves (progress lines); a failed one is marked here.
  trial.execute();
  if (state_probe_) state_probe_();
  const auto& r = *trial.result();
  if (!r.failed_step.empty()) {
    const int failed = stepIndex(q(r.failed_step));
    if (failed >= 0) Q_EMIT stepFinished(failed, false, q(r.comment));
  }
  Q_EMIT stepStarted(kReport);
  const nlohmann::json summary = trial.finish(ws);
  Q_EMIT stepFinished(kReport, summary["success"].get<bool>(), q(summary["comment"]));
  state_probe_ = nullptr;
  Q_EMIT connectionChanged(false, false, false, false);
  running_ = false;
  Q_EMIT trialFinished(q(summary.dump()));
}

void TrialWorker::failRun(const std::exception& e) {
  state_probe_ = nullptr;
  if (current_step_ >= 0) Q_EMIT stepFinished(current_step_, false, q(e.what()));
  current_step_ = -1;
  Q_EMIT connectionChanged(false, false, false, false);
  running_ = false;
  Q_EMIT trialFailed(q(e.what()));
}

void TrialWorker::runTrial(const TrialSettings& s) {
  startRun(s.step_mode);
  try {
    const fs::path root = s.workspace.isEmpty() ? fs::path("drawerbench-workspace")
                                                : fs::path(s.workspace.toStdString());
    workflow::Workspace ws(root.string());
    const std::string name = ws.new_entry("trials", "-seed" + std::to_string(s.seed));
    const fs::path folder = root / name;
    fs::create_directories(folder);
    Q_EMIT trialStarted(q(folder.string()));
    Q_EMIT logLine("trial folder: " + q(folder.string()));

    // 1. Calibration: hand-eye in the simulated cell, automatic viewpoints around a board.
    beginStep(kCalibrate);
    double et = 0.0, er = 0.0;
    const auto t0 = std::chrono::steady_clock::now();
    calibration::CalibrationFile cal = session::simulated_calibration(
        s.scenario.toStdString(), static_cast<std::uint64_t>(s.seed), 10.0, &et, &er);
    const double cal_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    {
      calibration::CalibrationFile shown = cal;
      shown.tcp_to_gripper.reset();
      Q_EMIT calibrationReady(q(calibration::calibration_to_json(shown).dump(2)), et * 1000.0, er);
    }
    endStep(kCalibrate, true,
            QString("T_T_C %1 mm, %2 deg from the truth")
                .arg(et * 1000.0, 0, 'f', 2)
                .arg(er, 0, 'f', 3));

    session::SimulatedTrialConfig cfg;
    cfg.scenario =
        sim::builtin_scenario(s.scenario.toStdString(), static_cast<std::uint64_t>(s.seed));
    cfg.demo.part = s.part.toStdString();
    cfg.demo.frames = s.frames;
    cfg.demo.opening = s.opening;
    cfg.demo.close_again = true;
    cfg.fault = s.fault.toStdString();
    cfg.speedup = s.speedup;
    cfg.scenario_name = s.scenario.toStdString();
    cfg.seed = s.seed;
    cfg.calibration_s = cal_s;
    cfg.tcp_to_gripper = s.tcp_to_gripper;
    cfg.lateral_limit_n = s.lateral_limit_n;
    cfg.axial_limit_n = s.axial_limit_n;
    cfg.waypoint_speed_m_s = s.waypoint_speed_m_s;

    auto last_emit = std::make_shared<std::chrono::steady_clock::time_point>();
    const session::TrialHooks hooks = makeHooks(last_emit);
    session::SimulatedTrial trial(cfg, cal, et, er, folder, name, hooks);

    // 2. The robot at its capture pose.
    beginStep(kCapturePose);
    trial.start_cell();
    Q_EMIT connectionChanged(true, true, true, true);
    state_probe_ = [this, &trial, last_emit] {
      const auto now = std::chrono::steady_clock::now();
      if (now - *last_emit < 33ms || trial.controller() == nullptr) return;
      *last_emit = now;
      const sim::ControllerState st = trial.controller()->state();
      emitRobotState(QVector<double>(st.actual_q.begin(), st.actual_q.end()),
                     static_cast<int>(st.safety_mode), 0.0, static_cast<int>(st.robot_mode));
    };
    state_probe_();
    endStep(kCapturePose, true, "robot at the recording pose");

    // 3. The demonstration through the robot's camera.
    beginStep(kRecord);
    trial.record();
    Q_EMIT demonstrationReady(q(trial.demo_dir().string()), prepare(trial.demo_dir()));
    endStep(kRecord, true, QString("%1 frames").arg(s.frames));

    // 4. Detection.
    beginStep(kDetect);
    trial.detect();
    Q_EMIT detectionReady(*trial.model());
    const auto emit_camera = [this, &trial] {
      const Eigen::Isometry3d T_C_B =
          (trial.capture_T_B_T() * trial.calibration().hand_eye->T_T_C).inverse();
      QVector<double> c(16), g(16), m(16);
      Eigen::Map<Eigen::Matrix4d>(c.data()) = T_C_B.matrix();
      Eigen::Map<Eigen::Matrix4d>(g.data()) = trial.calibration().tcp_to_gripper->T_T_G.matrix();
      Eigen::Map<Eigen::Matrix4d>(m.data()) = trial.calibration().hand_eye->T_T_C.matrix();
      Q_EMIT cameraPose(q(trial.scenario().robot.name), c, g, m);
    };
    emit_camera();
    const auto detected = [&trial] {
      return QString("%1, confidence %2, centre %3 mm from the truth")
          .arg(q(vision::to_string(trial.model()->cls)))
          .arg(trial.model()->confidence, 0, 'f', 2)
          .arg(trial.centre_error_m() * 1000.0, 0, 'f', 1);
    };
    endStep(kDetect, trial.detection_ok(), detected());

    // 5. The second look when the detector was unsure: a joint move in front of the front (in
    //    step mode it waits for the operator's go, through the runner), the demonstration again.
    if (trial.look_again()) {
      Q_EMIT demonstrationReady(q(trial.demo_dir().string()), prepare(trial.demo_dir()));
      Q_EMIT detectionReady(*trial.model());
      emit_camera();
      endStep(kLookAgain, trial.detection_ok(), q(trial.second_look_outcome()) + "; " + detected());
    } else {
      Q_EMIT stepStarted(kLookAgain);
      endStep(kLookAgain, true,
              trial.second_look_reason().empty()
                  ? QString("not needed: the detection is good to act on as seen")
                  : q(trial.second_look_reason() + "; " + trial.second_look_outcome()));
    }

    // 6. Plan, with the feasibility checks.
    planStep(trial, trial.calibration().hand_eye->T_T_C);
    executeAndReport(trial, ws);
  } catch (const std::exception& e) {
    failRun(e);
  }
}

void TrialWorker::runOnRobot(const RobotRunSettings& s) {
  startRun(s.step_mode);
  try {
    const fs::path root = s.workspace.toStdString();
    workflow::Workspace ws(root.string());
    const std::string name = ws.new_entry("trials", "-" + s.host.toStdString());
    const fs::path folder = root / name;
    Q_EMIT trialStarted(q(folder.string()));

    beginStep(kCalibrate);
    session::RobotTrialConfig c;
    c.host = s.host.toStdString();
    c.rtde_port = static_cast<std::uint16_t>(s.rtde_port);
    c.primary_port = static_cast<std::uint16_t>(s.primary_port);
    c.gripper_port = static_cast<std::uint16_t>(s.gripper_port);
    c.robot = s.robot.toStdString();
    c.model = s.model;
    c.model_source = "the model shown (detected on " + s.demo_dir.toStdString() + ")";
    c.calibration = calibration::read_calibration(s.calibration_file.toStdString());
    c.calibration_source = s.calibration_file.toStdString();
    c.demo_dir = s.demo_dir.toStdString();
    c.lateral_limit_n = s.lateral_limit_n;
    c.axial_limit_n = s.axial_limit_n;
    c.waypoint_speed_m_s = s.waypoint_speed_m_s;
    {
      calibration::CalibrationFile shown = c.calibration;
      shown.tcp_to_gripper.reset();
      Q_EMIT calibrationReady(q(calibration::calibration_to_json(shown).dump(2)), -1.0, 0.0);
    }
    endStep(kCalibrate, true, "loaded " + s.calibration_file);

    auto last_emit = std::make_shared<std::chrono::steady_clock::time_point>();
    session::RobotTrial trial(c, folder, name, makeHooks(last_emit));
    beginStep(kCapturePose);
    trial.connect();
    Q_EMIT connectionChanged(true, true, true, false);
    endStep(kCapturePose, true, "the demonstration's capture pose; robot connected");
    beginStep(kRecord);
    endStep(kRecord, true, "the open demonstration " + s.demo_dir);
    beginStep(kDetect);
    {
      const Eigen::Isometry3d T_C_B =
          (trial.capture_T_B_T() * c.calibration.hand_eye->T_T_C).inverse();
      QVector<double> cm(16), gm(16), mm(16);
      Eigen::Map<Eigen::Matrix4d>(cm.data()) = T_C_B.matrix();
      Eigen::Map<Eigen::Matrix4d>(mm.data()) = c.calibration.hand_eye->T_T_C.matrix();
      Eigen::Map<Eigen::Matrix4d>(gm.data()) = c.calibration.tcp_to_gripper
                                                   ? c.calibration.tcp_to_gripper->T_T_G.matrix()
                                                   : Eigen::Matrix4d::Identity();
      Q_EMIT cameraPose(s.robot, cm, gm, mm);
      const auto q0 = *trial.q_now();
      emitRobotState(QVector<double>(q0.begin(), q0.end()), -1, 0.0);
    }
    endStep(kDetect, true,
            QString("%1, confidence %2 (the model shown)")
                .arg(q(vision::to_string(s.model.cls)))
                .arg(s.model.confidence, 0, 'f', 2));
    Q_EMIT stepStarted(kLookAgain);
    endStep(kLookAgain, true, "not on a robot run: it acts on the model shown");
    planStep(trial, c.calibration.hand_eye->T_T_C);
    executeAndReport(trial, ws);
  } catch (const std::exception& e) {
    failRun(e);
  }
}

void TrialWorker::readTcpPose(const QString& host, int rtde_port) {
  try {
    const auto read =
        session::robot_capture_pose(host.toStdString(), static_cast<std::uint16_t>(rtde_port));
    const camera::CapturePose p = read(camera::CameraFrame{});
    Q_EMIT tcpPoseRead(QVector<double>(p.tcp_pose.begin(), p.tcp_pose.end()));
  } catch (const std::exception& e) {
    Q_EMIT tcpPoseFailed(q(e.what()));
  }
}

namespace {

// A calibration image with the detected board corners circled and the verdict on top.
QImage board_overlay(const calibration::GreyImage& image,
                     const calibration::BoardDetection& detection, const QString& name,
                     bool accepted, const QString& reason) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() < static_cast<std::size_t>(image.width) * image.height) {
    return {};
  }
  QImage out =
      QImage(image.pixels.data(), image.width, image.height, image.width, QImage::Format_Grayscale8)
          .convertToFormat(QImage::Format_RGB32);
  QPainter p(&out);
  p.setRenderHint(QPainter::Antialiasing);
  const double r = std::max(4.0, image.width / 90.0);
  p.setPen(QPen(QColor(40, 230, 90), std::max(2.0, r / 2.5)));
  p.setBrush(Qt::NoBrush);
  for (const Eigen::Vector2d& c : detection.image_points)
    p.drawEllipse(QPointF(c.x(), c.y()), r, r);
  QFont font = p.font();
  font.setPixelSize(std::max(12, image.height / 22));
  p.setFont(font);
  const QString text = accepted ? QString("%1: %2 corners").arg(name).arg(detection.size())
                                : QString("%1 rejected: %2").arg(name, reason);
  const QRect box(0, 0, out.width(), font.pixelSize() + 12);
  p.fillRect(box, QColor(0, 0, 0, 160));
  p.setPen(accepted ? QColor(120, 240, 150) : QColor(255, 120, 100));
  p.drawText(box.adjusted(8, 0, -8, 0), Qt::AlignVCenter | Qt::AlignLeft, text);
  return out;
}

}  // namespace

void TrialWorker::calibrateInCell(const QString& scenario, qint64 seed, int samples,
                                  const QString& out_file) {
  try {
    const calibration::BoardConfig board;
    const session::SimHandEye he = session::simulated_hand_eye(
        scenario.toStdString(), static_cast<std::uint64_t>(seed),
        static_cast<std::size_t>(std::max(8, samples)), 10.0, board,
        [this](const std::string& line) { Q_EMIT calibrationProgress(q(line)); },
        [this](const std::string& name, const calibration::GreyImage& image,
               const calibration::BoardDetection& detection, bool accepted,
               const std::string& reason) {
          Q_EMIT calibrationImage(board_overlay(image, detection, q(name), accepted, q(reason)),
                                  static_cast<int>(detection.size()), accepted);
        });
    calibration::CalibrationFile f;
    f.robot =
        sim::builtin_scenario(scenario.toStdString(), static_cast<std::uint64_t>(seed)).robot.name;
    f.camera = he.intrinsics;
    f.board = board;
    f.hand_eye = calibration::hand_eye_entry(he.run.result);
    f.tcp_to_gripper = calibration::CalibrationFile::TcpToGripper{
        sim::builtin_scenario(scenario.toStdString(), static_cast<std::uint64_t>(seed))
            .tool.gripper_mount,
        "measured"};
    calibration::write_calibration(f, out_file.toStdString());
    for (const auto& r : he.run.rejected) Q_EMIT calibrationProgress("rejected: " + q(r));
    const double et = calibration::translation_difference_m(he.run.result.T_T_C, he.truth);
    const double er = calibration::rotation_difference_deg(he.run.result.T_T_C, he.truth);
    Q_EMIT calibrationProgress(QString("solved in %1 s: %2 samples, %3, reprojection %4 px")
                                   .arg(he.seconds, 0, 'f', 1)
                                   .arg(he.run.samples.size())
                                   .arg(q(he.run.result.method))
                                   .arg(he.run.result.reprojection_px, 0, 'f', 3));
    calibration::CalibrationFile shown = f;
    shown.tcp_to_gripper.reset();
    // Saved (the window loads the file) first, then the result with its error against the
    // simulator's truth, which only the cell knows.
    Q_EMIT calibrationSaved(out_file, q(he.run.result.diversity.hint));
    Q_EMIT calibrationReady(q(calibration::calibration_to_json(shown).dump(2)), et * 1000.0, er);
  } catch (const std::exception& e) {
    Q_EMIT calibrationFailed(q(e.what()));
  }
}

void TrialWorker::importRecording(const QString& kind, const QString& path, const QString& out_dir,
                                  const QString& camera, int frames, const QString& robot_host,
                                  int rtde_port) {
  try {
    const camera::SourceSpec spec = picker_source_spec(kind, path, camera);
    if (spec.kind == "ros" && frames <= 0) frames = 30;  // a live source needs a count
    const auto source = camera::make_source(spec);
    camera::RecordOptions ro;
    ro.frames = static_cast<std::size_t>(std::max(0, frames));
    ro.scenario = source->name();
    if (!robot_host.isEmpty()) {
      ro.capture_pose = session::robot_capture_pose(robot_host.toStdString(),
                                                    static_cast<std::uint16_t>(rtde_port));
      Q_EMIT logLine("import: capture poses from the robot at " + robot_host);
    }
    Q_EMIT logLine("import: recording from " + q(source->name()));
    const camera::RecordResult r = camera::record_demonstration(*source, out_dir.toStdString(), ro);
    Q_EMIT logLine(QString("import: %1 frames into %2").arg(r.frames).arg(out_dir));
    Q_EMIT demonstrationReady(out_dir, prepare(out_dir.toStdString()));
  } catch (const std::exception& e) {
    Q_EMIT importFailed(q(e.what()));
  }
}

void TrialWorker::detectDemonstration(const QString& dir, const QVector<double>& T_T_C) {
  try {
    const vision::DepthSequence seq = vision::load_depth_sequence(dir.toStdString());
    vision::DetectorOptions dopt;
    if (T_T_C.size() == 16 && !seq.tcp_poses.empty()) {
      Eigen::Isometry3d T;
      T.matrix() = Eigen::Map<const Eigen::Matrix4d>(T_T_C.data());
      const Eigen::Isometry3d capture =
          geometry::to_isometry(geometry::UrPose::from_array(seq.tcp_poses.front()));
      dopt.up_in_camera = (capture * T).linear().transpose() * Eigen::Vector3d::UnitZ();
    }
    const vision::DetectionResult m = vision::detect(seq, dopt);
    Q_EMIT logLine(QString("detect %1: %2, confidence %3 (%4)")
                       .arg(dir, q(vision::to_string(m.cls)))
                       .arg(m.confidence, 0, 'f', 2)
                       .arg(q(m.reason)));
    Q_EMIT detectionReady(m);
  } catch (const std::exception& e) {
    Q_EMIT importFailed(q(e.what()));
  }
}

}  // namespace drawerbench::app
