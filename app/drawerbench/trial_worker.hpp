#pragma once
// The workflow's worker: runs a trial on its own thread, so that the GUI never blocks. The GUI
// thread only calls the thread-safe controls (next, runToEnd, pause, abort, stop) and receives
// signals (queued). The trial itself is session::SimulatedTrial on the embedded simulated cell:
// the same RTDE, primary and Modbus clients that drive a real UR5.

#include <QImage>
#include <QObject>
#include <QString>
#include <QStringList>
#include <QVector>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>

#include "app/session/trial_hooks.hpp"
#include "core/calibration/detection.hpp"
#include "core/planning/trial_plan.hpp"
#include "core/vision/detector.hpp"
#include "core/workflow/workspace.hpp"
#include "widgets/force_plot.hpp"
#include "widgets/model_view_geometry.hpp"

namespace drawerbench::app {

struct TrialSettings {
  QString scenario = QStringLiteral("thesis_two_drawers");
  QString part = QStringLiteral("cabinet/lower");
  qint64 seed = 1;
  QString fault = QStringLiteral("none");
  double speedup = 5.0;
  int frames = 20;
  double opening = 0.25;  // what the simulated person opens: m (drawer) or rad (door)
  bool step_mode = true;  // each step waits for Next
  QString workspace;      // folder; created when missing
  double lateral_limit_n = 40.0, axial_limit_n = 80.0;  // the force watchdog
  double waypoint_speed_m_s = 0.2;                      // the Trajectory panel's speed
  std::optional<Eigen::Isometry3d> tcp_to_gripper;      // entered; default measured
};

// A trial on a robot at an address (session::RobotTrial): the open demonstration, the model
// detected on it and a calibration file.
struct RobotRunSettings {
  QString host;
  int rtde_port = 30004, primary_port = 30001, gripper_port = 502;
  QString robot = QStringLiteral("ur5");  // ur5 (CB3) or ur5e
  QString calibration_file, demo_dir;
  vision::DetectionResult model;
  bool step_mode = true;
  QString workspace;
  double lateral_limit_n = 40.0, axial_limit_n = 80.0;
  double waypoint_speed_m_s = 0.2;
};

// A plan as the GUI shows it: every pose in the base frame and in the demonstration's camera
// frame (the 3D view's frame).
struct PlanView {
  planning::TrialPlan plan;
  Eigen::Isometry3d T_C_B = Eigen::Isometry3d::Identity();  // base frame into camera frame
  QString refusal;                                          // empty when feasible
};

class TrialWorker : public QObject {
  Q_OBJECT

 public:
  // The workflow's steps in order, as the sidebar lists them.
  static QStringList stepNames();
  static int stepIndex(const QString& name);  // -1 when not a step

  explicit TrialWorker(std::shared_ptr<widgets::ForcePlot::Feed> feed, QObject* parent = nullptr);
  ~TrialWorker() override;

  // Controls, from any thread.
  void next();      // let the waiting step go
  void runToEnd();  // auto mode from here on
  void pause();     // step mode from here on: hold before the next step
  void abort();     // end the trial at the next step boundary (robot stopped, log kept)
  void stop();      // STOP: the robot stops now, force mode ends, the trial ends
  // The Trajectory panel's opening and step: read when the plan step runs (so they can change
  // while the trial waits before it). Non-positive opening or angle: the demonstration's.
  void setPlanAdjustments(double opening_m, double step_m, double door_angle_deg,
                          double door_step_deg);
  // The hypothesis the operator accepted (the Model panel), -1 for the detector's choice: read
  // when the plan step runs, like the adjustments; a new trial clears it.
  void setAcceptedHypothesis(int index);
  bool running() const { return running_.load(); }

 public Q_SLOTS:
  // Runs a whole trial on the calling (worker) thread. Emits the signals below as it goes.
  void runTrial(const drawerbench::app::TrialSettings& settings);
  // The same steps against a robot at an address (calibrate = the calibration file, capture
  // pose and record = the open demonstration, detect = its model). Emits the same signals.
  void runOnRobot(const drawerbench::app::RobotRunSettings& settings);
  // Records a demonstration from a camera source (core/camera: "demonstration", "tum",
  // "rosbag", "ros") into out_dir, then emits demonstrationReady (or trialFailed with the error).
  // camera: a TUM camera name or an intrinsics JSON file (TUM only); frames 0 = all.
  // robot_host: when set, each frame's capture pose is the robot's (RTDE at rtde_port).
  void importRecording(const QString& kind, const QString& path, const QString& out_dir,
                       const QString& camera, int frames, const QString& robot_host = {},
                       int rtde_port = 30004);
  // Hand-eye calibration in the simulated cell (automatic viewpoints around a ChArUco board,
  // driven through RTDE + primary): progress lines, then the file written to out_file (camera,
  // board, T_T_C, and T_T_G as measured in the cell) and calibrationSaved.
  void calibrateInCell(const QString& scenario, qint64 seed, int samples, const QString& out_file);
  // The robot's TCP pose now (RTDE actual_TCP_pose): tcpPoseRead or tcpPoseFailed.
  void readTcpPose(const QString& host, int rtde_port);
  // Runs the detector on a demonstration (no robot needed) and emits detectionReady. T_T_C
  // (column-major 4x4, empty: none): with the capture pose it tells the detector where up is.
  void detectDemonstration(const QString& dir, const QVector<double>& T_T_C = {});

 Q_SIGNALS:
  void trialStarted(const QString& folder);
  void stepWaiting(int index);  // step mode: waiting for Next
  void stepStarted(int index);
  void stepFinished(int index, bool ok, const QString& detail);
  void logLine(const QString& line);
  // A new demonstration, read and deprojected on the worker (prepared: null when that failed;
  // the window then reads it itself and reports the error).
  void demonstrationReady(const QString& dir,
                          const std::shared_ptr<const widgets::PreparedDemonstration>& prepared);
  void detectionReady(const drawerbench::vision::DetectionResult& model);
  // Where the demonstration's camera sits in the robot's base (T_C_B, column-major 4x4), the
  // robot model's name, the TCP-to-gripper transform and the camera mount T_T_C (column-major):
  // the 3D view draws the robot, its tool and the plan in the camera frame with them.
  void cameraPose(const QString& robot_model, const QVector<double>& T_C_B,
                  const QVector<double>& T_T_G, const QVector<double>& T_T_C);
  void planReady(const drawerbench::app::PlanView& plan);
  // Live robot state (about 30 Hz): joints, safety mode, the RTDE sample rate (0 when unknown),
  // the robot mode (-1 unknown).
  void robotState(const QVector<double>& q, int safety_mode, double rtde_rate_hz,
                  int robot_mode = -1);
  // The calibration the trial uses (calibration_to_json) and its error against the truth.
  void calibrationReady(const QString& calibration_json, double error_mm, double error_deg);
  void connectionChanged(bool robot, bool gripper, bool sensor, bool camera);
  void trialFinished(const QString& summary_json);
  void trialFailed(const QString& message);
  void importFailed(const QString& message);      // import or offline detection
  void tcpPoseRead(const QVector<double>& pose);  // x, y, z, rx, ry, rz (UR pose)
  void tcpPoseFailed(const QString& message);
  void calibrationProgress(const QString& line);
  // Each image the wizard took, with the board's corners found in it drawn (green) and the
  // sample's verdict written on it.
  void calibrationImage(const QImage& overlay, int corners, bool accepted);
  // The file written, its diversity hint ("" when the poses were varied enough).
  void calibrationSaved(const QString& file, const QString& diversity_hint);
  void calibrationFailed(const QString& message);

 private:
  enum class Gate { kWait, kGo, kAbort };
  // Blocks (pre-execution steps) until the operator decides; emits robot state meanwhile.
  bool waitForGo(int index);
  std::optional<bool> pollGo(int index);  // the runner's gate: never blocks
  void emitRobotState(const QVector<double>& q, int safety_mode, double rate, int robot_mode = -1);
  // The steps both trial kinds share: the gate reset, a step's start (throws when the operator
  // aborts before it) and end, the plan step, the execution with the report, a failure.
  void startRun(bool step_mode);
  void beginStep(int index);
  void endStep(int index, bool ok, const QString& detail);
  template <class Trial>
  void planStep(Trial& trial, const Eigen::Isometry3d& T_T_C);
  template <class Trial>
  void executeAndReport(Trial& trial, workflow::Workspace& workspace);
  void failRun(const std::exception& e);
  int current_step_ = -1;  // worker thread only

  // The trial's hooks: events to the log and the sidebar, the gate, live samples.
  session::TrialHooks makeHooks(
      const std::shared_ptr<std::chrono::steady_clock::time_point>& last_emit);

  std::shared_ptr<widgets::ForcePlot::Feed> feed_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool step_mode_ = true;
  bool go_ = false;
  bool abort_ = false;
  int waiting_index_ = -1;
  std::atomic<bool> stop_{false};
  session::PlanAdjustments adjust_;  // under mutex_
  std::atomic<bool> running_{false};
  std::function<void()> state_probe_;  // emits the cell's state while waiting
};

}  // namespace drawerbench::app

Q_DECLARE_METATYPE(drawerbench::app::TrialSettings)
Q_DECLARE_METATYPE(drawerbench::app::RobotRunSettings)
Q_DECLARE_METATYPE(drawerbench::app::PlanView)
Q_DECLARE_METATYPE(drawerbench::vision::DetectionResult)
Q_DECLARE_METATYPE(std::shared_ptr<const drawerbench::widgets::PreparedDemonstration>)
