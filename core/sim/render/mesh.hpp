#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace drawerbench::sim::render {

// Surface appearance of a part: diffuse colour (linear RGB, 0..1) and whether the depth sensor
// sees it (infrared reflectivity; very dark or black surfaces return no depth on an L515).
struct Material {
  Eigen::Vector3f albedo{0.7f, 0.7f, 0.7f};
  float ir_reflectivity = 0.8f;  // 0..1; below the sensor's threshold: no depth
};

// An RGB texture (linear 0..1 per channel, row-major, row 0 at v = 0), sampled nearest.
struct Texture {
  int width = 0, height = 0;
  std::vector<Eigen::Vector3f> rgb;
  Eigen::Vector3f at(float u, float v) const;  // u, v in [0, 1]
};

// A triangle mesh of one labelled part, in the frame it is posed in.
struct TriangleMesh {
  std::string name;
  std::uint32_t label = 0;  // ground-truth id written to the label image (0 = nothing)
  Material material;
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  // Optional: texture coordinates per vertex and the texture that replaces the albedo.
  std::vector<Eigen::Vector2f> uv;
  std::shared_ptr<const Texture> texture;

  void transform(const Eigen::Isometry3d& pose);  // in place
  void append(const TriangleMesh& other);         // same label and material
};

// A box centred at the pose's origin with the given full sizes (12 triangles, outward winding).
TriangleMesh box_mesh(const Eigen::Isometry3d& pose, const Eigen::Vector3d& size);
// A capsule between two points (a cylinder of `segments` sides with hemispherical caps).
TriangleMesh capsule_mesh(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                          int segments = 12);

// A flat board (a textured rectangle of size_x x size_y metres in the pose's x-y plane, centred,
// facing +z and -z; uv (0,0) at the (-x, -y) corner).
TriangleMesh textured_plane(const Eigen::Isometry3d& pose, double size_x, double size_y,
                            std::shared_ptr<const Texture> texture);

// Calibration targets as printed boards (texture only; the geometry is textured_plane):
// a chessboard of squares_x x squares_y squares, and an OpenCV ChArUco board (the aruco
// dictionary by name, e.g. "DICT_5X5_100"). `pixels_per_square` sets the texture's resolution.
// Throws std::invalid_argument for bad sizes or an unknown dictionary.
std::shared_ptr<const Texture> chessboard_texture(int squares_x, int squares_y,
                                                  int pixels_per_square = 40);
std::shared_ptr<const Texture> charuco_texture(int squares_x, int squares_y, double square_m,
                                               double marker_m, const std::string& dictionary,
                                               int pixels_per_square = 80);

// Reads a Wavefront OBJ file (v and f records; polygons are fanned into triangles; vt/vn indices
// and other records are ignored; negative indices count from the end). Throws InputError naming
// the file and line for malformed input or indices out of range.
TriangleMesh load_obj(const std::filesystem::path& path);

}  // namespace drawerbench::sim::render
