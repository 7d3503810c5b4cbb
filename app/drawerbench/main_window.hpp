#pragma once
// The drawerbench main window: the workflow sidebar, the 3D model view and the image view in
// the centre, dockable panels (execution, capture, calibration, TCP-to-gripper, model,
// trajectory), the live force plot and the log console, a status bar with the connections,
// the robot's safety mode and the RTDE rate. The trial runs in a TrialWorker on its own
// thread; the window only sends it requests and draws what it reports.

#include <QElapsedTimer>
#include <QMainWindow>
#include <QThread>
#include <QTimer>
#include <memory>
#include <optional>

#include "app/drawerbench/trial_worker.hpp"
#include "core/kinematics/robot_model.hpp"
#include "widgets/model_view_geometry.hpp"

class QAction;
class QLabel;
class QListWidget;
class QPlainTextEdit;
class QSlider;
class QTabWidget;

namespace drawerbench::widgets {
class ModelView;
class ForcePlot;
}  // namespace drawerbench::widgets

namespace drawerbench::app {

class ExecutionPanel;
class CapturePreview;
class CapturePanel;
class CalibrationPanel;
class TcpGripperPanel;
class ModelPanel;
class TrajectoryPanel;
class ImageView;

// Where the robot and camera are (the connection dialog; persisted).
struct ConnectionSettings {
  bool simulated = true;  // the built-in cell on 127.0.0.1
  QString host = QStringLiteral("192.168.1.10");
  int rtde_port = 30004, primary_port = 30001, dashboard_port = 29999, gripper_port = 502;
  QString camera = QStringLiteral("simulated wrist camera");
  QString robot = QStringLiteral("ur5");  // the model at the address: ur5 (CB3) or ur5e
};

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  // workspace: where trials go (default: the last one used, else ./drawerbench-workspace).
  explicit MainWindow(const QString& workspace = {}, QWidget* parent = nullptr);
  ~MainWindow() override;

  // For tests and the latency benchmark.
  ExecutionPanel* executionPanel() const { return execution_; }
  CapturePanel* capturePanel() const { return capture_; }
  CalibrationPanel* calibrationPanel() const { return calibration_; }
  TcpGripperPanel* tcpGripperPanel() const { return tcp_gripper_; }
  ModelPanel* modelPanel() const { return model_panel_; }
  TrajectoryPanel* trajectoryPanel() const { return trajectory_; }
  widgets::ModelView* modelView() const { return view_; }
  widgets::ForcePlot* forcePlot() const { return plot_; }
  ImageView* imageView() const { return image_; }
  QListWidget* sidebar() const { return sidebar_; }
  QPlainTextEdit* logConsole() const { return log_; }
  TrialWorker* worker() const { return worker_; }
  QString workspace() const { return workspace_; }
  QString trialFolder() const { return trial_folder_; }
  QString lastSummary() const { return summary_; }  // the finished trial's JSON
  bool trialRunning() const;
  QString statusText() const;  // the status bar's labels, joined
  ConnectionSettings connection() const { return connection_; }
  void setConnection(const ConnectionSettings& c);
  // The centre's tabs: 0 the 3D view, 1 the image view.
  void showCentralTab(int index);

  // Exports; each returns "" or the error naming the file.
  QString exportForceLog(const QString& path) const;
  QString exportPlot(const QString& path) const;
  QString exportReport(const QString& path);
  QString exportCampaignTable(const QString& path) const;
  QString openForceLog(const QString& path);
  QString openDemonstration(const QString& dir);
  QString openDemonstration(widgets::PreparedDemonstration prepared);  // read elsewhere
  // Imports a recording through the worker into <workspace>/demonstrations/<time>-<kind>; the
  // result arrives as demonstrationReady (opened in the views) or an error in the log. Returns
  // the folder it will write.
  QString importRecording(const QString& kind, const QString& path, const QString& camera,
                          int frames);
  void detectOpenDemonstration();  // the detector on the open demonstration (worker thread)
  // The Model panel's Accept: hypothesis `index` of the shown detection becomes the model.
  void acceptHypothesis(int index);
  // Hand-eye calibration in the simulated cell (the Capture panel's scenario and seed) on the
  // worker; the file lands in <workspace>/calibration/ and is loaded. Returns its path.
  QString calibrateInCell(int samples);
  QString openDemonstrationDir() const { return demo_dir_; }

 public Q_SLOTS:
  void newTrial();
  void nextStep();
  void runToEnd();
  void pauseTrial();
  void abortTrial();
  void stopNow();  // STOP
  void showConnectionDialog();

 Q_SIGNALS:
  void trialEnded(bool success);
  void importEnded(bool ok, const QString& message);       // import or offline detection
  void recordingEnded(const QString& dir, qint64 frames);  // a recording from the preview
  void calibrationEnded(bool ok, const QString& file_or_error);
  void tcpPoseEnded(bool ok, const QString& error);

 protected:
  void closeEvent(QCloseEvent* event) override;
  // The desktop switched between light and dark: the step colours follow.
  void changeEvent(QEvent* event) override;

 private:
  void buildActions();
  void buildDocks();
  void connectWorker();
  // The sidebar, the views, the execution panel and the plot made ready for a new trial.
  void resetForTrial(double lateral_limit_n, double axial_limit_n, bool clear_detection);
  void setStepState(int index, const QString& state, const QString& detail = {});
  void appendLog(const QString& line);
  void updateRobot(const QVector<double>& q, int safety_mode, double rate, int robot_mode = -1);
  void restoreSettings();
  void saveSettings() const;

  QString workspace_;
  QString trial_folder_, demo_dir_, summary_;
  ConnectionSettings connection_;
  TrialSettings last_settings_;

  widgets::ModelView* view_ = nullptr;
  widgets::ForcePlot* plot_ = nullptr;
  ImageView* image_ = nullptr;
  QSlider* frame_slider_ = nullptr;
  QTabWidget* centre_ = nullptr;
  QListWidget* sidebar_ = nullptr;
  QPlainTextEdit* log_ = nullptr;
  ExecutionPanel* execution_ = nullptr;
  CapturePanel* capture_ = nullptr;
  CalibrationPanel* calibration_ = nullptr;
  TcpGripperPanel* tcp_gripper_ = nullptr;
  ModelPanel* model_panel_ = nullptr;
  TrajectoryPanel* trajectory_ = nullptr;
  QLabel *robot_label_ = nullptr, *gripper_label_ = nullptr, *sensor_label_ = nullptr,
         *camera_label_ = nullptr, *robot_mode_label_ = nullptr, *mode_label_ = nullptr,
         *rate_label_ = nullptr;
  QAction* stop_action_ = nullptr;

  QThread thread_;
  TrialWorker* worker_ = nullptr;
  CapturePreview* preview_ = nullptr;  // the Capture panel's live preview
  QString preview_error_;
  std::shared_ptr<widgets::ForcePlot::Feed> feed_;
  QStringList step_names_;
  QVector<QElapsedTimer> step_timers_;
  std::optional<PlanView> plan_;
  std::optional<vision::DetectionResult> last_model_;  // what the model panel shows
  Eigen::Isometry3d T_C_B_ = Eigen::Isometry3d::Identity();
  bool have_camera_frame_ = false;
  const kinematics::RobotModel* robot_model_ = nullptr;
  // The robot in the 3D view: the newest joints, drawn at most kRobotViewHz (a software
  // renderer takes 50-300 ms a frame; the force plot and the buttons must stay responsive).
  kinematics::Joints robot_q_{};
  kinematics::Joints drawn_q_{};
  bool robot_q_new_ = false;
  QTimer* robot_timer_ = nullptr;
  void drawRobot();
  Eigen::Isometry3d T_T_G_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_T_C_ = Eigen::Isometry3d::Identity();  // the camera mount
};

}  // namespace drawerbench::app
