#pragma once
// The main window's dockable panels. They show data and Q_EMIT the operator's requests; none
// of them talks to the robot (the MainWindow passes requests to the TrialWorker).

#include <Eigen/Geometry>
#include <QWidget>
#include <optional>

#include "app/drawerbench/trial_worker.hpp"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QListWidget;
class QPlainTextEdit;
class QPushButton;
class QRadioButton;
class QSpinBox;
class QTableWidget;
class QTimer;

namespace drawerbench::app {

// Execution: New trial, Next, Run to end, Pause, Abort, STOP; the current step, the result,
// a banner for protective stops with the recovery steps.
class ExecutionPanel : public QWidget {
  Q_OBJECT
 public:
  explicit ExecutionPanel(QWidget* parent = nullptr);
  QPushButton* newTrialButton() const { return new_trial_; }
  QPushButton* nextButton() const { return next_; }
  QPushButton* runButton() const { return run_; }
  QPushButton* pauseButton() const { return pause_; }
  QPushButton* abortButton() const { return abort_; }
  QPushButton* stopButton() const { return stop_; }
  QCheckBox* stepMode() const { return step_mode_; }
  void setRunning(bool running);
  void setCurrent(const QString& text);
  void setResult(const QString& text, bool success);
  void showBanner(const QString& text);  // empty hides it
  QString bannerText() const;
  QString resultText() const;

 private:
  QPushButton *new_trial_, *next_, *run_, *pause_, *abort_, *stop_;
  QCheckBox* step_mode_;
  QLabel *current_, *result_, *banner_;
};

// Capture: the simulated cell's scenario, part, seed, fault; the demonstration's frames and
// rate; the capture pose; the workspace's demonstrations (double-click opens one).
class CapturePanel : public QWidget {
  Q_OBJECT
 public:
  explicit CapturePanel(QWidget* parent = nullptr);
  void fill(TrialSettings& s) const;  // scenario, part, seed, fault, frames, opening, speed-up
  void setCapturePose(const QString& text);
  void setWorkspace(const QString& folder);  // lists its demonstrations
  void refresh();
  QListWidget* demonstrations() const { return list_; }
  QComboBox* scenario() const { return scenario_; }
  QComboBox* part() const { return part_; }
  QDoubleSpinBox* speedup() const { return speedup_; }
  // The source picker (core/camera): kind, path, TUM camera or intrinsics file, frames.
  QComboBox* sourceKind() const { return source_kind_; }
  QLineEdit* sourcePath() const { return source_path_; }
  QLineEdit* sourceCamera() const { return source_camera_; }
  QPushButton* importButton() const { return import_; }
  QPushButton* detectButton() const { return detect_; }
  // The live preview (the main window runs the source on a thread of its own).
  QPushButton* previewButton() const { return preview_; }
  QPushButton* recordButton() const { return record_; }
  void recordingEnded();  // the Record button back up (without asking to stop again)
  void setRecordingStatus(const QString& text);
  QComboBox* previewSource() const { return preview_source_; }
  void showPreviewFrame(const QImage& image, qint64 count, double rate_hz);
  void previewEnded(const QString& message);  // the button back to Start, the reason shown
  QString previewStatus() const;
  QPixmap previewPixmap() const;
  qint64 previewFrames() const { return preview_frames_; }
 Q_SIGNALS:
  // kind "simulator" (the scenario's wrist camera) or a core/camera kind with its path and camera.
  void previewRequested(const QString& kind, const QString& path, const QString& camera);
  void previewStopRequested();
  void recordToggled(bool on);  // Record pressed (true) or released (false) while previewing
  void openDemonstration(const QString& dir);
  void importRequested(const QString& kind, const QString& path, const QString& camera, int frames);
  void detectRequested();

 private:
  void fillParts();
  QComboBox *scenario_, *part_, *fault_;
  QSpinBox *seed_, *frames_;
  QDoubleSpinBox *opening_, *speedup_;
  QLabel* pose_;
  QListWidget* list_;
  QComboBox* source_kind_;
  QLineEdit *source_path_, *source_camera_;
  QSpinBox* source_frames_;
  QPushButton *import_, *detect_;
  QComboBox* preview_source_;
  QPushButton *preview_, *record_;
  QLabel *preview_image_, *preview_status_;
  qint64 preview_frames_ = 0;
  QString workspace_;
};

// Calibration: the hand-eye result the trial uses (method, reprojection, samples, sigma,
// diversity, T_T_C, the error against the simulator's truth); load a calibration file.
class CalibrationPanel : public QWidget {
  Q_OBJECT
 public:
  explicit CalibrationPanel(QWidget* parent = nullptr);
  void showCalibration(const QString& calibration_json, double error_mm, double error_deg);
  QString loadFile(const QString& path);               // "" or the error (naming the file)
  QString loadedFile() const { return loaded_file_; }  // the last file loaded, "" when none
  std::optional<Eigen::Isometry3d> loadedT_T_C() const { return loaded_T_T_C_; }
  QString summary() const;
  void appendProgress(const QString& line);
  QString progressText() const;
  QPushButton* calibrateButton() const { return calibrate_; }
  void setCalibrating(bool busy);
  // The wizard's live board detection: its latest image with the corners drawn.
  void showBoardImage(const QImage& overlay, int corners, bool accepted);
  QPixmap boardPixmap() const;
  int boardImages() const { return board_images_; }
  int boardCorners() const { return board_corners_; }  // in the latest image
 Q_SIGNALS:
  // Calibrate in the simulated cell with this many samples (automatic viewpoints).
  void calibrateRequested(int samples);

 private:
  QPlainTextEdit* text_;
  QPlainTextEdit* progress_;
  QPushButton* load_;
  QPushButton* calibrate_;
  QSpinBox* samples_;
  QString loaded_file_;
  std::optional<Eigen::Isometry3d> loaded_T_T_C_;
  QLabel* board_image_ = nullptr;
  int board_images_ = 0, board_corners_ = 0;
  bool board_accepted_ = false;
};

// TCP-to-gripper: from the TCP pose the pendant shows while the gripper is held in the wanted
// orientation (thesis 5.3.2), or entered directly as RPY + offset; shows T_T_G.
class TcpGripperPanel : public QWidget {
  Q_OBJECT
 public:
  explicit TcpGripperPanel(QWidget* parent = nullptr);
  std::optional<Eigen::Isometry3d> override() const;  // when "use for trials" is ticked
  Eigen::Isometry3d current() const;
  QString matrixText() const;
  QDoubleSpinBox* spin(int i) const { return spins_[i]; }  // roll pitch yaw (deg), x y z (m)
  QRadioButton* directMode() const { return direct_; }
  QCheckBox* useForTrials() const { return use_; }
  QPushButton* readTcpButton() const { return read_tcp_; }
  // The TCP's orientation as the robot reports it (thesis 5.3.2: the gripper held in the wanted
  // orientation): measured mode, these RPY angles (radians).
  void setMeasuredTcpRpy(double roll, double pitch, double yaw);
 Q_SIGNALS:
  void readTcpRequested();  // read the TCP pose from the connected robot

 private:
  void recompute();
  QRadioButton *measured_, *direct_;
  QDoubleSpinBox* spins_[6];
  QCheckBox* use_;
  QPushButton* read_tcp_;
  QLabel* matrix_ = nullptr;  // made after the spin boxes, whose signals recompute()
  QLabel* error_ = nullptr;
  Eigen::Isometry3d T_T_G_ = Eigen::Isometry3d::Identity();
  bool valid_ = false;
};

// Model inspection: every hypothesis (class, score, size, state range, verdict); selecting a
// row selects it in the 3D view; Accept makes the selected hypothesis the model (planned for
// at the plan step, or by Run on robot); Export PLY writes the demonstration's frames.
class ModelPanel : public QWidget {
  Q_OBJECT
 public:
  explicit ModelPanel(QWidget* parent = nullptr);
  void showDetection(const vision::DetectionResult& model);
  void selectRow(int row);
  QTableWidget* table() const { return table_; }
  QPushButton* acceptButton() const { return accept_; }
  QString summary() const;
 Q_SIGNALS:
  void hypothesisSelected(int index);
  void acceptRequested(int index);
  void exportPlyRequested();

 private:
  QLabel* summary_;
  QTableWidget* table_;
  QPushButton* accept_;
  QPushButton* ply_;
  std::vector<bool> acceptable_;  // per row: a drawer or door with its model
};

// Trajectory preview: the plan's opening, step and speed, the waypoint table (pose, opening,
// joints, feasibility), the checks; Animate runs a ghost robot along the plan in the 3D view.
class TrajectoryPanel : public QWidget {
  Q_OBJECT
 public:
  explicit TrajectoryPanel(QWidget* parent = nullptr);
  void showPlan(const PlanView& plan);
  QTableWidget* table() const { return table_; }
  QPushButton* animateButton() const { return animate_; }
  QString feasibilityText() const;
  // What the next plan uses (0 opening or angle: the demonstration's, minus the margin).
  QDoubleSpinBox* openingSpin() const { return opening_; }
  QDoubleSpinBox* stepSpin() const { return step_; }
  QDoubleSpinBox* doorAngleSpin() const { return door_angle_; }
  QDoubleSpinBox* doorStepSpin() const { return door_step_; }
  QDoubleSpinBox* speedSpin() const { return speed_; }
 Q_SIGNALS:
  void adjustmentsChanged();                       // opening, step, angle or angle step edited
  void animateFrame(const kinematics::Joints& q);  // one pose of the animation
  void rowSelected(int row);

 private:
  QLabel *params_, *feasibility_;
  QDoubleSpinBox *opening_, *step_, *door_angle_, *door_step_, *speed_;
  QTableWidget* table_;
  QPushButton* animate_;
  QTimer* timer_;
  std::vector<kinematics::Joints> poses_;
  std::size_t next_pose_ = 0;
};

}  // namespace drawerbench::app
