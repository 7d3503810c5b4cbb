#include "core/camera/bag_source.hpp"

#include <geometry_msgs/Transform.h>
#include <ros/exception.h>
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>

#include <std_msgs/Float32.h>
#include <boost/make_shared.hpp>

#include <cmath>
#include <map>
#include <regex>
#include <vector>

#include "core/camera/association.hpp"
#include "core/camera/registration.hpp"
#include "core/camera/ros_conversion.hpp"
#include "core/common/input_error.hpp"

namespace drawerbench::camera {

namespace {

constexpr const char* kColor = "/camera/color/image_raw";
constexpr const char* kDepth = "/camera/aligned_depth_to_color/image_raw";
constexpr const char* kInfo = "/camera/color/camera_info";

const char* kCorruptFix =
    "copy the bag again; a recording cut off while writing (.bag.active) needs `rosbag reindex`";

std::string list_topics(const std::map<std::string, std::string>& topics) {
  std::string out;
  for (const auto& [topic, type] : topics) {
    if (!out.empty()) out += ", ";
    out += topic + " (" + type + ")";
  }
  return out.empty() ? "none" : out;
}

// The RealSense SDK's recording layout (librealsense's ros_file_format.h): one sensor per
// stream group, /device_<d>/sensor_<s>/<Stream>_<i>/image/data with info/camera_info beside it.
std::string find_topic(const std::map<std::string, std::string>& topics, const std::regex& re) {
  for (const auto& [topic, type] : topics) {
    if (std::regex_match(topic, re)) return topic;
  }
  return {};
}

}  // namespace

struct BagSource::Impl {
  rosbag::Bag bag;
  std::unique_ptr<rosbag::View> color_view, depth_view;
  rosbag::View::iterator color_it, depth_it;
  std::size_t color_pos = 0, depth_pos = 0;  // the image index *color_it / *depth_it holds
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  std::vector<double> color_stamps;
  std::size_t next = 0;
  recording::CameraIntrinsics intrinsics;
  ros_detail::DepthUnits units;
  bool aligned = true;
  // RealSense SDK recordings with both streams' extrinsics: depth registered into colour.
  std::optional<ros_detail::Registration> registration;
  bool color_compressed = false, depth_compressed = false;  // sensor_msgs/CompressedImage
};

BagSource::BagSource(std::filesystem::path bag, BagOptions options)
    : path_(std::move(bag)), options_(std::move(options)) {}

BagSource::~BagSource() = default;

std::string BagSource::name() const { return "rosbag " + path_.string(); }

const BagOptions& BagSource::resolved() const { return options_; }

void BagSource::open() {
  if (impl_) return;
  const std::string source = path_.string();
  if (!(options_.tolerance_s >= 0.0) || !std::isfinite(options_.tolerance_s)) {
    throw InputError(name(), "tolerance_s", "must be a finite number of seconds >= 0");
  }
  if (!(options_.depth_scale_m > 0) || !(options_.float_depth_scale_m > 0)) {
    throw InputError(name(), "depth_scale_m", "depth scales must be positive");
  }
  if (!std::filesystem::exists(path_)) {
    throw InputError(source, "", "does not exist", "check the bag's path");
  }
  auto impl = std::make_unique<Impl>();
  impl->units = {options_.depth_scale_m, options_.float_depth_scale_m};
  try {
    impl->bag.open(source, rosbag::bagmode::Read);
  } catch (const rosbag::BagUnindexedException&) {
    throw InputError(source, "", "is not indexed (its recording was cut off)",
                     "run `rosbag reindex " + source + "`");
  } catch (const rosbag::BagException& e) {
    throw InputError(source, "",
                     std::string("is truncated or corrupt (not a readable ROS 1 bag): ") + e.what(),
                     kCorruptFix);
  }
  try {
    std::map<std::string, std::string> topics;
    {
      rosbag::View all(impl->bag);
      for (const rosbag::ConnectionInfo* c : all.getConnections()) {
        topics[c->topic] = c->datatype;
      }
    }
    // Which topics: the caller's, the default (realsense2_camera's aligned topics), or the
    // RealSense SDK's recording layout.
    BagOptions& o = options_;
    const bool given = !o.color_topic.empty() || !o.depth_topic.empty() || !o.info_topic.empty();
    std::string units_topic;
    if (!given && topics.count(kColor) == 0) {
      static const std::regex color_re(R"(/device_\d+/sensor_\d+/Color_\d+/image/data)");
      static const std::regex depth_re(R"(/device_\d+/sensor_\d+/Depth_\d+/image/data)");
      const std::string color = find_topic(topics, color_re);
      const std::string depth = find_topic(topics, depth_re);
      if (!color.empty() && !depth.empty()) {
        const std::string stem = "/image/data";
        o.color_topic = color;
        o.depth_topic = depth;
        const std::string depth_info =
            depth.substr(0, depth.size() - stem.size()) + "/info/camera_info";
        // Recorded RealSense depth is in the depth camera's frame (the SDK records streams,
        // not their alignment): the depth stream's intrinsics are the ones that describe it.
        o.info_topic = depth_info;
        impl->aligned = false;
        const std::string sensor = depth.substr(0, depth.find("/Depth_"));
        units_topic = sensor + "/option/Depth_Units/value";
        // Each stream's extrinsics: <stream>/tf/<group>, from the group's reference stream to
        // the stream (librealsense's ros_writer). With both, and the colour camera_info, depth
        // is registered into the colour image (which may differ in size, as on an L515).
        const std::string depth_stem = depth.substr(0, depth.size() - stem.size());
        const std::string color_stem = color.substr(0, color.size() - stem.size());
        const std::string color_info = color_stem + "/info/camera_info";
        for (const auto& [topic, type] : topics) {
          if (type != "geometry_msgs/Transform" || topic.rfind(depth_stem + "/tf/", 0) != 0)
            continue;
          const std::string group = topic.substr(depth_stem.size() + 4);
          const std::string color_tf = color_stem + "/tf/" + group;
          const auto c = topics.find(color_tf);
          const auto ci = topics.find(color_info);
          if (c == topics.end() || c->second != "geometry_msgs/Transform" || ci == topics.end() ||
              ci->second != "sensor_msgs/CameraInfo")
            continue;
          const auto first = [&](const std::string& t) {
            rosbag::View view(impl->bag, rosbag::TopicQuery(t));
            for (const rosbag::MessageInstance& m : view) {
              if (const auto tf = m.instantiate<geometry_msgs::Transform>()) return tf;
            }
            return boost::shared_ptr<geometry_msgs::Transform>();
          };
          const auto to_rigid = [&](const geometry_msgs::Transform& tf, const std::string& t) {
            try {
              return rigid_from_quaternion(tf.rotation.x, tf.rotation.y, tf.rotation.z,
                                           tf.rotation.w, tf.translation.x, tf.translation.y,
                                           tf.translation.z);
            } catch (const std::invalid_argument&) {
              throw InputError(source, t, "the extrinsics' rotation is not a quaternion",
                               "the recording is corrupt; re-record it");
            }
          };
          const auto tf_depth = first(topic), tf_color = first(color_tf);
          if (!tf_depth || !tf_color) continue;
          ros_detail::Registration reg;
          // p_depth = T_d * p_ref, p_color = T_c * p_ref: p_color = T_c * T_d^-1 * p_depth.
          reg.color_from_depth =
              compose(to_rigid(*tf_color, color_tf), inverse(to_rigid(*tf_depth, topic)));
          reg.color_info_topic = color_info;
          impl->registration = reg;
          break;
        }
      }
    }
    if (o.color_topic.empty()) o.color_topic = kColor;
    if (o.depth_topic.empty()) o.depth_topic = kDepth;
    if (o.info_topic.empty()) o.info_topic = kInfo;

    const auto require_topic = [&](const std::string& topic, const char* type, const char* what,
                                   const char* fix) {
      const auto it = topics.find(topic);
      if (it == topics.end()) {
        throw InputError(source, topic,
                         std::string("the bag has no ") + what +
                             " on this topic; it holds: " + list_topics(topics),
                         fix);
      }
      const bool image_topic = std::string(type) == "sensor_msgs/Image";
      if (it->second != type && !(image_topic && it->second == "sensor_msgs/CompressedImage")) {
        throw InputError(source, topic,
                         "is " + it->second + ", expected " + type +
                             (image_topic ? " or sensor_msgs/CompressedImage" : ""),
                         fix);
      }
    };
    require_topic(o.color_topic, "sensor_msgs/Image", "colour images",
                  "record the colour image_raw topic, or give the colour topic");
    require_topic(o.depth_topic, "sensor_msgs/Image", "depth images",
                  "record aligned_depth_to_color/image_raw, or give the depth topic");
    require_topic(o.info_topic, "sensor_msgs/CameraInfo", "camera_info",
                  "record the colour camera_info with the images (rosbag record ... "
                  "/camera/color/camera_info), or give its topic");

    // Intrinsics: the first camera_info.
    {
      rosbag::View info_view(impl->bag, rosbag::TopicQuery(o.info_topic));
      bool found = false;
      for (const rosbag::MessageInstance& m : info_view) {
        const auto info = m.instantiate<sensor_msgs::CameraInfo>();
        if (!info) continue;
        impl->intrinsics = ros_detail::intrinsics_from(*info, source, o.info_topic);
        found = true;
        break;
      }
      if (!found) {
        throw InputError(source, o.info_topic, "the bag has no camera_info message",
                         "record camera_info together with the images");
      }
    }
    if (impl->registration) {
      rosbag::View info_view(impl->bag, rosbag::TopicQuery(impl->registration->color_info_topic));
      for (const rosbag::MessageInstance& m : info_view) {
        const auto info = m.instantiate<sensor_msgs::CameraInfo>();
        if (!info) continue;
        impl->registration->color =
            ros_detail::intrinsics_from(*info, source, impl->registration->color_info_topic);
        impl->registration->depth = impl->intrinsics;
        impl->intrinsics = impl->registration->color;
        impl->aligned = true;
        break;
      }
      if (impl->registration->color.width == 0) impl->registration.reset();
    }
    if (!units_topic.empty() && topics.count(units_topic) != 0) {
      rosbag::View units_view(impl->bag, rosbag::TopicQuery(units_topic));
      for (const rosbag::MessageInstance& m : units_view) {
        const auto value = m.instantiate<std_msgs::Float32>();
        if (!value) continue;
        if (!(value->data > 0) || !std::isfinite(value->data)) {
          throw InputError(source, units_topic,
                           "depth units " + std::to_string(value->data) + " are not positive",
                           "the recording is corrupt; re-record it");
        }
        impl->units.depth_scale_m = value->data;
        break;
      }
    }

    // Every image's stamp, read once (and each message's encoding checked here, so a wrong
    // stream fails before anything is recorded).
    // Compressed streams (image_transport's compressed / compressedDepth) are decoded frame by
    // frame; their first image is decoded here, so a stream that does not decode fails now.
    impl->color_compressed = topics[o.color_topic] == "sensor_msgs/CompressedImage";
    impl->depth_compressed = topics[o.depth_topic] == "sensor_msgs/CompressedImage";
    const auto stamps = [&](const std::string& topic, bool color) {
      std::vector<double> out;
      const bool compressed = color ? impl->color_compressed : impl->depth_compressed;
      rosbag::View view(impl->bag, rosbag::TopicQuery(topic));
      for (const rosbag::MessageInstance& m : view) {
        std_msgs::Header header;
        if (compressed) {
          const auto image = m.instantiate<sensor_msgs::CompressedImage>();
          if (!image) continue;
          if (out.empty()) ros_detail::decompress(*image, !color, source, topic);
          header = image->header;
        } else {
          const auto image = m.instantiate<sensor_msgs::Image>();
          if (!image) continue;
          if (color) {
            ros_detail::check_color_encoding(*image, source, topic);
          } else {
            ros_detail::check_depth_encoding(*image, source, topic);
          }
          header = image->header;
        }
        const double t = ros_detail::stamp_s(header, m.getTime().toSec());
        if (!out.empty() && t < out.back()) {
          throw InputError(source, topic,
                           "image stamps go backwards (" + std::to_string(out.back()) +
                               " s, then " + std::to_string(t) + " s)",
                           "the images must be in time order; re-record them");
        }
        out.push_back(t);
      }
      if (out.empty()) {
        throw InputError(source, topic, "the topic has no image messages",
                         "record the stream, or give another topic");
      }
      return out;
    };
    impl->color_stamps = stamps(o.color_topic, true);
    const std::vector<double> depth_stamps = stamps(o.depth_topic, false);
    impl->pairs = associate_by_timestamp(impl->color_stamps, depth_stamps, o.tolerance_s);
    if (impl->pairs.empty()) {
      throw InputError(source, o.depth_topic,
                       "colour and depth are not synchronised: no pair of stamps within " +
                           std::to_string(o.tolerance_s) + " s (the closest are " +
                           std::to_string(closest_gap_s(impl->color_stamps, depth_stamps)) +
                           " s apart)",
                       "record both streams from one camera at the same time, or raise the "
                       "tolerance");
    }
    impl->color_view = std::make_unique<rosbag::View>(impl->bag, rosbag::TopicQuery(o.color_topic));
    impl->depth_view = std::make_unique<rosbag::View>(impl->bag, rosbag::TopicQuery(o.depth_topic));
    impl->color_it = impl->color_view->begin();
    impl->depth_it = impl->depth_view->begin();
  } catch (const rosbag::BagException& e) {
    throw InputError(source, "", std::string("is truncated or corrupt: ") + e.what(), kCorruptFix);
  } catch (const ros::Exception& e) {
    // Deserialisation past a message's end (ros::serialization::StreamOverrunException).
    throw InputError(source, "", std::string("holds a corrupt message: ") + e.what(), kCorruptFix);
  }
  impl_ = std::move(impl);
}

std::optional<std::size_t> BagSource::frames() const {
  if (!impl_) return std::nullopt;
  return impl_->pairs.size();
}

std::optional<CameraFrame> BagSource::next() {
  open();
  Impl& s = *impl_;
  if (s.next >= s.pairs.size()) return std::nullopt;
  const auto [ci, di] = s.pairs[s.next];
  const std::string source = path_.string();
  try {
    // Pairs increase in both streams, so each iterator only moves forward. Messages of another
    // type on the topic were skipped when counting; skip them here too.
    const auto advance = [&](rosbag::View::iterator& it, std::size_t& pos, std::size_t to,
                             rosbag::View& view, bool compressed, bool depth_stream,
                             const std::string& topic) -> boost::shared_ptr<sensor_msgs::Image> {
      while (it != view.end()) {
        if (compressed) {
          const auto image = it->instantiate<sensor_msgs::CompressedImage>();
          ++it;
          if (!image) continue;
          if (pos++ == to) {
            return boost::make_shared<sensor_msgs::Image>(
                ros_detail::decompress(*image, depth_stream, source, topic));
          }
          continue;
        }
        const auto image = it->instantiate<sensor_msgs::Image>();
        ++it;
        if (!image) continue;
        if (pos++ == to) return image;
      }
      return nullptr;
    };
    const auto color = advance(s.color_it, s.color_pos, ci, *s.color_view, s.color_compressed,
                               false, options_.color_topic);
    const auto depth = advance(s.depth_it, s.depth_pos, di, *s.depth_view, s.depth_compressed, true,
                               options_.depth_topic);
    if (!color || !depth) {
      throw InputError(source, "", "changed while it was read", "copy the bag and read the copy");
    }
    CameraFrame f =
        s.registration
            ? ros_detail::make_registered_frame(*color, *depth, *s.registration, s.units, source,
                                                options_.color_topic, options_.depth_topic)
            : ros_detail::make_frame(*color, *depth, s.intrinsics, s.units, source,
                                     options_.color_topic, options_.depth_topic);
    f.timestamp_s = s.color_stamps[ci];
    f.depth_aligned_to_color = s.aligned;
    ++s.next;
    return f;
  } catch (const rosbag::BagException& e) {
    throw InputError(source, "", std::string("is truncated or corrupt: ") + e.what(), kCorruptFix);
  } catch (const ros::Exception& e) {
    throw InputError(source, "", std::string("holds a corrupt message: ") + e.what(), kCorruptFix);
  }
}

}  // namespace drawerbench::camera
