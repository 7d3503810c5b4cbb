// The model view's geometry without VTK or a display: boxes, the frustum, the model at a frame's
// state, hypothesis frames, colours, preset directions, camera projection parameters and clouds.
#include <Eigen/Geometry>
#include <QtTest>
#include <cmath>
#include <numbers>

#include "widgets/model_view_geometry.hpp"

using namespace drawerbench;
using namespace drawerbench::widgets;

namespace {

bool near(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol = 1e-9) {
  return (a - b).norm() <= tol;
}

// A drawer front 1 m ahead, facing the camera: x_A = +z (into the cabinet), z_A = -y (up).
Eigen::Matrix4d facing_front(const Eigen::Vector3d& centre) {
  return scene_frame_without_model(centre);
}

recording::CameraIntrinsics l515() {
  recording::CameraIntrinsics in;
  in.width = 640;
  in.height = 480;
  in.fx = 600;
  in.fy = 610;
  in.cx = 318.5;
  in.cy = 242.0;
  return in;
}

}  // namespace

class TestModelViewGeometry : public QObject {
  Q_OBJECT

 private slots:
  void boxCornersSpanWidthHeightDepthInTheFrame() {
    const Eigen::Matrix4d T = facing_front({0.1, 0.2, 1.0});
    const auto c = box_corners(T, 0.6, 0.2, 0.02);
    // Corner 0: x_A -, y_A -, z_A -: 1 cm towards the camera, y_A = -x_C so +x_C, z_A = -y_C so
    // +y_C.
    QVERIFY(near(c[0], Eigen::Vector3d(0.1 + 0.3, 0.2 + 0.1, 1.0 - 0.01)));
    QVERIFY(near(c[7], Eigen::Vector3d(0.1 - 0.3, 0.2 - 0.1, 1.0 + 0.01)));
    // Every edge is parallel to one axis and as long as that side.
    for (const auto& e : box_edges()) {
      const Eigen::Vector3d v =
          c[static_cast<std::size_t>(e[1])] - c[static_cast<std::size_t>(e[0])];
      const double len = v.norm();
      QVERIFY(std::abs(len - 0.6) < 1e-9 || std::abs(len - 0.2) < 1e-9 ||
              std::abs(len - 0.02) < 1e-9);
    }
    // Faces are planar quads with outward normals.
    const Eigen::Vector3d centre = T.block<3, 1>(0, 3);
    for (const auto& f : box_faces()) {
      const Eigen::Vector3d a = c[static_cast<std::size_t>(f[0])];
      const Eigen::Vector3d n =
          (c[static_cast<std::size_t>(f[1])] - a).cross(c[static_cast<std::size_t>(f[2])] - a);
      QVERIFY(n.dot(a - centre) > 0);
    }
  }

  void frustumCornersAreTheImageCornersAtTheDepth() {
    const auto in = l515();
    const auto f = frustum_points(in, 0.3);
    QVERIFY(near(f[0], Eigen::Vector3d::Zero()));
    for (int i = 1; i <= 4; ++i) QCOMPARE(f[static_cast<std::size_t>(i)].z(), 0.3);
    // The top-left corner projects to pixel (-0.5, -0.5), the bottom-right to (639.5, 479.5).
    auto project = [&in](const Eigen::Vector3d& p) {
      return Eigen::Vector2d(in.fx * p.x() / p.z() + in.cx, in.fy * p.y() / p.z() + in.cy);
    };
    QVERIFY((project(f[1]) - Eigen::Vector2d(-0.5, -0.5)).norm() < 1e-9);
    QVERIFY((project(f[3]) - Eigen::Vector2d(639.5, 479.5)).norm() < 1e-9);
    QVERIFY(f[1].y() < 0 && f[1].x() < 0);  // top left: up is -y
  }

  void hypothesisFrameIsCanonical() {
    vision::Hypothesis h;
    h.centre_C = {0.0, 0.1, 1.2};
    h.normal_C = Eigen::Vector3d(0.3, 0.0, 1.0).normalized();
    const Eigen::Matrix4d T = hypothesis_frame(h, -Eigen::Vector3d::UnitY());
    const Eigen::Matrix3d R = T.block<3, 3>(0, 0);
    QVERIFY((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-9);
    QVERIFY(std::abs(R.determinant() - 1.0) < 1e-9);
    QVERIFY(near(R.col(0), h.normal_C));
    QVERIFY(R.col(2).dot(-Eigen::Vector3d::UnitY()) > 0.99);
    QVERIFY((near(T.block<3, 1>(0, 3), h.centre_C)));
    // Up parallel to the normal: image up is used instead.
    const Eigen::Matrix4d T2 = hypothesis_frame(h, h.normal_C);
    QVERIFY((T2.block<3, 1>(0, 2).dot(-Eigen::Vector3d::UnitY()) > 0.99));
  }

  void drawerMovesAlongMinusXaAtItsState() {
    vision::DetectionResult m;
    m.cls = vision::ArticulationClass::kDrawer;
    m.T_C_A = facing_front({0, 0, 1.0});
    m.width_m = 0.5;
    m.height_m = 0.2;
    m.states_m = {0.0, 0.1, 0.25};
    QVERIFY(model_pose_at_frame(m, 0).isApprox(m.T_C_A));
    const Eigen::Matrix4d T2 = model_pose_at_frame(m, 2);
    QVERIFY(near(T2.block<3, 1>(0, 3), Eigen::Vector3d(0, 0, 0.75)));  // towards the camera
    QVERIFY((T2.block<3, 3>(0, 0).isApprox(m.T_C_A.block<3, 3>(0, 0))));
    QVERIFY(model_pose_at_frame(m, 9).isApprox(m.T_C_A));  // no state: first state
    QVERIFY(!hinge_segment(m).has_value());
  }

  void doorTurnsAboutItsHingeTowardsTheOpenSide() {
    // A 0.4 m wide door, hinge on its left edge as seen from the front (y_A = -x_C side, so
    // the hinge is at x_C = +0.2), axis vertical.
    vision::DetectionResult m;
    m.cls = vision::ArticulationClass::kDoor;
    m.T_C_A = facing_front({0, 0, 1.0});
    m.width_m = 0.4;
    m.height_m = 0.6;
    m.hinge_point_C = Eigen::Vector3d(0.2, 0.1, 1.0);
    m.hinge_axis_C = Eigen::Vector3d(0, 1, 0);
    m.states_rad = {0.0, std::numbers::pi / 2};
    const Eigen::Matrix4d T = model_pose_at_frame(m, 1);
    // Turned by 90 degrees: the centre swings out towards the camera (-x_A = -z_C), 0.2 m from
    // the hinge, and x_A now lies in the closed plane.
    QVERIFY((near(T.block<3, 1>(0, 3), Eigen::Vector3d(0.2, 0.0, 0.8), 1e-9)));
    QVERIFY((std::abs(T.block<3, 1>(0, 0).dot(Eigen::Vector3d::UnitZ())) < 1e-9));
    // The hinge axis does not move, and corners on the hinge stay there.
    const auto c0 = box_corners(m.T_C_A, m.width_m, m.height_m, 0.0);
    const auto c1 = box_corners(T, m.width_m, m.height_m, 0.0);
    QVERIFY(near(c0[0], c1[0], 1e-9));  // y_A -: x_C = +0.2, the hinge side
    const auto seg = hinge_segment(m);
    QVERIFY(seg.has_value());
    QVERIFY(near(0.5 * (seg->first + seg->second), Eigen::Vector3d(0.2, 0.0, 1.0)));
    QCOMPARE((seg->second - seg->first).norm(), 0.6 + 0.1);
  }

  void relativeScoresAndColours() {
    std::vector<vision::Hypothesis> hs(3);
    hs[0].score = 4.0;
    hs[1].score = 1.0;
    hs[2].score = -2.0;
    const auto r = relative_scores(hs);
    QCOMPARE(r.size(), std::size_t{3});
    QCOMPARE(r[0], 1.0);
    QCOMPARE(r[1], 0.25);
    QCOMPARE(r[2], 0.0);
    hs[0].score = 0.0;
    hs[1].score = 0.0;
    for (double v : relative_scores(hs)) QCOMPARE(v, 0.0);
    const Rgb low = confidence_colour(0.0), mid = confidence_colour(0.5),
              high = confidence_colour(1.0);
    QVERIFY(low[0] > 200 && low[1] < 100);    // red
    QVERIFY(mid[0] > 200 && mid[1] > 150);    // amber
    QVERIFY(high[1] > 200 && high[0] < 120);  // green
    QCOMPARE(confidence_colour(7.0), high);
    QCOMPARE(confidence_colour(-1.0), low);
    QCOMPARE(confidence_colour(std::nan("")), low);
  }

  void presetDirections() {
    const Eigen::Matrix4d T = facing_front({0, 0, 1});
    const auto cam = preset_direction(ViewPreset::kCamera, T);
    QVERIFY(near(cam.direction, Eigen::Vector3d::UnitZ()));
    QVERIFY(near(cam.view_up, -Eigen::Vector3d::UnitY()));
    const auto front = preset_direction(ViewPreset::kFront, T);
    QVERIFY((near(front.direction, T.block<3, 1>(0, 0))));
    QVERIFY((near(front.view_up, T.block<3, 1>(0, 2))));
    const auto top = preset_direction(ViewPreset::kTop, T);
    QVERIFY((near(top.direction, -T.block<3, 1>(0, 2))));
    const auto side = preset_direction(ViewPreset::kSide, T);
    QVERIFY((near(side.direction, T.block<3, 1>(0, 1))));
    for (const auto& v : {cam, front, top, side})
      QVERIFY(std::abs(v.direction.dot(v.view_up)) < 1e-9);
  }

  void fitViewSeesEveryPointWithTheMargin() {
    const Eigen::Matrix4d T = facing_front({0.2, -0.1, 1.5});
    const auto corners = box_corners(T, 0.8, 0.3, 0.05);
    const std::vector<Eigen::Vector3d> points(corners.begin(), corners.end());
    const ViewDirection view = preset_direction(ViewPreset::kFront, T);
    const double angle = 30.0, aspect = 4.0 / 3.0, margin = 1.5;
    const CameraPose pose = fit_view(view, points, angle, aspect, margin);
    const Eigen::Vector3d dir = (pose.focal_point - pose.position).normalized();
    QVERIFY(near(dir, view.direction, 1e-9));
    QVERIFY(near(pose.view_up, view.view_up, 1e-9));
    // Every corner inside the frustum; the widest one at 1 / margin of the half width.
    const Eigen::Vector3d right = dir.cross(pose.view_up);
    const double tan_v = std::tan(angle / 2 * std::numbers::pi / 180), tan_h = tan_v * aspect;
    double widest = 0.0;
    for (const auto& p : points) {
      const Eigen::Vector3d q = p - pose.position;
      const double z = q.dot(dir);
      QVERIFY(z > 0);
      QVERIFY(std::abs(q.dot(right)) / z <= tan_h + 1e-9);
      QVERIFY(std::abs(q.dot(pose.view_up)) / z <= tan_v + 1e-9);
      widest = std::max(widest, std::abs(q.dot(right)) / z / tan_h);
    }
    QVERIFY(std::abs(widest - 1.0 / margin) < 0.02);
    // The box is centred across the view.
    QVERIFY(std::abs((T.block<3, 1>(0, 3) - pose.position).dot(right)) < 1e-9);
  }

  void cameraProjectionParameters() {
    const auto in = l515();
    QVERIFY(std::abs(camera_view_angle_deg(in) -
                     2 * std::atan(240.0 / 610.0) * 180 / std::numbers::pi) < 1e-9);
    recording::CameraIntrinsics centred = in;
    centred.cx = 319.5;
    centred.cy = 239.5;
    QVERIFY(camera_window_center(centred).norm() < 1e-12);
    const Eigen::Vector2d wc = camera_window_center(in);
    QVERIFY(wc.x() > 0);  // principal point left of centre: the axis shifts left (NDC -wc)
    QVERIFY(wc.y() > 0);  // below the centre in the image: lower on screen
  }

  void cloudHasOnePointPerPixelWithDepth() {
    recording::CameraIntrinsics in;
    in.width = 4;
    in.height = 3;
    in.fx = in.fy = 2.0;
    in.cx = 1.5;
    in.cy = 1.0;
    recording::Frame f;
    f.width = 4;
    f.height = 3;
    f.depth.assign(12, 4000);  // 1 m at 0.25 mm
    f.depth[5] = 0;
    f.rgb.resize(36);
    for (int i = 0; i < 36; ++i) f.rgb[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i);
    Cloud cloud;
    frame_to_cloud(f, in, 0.00025, cloud);
    QCOMPARE(cloud.size(), std::size_t{11});
    // Pixel (u, v) = (3, 2) is the last point: x = (3 - 1.5) / 2, y = (2 - 1) / 2, z = 1.
    QCOMPARE(cloud.xyz[30], 0.75f);
    QCOMPARE(cloud.xyz[31], 0.5f);
    QCOMPARE(cloud.xyz[32], 1.0f);
    QCOMPARE(int(cloud.rgb[30]), 33);
    // Pixel 6 (after the hole at 5) is point 5.
    QCOMPARE(int(cloud.rgb[15]), 18);
    f.depth.pop_back();
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, frame_to_cloud(f, in, 0.00025, cloud));
  }
};

QTEST_APPLESS_MAIN(TestModelViewGeometry)
#include "test_model_view_geometry.moc"
