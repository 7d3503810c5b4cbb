#pragma once

// The baseline `drawerctl bench detect` compares the detector with: PCL's organized planar
// segmentation of every depth frame (IntegralImageNormalEstimation + OrganizedMultiPlane-
// Segmentation::segmentAndRefine), the usual first step of plane-based drawer detectors. PCL
// headers stay in pcl_baseline.cpp (target DrawerBench::visionbaseline).

#include <vector>

#include "core/vision/detector.hpp"

namespace drawerbench::vision::baseline {

// Settings that find planes in the L515 model's noise (../shared/reference/kinematics-sensors-
// perception.md: PCL's defaults of 2°
// and curvature 0.001 find nothing on noisy depth; 6° and 0.3 find walls and fronts whole).
struct PlaneSegmentationOptions {
  double angular_threshold_deg = 6.0;  // normals of neighbours in one plane
  double distance_threshold_m = 0.02;  // plane offsets of neighbours in one plane
  double max_curvature = 0.3;
  unsigned min_inliers = 1000;        // pixels per plane
  float max_depth_change = 0.02f;     // integral-image normals: depth-change factor
  float normal_smoothing_px = 10.0f;  // integral-image normals: smoothing window
};

struct PlaneSegmentationResult {
  int frames = 0;
  int planes = 0;                              // over all frames
  std::vector<int> planes_per_frame;           // one per frame
  std::vector<double> largest_plane_fraction;  // inliers of the largest plane / valid pixels
  double seconds = 0.0;                        // segmentation only (the sequence is already loaded)
};

// Segments every frame of the sequence (organized point cloud from the intrinsics; pixels without
// depth are NaN) with AVERAGE_3D_GRADIENT normals and OrganizedMultiPlaneSegmentation.
PlaneSegmentationResult segment_all_frames_pcl(const DepthSequence& sequence,
                                               const PlaneSegmentationOptions& options = {});

}  // namespace drawerbench::vision::baseline
