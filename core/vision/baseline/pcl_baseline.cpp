#include "core/vision/baseline/pcl_baseline.hpp"

#include <pcl/features/integral_image_normal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

namespace drawerbench::vision::baseline {

PlaneSegmentationResult segment_all_frames_pcl(const DepthSequence& sequence,
                                               const PlaneSegmentationOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  PlaneSegmentationResult result;
  const int w = sequence.width(), h = sequence.height();
  const auto& in = sequence.intrinsics;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (const auto& depth : sequence.depth_m) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    cloud->width = static_cast<std::uint32_t>(w);
    cloud->height = static_cast<std::uint32_t>(h);
    cloud->is_dense = false;
    cloud->points.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
    std::size_t valid = 0;
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const std::size_t i =
            static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
        pcl::PointXYZ& p = (*cloud)[i];
        const float z = depth[i];
        if (std::isfinite(z) && z > 0.0f) {
          p.x = static_cast<float>((u - in.cx) / in.fx) * z;
          p.y = static_cast<float>((v - in.cy) / in.fy) * z;
          p.z = z;
          ++valid;
        } else {
          p.x = p.y = p.z = nan;
        }
      }
    }
    pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
    pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setNormalEstimationMethod(ne.AVERAGE_3D_GRADIENT);
    ne.setMaxDepthChangeFactor(options.max_depth_change);
    ne.setNormalSmoothingSize(options.normal_smoothing_px);
    ne.setInputCloud(cloud);
    ne.compute(*normals);

    pcl::OrganizedMultiPlaneSegmentation<pcl::PointXYZ, pcl::Normal, pcl::Label> mps;
    mps.setMinInliers(options.min_inliers);
    mps.setAngularThreshold(options.angular_threshold_deg * std::numbers::pi / 180.0);
    mps.setDistanceThreshold(options.distance_threshold_m);
    mps.setMaximumCurvature(options.max_curvature);
    mps.setInputNormals(normals);
    mps.setInputCloud(cloud);
    std::vector<pcl::PlanarRegion<pcl::PointXYZ>,
                Eigen::aligned_allocator<pcl::PlanarRegion<pcl::PointXYZ>>>
        regions;
    mps.segmentAndRefine(regions);

    std::size_t largest = 0;
    for (const auto& r : regions) largest = std::max<std::size_t>(largest, r.getCount());
    result.planes_per_frame.push_back(static_cast<int>(regions.size()));
    result.largest_plane_fraction.push_back(
        valid > 0 ? static_cast<double>(largest) / static_cast<double>(valid) : 0.0);
    result.planes += static_cast<int>(regions.size());
    ++result.frames;
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace drawerbench::vision::baseline
