#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/common/input_error.hpp"
#include "core/sim/render/mesh.hpp"
#include "core/sim/render/raycaster.hpp"
#include "core/sim/render/sensor_model.hpp"

namespace drawerbench::sim::render {
namespace {

// A 4 x 4 m wall whose near face is the plane z = distance in the camera frame.
TriangleMesh wall(double distance, const Eigen::Isometry3d& tilt = Eigen::Isometry3d::Identity()) {
  TriangleMesh m = box_mesh(
      tilt * Eigen::Translation3d(0.0, 0.0, distance + 0.05) * Eigen::Isometry3d::Identity(),
      Eigen::Vector3d(4.0, 4.0, 0.1));
  m.name = "wall";
  m.label = 7;
  return m;
}

TEST(Raycaster, DepthOfAFacingPlaneIsExact) {
  Raycaster rc;
  rc.set_meshes({wall(1.234)});
  const Intrinsics k;
  const IdealFrame f = rc.render(Eigen::Isometry3d::Identity(), k);
  ASSERT_EQ(f.depth_m.size(), 640U * 480U);
  double worst = 0.0;
  for (std::size_t p = 0; p < f.depth_m.size(); ++p) {
    worst = std::max(worst, std::abs(f.depth_m[p] - 1.234));
    ASSERT_EQ(f.label[p], 7U);
  }
  EXPECT_LT(worst, 1e-4);  // 0.1 mm
  EXPECT_NEAR(f.cos_incidence[240 * 640 + 320], 1.0, 1e-3);
}

TEST(Raycaster, DepthOfATiltedPlaneMatchesTheRayPlaneIntersection) {
  Raycaster rc;
  // The plane through (0, 0, 1) with normal n, tilted 30 degrees about y.
  const Eigen::Isometry3d tilt = Eigen::Translation3d(0.0, 0.0, 1.0) *
                                 Eigen::AngleAxisd(0.5236, Eigen::Vector3d::UnitY()) *
                                 Eigen::Translation3d(0.0, 0.0, -1.0);
  rc.set_meshes({wall(1.0, tilt)});
  const Intrinsics k;
  const IdealFrame f = rc.render(Eigen::Isometry3d::Identity(), k);
  const Eigen::Vector3d n = tilt.linear() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d p0(0.0, 0.0, 1.0);
  double worst = 0.0;
  for (int v = 0; v < k.height; v += 7) {
    for (int u = 0; u < k.width; u += 7) {
      const Eigen::Vector3d d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const double t = n.dot(p0) / n.dot(d);  // z of the hit, since d.z = 1
      worst = std::max(worst, std::abs(f.depth_m[static_cast<std::size_t>(v * k.width + u)] - t));
    }
  }
  EXPECT_LT(worst, 1e-4);
}

TEST(Raycaster, NothingHitIsZeroAndTheCameraPoseIsUsed) {
  Raycaster rc;
  rc.set_meshes({wall(1.0)});
  // Turned around: the wall is behind the camera.
  const IdealFrame f =
      rc.render(Eigen::Isometry3d(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY())), {});
  for (float d : f.depth_m) ASSERT_EQ(d, 0.0f);
  for (auto l : f.label) ASSERT_EQ(l, 0U);
  // Moved back by 0.5 m.
  const IdealFrame g = rc.render(Eigen::Isometry3d(Eigen::Translation3d(0, 0, -0.5)), {});
  EXPECT_NEAR(g.depth_m[240 * 640 + 320], 1.5, 1e-4);
}

TEST(SensorModel, IdealModeOnlyQuantises) {
  Raycaster rc;
  rc.set_meshes({wall(0.8)});
  const IdealFrame f = rc.render(Eigen::Isometry3d::Identity(), {});
  DepthSensorModel dm;
  dm.enabled = false;
  ColourModel cm;
  cm.enabled = false;
  std::mt19937_64 rng(1);
  const auto out = apply_sensor(f, dm, cm, rng);
  ASSERT_TRUE(out);
  for (std::size_t p = 0; p < out->depth.size(); ++p) {
    ASSERT_NEAR(out->depth[p] * dm.depth_scale_m, f.depth_m[p], dm.depth_scale_m / 2 + 1e-7);
  }
}

TEST(SensorModel, NoiseGrowsWithDistanceLikeTheL515) {
  for (double z : {0.5, 1.0, 2.0}) {
    Raycaster rc;
    rc.set_meshes({wall(z)});
    const IdealFrame f = rc.render(Eigen::Isometry3d::Identity(), {});
    DepthSensorModel dm;
    std::mt19937_64 rng(3);
    double sum = 0, sum2 = 0;
    std::size_t n = 0;
    for (int frame = 0; frame < 5; ++frame) {
      const auto out = apply_sensor(f, dm, ColourModel{}, rng);
      ASSERT_TRUE(out);
      for (std::size_t p = 0; p < out->depth.size(); p += 13) {
        if (out->depth[p] == 0) continue;
        const double e = out->depth[p] * dm.depth_scale_m - z;
        sum += e;
        sum2 += e * e;
        ++n;
      }
    }
    const double mean = sum / n;
    const double sd = std::sqrt(sum2 / n - mean * mean);
    const double expected = dm.noise_base_m + dm.noise_per_m * z;
    EXPECT_NEAR(sd, expected, 0.25 * expected) << "at " << z << " m";
    EXPECT_LT(std::abs(mean), 0.2 * expected);
  }
}

TEST(SensorModel, DarkGrazingAndTooCloseSurfacesGiveNoDepth) {
  DepthSensorModel dm;
  std::mt19937_64 rng(5);
  {
    Raycaster rc;
    TriangleMesh dark = wall(1.0);
    dark.material.ir_reflectivity = 0.05f;
    rc.set_meshes({dark});
    const auto out = apply_sensor(rc.render(Eigen::Isometry3d::Identity(), {}), dm, {}, rng);
    for (auto d : out->depth) ASSERT_EQ(d, 0);
  }
  {
    Raycaster rc;
    rc.set_meshes({wall(0.15)});  // closer than the 0.25 m minimum range
    const auto out = apply_sensor(rc.render(Eigen::Isometry3d::Identity(), {}), dm, {}, rng);
    for (auto d : out->depth) ASSERT_EQ(d, 0);
  }
  {
    Raycaster rc;  // seen at 80 degrees incidence
    const Eigen::Isometry3d tilt = Eigen::Translation3d(0.0, 0.0, 1.0) *
                                   Eigen::AngleAxisd(1.396, Eigen::Vector3d::UnitY()) *
                                   Eigen::Translation3d(0.0, 0.0, -1.0);
    rc.set_meshes({wall(1.0, tilt)});
    const auto out = apply_sensor(rc.render(Eigen::Isometry3d::Identity(), {}), dm, {}, rng);
    EXPECT_EQ(out->depth[240 * 640 + 320], 0);
  }
  DepthSensorModel drops;
  drops.frame_drop_probability = 1.0;
  Raycaster rc;
  rc.set_meshes({wall(1.0)});
  EXPECT_FALSE(apply_sensor(rc.render(Eigen::Isometry3d::Identity(), {}), drops, {}, rng));
}

TEST(SensorModel, DepthEdgesGetMissingOrMixedPixels) {
  // A small box in front of the wall: a 0.4 m jump at its silhouette.
  Raycaster rc;
  TriangleMesh near =
      box_mesh(Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.65)), Eigen::Vector3d(0.2, 0.2, 0.1));
  near.label = 2;
  rc.set_meshes({wall(1.0), near});
  const IdealFrame f = rc.render(Eigen::Isometry3d::Identity(), {});
  std::mt19937_64 rng(9);
  const auto out = apply_sensor(f, DepthSensorModel{}, ColourModel{}, rng);
  int edge = 0, missing_or_mixed = 0;
  for (int v = 1; v < 479; ++v) {
    for (int u = 1; u < 639; ++u) {
      const std::size_t p = static_cast<std::size_t>(v * 640 + u);
      if (f.label[p] == f.label[p + 1]) continue;  // not at the silhouette
      ++edge;
      const double d = out->depth[p] * 0.00025;
      if (out->depth[p] == 0 || (d > 0.62 && d < 0.97)) ++missing_or_mixed;
    }
  }
  ASSERT_GT(edge, 50);
  EXPECT_GT(missing_or_mixed, edge / 3);
}

TEST(Mesh, ObjFilesLoadAndBadOnesNameTheLine) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("render_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "quad.obj")
      << "# a quad\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nvt 0 0\nf 1/1 2/1 3/1 4/1\n";
  const TriangleMesh m = load_obj(dir / "quad.obj");
  EXPECT_EQ(m.vertices.size(), 4U);
  EXPECT_EQ(m.triangles.size(), 2U);
  std::ofstream(dir / "bad.obj") << "v 0 0 0\nv 1 0 0\nf 1 2 9\n";
  try {
    load_obj(dir / "bad.obj");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "line 3");
    EXPECT_NE(e.problem().find("9"), std::string::npos);
  }
  EXPECT_THROW(load_obj(dir / "missing.obj"), InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace drawerbench::sim::render
