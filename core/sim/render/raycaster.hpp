#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/sim/render/mesh.hpp"

namespace drawerbench::sim::render {

// Pinhole intrinsics of a colour-aligned depth image (pixels; optical frame: x right, y down,
// z forward).
struct Intrinsics {
  int width = 640;
  int height = 480;
  double fx = 606.77, fy = 607.19, cx = 319.81, cy = 236.51;  // a published L515 unit
  static Intrinsics l515_640x480() { return {}; }
};

// What the camera would see without sensor effects: per pixel the depth along the optical axis
// (z, metres; 0 = no hit), the part label, the surface's albedo, IR reflectivity and the cosine
// of the incidence angle (1 = facing the camera).
struct IdealFrame {
  int width = 0, height = 0;
  std::vector<float> depth_m;
  std::vector<std::uint32_t> label;
  std::vector<Eigen::Vector3f> albedo;
  std::vector<float> ir_reflectivity;
  std::vector<float> cos_incidence;
};

// Embree ray casting of triangle meshes: one ray per pixel centre, in 4x4 packets over all
// cores. Meshes are given in the world frame; set_meshes() replaces them (the scene is rebuilt:
// the cell's scenes have a few thousand triangles at most).
class Raycaster {
 public:
  Raycaster();
  ~Raycaster();
  Raycaster(const Raycaster&) = delete;
  Raycaster& operator=(const Raycaster&) = delete;

  void set_meshes(std::vector<TriangleMesh> meshes);
  const std::vector<TriangleMesh>& meshes() const { return meshes_; }
  // T_W_C: the camera's optical frame in the world frame.
  IdealFrame render(const Eigen::Isometry3d& T_W_C, const Intrinsics& k) const;
  // The same into an existing frame (its buffers are reused: no allocation once sized).
  void render_into(const Eigen::Isometry3d& T_W_C, const Intrinsics& k, IdealFrame& out) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  std::vector<TriangleMesh> meshes_;
};

}  // namespace drawerbench::sim::render
