#pragma once

#include <Eigen/Core>
#include <QPoint>
#include <QPointF>
#include <QString>
#include <memory>
#include <vector>

#include "widgets/model_view_geometry.hpp"  // recording and vision types, ViewPreset
#include "widgets/vtk_view.hpp"

namespace drawerbench::widgets {

// The 3D model view: a demonstration in the camera's optical frame C (x right, y down, z
// forward), as the detector sees it. Its API is the GUI thread's;
// VtkView's render thread draws it (every VTK change goes there through post()).
//
// - The colour point cloud of one frame (setDemonstration() + setFrame(), or setCloud() for a
//   frame from elsewhere): one vtkPolyData with a vertex per pixel with depth and 8-bit colours,
//   point size 2, unlit. A 640x480 frame is 307 200 points (docs/benchmarks.md, "Model view").
//   From the camera preset the cloud reproduces the colour image pixel for pixel.
// - A detection (setDetection()): every hypothesis as a wireframe box (its front, 2 cm deep, at
//   the first frame's state) coloured by its score relative to the best (red -> amber ->
//   green), pickable: a click (press and release without dragging) on one emits
//   hypothesisPicked(index) and selects it (white, thicker). The chosen model as a translucent
//   cyan box at the shown frame's state (drawers slide, doors turn about the hinge), with its
//   S_A axes (x red, y green, z blue arrows), the opening direction (orange arrow, from the
//   handle when one was found) and, for doors, the hinge axis (magenta line).
// - The camera frustum (0.3 m deep, from the intrinsics) with a triangle on its top edge.
// - Overlays as plain data: poses (4x4, camera frame) as small triads (grasp pose, waypoints)
//   and a polyline (the TCP path, yellow); the robot as a chain of links at its live joint
//   angles (setRobot) with its tool as bodies (setTool); red markers where a plan failed
//   (setMarkers).
// - Preset views (ViewPreset): camera, front, top, side; resetCamera() goes back to the camera
//   view. The mouse works as in VtkView (left rotates, middle or shift+left pans, right and the
//   wheel zoom).
// - Text over the picture (setHudVisible()): frame and point count, the model (class,
//   confidence, size, the frame's opening), the selected hypothesis and its verdict, the view's
//   name, a colour legend.
//
// Reading a frame decodes its two PNGs on the GUI thread (about 6 ms for 640x480). Files never
// throw: setDemonstration() returns the error, setFrame() keeps the last cloud and reports it
// through lastError() and errorOccurred(). setCloud() throws std::invalid_argument for a frame
// whose size does not match the intrinsics (a programming error).
class ModelView : public VtkView {
  Q_OBJECT

 public:
  static constexpr double kFrustumDepthM = 0.3;
  static constexpr double kHypothesisDepthM = 0.02;
  static constexpr double kChosenDepthM = 0.03;
  static constexpr double kTriadSizeM = 0.05;

  explicit ModelView(QWidget* parent = nullptr);
  ~ModelView() override;

  // --- the cloud
  // Reads the demonstration's meta.json (core/recording) and shows frame 0 from the camera.
  // Returns "" or the error (InputError's text naming the file); the view is unchanged then.
  QString setDemonstration(const QString& dir);
  // The same from a demonstration prepared elsewhere (prepare_demonstration on a worker): only
  // the upload happens here.
  void setDemonstration(PreparedDemonstration prepared);
  int frameCount() const;
  int currentFrame() const;  // -1 when no demonstration is shown
  // A frame that did not come from a demonstration directory (a live camera); frame index -1.
  void setCloud(const recording::Frame& frame, const recording::CameraIntrinsics& intrinsics,
                double depth_scale_m);
  std::size_t pointCount() const;
  QString lastError() const;

  // While the mouse turns, pans or zooms the view, a slow renderer draws a random subset of at
  // most kInteractivePoints points (a 640x480 frame: one in six); the whole cloud is back when
  // the buttons are released (or 250 ms after the last wheel step). kAuto decimates only when a
  // frame with the whole cloud took longer than kSlowFrameMs to render (Mesa's llvmpipe; a GPU
  // queues its work and returns at once), kAlways and kNever force it.
  enum class Decimation { kAuto, kAlways, kNever };
  static constexpr std::size_t kInteractivePoints = 50000;
  static constexpr double kSlowFrameMs = 40.0;
  void setInteractiveDecimation(Decimation mode);
  Decimation interactiveDecimation() const;
  std::size_t renderedPointCount() const;  // what the next frame draws: all or the subset
  double lastFullFrameMs() const;          // paint time of the last frame with the whole cloud

  // --- the detection
  void setDetection(const vision::DetectionResult& result);
  void clearDetection();
  int hypothesisCount() const;
  int selectedHypothesis() const;  // -1: none
  void setSelectedHypothesis(int index);
  // The hypothesis under a widget position (logical pixels), -1 for none; emits nothing.
  int hypothesisAt(const QPoint& position);
  // The frames the boxes are drawn in (tests, and the image view later).
  Eigen::Matrix4d hypothesisPose(int index) const;
  Eigen::Matrix4d chosenPose() const;  // the model at the shown frame's state

  // --- overlays (camera frame)
  void setPoses(const std::vector<Eigen::Matrix4d>& poses_C, double size_m = kTriadSizeM);
  void setPath(const std::vector<Eigen::Vector3d>& points_C);
  // The robot as a chain of points in the camera frame (base, joints, flange, tool tip): thick
  // grey links and blue joints. Empty hides it.
  void setRobot(const std::vector<Eigen::Vector3d>& chain_C);
  std::size_t robotPointCount() const;
  // The tool on the robot as bodies, camera frame: spheres (the gripper and the camera holder
  // as the planner checks them for collisions) and boxes (the camera), each with its colour,
  // shaded. Empty hides them.
  struct ToolSphere {
    Eigen::Vector3d centre_C;
    double radius_m = 0.0;
    Rgb colour{};
  };
  struct ToolBox {
    Eigen::Matrix4d pose_C = Eigen::Matrix4d::Identity();  // centre and axes
    Eigen::Vector3d size_m = Eigen::Vector3d::Zero();      // along the pose's x, y, z
    Rgb colour{};
  };
  void setTool(const std::vector<ToolSphere>& spheres, const std::vector<ToolBox>& boxes);
  std::size_t toolBodyCount() const;
  // Feasibility markers: points (camera frame) where a plan failed, drawn large and red.
  void setMarkers(const std::vector<Eigen::Vector3d>& points_C);
  std::size_t markerCount() const;
  void clearOverlays();

  // --- camera
  void setViewPreset(ViewPreset preset);
  ViewPreset viewPreset() const;  // the last preset chosen (the mouse may have moved it since)
  // Where a point of C lands in the widget (logical pixels, y down) with the current camera.
  QPointF projectToWidget(const Eigen::Vector3d& p_C) const;

  // The text over the picture (frame, model, selected hypothesis, view name, legend); on by
  // default.
  void setHudVisible(bool visible);
  bool hudVisible() const;

 public Q_SLOTS:
  void setFrame(int index);
  void resetCamera();  // the camera preset

 Q_SIGNALS:
  void hypothesisPicked(int index);
  void frameChanged(int index);
  void errorOccurred(const QString& message);

 protected:
  void mousePressEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void paintOverlay(QPainter& painter) override;

 private:
  void setCloudData(std::shared_ptr<const Cloud> cloud);
  void rebuildDetection();
  void updateChosen();
  void updateFrustum();
  void applyPreset();
  void beginInteraction();
  void endInteraction();

  struct Impl;
  std::unique_ptr<Impl> d_;
};

}  // namespace drawerbench::widgets
