// Depth registered into another camera (register_depth): a plane seen by a depth camera and
// by a colour camera of twice the resolution, 10 cm beside and 5 cm behind it, against the
// pinhole geometry computed here; the transforms' algebra; bad sizes.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "core/camera/registration.hpp"

namespace drawerbench::camera {
namespace {

recording::CameraIntrinsics camera(int w, int h, double f) {
  recording::CameraIntrinsics k;
  k.width = w;
  k.height = h;
  k.fx = k.fy = f;
  k.cx = (w - 1) / 2.0;
  k.cy = (h - 1) / 2.0;
  return k;
}

TEST(RegisterDepth, APlaneSeenFromABiggerCameraBesideIt) {
  const auto depth_k = camera(8, 6, 5.0), color_k = camera(16, 12, 10.0);
  const double scale = 0.00025;
  const std::vector<std::uint16_t> depth(8 * 6, 4000);  // 1 m everywhere
  RigidTransform color_from_depth;                      // p_c = p_d + (0.1, 0, 0.05)
  color_from_depth.t = {0.1, 0.0, 0.05};
  const auto out = register_depth(depth, depth_k, color_from_depth, color_k, scale);
  ASSERT_EQ(out.size(), 16u * 12u);
  int with_depth = 0;
  for (int b = 0; b < 12; ++b) {
    for (int a = 0; a < 16; ++a) {
      // The plane point this colour pixel sees, back in the depth camera's image.
      const double z_c = 1.05;
      const double x_d = (a - color_k.cx) / color_k.fx * z_c - 0.1;
      const double y_d = (b - color_k.cy) / color_k.fy * z_c;
      const double u_d = depth_k.fx * x_d + depth_k.cx, v_d = depth_k.fy * y_d + depth_k.cy;
      const bool inside = u_d >= -0.5 && u_d < 7.5 && v_d >= -0.5 && v_d < 5.5;
      const bool edge = std::abs(u_d + 0.5) < 0.05 || std::abs(u_d - 7.5) < 0.05 ||
                        std::abs(v_d + 0.5) < 0.05 || std::abs(v_d - 5.5) < 0.05;
      if (edge) continue;
      const std::uint16_t d = out[static_cast<std::size_t>(b) * 16 + a];
      if (inside) {
        EXPECT_EQ(d, 4200) << "colour pixel " << a << "," << b;  // 1.05 m
        ++with_depth;
      } else {
        EXPECT_EQ(d, 0) << "colour pixel " << a << "," << b;
      }
    }
  }
  EXPECT_GT(with_depth, 100);
}

TEST(RegisterDepth, TheNearestSurfaceWinsAndIdentityKeepsTheImage) {
  const auto k = camera(4, 3, 4.0);
  const std::vector<std::uint16_t> depth{4000, 4000, 8000, 8000, 4000, 0,
                                         8000, 8000, 4000, 4000, 8000, 8000};
  EXPECT_EQ(register_depth(depth, k, RigidTransform{}, k, 0.00025), depth);
  // One row: a pixel at 1 m, two at 2 m. Seen from 20 cm to the left, the near pixel's
  // footprint (0.3..1.3) and the far one's (0.9..1.9) both cover pixel 1: the near one wins.
  recording::CameraIntrinsics row;
  row.width = 3;
  row.height = 1;
  row.fx = row.fy = 4.0;
  row.cx = 1.0;
  row.cy = 0.0;
  RigidTransform shifted;
  shifted.t = {0.2, 0.0, 0.0};
  const auto out = register_depth({4000, 8000, 8000}, row, shifted, row, 0.00025);
  EXPECT_EQ(out[1], 4000);
  EXPECT_EQ(out[0], 0);     // nothing maps there any more
  EXPECT_EQ(out[2], 8000);  // the far pixel next to it
}

TEST(RegisterDepth, TransformAlgebra) {
  // 90 degrees about z, then a translation; composed with its inverse: identity.
  const RigidTransform T =
      rigid_from_quaternion(0.0, 0.0, std::sin(M_PI / 4), std::cos(M_PI / 4), 0.1, 0.2, 0.3);
  EXPECT_NEAR(T.R[1], -1.0, 1e-12);  // x' = -y
  EXPECT_NEAR(T.R[3], 1.0, 1e-12);   // y' = x
  const RigidTransform I = compose(T, inverse(T));
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(I.R[i], i % 4 == 0 ? 1.0 : 0.0, 1e-12);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(I.t[i], 0.0, 1e-12);
  EXPECT_THROW(rigid_from_quaternion(0, 0, 0, 0, 0, 0, 0), std::invalid_argument);
}

TEST(RegisterDepth, BadInput) {
  const auto k = camera(4, 3, 4.0);
  EXPECT_THROW(register_depth(std::vector<std::uint16_t>(5, 1), k, {}, k, 0.001),
               std::invalid_argument);
  auto bad = k;
  bad.fx = 0;
  EXPECT_THROW(register_depth(std::vector<std::uint16_t>(12, 1), bad, {}, k, 0.001),
               std::invalid_argument);
  EXPECT_THROW(register_depth(std::vector<std::uint16_t>(12, 1), k, {}, k, 0.0),
               std::invalid_argument);
}

}  // namespace
}  // namespace drawerbench::camera
