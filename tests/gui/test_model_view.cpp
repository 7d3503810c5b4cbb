// ModelView on demonstrations the simulated camera records and the detector's answer for them:
// the cloud's colours and the boxes on screen, frame switching, picking, preset views and
// overlays, checked by pixels and by scene state. Screenshots go to DRAWERBENCH_SCREENSHOT_DIR.
#include <vtkCamera.h>
#include <vtkRenderer.h>

#include <unistd.h>
#include <QApplication>
#include <QImage>
#include <QSignalSpy>
#include <QtTest>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/geometry/ur_pose.hpp"
#include "core/recording/demonstration.hpp"
#include "core/sim/dataset.hpp"
#include "core/sim/sim_camera.hpp"
#include "core/vision/detector.hpp"
#include "widgets/model_view.hpp"

using namespace drawerbench;
using drawerbench::widgets::ModelView;
using drawerbench::widgets::Rgb;
using drawerbench::widgets::ViewPreset;
namespace fs = std::filesystem;

namespace {

constexpr int kWidth = 640, kHeight = 480;

bool near_colour(QRgb pixel, int r, int g, int b, int tolerance) {
  return std::abs(qRed(pixel) - r) <= tolerance && std::abs(qGreen(pixel) - g) <= tolerance &&
         std::abs(qBlue(pixel) - b) <= tolerance;
}

bool near_colour(QRgb pixel, const Rgb& c, int tolerance) {
  return near_colour(pixel, c[0], c[1], c[2], tolerance);
}

void save_screenshot(const QImage& image, const QString& name) {
  const QString dir = qEnvironmentVariable("DRAWERBENCH_SCREENSHOT_DIR");
  if (!dir.isEmpty()) image.save(dir + "/" + name);
}

// Pixels of `colour` (within tolerance) in a square of radius r around p.
int count_colour_near(const QImage& image, const QPointF& p, const Rgb& colour, int r,
                      int tolerance) {
  int n = 0;
  for (int y = static_cast<int>(p.y()) - r; y <= static_cast<int>(p.y()) + r; ++y) {
    for (int x = static_cast<int>(p.x()) - r; x <= static_cast<int>(p.x()) + r; ++x) {
      if (x < 0 || y < 0 || x >= image.width() || y >= image.height()) continue;
      if (near_colour(image.pixel(x, y), colour, tolerance)) ++n;
    }
  }
  return n;
}

// Fraction of pixels that differ by more than `threshold` in any channel.
double changed_fraction(const QImage& a, const QImage& b, int threshold = 30) {
  if (a.size() != b.size()) return 1.0;
  long changed = 0;
  for (int y = 0; y < a.height(); ++y) {
    for (int x = 0; x < a.width(); ++x) {
      const QRgb p = a.pixel(x, y), q = b.pixel(x, y);
      if (!near_colour(p, qRed(q), qGreen(q), qBlue(q), threshold)) ++changed;
    }
  }
  return static_cast<double>(changed) / (a.width() * a.height());
}

struct Recorded {
  fs::path dir;
  nlohmann::json truth;
  vision::DetectionResult model;
};

// A demonstration of sample `index` of the mixed dataset (seed 2026) and its detection, with
// the up vector a calibrated robot gives the detector (as tests/unit/vision does).
Recorded record(const std::string& name, int index) {
  Recorded r;
  r.dir = fs::temp_directory_path() /
          ("drawerbench_model_view_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(r.dir);
  const sim::DatasetSample sample = sim::generate_sample("mixed", 2026, index);
  sim::DemoOptions o = sample.demo;
  o.frames = 20;
  r.truth = nlohmann::json::parse(sim::write_demonstration(sample.scenario, o, r.dir));
  const vision::DepthSequence seq = vision::load_depth_sequence(r.dir);
  Eigen::Matrix4d T_T_C;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      T_T_C(i, j) = r.truth["T_T_C"][static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
    }
  }
  const Eigen::Isometry3d T_B_T =
      geometry::to_isometry(geometry::UrPose::from_array(seq.tcp_poses.front()));
  const Eigen::Matrix3d R_B_C = T_B_T.rotation() * T_T_C.block<3, 3>(0, 0);
  vision::DetectorOptions opt;
  opt.up_in_camera = R_B_C.transpose() * Eigen::Vector3d::UnitZ();
  r.model = vision::detect(seq, opt);
  return r;
}

Eigen::Vector3d near_face_centre(const Eigen::Matrix4d& T, double depth) {
  return T.block<3, 1>(0, 3) - T.block<3, 1>(0, 0) * 0.5 * depth;
}

Eigen::Vector3d camera_direction(ModelView& view) {
  double dop[3];
  view.camera()->GetDirectionOfProjection(dop);
  return {dop[0], dop[1], dop[2]};
}

}  // namespace

class TestModelView : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase();
  void cleanupTestCase();
  void showsTheCloudsColoursAndTheChosenBox();
  void switchingFramesChangesThePicture();
  void clickingAHypothesisEmitsItsIndex();
  void dragsWithASubsetOfThePoints();
  void presetViewsChangeTheCamera();
  void drawsPosesAndAPath();
  void showsADoorsHinge();
  void reportsBrokenInput();

 private:
  QImage grab() { return view_->grabFramebuffer(); }

  Recorded drawer_;
  std::unique_ptr<ModelView> view_;
};

void TestModelView::initTestCase() {
  // Seed 2026, sample 7: a drawer front seen from the right, 49 degrees off its normal, the
  // demonstrator's arm in view (tests/unit/vision/test_detector.cpp).
  drawer_ = record("drawer", 7);
  QCOMPARE(drawer_.model.cls, vision::ArticulationClass::kDrawer);
  QVERIFY(drawer_.model.hypotheses.size() >= 1);
  view_ = std::make_unique<ModelView>();
  view_->resize(kWidth, kHeight);
  view_->show();
  QVERIFY(QTest::qWaitForWindowExposed(view_.get()));
  QCOMPARE(view_->setDemonstration(QString::fromStdString(drawer_.dir.string())), QString());
  view_->setDetection(drawer_.model);
  QCOMPARE(view_->frameCount(), 20);
  QCOMPARE(view_->currentFrame(), 0);
  QCOMPARE(view_->hypothesisCount(), static_cast<int>(drawer_.model.hypotheses.size()));
}

void TestModelView::cleanupTestCase() {
  view_.reset();
  if (!drawer_.dir.empty()) fs::remove_all(drawer_.dir);
}

void TestModelView::showsTheCloudsColoursAndTheChosenBox() {
  view_->setFrame(0);
  view_->resetCamera();
  // The cloud alone (no boxes, no text): from the camera preset it reproduces the colour image
  // pixel for pixel (points of 2 px: compare with the pixel or its neighbours).
  view_->clearDetection();
  view_->setHudVisible(false);
  const QImage cloud = grab();
  view_->setHudVisible(true);
  view_->setDetection(drawer_.model);
  save_screenshot(cloud, "model_view_cloud_only.png");
  QCOMPARE(cloud.size(), QSize(kWidth, kHeight));
  const recording::DemonstrationMeta meta = recording::read_demonstration_meta(drawer_.dir);
  const recording::Frame frame = recording::read_frame(drawer_.dir, meta, 0);
  int compared = 0, matched = 0;
  for (int v = 8; v < kHeight - 8; v += 7) {
    for (int u = 8; u < kWidth - 8; u += 7) {
      const std::size_t i = static_cast<std::size_t>(v) * kWidth + u;
      if (frame.depth[i] == 0) continue;
      const QRgb p = cloud.pixel(u, v);
      ++compared;
      bool ok = false;
      for (int du = -1; du <= 1 && !ok; ++du) {
        for (int dv = -1; dv <= 1 && !ok; ++dv) {
          const std::size_t j = static_cast<std::size_t>(v + dv) * kWidth + (u + du);
          ok = near_colour(p, frame.rgb[3 * j], frame.rgb[3 * j + 1], frame.rgb[3 * j + 2], 12);
        }
      }
      if (ok) ++matched;
    }
  }
  QVERIFY2(compared > 2000, qPrintable(QString("only %1 pixels with depth").arg(compared)));
  QVERIFY2(
      matched > 0.95 * compared,
      qPrintable(QString("%1 of %2 pixels show the cloud's colour").arg(matched).arg(compared)));

  // With the detection: the chosen box's cyan edges where the near face's sides project.
  const QImage image = grab();
  save_screenshot(image, "model_view_camera.png");

  const Eigen::Matrix4d T = view_->chosenPose();
  QVERIFY(T.isApprox(drawer_.model.T_C_A));
  const auto corners = widgets::box_corners(T, drawer_.model.width_m, drawer_.model.height_m,
                                            ModelView::kChosenDepthM);
  int sides_seen = 0;
  for (int e = 0; e < 4; ++e) {
    const auto& edge = widgets::box_edges()[static_cast<std::size_t>(e)];
    const Eigen::Vector3d mid = 0.5 * (corners[static_cast<std::size_t>(edge[0])] +
                                       corners[static_cast<std::size_t>(edge[1])]);
    const QPointF p = view_->projectToWidget(mid);
    if (count_colour_near(image, p, widgets::kChosenBoxColour, 3, 40) > 0) ++sides_seen;
  }
  QVERIFY2(sides_seen >= 3, qPrintable(QString("cyan on %1 of 4 sides").arg(sides_seen)));
  // The camera preset puts the camera at the optical centre.
  double position[3];
  view_->camera()->GetPosition(position);
  QVERIFY(Eigen::Vector3d(position[0], position[1], position[2]).norm() < 1e-9);
  // The principal point projects where the image has it.
  const QPointF pp = view_->projectToWidget({0, 0, 1});
  QVERIFY2(std::abs(pp.x() - (meta.intrinsics.cx + 0.5)) < 0.05 &&
               std::abs(pp.y() - (meta.intrinsics.cy + 0.5)) < 0.05,
           qPrintable(QString("principal point at %1, %2").arg(pp.x()).arg(pp.y())));
}

void TestModelView::switchingFramesChangesThePicture() {
  view_->setFrame(0);
  view_->resetCamera();
  const QImage first = grab();
  // The frame where the drawer is open farthest.
  const auto& states = drawer_.model.states_m;
  const int open =
      static_cast<int>(std::max_element(states.begin(), states.end()) - states.begin());
  QVERIFY(states[static_cast<std::size_t>(open)] > 0.05);
  QSignalSpy changed(view_.get(), &ModelView::frameChanged);
  view_->setFrame(open);
  QCOMPARE(changed.count(), 1);
  QCOMPARE(changed.at(0).at(0).toInt(), open);
  QCOMPARE(view_->currentFrame(), open);
  const QImage opened = grab();
  save_screenshot(opened, "model_view_camera_open.png");
  const double fraction = changed_fraction(first, opened);
  QVERIFY2(fraction > 0.02, qPrintable(QString("only %1 of the pixels changed").arg(fraction)));
  // The chosen box moved out with the drawer (towards -x_A by the frame's state).
  const Eigen::Vector3d moved =
      view_->chosenPose().block<3, 1>(0, 3) - drawer_.model.T_C_A.block<3, 1>(0, 3);
  QVERIFY(std::abs(moved.norm() - states[static_cast<std::size_t>(open)]) < 1e-9);
  QVERIFY((moved.dot(drawer_.model.T_C_A.block<3, 1>(0, 0)) < 0));
  // Out of range: reported, nothing changes.
  QSignalSpy errors(view_.get(), &ModelView::errorOccurred);
  view_->setFrame(999);
  QCOMPARE(errors.count(), 1);
  QCOMPARE(view_->currentFrame(), open);
  view_->setFrame(0);
}

void TestModelView::clickingAHypothesisEmitsItsIndex() {
  view_->setFrame(0);
  view_->setViewPreset(ViewPreset::kFront);
  grab();
  QSignalSpy picked(view_.get(), &ModelView::hypothesisPicked);
  int checked = 0;
  for (int i = 0; i < view_->hypothesisCount(); ++i) {
    const QPointF p = view_->projectToWidget(
        near_face_centre(view_->hypothesisPose(i), ModelView::kHypothesisDepthM));
    if (!QRectF(2, 2, kWidth - 4, kHeight - 4).contains(p)) continue;
    const int under = view_->hypothesisAt(p.toPoint());
    if (under != i) continue;  // another hypothesis' box is in front of this one's centre
    picked.clear();
    QTest::mouseClick(view_.get(), Qt::LeftButton, Qt::NoModifier, p.toPoint());
    QCOMPARE(picked.count(), 1);
    QCOMPARE(picked.at(0).at(0).toInt(), i);
    QCOMPARE(view_->selectedHypothesis(), i);
    ++checked;
  }
  // The chosen hypothesis (first, verdict "chosen") is pickable at its centre.
  QCOMPARE(drawer_.model.hypotheses.front().verdict, std::string("chosen"));
  QVERIFY(checked >= 1);
  const QImage selected = grab();
  save_screenshot(selected, "model_view_front_selected.png");
  // Clicking the background picks nothing and clears the selection; dragging never picks.
  picked.clear();
  QTest::mouseClick(view_.get(), Qt::LeftButton, Qt::NoModifier, QPoint(3, 3));
  QCOMPARE(picked.count(), 0);
  QCOMPARE(view_->selectedHypothesis(), -1);
  const QPointF c0 = view_->projectToWidget(
      near_face_centre(view_->hypothesisPose(0), ModelView::kHypothesisDepthM));
  QTest::mousePress(view_.get(), Qt::LeftButton, Qt::NoModifier, c0.toPoint());
  QMouseEvent move(QEvent::MouseMove, c0 + QPointF(40, 0), view_->mapToGlobal(c0 + QPointF(40, 0)),
                   Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(view_.get(), &move);
  QTest::mouseRelease(view_.get(), Qt::LeftButton, Qt::NoModifier, (c0 + QPointF(40, 0)).toPoint());
  QCOMPARE(picked.count(), 0);
  view_->resetCamera();
}

void TestModelView::dragsWithASubsetOfThePoints() {
  view_->setFrame(0);
  view_->resetCamera();
  const std::size_t all = view_->pointCount();
  QVERIFY(all > ModelView::kInteractivePoints);
  QCOMPARE(view_->renderedPointCount(), all);
  view_->setInteractiveDecimation(ModelView::Decimation::kAlways);
  const QPoint start(100, 240);
  QTest::mousePress(view_.get(), Qt::LeftButton, Qt::NoModifier, start);
  const std::size_t subset = view_->renderedPointCount();
  QVERIFY2(subset < all && subset <= ModelView::kInteractivePoints + 1000 &&
               subset > ModelView::kInteractivePoints / 2,
           qPrintable(QString("%1 of %2 points while dragging").arg(subset).arg(all)));
  QMouseEvent move(QEvent::MouseMove, QPointF(160, 240), view_->mapToGlobal(QPointF(160, 240)),
                   Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(view_.get(), &move);
  const QImage dragging = grab();
  save_screenshot(dragging, "model_view_dragging.png");
  // Still a picture of the cloud (its colours over most of the frame), not the background.
  int background = 0;
  for (int y = 0; y < kHeight; y += 4) {
    for (int x = 0; x < kWidth; x += 4)
      background += near_colour(dragging.pixel(x, y), 11, 13, 17, 6);
  }
  QVERIFY(background < (kWidth / 4) * (kHeight / 4) / 2);
  QTest::mouseRelease(view_.get(), Qt::LeftButton, Qt::NoModifier, QPoint(160, 240));
  QCOMPARE(view_->renderedPointCount(), all);
  // A wheel step decimates too, until 250 ms after the last one.
  QWheelEvent wheel(QPointF(320, 240), view_->mapToGlobal(QPointF(320, 240)), QPoint(),
                    QPoint(0, 120), Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase, false);
  QApplication::sendEvent(view_.get(), &wheel);
  QVERIFY(view_->renderedPointCount() < all);
  QTRY_COMPARE_WITH_TIMEOUT(view_->renderedPointCount(), all, 2000);
  view_->setInteractiveDecimation(ModelView::Decimation::kNever);
  QTest::mousePress(view_.get(), Qt::LeftButton, Qt::NoModifier, start);
  QCOMPARE(view_->renderedPointCount(), all);
  QTest::mouseRelease(view_.get(), Qt::LeftButton, Qt::NoModifier, start);
  view_->setInteractiveDecimation(ModelView::Decimation::kAuto);
  view_->resetCamera();
}

void TestModelView::presetViewsChangeTheCamera() {
  view_->setFrame(0);
  const Eigen::Matrix4d T = view_->chosenPose();
  struct Case {
    ViewPreset preset;
    const char* name;
    Eigen::Vector3d direction;
  };
  const Case cases[] = {{ViewPreset::kCamera, "camera", Eigen::Vector3d::UnitZ()},
                        {ViewPreset::kFront, "front", T.block<3, 1>(0, 0)},
                        {ViewPreset::kTop, "top", -T.block<3, 1>(0, 2)},
                        {ViewPreset::kSide, "side", T.block<3, 1>(0, 1)}};
  std::vector<QImage> images;
  for (const Case& c : cases) {
    view_->setViewPreset(c.preset);
    QCOMPARE(view_->viewPreset(), c.preset);
    const QImage image = grab();
    save_screenshot(image, QString("model_view_%1.png").arg(c.name));
    const Eigen::Vector3d dop = camera_direction(*view_);
    QVERIFY2(dop.dot(c.direction.normalized()) > 0.999,
             qPrintable(QString("%1: looks along %2 %3 %4")
                            .arg(c.name)
                            .arg(dop.x())
                            .arg(dop.y())
                            .arg(dop.z())));
    // The model is in view, and its cyan is on screen.
    const QPointF centre = view_->projectToWidget(T.block<3, 1>(0, 3));
    QVERIFY2(QRectF(0, 0, kWidth, kHeight).contains(centre), c.name);
    int cyan = 0;
    for (int y = 0; y < image.height(); ++y) {
      for (int x = 0; x < image.width(); ++x) {
        if (near_colour(image.pixel(x, y), widgets::kChosenBoxColour, 40)) ++cyan;
      }
    }
    QVERIFY2(cyan > 50, qPrintable(QString("%1: %2 cyan pixels").arg(c.name).arg(cyan)));
    for (const QImage& other : images) {
      const double changed = changed_fraction(image, other);
      QVERIFY2(changed > 0.01, qPrintable(QString("%1: only %2 changed").arg(c.name).arg(changed)));
    }
    images.push_back(image);
  }
  // The mouse moves the camera; resetCamera() goes back to the camera preset.
  view_->setViewPreset(ViewPreset::kTop);
  view_->resetCamera();
  QCOMPARE(view_->viewPreset(), ViewPreset::kCamera);
  double position[3];
  view_->camera()->GetPosition(position);
  QVERIFY(Eigen::Vector3d(position[0], position[1], position[2]).norm() < 1e-9);
  QVERIFY(camera_direction(*view_).dot(Eigen::Vector3d::UnitZ()) > 0.999);
}

void TestModelView::drawsPosesAndAPath() {
  // A grasp pose at the handle and waypoints along the opening direction (plain data, as
  // planning will give them), and the TCP path through them.
  const vision::DetectionResult& m = drawer_.model;
  const Eigen::Vector3d start =
      m.handle_C ? *m.handle_C : Eigen::Vector3d(m.T_C_A.block<3, 1>(0, 3));
  std::vector<Eigen::Matrix4d> poses;
  std::vector<Eigen::Vector3d> path;
  for (int k = 0; k <= 4; ++k) {
    Eigen::Matrix4d T = m.T_C_A;
    T.block<3, 1>(0, 3) = start + m.opening_direction_C * (0.05 * k);
    poses.push_back(T);
    path.push_back(T.block<3, 1>(0, 3) + m.T_C_A.block<3, 1>(0, 2) * 0.08);  // 8 cm above
  }
  view_->setPoses(poses);
  view_->setPath(path);
  view_->setViewPreset(ViewPreset::kSide);
  const QImage image = grab();
  save_screenshot(image, "model_view_overlays.png");
  int yellow = 0;
  for (std::size_t k = 0; k + 1 < path.size(); ++k) {
    yellow += count_colour_near(image, view_->projectToWidget(0.5 * (path[k] + path[k + 1])),
                                widgets::kPathColour, 3, 40) > 0;
  }
  QVERIFY2(yellow >= 3, qPrintable(QString("the path on %1 of 4 segments").arg(yellow)));
  view_->clearOverlays();
  const QImage cleared = grab();
  int left = 0;
  for (std::size_t k = 0; k + 1 < path.size(); ++k) {
    left += count_colour_near(cleared, view_->projectToWidget(0.5 * (path[k] + path[k + 1])),
                              widgets::kPathColour, 3, 20) > 0;
  }
  QCOMPARE(left, 0);
  view_->resetCamera();
}

void TestModelView::showsADoorsHinge() {
  // Seed 2026, sample 22: a door seen from the right, opened by 56 degrees.
  Recorded door = record("door", 22);
  QCOMPARE(door.model.cls, vision::ArticulationClass::kDoor);
  ModelView view;
  view.resize(kWidth, kHeight);
  view.show();
  QVERIFY(QTest::qWaitForWindowExposed(&view));
  QCOMPARE(view.setDemonstration(QString::fromStdString(door.dir.string())), QString());
  view.setDetection(door.model);
  const auto& states = door.model.states_rad;
  const int open =
      static_cast<int>(std::max_element(states.begin(), states.end()) - states.begin());
  view.setFrame(open);
  // The box turned about the hinge: its hinge-side edge stayed, its centre moved.
  const Eigen::Matrix4d T = view.chosenPose();
  QVERIFY(((T.block<3, 1>(0, 3) - door.model.T_C_A.block<3, 1>(0, 3)).norm() > 0.05));
  view.setViewPreset(ViewPreset::kTop);
  const QImage top = view.grabFramebuffer();
  save_screenshot(top, "model_view_door_top.png");
  view.resetCamera();
  const QImage image = view.grabFramebuffer();
  save_screenshot(image, "model_view_door_camera.png");
  const auto segment = widgets::hinge_segment(door.model);
  QVERIFY(segment.has_value());
  // Where the hinge reaches beyond the door (5 cm at each end; along the door's edge the
  // translucent box tints it and the cloud's points may hide it).
  int seen = 0;
  for (double t : {0.03, 0.06, 0.09, 0.91, 0.94, 0.97}) {
    const QPointF p = view.projectToWidget(segment->first + t * (segment->second - segment->first));
    seen += count_colour_near(image, p, widgets::kHingeColour, 3, 50) > 0;
  }
  QVERIFY2(seen >= 3, qPrintable(QString("the hinge at %1 of 6 points").arg(seen)));
  int cyan = 0;
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      cyan += near_colour(image.pixel(x, y), widgets::kChosenBoxColour, 40);
    }
  }
  QVERIFY(cyan > 50);
  fs::remove_all(door.dir);
}

void TestModelView::reportsBrokenInput() {
  ModelView view;
  const QString error = view.setDemonstration("/nonexistent/demonstration");
  QVERIFY(!error.isEmpty());
  QVERIFY2(error.contains("/nonexistent/demonstration"), qPrintable(error));
  QCOMPARE(view.frameCount(), 0);
  QCOMPARE(view.currentFrame(), -1);
  QCOMPARE(view.pointCount(), std::size_t{0});
  view.setFrame(3);  // no demonstration: nothing happens
  QCOMPARE(view.currentFrame(), -1);
  // An empty detection (unknown, no hypotheses) shows nothing and picks nothing.
  vision::DetectionResult unknown;
  view.setDetection(unknown);
  QCOMPARE(view.hypothesisCount(), 0);
  QCOMPARE(view.hypothesisAt(QPoint(10, 10)), -1);
}

int main(int argc, char** argv) {
  drawerbench::widgets::VtkView::configure_default_surface_format();
  QApplication app(argc, argv);
  TestModelView test;
  return QTest::qExec(&test, argc, argv);
}

#include "test_model_view.moc"
