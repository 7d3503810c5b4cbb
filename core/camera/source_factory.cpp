#include "core/camera/source_factory.hpp"

#include "core/camera/demonstration_source.hpp"
#include "core/camera/tum_source.hpp"
#include "core/common/input_error.hpp"
#if DRAWERBENCH_WITH_ROS
#include "core/camera/bag_source.hpp"
#include "core/camera/ros_topic_source.hpp"
#endif

namespace drawerbench::camera {

std::vector<std::string> source_kinds() {
#if DRAWERBENCH_WITH_ROS
  return {"demonstration", "tum", "rosbag", "ros"};
#else
  return {"demonstration", "tum"};
#endif
}

std::unique_ptr<CameraSource> make_source(const SourceSpec& s, const std::string& prefix) {
  const auto need_path = [&] {
    if (s.path.empty()) {
      throw InputError("camera source", prefix + "path",
                       "no path given for a " + s.kind + " source",
                       s.kind == "rosbag" ? "name the .bag file" : "name the recording's folder");
    }
  };
  if (s.kind == "demonstration") {
    need_path();
    return std::make_unique<DemonstrationSource>(s.path);
  }
  if (s.kind == "tum") {
    need_path();
    TumOptions o;
    o.associations = s.associations;
    o.tolerance_s = s.tolerance_s;
    o.intrinsics_file = s.intrinsics_file;
    o.camera = s.camera;
    return std::make_unique<TumSource>(s.path, o);
  }
  if (s.kind == "rosbag" || s.kind == "ros") {
#if DRAWERBENCH_WITH_ROS
    if (s.kind == "rosbag") {
      need_path();
      BagOptions o;
      o.color_topic = s.color_topic;
      o.depth_topic = s.depth_topic;
      o.info_topic = s.info_topic;
      o.tolerance_s = s.tolerance_s;
      return std::make_unique<BagSource>(s.path, o);
    }
    RosTopicOptions o;
    if (!s.color_topic.empty()) o.color_topic = s.color_topic;
    if (!s.depth_topic.empty()) o.depth_topic = s.depth_topic;
    if (!s.info_topic.empty()) o.info_topic = s.info_topic;
    o.tolerance_s = s.tolerance_s;
    o.timeout_s = s.timeout_s;
    return std::make_unique<RosTopicSource>(o);
#else
    throw InputError("camera source", prefix + "kind",
                     "\"" + s.kind + "\": this build has no ROS 1 support",
                     "install Debian's ROS 1 packages (packaging/install-deps.sh) and build "
                     "again with -DDRAWERBENCH_WITH_ROS=ON");
#endif
  }
  std::string kinds;
  for (const auto& k : source_kinds()) kinds += (kinds.empty() ? "" : ", ") + k;
  throw InputError("camera source", prefix + "kind", "unknown camera source \"" + s.kind + "\"",
                   "use one of " + kinds);
}

}  // namespace drawerbench::camera
