// drawerctl import: a recording from any camera source (our demonstrations, TUM RGB-D, ROS 1
// bags, live ROS topics) into a demonstration folder the detector reads.
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "app/drawerctl/cli_args.hpp"
#include "app/drawerctl/commands.hpp"
#include "app/session/camera_sources.hpp"
#include "core/camera/source_factory.hpp"
#include "core/common/input_error.hpp"

namespace drawerbench::cli {

namespace {

struct ImportOptions {
  std::string kind, path, out;
  std::size_t frames = 0;
  double tolerance_s = 0.02, timeout_s = 10.0;
  std::string associations, intrinsics, camera_name;
  std::string color_topic, depth_topic, info_topic;
  std::string capture_pose;  // x,y,z,rx,ry,rz for every frame (the robot's, at capture)
  std::string robot_host;    // or: each frame's pose from this robot's RTDE as it is recorded
  std::uint16_t robot_rtde_port = 30004;
  bool json = false;
};

int run_import(const ImportOptions& o) {
  camera::SourceSpec spec;
  spec.kind = o.kind;
  spec.path = o.path;
  spec.tolerance_s = o.tolerance_s;
  spec.timeout_s = o.timeout_s;
  spec.associations = o.associations;
  spec.intrinsics_file = o.intrinsics;
  spec.camera = o.camera_name;
  spec.color_topic = o.color_topic;
  spec.depth_topic = o.depth_topic;
  spec.info_topic = o.info_topic;
  if (!(o.tolerance_s > 0.0 && o.tolerance_s < 1.0)) {
    throw InputError("--tolerance", "", "value " + std::to_string(o.tolerance_s),
                     "use a pairing tolerance between 0 and 1 s (default 0.02)");
  }
  if (o.kind == "ros" && o.frames == 0) {
    throw InputError("--frames", "", "a live source needs a frame count",
                     "give --frames N (e.g. 30: three seconds at 10 fps)");
  }
  const std::unique_ptr<camera::CameraSource> source = camera::make_source(spec, "--");
  camera::RecordOptions ro;
  ro.frames = o.frames;
  ro.scenario = source->name();
  if (!o.capture_pose.empty() && !o.robot_host.empty()) {
    throw InputError("--capture-pose", "", "given together with --robot-host",
                     "give one: a fixed pose, or the robot to read each frame's pose from");
  }
  if (!o.robot_host.empty()) {
    ro.capture_pose = session::robot_capture_pose(o.robot_host, o.robot_rtde_port);
  }
  if (!o.capture_pose.empty()) {
    const auto pose = parse_array<6>(o.capture_pose, "--capture-pose", "0.1,-0.4,0.5,2.2,-2.2,0");
    ro.capture_pose = [pose](const camera::CameraFrame&) {
      camera::CapturePose p;
      p.tcp_pose = pose;
      return p;
    };
  }
  const camera::RecordResult r = camera::record_demonstration(*source, o.out, ro);
  if (o.json) {
    print_json({{"source", source->name()},
                {"kind", source->kind()},
                {"frames", r.frames},
                {"out", o.out},
                {"width", r.meta.intrinsics.width},
                {"height", r.meta.intrinsics.height},
                {"depth_scale_m", r.meta.depth_scale_m}});
  } else {
    std::cout << "imported " << r.frames << " frames from " << source->name() << " into " << o.out
              << " (" << r.meta.intrinsics.width << " x " << r.meta.intrinsics.height
              << ", depth scale " << r.meta.depth_scale_m << " m)\n";
  }
  return 0;
}

}  // namespace

void add_import_commands(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ImportOptions>();
  std::string kinds;
  for (const auto& k : camera::source_kinds()) kinds += (kinds.empty() ? "" : ", ") + k;
  auto* c = app.add_subcommand(
      "import", "record a demonstration from a camera source (" + kinds + ") for detect");
  c->add_option("--kind", o->kind, "the source: " + kinds)->required();
  c->add_option("--path", o->path, "the recording: a folder (demonstration, tum) or a .bag file");
  c->add_option("--out", o->out, "the demonstration folder to write (must not exist)")->required();
  c->add_option("--frames", o->frames, "frames to record (0: all of a recording)")
      ->capture_default_str();
  c->add_option("--tolerance", o->tolerance_s, "colour/depth pairing tolerance, s")
      ->capture_default_str();
  c->add_option("--associations", o->associations, "TUM: associations file");
  c->add_option("--intrinsics", o->intrinsics, "TUM: intrinsics JSON file");
  c->add_option("--camera", o->camera_name, "TUM: camera name (fr1, fr2, fr3, ros)");
  c->add_option("--color-topic", o->color_topic, "bags and topics: colour image topic");
  c->add_option("--depth-topic", o->depth_topic, "bags and topics: aligned depth topic");
  c->add_option("--info-topic", o->info_topic, "bags and topics: camera_info topic");
  c->add_option("--timeout", o->timeout_s, "live topics: seconds to wait for data")
      ->capture_default_str();
  c->add_option("--capture-pose", o->capture_pose,
                "the robot's TCP pose at capture, x,y,z,rx,ry,rz (default: the recording's, "
                "else zeros)");
  c->add_option("--robot-host", o->robot_host,
                "read each frame's capture pose from this robot's RTDE as it is recorded");
  c->add_option("--robot-rtde-port", o->robot_rtde_port, "the robot's RTDE port")
      ->capture_default_str();
  c->add_flag("--json", o->json, "print JSON");
  c->callback([o, &exit_code] { exit_code = run_import(*o); });
}

}  // namespace drawerbench::cli
