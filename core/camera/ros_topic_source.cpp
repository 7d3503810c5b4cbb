#include "core/camera/ros_topic_source.hpp"

#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <limits>
#include <mutex>

#include "core/camera/ros_conversion.hpp"
#include "core/common/input_error.hpp"

namespace drawerbench::camera {

namespace {

const char* kMasterFix =
    "start a master (roscore, or rosmaster --core) and set ROS_MASTER_URI; when the camera runs "
    "on another machine, set ROS_IP (or ROS_HOSTNAME) on both";

// roscpp keeps one node per process: initialise it once, on the first source, and refuse a
// later source that names another master (roscpp cannot switch).
void ensure_ros_initialised(const RosTopicOptions& o) {
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  if (!ros::isInitialized()) {
    ros::M_string remappings;
    if (!o.master_uri.empty()) remappings["__master"] = o.master_uri;
    // No SIGINT handler (the application owns its signals), no /rosout publisher (our logs are
    // ours), an anonymous name (two DrawerBench processes must not evict each other).
    ros::init(remappings, o.node_name,
              ros::init_options::NoSigintHandler | ros::init_options::AnonymousName |
                  ros::init_options::NoRosout);
  } else if (!o.master_uri.empty() && o.master_uri != ros::master::getURI()) {
    throw InputError(
        "master_uri", "",
        "this process is connected to " + ros::master::getURI() + ", not " + o.master_uri,
        "use one ROS master per DrawerBench process");
  }
  // Without a bound, roscpp retries an unreachable master forever.
  ros::master::setRetryTimeout(ros::WallDuration(std::max(1.0, o.timeout_s)));
}

// Started explicitly (once the master answers), so that the node outlives every NodeHandle:
// roscpp shuts down a node that its last NodeHandle started when that handle goes away.
void ensure_ros_started() {
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  if (!ros::isStarted()) ros::start();
}

double header_stamp(const sensor_msgs::Image& image) {
  return ros_detail::stamp_s(image.header, ros::Time::now().toSec());
}

}  // namespace

struct RosTopicSource::Impl {
  ros::CallbackQueue queue;
  std::unique_ptr<ros::NodeHandle> node;
  std::unique_ptr<ros::AsyncSpinner> spinner;
  ros::Subscriber color_sub, depth_sub, info_sub;

  std::mutex mutex;
  std::condition_variable changed;
  std::deque<sensor_msgs::ImageConstPtr> colors, depths;
  sensor_msgs::CameraInfoConstPtr info;
  std::size_t colors_seen = 0, depths_seen = 0;
  double closest_gap_s = std::numeric_limits<double>::infinity();
  std::size_t queue_size = 10;

  ~Impl() {
    // The spinner thread must stop before the queues it fills go away.
    if (spinner) spinner->stop();
    color_sub.shutdown();
    depth_sub.shutdown();
    info_sub.shutdown();
  }

  void push(std::deque<sensor_msgs::ImageConstPtr>& q, std::size_t& seen,
            const sensor_msgs::ImageConstPtr& m) {
    {
      const std::lock_guard<std::mutex> lock(mutex);
      q.push_back(m);
      ++seen;
      while (q.size() > queue_size) q.pop_front();  // a slow consumer loses the oldest
    }
    changed.notify_all();
  }

  // One synchronised pair from the queues, if one is decided (under the mutex). A colour image
  // pairs with the closest depth within the tolerance, but only once a depth at or after its
  // stamp has arrived (until then a closer one may still come) and no later colour image is
  // closer to that depth; colour images that cannot pair any more are dropped.
  bool take_pair(double tolerance_s, sensor_msgs::ImageConstPtr& color,
                 sensor_msgs::ImageConstPtr& depth) {
    while (!colors.empty() && !depths.empty()) {
      const double tc = header_stamp(*colors.front());
      std::size_t best = 0;
      double best_gap = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < depths.size(); ++j) {
        const double gap = std::abs(header_stamp(*depths[j]) - tc);
        if (gap < best_gap) best_gap = gap, best = j;
      }
      closest_gap_s = std::min(closest_gap_s, best_gap);
      const double newest_depth = header_stamp(*depths.back());
      if (best_gap > tolerance_s) {
        if (newest_depth > tc + tolerance_s) {
          colors.pop_front();  // every depth that could pair with it has passed
          continue;
        }
        return false;  // its depth may still come
      }
      if (newest_depth < tc && best_gap > 0) return false;  // a closer depth may still come
      const double td = header_stamp(*depths[best]);
      if (colors.size() > 1 && std::abs(header_stamp(*colors[1]) - td) < best_gap) {
        colors.pop_front();  // the next colour image is this depth's better partner
        continue;
      }
      color = colors.front();
      depth = depths[best];
      colors.pop_front();
      depths.erase(depths.begin(), depths.begin() + static_cast<std::ptrdiff_t>(best) + 1);
      return true;
    }
    return false;
  }
};

RosTopicSource::RosTopicSource(RosTopicOptions options) : options_(std::move(options)) {}

RosTopicSource::~RosTopicSource() = default;

std::string RosTopicSource::name() const {
  return "ROS topics " + options_.color_topic + " + " + options_.depth_topic;
}

void RosTopicSource::open() {
  if (impl_) return;
  const RosTopicOptions& o = options_;
  if (!(o.tolerance_s >= 0.0) || !std::isfinite(o.tolerance_s)) {
    throw InputError(name(), "tolerance_s", "must be a finite number of seconds >= 0");
  }
  if (!(o.timeout_s > 0) || !std::isfinite(o.timeout_s)) {
    throw InputError(name(), "timeout_s", "must be a positive number of seconds");
  }
  if (!(o.depth_scale_m > 0) || !(o.float_depth_scale_m > 0)) {
    throw InputError(name(), "depth_scale_m", "depth scales must be positive");
  }
  ensure_ros_initialised(o);
  const std::string master = ros::master::getURI();
  if (!ros::master::check()) {
    throw InputError(master, "", "no ROS master answers", kMasterFix);
  }
  ensure_ros_started();
  auto impl = std::make_unique<Impl>();
  impl->queue_size = static_cast<std::size_t>(std::max(1, o.queue_size));
  impl->node = std::make_unique<ros::NodeHandle>();
  impl->node->setCallbackQueue(&impl->queue);
  Impl* s = impl.get();
  const auto hints = ros::TransportHints().tcpNoDelay();
  const auto queue = static_cast<std::uint32_t>(impl->queue_size);
  impl->color_sub = impl->node->subscribe<sensor_msgs::Image>(
      o.color_topic, queue,
      [s](const sensor_msgs::ImageConstPtr& m) { s->push(s->colors, s->colors_seen, m); },
      ros::VoidConstPtr(), hints);
  impl->depth_sub = impl->node->subscribe<sensor_msgs::Image>(
      o.depth_topic, queue,
      [s](const sensor_msgs::ImageConstPtr& m) { s->push(s->depths, s->depths_seen, m); },
      ros::VoidConstPtr(), hints);
  impl->info_sub = impl->node->subscribe<sensor_msgs::CameraInfo>(
      o.info_topic, 1,
      [s](const sensor_msgs::CameraInfoConstPtr& m) {
        {
          const std::lock_guard<std::mutex> lock(s->mutex);
          s->info = m;
        }
        s->changed.notify_all();
      },
      ros::VoidConstPtr(), hints);
  impl->spinner = std::make_unique<ros::AsyncSpinner>(1, &impl->queue);
  impl->spinner->start();

  std::unique_lock<std::mutex> lock(impl->mutex);
  const auto timeout = std::chrono::duration<double>(o.timeout_s);
  if (!impl->changed.wait_for(lock, timeout, [&] { return impl->info != nullptr; })) {
    throw InputError(master, o.info_topic,
                     "missing camera_info: no message within " + std::to_string(o.timeout_s) + " s",
                     "start the camera driver (it publishes camera_info next to the images), "
                     "or give the camera_info topic; `rostopic list` shows what is published");
  }
  // Checked now so a broken calibration fails at open, not at the first frame.
  ros_detail::intrinsics_from(*impl->info, master, o.info_topic);
  lock.unlock();
  impl_ = std::move(impl);
}

std::optional<CameraFrame> RosTopicSource::next() {
  open();
  Impl& s = *impl_;
  const RosTopicOptions& o = options_;
  const std::string master = ros::master::getURI();
  sensor_msgs::ImageConstPtr color, depth;
  sensor_msgs::CameraInfoConstPtr info;
  {
    std::unique_lock<std::mutex> lock(s.mutex);
    const auto timeout = std::chrono::duration<double>(o.timeout_s);
    if (!s.changed.wait_for(lock, timeout,
                            [&] { return s.take_pair(o.tolerance_s, color, depth); })) {
      if (s.colors_seen == 0 || s.depths_seen == 0) {
        const std::string& topic = s.colors_seen == 0 ? o.color_topic : o.depth_topic;
        throw InputError(
            master, topic, "no image within " + std::to_string(o.timeout_s) + " s",
            "check the topic with `rostopic hz " + topic + "`; the camera driver must publish it");
      }
      throw InputError(master, o.depth_topic,
                       "colour and depth are not synchronised: no pair of stamps within " +
                           std::to_string(o.tolerance_s) + " s in " + std::to_string(o.timeout_s) +
                           " s (the closest were " + std::to_string(s.closest_gap_s) + " s apart)",
                       "subscribe to one camera's colour and aligned depth, or raise the "
                       "tolerance");
    }
    info = s.info;
  }
  const auto intrinsics = ros_detail::intrinsics_from(*info, master, o.info_topic);
  CameraFrame f =
      ros_detail::make_frame(*color, *depth, intrinsics, {o.depth_scale_m, o.float_depth_scale_m},
                             master, o.color_topic, o.depth_topic);
  f.timestamp_s = header_stamp(*color);
  return f;
}

}  // namespace drawerbench::camera
