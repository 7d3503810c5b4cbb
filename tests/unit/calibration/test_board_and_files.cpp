// Boards and their printable files, detection, calibration files, the quality gate, viewpoint
// planning, and the workspace database.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/calibration/board.hpp"
#include "core/calibration/calibration_file.hpp"
#include "core/calibration/detection.hpp"
#include "core/calibration/intrinsics.hpp"
#include "core/calibration/viewpoints.hpp"
#include "core/common/input_error.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "core/workflow/workspace.hpp"

namespace drawerbench::calibration {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("drawerbench_calib_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string field_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.field();
  }
  return "<no error>";
}

TEST(Board, JsonDefaultsAndErrorsNameTheField) {
  const BoardConfig d = board_from_json(nlohmann::json::object(), "b.json");
  EXPECT_EQ(d.squares_x, 8);
  EXPECT_EQ(d.corner_count(), 35);
  const BoardConfig round = board_from_json(board_to_json(d), "b.json");
  EXPECT_EQ(round.dictionary, d.dictionary);
  EXPECT_EQ(field_of([] {
              board_from_json({{"square_m", 0.03}, {"marker_m", 0.04}}, "b.json");
            }),
            "marker_m");
  EXPECT_EQ(field_of([] {
              board_from_json({{"dictionary", "DICT_9X9_50"}}, "b.json");
            }),
            "dictionary");
  EXPECT_EQ(field_of([] {
              board_from_json({{"squares", {20, 20}}, {"dictionary", "DICT_4X4_50"}}, "b.json");
            }),
            "dictionary");  // 200 markers do not fit a 50-marker dictionary
  EXPECT_EQ(field_of([] { board_from_json({{"squares", {2, 7}}}, "b.json"); }), "squares[0]");
  EXPECT_EQ(field_of([] { board_from_json({{"sqaures", {5, 7}}}, "b.json"); }), "sqaures");
  EXPECT_EQ(field_of([] {
              board_from_json({{"type", "chessboard"}, {"squares", {8, 6}}}, "b.json");
            }),
            "squares");  // even x even looks the same turned round
  EXPECT_EQ(board_corners(d).size(), 35U);
}

TEST(Board, PrintableFilesAreAtTrueScale) {
  const fs::path dir = temp_dir("print");
  const BoardConfig b;  // 8 x 6 x 35 mm = 280 x 210 mm, plus 2 x 10 mm margin
  write_board_pdf(b, dir / "board.pdf", 600.0, 0.01);
  const std::string pdf = read_all(dir / "board.pdf");
  ASSERT_EQ(pdf.rfind("%PDF-1.4", 0), 0U);
  EXPECT_NE(pdf.find("%%EOF"), std::string::npos);
  // 300 mm = 850.39 pt, 230 mm = 651.97 pt. The squares are exact (827 px per 35 mm at 600 dpi);
  // the margin is rounded to whole pixels (236 px = 9.99 mm), hence the 0.2 pt tolerance.
  const auto media = pdf.find("/MediaBox [0 0 ");
  ASSERT_NE(media, std::string::npos);
  double w = 0, h = 0;
  std::istringstream(pdf.substr(media + 15)) >> w >> h;
  EXPECT_NEAR(w, 300.0 / 25.4 * 72.0, 0.2);
  EXPECT_NEAR(h, 230.0 / 25.4 * 72.0, 0.2);
  EXPECT_NE(pdf.find("print at 100 %"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "board.pdf.tmp"));

  write_board_png(b, dir / "board.png", 300.0, 0.01);
  const std::string png = read_all(dir / "board.png");
  const auto phys = png.find("pHYs");
  ASSERT_NE(phys, std::string::npos);
  const auto be32 = [&](std::size_t at) {
    return (static_cast<std::uint32_t>(static_cast<unsigned char>(png[at])) << 24) |
           (static_cast<std::uint32_t>(static_cast<unsigned char>(png[at + 1])) << 16) |
           (static_cast<std::uint32_t>(static_cast<unsigned char>(png[at + 2])) << 8) |
           static_cast<std::uint32_t>(static_cast<unsigned char>(png[at + 3]));
  };
  // 413 px per 35 mm square = 11800 px/m (about 299.7 dpi); unit byte 1 = metre.
  EXPECT_EQ(be32(phys + 4), 11800U);
  EXPECT_EQ(png[phys + 12], 1);
  // The file reads back as an image in which the whole board is found.
  const GreyImage back = read_grey_image((dir / "board.png").string());
  EXPECT_EQ(back.width, 8 * 413 + 2 * 118);
  GreyImage small = render_board(b, 60.0, 0.01);
  const BoardDetection d = detect_board(b, small);
  EXPECT_TRUE(d.usable()) << d.problem;
  EXPECT_EQ(d.size(), 35U);
  EXPECT_EQ(d.markers, 24);
  EXPECT_THROW(write_board_pdf(b, dir / "no" / "such" / "board.pdf"), InputError);
  EXPECT_THROW(render_board(b, 10.0, 0.01), InputError);
  fs::remove_all(dir);
}

TEST(Board, DetectionSaysWhyWhenTheBoardIsMissingOrCut) {
  const BoardConfig b;
  const GreyImage full = render_board(b, 60.0, 0.01);
  GreyImage blank{full.width, full.height, std::vector<std::uint8_t>(full.pixels.size(), 200)};
  EXPECT_NE(detect_board(b, blank).problem.find("board not found"), std::string::npos);
  // Only a strip of the board: one row of markers at most.
  GreyImage strip = full;
  for (int y = 0; y < strip.height; ++y) {
    if (y > strip.height / 7) {
      std::fill(strip.pixels.begin() + static_cast<std::ptrdiff_t>(y) * strip.width,
                strip.pixels.begin() + static_cast<std::ptrdiff_t>(y + 1) * strip.width, 255);
    }
  }
  const BoardDetection cut = detect_board(b, strip);
  EXPECT_FALSE(cut.usable());
  EXPECT_FALSE(cut.problem.empty());
  const GreyImage empty;
  EXPECT_EQ(detect_board(b, empty).problem, "empty or malformed image");
  EXPECT_THROW(read_grey_image("/nonexistent/board.png"), InputError);
}

TEST(Board, AChessboardIsTheFallback) {
  BoardConfig b;
  b.type = BoardConfig::Type::kChessboard;
  b.squares_x = 9;
  b.squares_y = 6;
  b.square_m = 0.03;
  validate_board(b, "b.json");
  const BoardDetection d = detect_board(b, render_board(b, 60.0, 0.01));
  ASSERT_TRUE(d.usable()) << d.problem;
  EXPECT_EQ(d.size(), 40U);  // 8 x 5 inner corners
  // Neighbouring corners lie one square apart in the image (60 dpi: 71 px per 30 mm square).
  EXPECT_NEAR((d.image_points[1] - d.image_points[0]).norm(), 71.0, 1.0);
}

TEST(Intrinsics, RecoversTheCameraAndFlagsAnOutlierView) {
  CameraIntrinsics truth;
  truth.width = 640;
  truth.height = 480;
  truth.fx = 606.8;
  truth.fy = 607.2;
  truth.cx = 319.8;
  truth.cy = 236.5;
  const BoardConfig b;
  const auto corners = board_corners(b);
  std::vector<BoardDetection> views;
  for (int v = 0; v < 12; ++v) {
    // The board 0.45-0.6 m away, tilted about both axes, moved around the image.
    const double a = 0.5 * std::sin(1.3 * v), c = 0.5 * std::cos(0.9 * v);
    const Eigen::Isometry3d T_C_board =
        Eigen::Translation3d(-0.14 + 0.08 * std::sin(2.1 * v), -0.1 + 0.06 * std::cos(1.7 * v),
                             0.45 + 0.012 * v) *
        Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()) *
        Eigen::AngleAxisd(c, Eigen::Vector3d::UnitY());
    BoardDetection d;
    for (std::size_t i = 0; i < corners.size(); ++i) {
      d.ids.push_back(static_cast<int>(i));
      d.object_points.push_back(corners[i]);
      Eigen::Vector2d uv = truth.project(T_C_board * corners[i]);
      if (v == 5)
        uv += Eigen::Vector2d(i % 2 == 0 ? 2.5 : -2.5, i % 3 == 0 ? 2.5 : -2.0);  // a bad view
      d.image_points.push_back(uv);
    }
    views.push_back(d);
  }
  const IntrinsicsCalibration cal = calibrate_intrinsics(b, views, 640, 480);
  ASSERT_EQ(cal.outliers.size(), 1U);
  EXPECT_EQ(cal.outliers[0], 5U);
  EXPECT_EQ(cal.used.size(), 11U);
  EXPECT_NEAR(cal.intrinsics.fx, truth.fx, 0.5);
  EXPECT_NEAR(cal.intrinsics.cy, truth.cy, 0.5);
  EXPECT_LT(cal.rms_px, 0.01);
  EXPECT_GT(cal.per_view_px[5], 1.0);
  // Too few views is an error that names the views.
  views.resize(3);
  EXPECT_THROW(calibrate_intrinsics(b, views, 640, 480), InputError);
}

CalibrationFile complete_file() {
  CalibrationFile f;
  CameraIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = k.fy = 600;
  k.cx = 320;
  k.cy = 240;
  f.camera = k;
  f.board = BoardConfig{};
  CalibrationFile::HandEye h;
  h.T_T_C =
      Eigen::Translation3d(-0.06, 0.06, 0.06) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ());
  h.method = "refined";
  h.initial_method = "PARK";
  h.reprojection_px = 0.3;
  h.samples = 15;
  h.sigma_translation_m = 0.0002;
  h.sigma_rotation_deg = 0.02;
  f.hand_eye = h;
  f.tcp_to_gripper =
      CalibrationFile::TcpToGripper{Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.28)), "entered"};
  return f;
}

TEST(CalibrationFile, RoundTripAndVersioning) {
  const fs::path dir = temp_dir("file");
  write_calibration(complete_file(), dir / "c.json");
  const CalibrationFile back = read_calibration(dir / "c.json");
  EXPECT_FALSE(back.created_utc.empty());
  ASSERT_TRUE(back.hand_eye && back.camera && back.tcp_to_gripper && back.board);
  EXPECT_TRUE(back.hand_eye->T_T_C.isApprox(complete_file().hand_eye->T_T_C, 1e-15));
  EXPECT_EQ(back.hand_eye->samples, 15U);
  EXPECT_TRUE(calibration_problems(&back).empty());

  nlohmann::json j = calibration_to_json(back);
  j["version"] = 2;
  EXPECT_EQ(field_of([&] { calibration_from_json(j, "c.json"); }), "version");
  j["version"] = 1;
  j["format"] = "drawerbench-demonstration";
  EXPECT_EQ(field_of([&] { calibration_from_json(j, "c.json"); }), "format");
  j["format"] = "drawerbench-calibration";
  j["hand_eye"]["T_T_C"]["matrix"][0][0] = 2.0;  // not a rotation
  EXPECT_EQ(field_of([&] { calibration_from_json(j, "c.json"); }).rfind("hand_eye.T_T_C", 0), 0U);
  j = calibration_to_json(back);
  j["camera"]["fx"] = -1;
  EXPECT_EQ(field_of([&] { calibration_from_json(j, "c.json"); }), "camera.fx");
  fs::remove_all(dir);
}

TEST(CalibrationFile, TheQualityGateSaysWhyACalibrationMayNotBeUsed) {
  const auto none = calibration_problems(nullptr);
  ASSERT_EQ(none.size(), 1U);
  EXPECT_NE(none[0].find("no calibration"), std::string::npos);
  CalibrationFile f = complete_file();
  f.hand_eye->reprojection_px = 2.5;
  f.hand_eye->samples = 4;
  f.tcp_to_gripper.reset();
  const auto p = calibration_problems(&f);
  ASSERT_EQ(p.size(), 3U);
  EXPECT_NE(p[0].find("2.500 px is above 1.000 px"), std::string::npos) << p[0];
  EXPECT_NE(p[1].find("4 samples"), std::string::npos) << p[1];
  EXPECT_NE(p[2].find("T_T_G"), std::string::npos) << p[2];
  CalibrationFile no_he = complete_file();
  no_he.hand_eye.reset();
  EXPECT_NE(calibration_problems(&no_he)[0].find("calibrate handeye"), std::string::npos);
}

TEST(Viewpoints, PlannedViewpointsAreReachableCollisionFreeAndShowTheBoard) {
  const auto& model = kinematics::builtin_robot_model("ur5");
  const kinematics::Joints q0{-1.267719, -1.646467, 0.902003, 0.408454, -1.283725, -0.686827};
  const Eigen::Isometry3d T_T_C = Eigen::Translation3d(-0.06, 0.06, 0.06) *
                                  Eigen::AngleAxisd(-3.0 * M_PI / 4.0, Eigen::Vector3d::UnitZ());
  const Eigen::Isometry3d T_B_C = kinematics::forward_kinematics(model, q0) * T_T_C;
  const BoardConfig b;
  const Eigen::Isometry3d T_B_board =
      T_B_C * Eigen::Translation3d(-b.width_m() / 2, b.height_m() / 2, 0.5) *
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
  CameraIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = k.fy = 607;
  k.cx = 320;
  k.cy = 240;
  WorkcellModel cell;
  cell.tool_spheres = {{Eigen::Vector3d(0, 0, 0.02), 0.055},
                       {Eigen::Vector3d(0, 0, 0.12), 0.07},
                       {T_T_C.translation(), 0.05}};
  cell.self_spheres = {{T_T_C.translation(), 0.05}};
  cell.floor_z_m = -0.05;
  ViewpointOptions o;
  o.count = 10;
  const ViewpointPlan plan = plan_viewpoints(model, q0, T_B_board, T_T_C, T_B_C, b, k, cell, o);
  ASSERT_EQ(plan.viewpoints.size(), 10U);
  for (const auto& v : plan.viewpoints) {
    const Eigen::Isometry3d fk = kinematics::forward_kinematics(model, v.q);
    EXPECT_LT((fk.translation() - v.T_B_T.translation()).norm(), 1e-6);
    EXPECT_TRUE(collision_reason(model, v.q, cell).empty());
    EXPECT_TRUE(kinematics::within_limits(model, v.q));
    EXPECT_GE(v.tilt_deg, o.min_tilt_deg - 1e-9);
    EXPECT_LE(v.tilt_deg, o.max_tilt_deg + 1e-9);
  }
  // A wall across the space the camera would move in: candidates are refused, with the reason.
  WorkcellModel walled = cell;
  walled.obstacles.push_back(
      {"wall", T_B_board * Eigen::Translation3d(0.14, 0.105, 0.45) * Eigen::Isometry3d::Identity(),
       Eigen::Vector3d(3.0, 3.0, 0.1)});
  const ViewpointPlan blocked =
      plan_viewpoints(model, q0, T_B_board, T_T_C, T_B_C, b, k, walled, o);
  EXPECT_LT(blocked.viewpoints.size(), plan.viewpoints.size());
  bool named = false;
  for (const auto& r : blocked.rejections) named = named || r.find("wall") != std::string::npos;
  EXPECT_TRUE(named);
}

TEST(Workspace, CalibrationsAreRecordedAndSurviveReopening) {
  const fs::path dir = temp_dir("ws");
  {
    workflow::Workspace ws(dir);
    workflow::Workspace::CalibrationRow r;
    r.created_utc = "2026-12-14T06:00:00Z";
    r.file = "calibration/a.json";
    r.method = "refined";
    r.reprojection_px = 0.3;
    r.samples = 15;
    r.usable = true;
    EXPECT_EQ(ws.add_calibration(r), 1);
    r.file = "calibration/b.json";
    r.usable = false;
    r.problems = "too few samples\n";
    EXPECT_EQ(ws.add_calibration(r), 2);
  }
  workflow::Workspace again(dir);
  const auto rows = again.calibrations();
  ASSERT_EQ(rows.size(), 2U);
  EXPECT_EQ(rows[1].problems, "too few samples\n");
  ASSERT_TRUE(again.latest_usable_calibration());
  EXPECT_EQ(again.latest_usable_calibration()->file, "calibration/a.json");
  // A file in the way of the folder is refused clearly.
  std::ofstream(dir / "not_a_folder") << "x";
  EXPECT_THROW(workflow::Workspace(dir / "not_a_folder"), InputError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace drawerbench::calibration
