#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace drawerbench::sim::render {

// Surface appearance of a part: diffuse colour (linear RGB, 0..1) and whether the depth sensor
// sees it (infrared reflectivity; very dark or black surfaces return no depth on an L515).
struct Material {
  Eigen::Vector3f albedo{0.7f, 0.7f, 0.7f};
  float ir_reflectivity = 0.8f;  // 0..1; below the sensor's threshold: no depth
};

// A triangle mesh of one labelled part, in the frame it is posed in.
struct TriangleMesh {
  std::string name;
  std::uint32_t label = 0;  // ground-truth id written to the label image (0 = nothing)
  Material material;
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;

  void transform(const Eigen::Isometry3d& pose);  // in place
  void append(const TriangleMesh& other);         // same label and material
};

// A box centred at the pose's origin with the given full sizes (12 triangles, outward winding).
TriangleMesh box_mesh(const Eigen::Isometry3d& pose, const Eigen::Vector3d& size);
// A capsule between two points (a cylinder of `segments` sides with hemispherical caps).
TriangleMesh capsule_mesh(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                          int segments = 12);

// Reads a Wavefront OBJ file (v and f records; polygons are fanned into triangles; vt/vn indices
// and other records are ignored; negative indices count from the end). Throws InputError naming
// the file and line for malformed input or indices out of range.
TriangleMesh load_obj(const std::filesystem::path& path);

}  // namespace drawerbench::sim::render
