#include "core/sim/render/raycaster.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>

namespace drawerbench::sim::render {

struct Raycaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<unsigned> mesh_of_geometry;

  Impl() {
    device = rtcNewDevice("threads=1");  // we parallelise the rows ourselves
    if (!device) {
      throw std::runtime_error("Embree: cannot create a device (error " +
                               std::to_string(rtcGetDeviceError(nullptr)) + ")");
    }
  }
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }
};

Raycaster::Raycaster() : impl_(std::make_unique<Impl>()) { set_meshes({}); }
Raycaster::~Raycaster() = default;

void Raycaster::set_meshes(std::vector<TriangleMesh> meshes) {
  meshes_ = std::move(meshes);
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_LOW);
  impl_->mesh_of_geometry.clear();
  for (unsigned i = 0; i < meshes_.size(); ++i) {
    const TriangleMesh& m = meshes_[i];
    if (m.triangles.empty()) continue;
    RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.vertices.size()));
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
      vb[3 * v] = m.vertices[v].x();
      vb[3 * v + 1] = m.vertices[v].y();
      vb[3 * v + 2] = m.vertices[v].z();
    }
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), m.triangles.size()));
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
      for (int c = 0; c < 3; ++c) {
        const std::uint32_t idx = m.triangles[t][static_cast<std::size_t>(c)];
        if (idx >= m.vertices.size()) {
          rtcReleaseGeometry(g);
          throw std::invalid_argument("mesh \"" + m.name + "\": triangle " + std::to_string(t) +
                                      " uses vertex " + std::to_string(idx) + " of " +
                                      std::to_string(m.vertices.size()));
        }
        ib[3 * t + static_cast<std::size_t>(c)] = idx;
      }
    }
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(impl_->scene, g);
    rtcReleaseGeometry(g);
    if (impl_->mesh_of_geometry.size() <= id) impl_->mesh_of_geometry.resize(id + 1);
    impl_->mesh_of_geometry[id] = i;
  }
  rtcCommitScene(impl_->scene);
}

IdealFrame Raycaster::render(const Eigen::Isometry3d& T_W_C, const Intrinsics& k) const {
  IdealFrame f;
  render_into(T_W_C, k, f);
  return f;
}

void Raycaster::render_into(const Eigen::Isometry3d& T_W_C, const Intrinsics& k,
                            IdealFrame& f) const {
  if (k.width <= 0 || k.height <= 0 || k.width > 8192 || k.height > 8192 || !(k.fx > 0) ||
      !(k.fy > 0)) {
    throw std::invalid_argument("Raycaster::render: bad intrinsics");
  }
  f.width = k.width;
  f.height = k.height;
  const auto n = static_cast<std::size_t>(k.width) * static_cast<std::size_t>(k.height);
  // Every pixel is written below (misses too): resize without filling.
  f.depth_m.resize(n);
  f.label.resize(n);
  f.albedo.resize(n);
  f.ir_reflectivity.resize(n);
  f.cos_incidence.resize(n);
  const Eigen::Matrix3f r = T_W_C.linear().cast<float>();
  const Eigen::Vector3f o = T_W_C.translation().cast<float>();
  const auto fx = static_cast<float>(k.fx), fy = static_cast<float>(k.fy);
  const auto cx = static_cast<float>(k.cx), cy = static_cast<float>(k.cy);
  const int tiles_x = (k.width + 3) / 4;
  const int tile_rows = (k.height + 3) / 4;

  const auto work = [&](int row_begin, int row_end) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    for (int ty = row_begin; ty < row_end; ++ty) {
      for (int tx = 0; tx < tiles_x; ++tx) {
        for (int i = 0; i < 16; ++i) {
          const int u = tx * 4 + (i & 3), v = ty * 4 + (i >> 2);
          valid[i] = (u < k.width && v < k.height) ? -1 : 0;
          // Ray through the pixel's centre; unit z in the camera frame, so t is the depth.
          const Eigen::Vector3f d_c((static_cast<float>(u) - cx) / fx,
                                    (static_cast<float>(v) - cy) / fy, 1.0f);
          const Eigen::Vector3f d = r * d_c;
          rh.ray.org_x[i] = o.x();
          rh.ray.org_y[i] = o.y();
          rh.ray.org_z[i] = o.z();
          rh.ray.dir_x[i] = d.x();
          rh.ray.dir_y[i] = d.y();
          rh.ray.dir_z[i] = d.z();
          rh.ray.tnear[i] = 0.0f;
          rh.ray.tfar[i] = std::numeric_limits<float>::infinity();
          rh.ray.time[i] = 0.0f;
          rh.ray.mask[i] = 0xFFFFFFFFU;
          rh.ray.id[i] = 0;
          rh.ray.flags[i] = 0;
          rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(valid, impl_->scene, &context, &rh);
        for (int i = 0; i < 16; ++i) {
          if (!valid[i]) continue;
          const int u = tx * 4 + (i & 3), v = ty * 4 + (i >> 2);
          const std::size_t p = static_cast<std::size_t>(v) * static_cast<std::size_t>(k.width) +
                                static_cast<std::size_t>(u);
          if (rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) {
            f.depth_m[p] = 0.0f;
            f.label[p] = 0U;
            f.albedo[p].setZero();
            f.ir_reflectivity[p] = 0.0f;
            f.cos_incidence[p] = 0.0f;
            continue;
          }
          const TriangleMesh& m = meshes_[impl_->mesh_of_geometry[rh.hit.geomID[i]]];
          f.depth_m[p] = rh.ray.tfar[i];
          f.label[p] = m.label;
          if (m.texture && m.uv.size() == m.vertices.size()) {
            // Barycentric (u, v) of the hit on triangle primID: uv = (1-u-v) uv0 + u uv1 + v uv2.
            const auto& tri = m.triangles[rh.hit.primID[i]];
            const float bu = rh.hit.u[i], bv = rh.hit.v[i];
            const Eigen::Vector2f uv =
                (1.0f - bu - bv) * m.uv[tri[0]] + bu * m.uv[tri[1]] + bv * m.uv[tri[2]];
            f.albedo[p] = m.texture->at(uv.x(), uv.y());
          } else {
            f.albedo[p] = m.material.albedo;
          }
          f.ir_reflectivity[p] = m.material.ir_reflectivity;
          const Eigen::Vector3f ng(rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]);
          const Eigen::Vector3f d(rh.ray.dir_x[i], rh.ray.dir_y[i], rh.ray.dir_z[i]);
          const float denom = ng.norm() * d.norm();
          f.cos_incidence[p] = denom > 0.0f ? std::abs(ng.dot(d)) / denom : 0.0f;
        }
      }
    }
  };
  const unsigned threads = std::max(1U, std::min(std::thread::hardware_concurrency(), 8U));
  std::vector<std::thread> pool;
  const int per = (tile_rows + static_cast<int>(threads) - 1) / static_cast<int>(threads);
  for (unsigned t = 1; t < threads; ++t) {
    const int b = static_cast<int>(t) * per, e = std::min(tile_rows, b + per);
    if (b < e) pool.emplace_back(work, b, e);
  }
  work(0, std::min(tile_rows, per));
  for (auto& th : pool) th.join();
}

}  // namespace drawerbench::sim::render
