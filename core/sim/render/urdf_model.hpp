#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/sim/render/mesh.hpp"

namespace drawerbench::sim::render {

// An articulated model from a URDF file with OBJ visuals, as PartNet-Mobility ships them
// (mobility.urdf next to textured_objs/*.obj): links with visual meshes, joints (fixed,
// prismatic, revolute, continuous) with origins, axes and limits. For the camera only: the
// meshes of every link at given joint positions.
class UrdfModel {
 public:
  struct Joint {
    std::string name;
    enum class Type { kFixed, kPrismatic, kRevolute, kContinuous } type = Type::kFixed;
    std::string parent, child;
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // parent link -> joint frame
    Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
    double lower = 0.0, upper = 0.0;
  };

  // Throws InputError naming the file (and the link or mesh) for unreadable URDF, a missing
  // mesh file, a geometry other than meshes, boxes, cylinders and spheres, or a bad scale.
  static UrdfModel load(const std::filesystem::path& urdf, double scale = 1.0);

  const std::vector<Joint>& joints() const { return joints_; }
  const Joint* joint(const std::string& name) const;
  // A link's visual geometry in the link frame (nullptr: no such link or no geometry).
  const TriangleMesh* link_mesh(const std::string& name) const;
  const std::string& root() const { return root_; }
  // Each link's pose in the model frame for the given joint positions (missing joints: 0;
  // values are clamped to the joint's limits).
  std::map<std::string, Eigen::Isometry3d> link_poses(
      const std::map<std::string, double>& positions) const;
  // One mesh per link with geometry, posed by `pose` * the link's pose; labels first_label,
  // first_label + 1, ... in link order, mesh names "<prefix>/<link>".
  std::vector<TriangleMesh> meshes(const Eigen::Isometry3d& pose,
                                   const std::map<std::string, double>& positions,
                                   std::uint32_t first_label, const std::string& prefix) const;

 private:
  struct Link {
    std::string name;
    TriangleMesh mesh;  // in the link frame, scaled
  };
  std::vector<Link> links_;
  std::vector<Joint> joints_;
  std::string root_;
  double scale_ = 1.0;
};

}  // namespace drawerbench::sim::render
