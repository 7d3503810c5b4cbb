// URDF models in the PartNet-Mobility layout (mobility.urdf + OBJ meshes): loaded, articulated,
// rendered.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/common/input_error.hpp"
#include "core/sim/render/raycaster.hpp"
#include "core/sim/render/urdf_model.hpp"

namespace drawerbench::sim::render {
namespace {

namespace fs = std::filesystem;

// A unit cube OBJ centred at the origin.
void write_cube(const fs::path& path) {
  std::ofstream f(path);
  for (int i = 0; i < 8; ++i) {
    f << "v " << ((i & 1) ? 0.5 : -0.5) << " " << ((i & 2) ? 0.5 : -0.5) << " "
      << ((i & 4) ? 0.5 : -0.5) << "\n";
  }
  f << "f 1 5 7 3\nf 2 4 8 6\nf 1 2 6 5\nf 3 7 8 4\nf 1 3 4 2\nf 5 6 8 7\n";
}

fs::path make_model(const std::string& mesh_name = "textured_objs/cube.obj") {
  const fs::path dir = fs::temp_directory_path() / ("urdf_test_" + std::to_string(::getpid()));
  fs::create_directories(dir / "textured_objs");
  write_cube(dir / "textured_objs" / "cube.obj");
  // A carcass and a drawer front that slides along +z (towards a camera looking along -z).
  std::ofstream(dir / "mobility.urdf")
      << R"(<?xml version="1.0"?>
<robot name="cabinet">
  <link name="base"/>
  <link name="link_0">
    <visual><origin xyz="0 0 -0.3"/><geometry><mesh filename=")"
      << mesh_name << R"(" scale="0.6 0.6 0.4"/></geometry></visual>
  </link>
  <link name="link_1">
    <visual><origin xyz="0 0 0"/><geometry><box size="0.4 0.2 0.02"/></geometry></visual>
  </link>
  <joint name="joint_0" type="fixed"><parent link="base"/><child link="link_0"/></joint>
  <joint name="joint_1" type="prismatic">
    <parent link="link_0"/><child link="link_1"/>
    <origin xyz="0 0 0.31"/><axis xyz="0 0 1"/><limit lower="0" upper="0.3"/>
  </joint>
</robot>
)";
  return dir;
}

TEST(Urdf, ArticulatedModelsRenderAtTheirJointPositions) {
  const fs::path dir = make_model();
  const UrdfModel model = UrdfModel::load(dir / "mobility.urdf");
  ASSERT_EQ(model.joints().size(), 2U);
  // Camera 1 m above the model looking down (-z in the model frame).
  Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();
  T_W_C.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T_W_C.translation() = Eigen::Vector3d(0, 0, 1.0);
  const auto depth_at_centre = [&](double q) {
    Raycaster rc;
    rc.set_meshes(model.meshes(Eigen::Isometry3d::Identity(), {{"joint_1", q}}, 1, "cabinet"));
    return rc.render(T_W_C, {}).depth_m[240 * 640 + 320];
  };
  // Front top face at z = 0.31 + 0.01: 0.68 m from the camera; opened 0.2: 0.48 m.
  EXPECT_NEAR(depth_at_centre(0.0), 0.68, 1e-4);
  EXPECT_NEAR(depth_at_centre(0.2), 0.48, 1e-4);
  EXPECT_NEAR(depth_at_centre(0.9), 0.38, 1e-4);  // clamped to the 0.3 m limit
  const auto meshes = model.meshes(Eigen::Isometry3d::Identity(), {}, 10, "cabinet");
  ASSERT_EQ(meshes.size(), 2U);
  EXPECT_EQ(meshes[0].name, "cabinet/link_0");
  EXPECT_EQ(meshes[1].label, 11U);
  fs::remove_all(dir);
}

TEST(Urdf, BrokenModelsNameTheFile) {
  const fs::path dir = make_model("textured_objs/missing.obj");
  try {
    UrdfModel::load(dir / "mobility.urdf");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.obj"), std::string::npos) << e.what();
  }
  EXPECT_THROW(UrdfModel::load(dir / "nope.urdf"), InputError);
  std::ofstream(dir / "bad.urdf") << "<robot name='x'><joint name='j' type='fixed'>"
                                     "<parent link='a'/><child link='b'/></joint></robot>";
  EXPECT_THROW(UrdfModel::load(dir / "bad.urdf"), InputError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace drawerbench::sim::render
