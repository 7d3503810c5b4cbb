#pragma once

// The geometry of the 3D model view (ModelView) that does not need VTK or a display: box corners
// and edges, the camera frustum, the model's pose at a frame, hypothesis frames, colours by
// confidence, preset view directions and the point cloud of a frame. Everything is in the
// camera's optical frame C (x right, y down, z forward; metres), the frame the detector reports.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <utility>
#include <vector>

#include "core/recording/demonstration.hpp"
#include "core/vision/detector.hpp"

namespace drawerbench::widgets {

using Rgb = std::array<std::uint8_t, 3>;

// The 8 corners of a box around a front: S_A is the box's frame (origin at the front's centre),
// `width` along y_A, `height` along z_A, `depth` along x_A centred on the front (from -depth/2,
// towards the camera side, to +depth/2, into the cabinet). Corner i has
// x = (i & 4 ? +1 : -1) depth/2, y = (i & 1 ? +1 : -1) width/2, z = (i & 2 ? +1 : -1) height/2.
std::array<Eigen::Vector3d, 8> box_corners(const Eigen::Matrix4d& T_C_A, double width_m,
                                           double height_m, double depth_m);
// The 12 edges of box_corners() as corner index pairs.
const std::array<std::array<int, 2>, 12>& box_edges();
// The 6 faces of box_corners() as corner index quads, counter-clockwise seen from outside.
const std::array<std::array<int, 4>, 6>& box_faces();

// The camera frustum to `depth_m` along z: [0] the optical centre, then the image corners
// (u, v) = (0, 0), (width, 0), (width, height), (0, height) at that depth (pixel edges, so the
// frustum encloses every pixel).
std::array<Eigen::Vector3d, 5> frustum_points(const recording::CameraIntrinsics& in,
                                              double depth_m);

// The frame of a hypothesis' front: origin its centre, x = its normal (into the cabinet), z the
// in-plane direction closest to `up_C` (image up, -y of C, when up_C is parallel to the normal or
// zero), y = z x x: the canonical frame S_A of docs/formats.md for that front.
Eigen::Matrix4d hypothesis_frame(const vision::Hypothesis& h, const Eigen::Vector3d& up_C);

// The up direction for hypothesis frames: the chosen model's z_A, else image up (-y of C).
Eigen::Vector3d detection_up(const vision::DetectionResult& result);

// The chosen part's S_A at a frame's state: drawers moved by states_m[frame] along -x_A; doors
// turned by states_rad[frame] about the hinge, the free edge swinging towards -x_A (the
// detector's angle convention). Frames without a state, or unknown models, give T_C_A.
Eigen::Matrix4d model_pose_at_frame(const vision::DetectionResult& result, int frame);

// A door's hinge as a segment along the axis, centred on the front's extent along it and 10 cm
// longer; nullopt for drawers and doors without a hinge.
std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> hinge_segment(
    const vision::DetectionResult& result);

// Each hypothesis' score relative to the best (score / max score, clamped to 0..1; all 0 when
// no score is positive).
std::vector<double> relative_scores(const std::vector<vision::Hypothesis>& hypotheses);

// A colour ramp for confidence 0..1 (clamped): red (0) -> amber (0.5) -> green (1), bright
// enough to read on the view's dark background.
Rgb confidence_colour(double confidence);

// Fixed colours of the view (8-bit RGB).
inline constexpr Rgb kChosenBoxColour{20, 200, 255};  // the chosen model: cyan
inline constexpr Rgb kOpeningColour{255, 140, 30};    // the opening direction: orange
inline constexpr Rgb kHingeColour{255, 70, 200};      // a door's hinge: magenta
inline constexpr Rgb kFrustumColour{200, 205, 215};   // the camera frustum: light grey
inline constexpr Rgb kPathColour{255, 230, 60};       // the TCP path: yellow
inline constexpr Rgb kAxisColours[3] = {{235, 60, 60}, {70, 220, 90}, {70, 130, 255}};  // x y z

// Preset views. kCamera looks from the optical centre along +z with image up (-y) up, as the
// colour image does. kFront looks at the front along +x_A (from the cabinet's front), z_A up;
// kTop looks down along -z_A with x_A (into the cabinet) up on the screen; kSide looks along
// +y_A (from the front's right as seen from the front) with z_A up.
enum class ViewPreset { kCamera, kFront, kTop, kSide };

struct ViewDirection {
  Eigen::Vector3d direction;  // from the camera towards the focal point (unit)
  Eigen::Vector3d view_up;    // unit, perpendicular to direction
};
// `T_C_A`: the model's frame (with no model: identity rotated so that x_A = +z of C and
// z_A = -y of C, see scene_frame_without_model()).
ViewDirection preset_direction(ViewPreset preset, const Eigen::Matrix4d& T_C_A);
// The frame the presets use when there is no model: origin `centre_C`, x = +z of C, z = -y of C.
Eigen::Matrix4d scene_frame_without_model(const Eigen::Vector3d& centre_C);

// A camera looking along `view` that sees every point of `points` with `margin` (1: the
// outermost just touches the border, 1.5: the points fill two thirds) for a vertical view angle
// `view_angle_deg` and aspect `aspect` (width / height): the points' extent across the view is
// centred, and their nearest depth along the view is where the extent fits.
struct CameraPose {
  Eigen::Vector3d position, focal_point, view_up;
};
CameraPose fit_view(const ViewDirection& view, const std::vector<Eigen::Vector3d>& points,
                    double view_angle_deg, double aspect, double margin);

// VTK's view angle (vertical, degrees) and window centre (normalised -1..1) that make a
// perspective camera at the optical centre reproduce the image: the principal point of pixel
// (cx, cy) (pixel centres at integers, as in OpenCV) projects where the image has it.
double camera_view_angle_deg(const recording::CameraIntrinsics& in);
Eigen::Vector2d camera_window_center(const recording::CameraIntrinsics& in);

// A frame's point cloud: one point per pixel with depth (row-major order), xyz in C as float,
// the pixel's colour as RGB8.
struct Cloud {
  std::vector<float> xyz;         // 3 per point
  std::vector<std::uint8_t> rgb;  // 3 per point
  std::size_t size() const { return xyz.size() / 3; }
};
// Deprojects a frame (rgb and depth of in.width x in.height; depth units of depth_scale_m, 0 =
// none) into `out` (reusing its storage). Throws std::invalid_argument when the images do not
// match the intrinsics.
void frame_to_cloud(const recording::Frame& frame, const recording::CameraIntrinsics& in,
                    double depth_scale_m, Cloud& out);

// A demonstration's meta.json and its first frame, read and deprojected (any thread: a worker
// does this so that the GUI thread only uploads the cloud). InputError / std::exception naming
// the file on bad input, as ModelView::setDemonstration reports it.
struct PreparedDemonstration {
  std::filesystem::path dir;
  recording::DemonstrationMeta meta;
  recording::Frame first;
  Cloud cloud;
};
PreparedDemonstration prepare_demonstration(const std::filesystem::path& dir);

}  // namespace drawerbench::widgets
