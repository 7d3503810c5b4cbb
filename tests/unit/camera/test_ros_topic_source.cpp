// Live ROS 1 topics for real: a rosmaster from Debian's packages on loopback, a publisher node
// in its own process (camera_test_publisher), and RosTopicSource recording a demonstration from
// it; then the failures it names (wrong encoding, missing camera_info, unsynchronised streams).
// Skipped, saying so, only when rosmaster is not installed.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <ros/ros.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "core/camera/ros_topic_source.hpp"
#include "core/common/input_error.hpp"
#include "core/recording/demonstration.hpp"
#include "tests/support/loopback.hpp"
#include "tests/unit/camera/camera_test_support.hpp"

extern char** environ;

namespace drawerbench::camera {
namespace {

using test::contains;
using test::fresh_dir;
using test::input_error;
namespace fs = std::filesystem;

// A child process (rosmaster, the publisher) with its output in a log file, stopped with
// SIGTERM (then SIGKILL) when the object goes away. posix_spawn, not fork: the test process
// has roscpp's threads.
class Child {
 public:
  Child(const std::vector<std::string>& args, const fs::path& log) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    if (posix_spawnp(&pid_, argv[0], &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Child() { stop(); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  bool started() const { return pid_ > 0; }
  bool running() {
    if (pid_ <= 0) return false;
    int status = 0;
    return ::waitpid(pid_, &status, WNOHANG) == 0;
  }
  void stop() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    int status = 0;
    const bool gone = drawerbench::test::eventually(
        [&] { return ::waitpid(pid_, &status, WNOHANG) != 0; }, std::chrono::milliseconds(5000));
    if (!gone) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status, 0);
    }
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
};

std::string find_in_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  dirs += ":/usr/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const fs::path candidate = fs::path(dirs.substr(start, end - start)) / program;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
    start = end + 1;
  }
  return {};
}

bool port_open(std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(port);
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  return ok;
}

class CameraRosTopicSource : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string rosmaster = find_in_path("rosmaster");
    if (rosmaster.empty()) return;  // SetUp skips
    dir_ = new fs::path(fresh_dir("ros_live"));
    const std::uint16_t port = drawerbench::test::unused_loopback_port();
    master_uri_ = new std::string("http://127.0.0.1:" + std::to_string(port) + "/");
    // Everything on loopback, logs in the test's directory: nothing leaves this machine.
    ::setenv("ROS_MASTER_URI", master_uri_->c_str(), 1);
    ::setenv("ROS_IP", "127.0.0.1", 1);
    ::unsetenv("ROS_HOSTNAME");
    ::setenv("ROS_HOME", dir_->c_str(), 1);
    ::setenv("ROS_LOG_DIR", dir_->c_str(), 1);
    master_ = new Child({rosmaster, "--core", "-p", std::to_string(port)}, *dir_ / "rosmaster.log");
    ready_ = master_->started() &&
             drawerbench::test::eventually([&] { return port_open(port) || !master_->running(); },
                                           std::chrono::milliseconds(30000)) &&
             master_->running();
  }
  static void TearDownTestSuite() {
    // Unregister from the master while it still answers, then stop it.
    if (ros::isInitialized()) ros::shutdown();
    delete master_;
    master_ = nullptr;
  }
  void SetUp() override {
    if (!master_) {
      GTEST_SKIP() << "rosmaster is not installed (Debian: apt-get install python3-rosmaster, "
                      "or run packaging/install-deps.sh); the live ROS test needs a real master";
    }
    ASSERT_TRUE(ready_) << "rosmaster did not start; see " << (*dir_ / "rosmaster.log");
  }

  // A publisher under its own namespace, so a test never sees another test's frames.
  std::unique_ptr<Child> publish(const std::string& ns, const std::string& mode) {
    auto child = std::make_unique<Child>(
        std::vector<std::string>{DRAWERBENCH_CAMERA_TEST_PUBLISHER, ns, mode},
        *dir_ / ("publisher" + ns.substr(1) + ".log"));
    EXPECT_TRUE(child->started());
    return child;
  }

  static RosTopicOptions topics(const std::string& ns, double timeout_s) {
    RosTopicOptions o;
    o.color_topic = ns + "/camera/color/image_raw";
    o.depth_topic = ns + "/camera/aligned_depth_to_color/image_raw";
    o.info_topic = ns + "/camera/color/camera_info";
    o.timeout_s = timeout_s;
    return o;
  }

  static inline Child* master_ = nullptr;
  static inline fs::path* dir_ = nullptr;
  static inline std::string* master_uri_ = nullptr;
  static inline bool ready_ = false;
};

TEST_F(CameraRosTopicSource, RecordsADemonstrationFromLiveTopics) {
  const auto publisher = publish("/good", "good");
  RosTopicSource source(topics("/good", 20.0));
  EXPECT_EQ(source.kind(), "ros");
  EXPECT_FALSE(source.frames());  // live
  RecordOptions options;
  options.frames = 5;
  options.scenario = "live test";
  int poses = 0;
  options.capture_pose = [&](const CameraFrame&) {
    ++poses;
    return CapturePose{{0.3, 0.1, 0.5, 0.0, 3.14, 0.0}, {0, -1.57, 1.57, -1.57, -1.57, 0}};
  };
  const fs::path out = *dir_ / "demo";
  ASSERT_EQ(record_demonstration(source, out, options).frames, 5U);
  EXPECT_EQ(poses, 5);

  const auto meta = recording::read_demonstration_meta(out);
  EXPECT_EQ(meta.source, "ros");
  EXPECT_EQ(meta.intrinsics.width, 8);
  EXPECT_DOUBLE_EQ(meta.intrinsics.fy, 5.5);
  EXPECT_DOUBLE_EQ(meta.depth_scale_m, 0.001);
  ASSERT_EQ(meta.frames.size(), 5U);
  int previous = -1;
  for (int i = 0; i < 5; ++i) {
    const auto f = recording::read_frame(out, meta, i);
    // Each pair is one published frame: its colour's red and its depth both say which.
    const int j = (f.depth[0] - 1000) / 100;
    EXPECT_EQ(f.rgb[0], j % 256) << "frame " << i << " pairs colour and depth of two frames";
    for (std::size_t p = 0; p < f.depth.size(); ++p) {
      ASSERT_EQ(f.depth[p], 1000 + 100 * j + static_cast<int>(p));
    }
    EXPECT_EQ(f.rgb[3 * 9 + 1], 10);  // pixel (1, 1): green 10 x
    EXPECT_EQ(f.rgb[3 * 9 + 2], 20);  // blue 20 y
    EXPECT_GT(j, previous);
    previous = j;
    EXPECT_DOUBLE_EQ(meta.frames[static_cast<std::size_t>(i)].tcp_pose[4], 3.14);
  }
}

TEST_F(CameraRosTopicSource, WrongEncodingIsNamed) {
  const auto publisher = publish("/mono", "mono8");
  RosTopicSource source(topics("/mono", 20.0));
  source.open();
  const std::string e = input_error([&] { source.next(); });
  EXPECT_TRUE(contains(e, "/mono/camera/color/image_raw.encoding")) << e;
  EXPECT_TRUE(contains(e, "this stream is 'mono8'")) << e;
}

TEST_F(CameraRosTopicSource, MissingCameraInfo) {
  const auto publisher = publish("/noinfo", "noinfo");
  RosTopicSource source(topics("/noinfo", 3.0));
  const std::string e = input_error([&] { source.open(); });
  EXPECT_TRUE(contains(e, *master_uri_)) << e;
  EXPECT_TRUE(contains(e, "field '/noinfo/camera/color/camera_info': missing camera_info")) << e;
}

TEST_F(CameraRosTopicSource, UnsynchronisedStreams) {
  const auto publisher = publish("/offset", "offset");
  RosTopicSource source(topics("/offset", 4.0));
  source.open();
  const std::string e = input_error([&] { source.next(); });
  EXPECT_TRUE(contains(e, "colour and depth are not synchronised")) << e;
  // How far apart they were: depth is stamped 33 ms after colour, so the nearest colour image is
  // about 33 ms away (less when the publisher's period jitters, as it does under load), always
  // beyond the 20 ms tolerance.
  const std::string key = "the closest were ";
  const auto at = e.find(key);
  ASSERT_NE(at, std::string::npos) << e;
  const double closest = std::stod(e.substr(at + key.size()));
  EXPECT_GT(closest, 0.02) << e;
  EXPECT_LT(closest, 0.05) << e;
}

TEST_F(CameraRosTopicSource, NothingPublished) {
  const auto publisher = publish("/good2", "good");
  auto o = topics("/good2", 3.0);
  o.depth_topic = "/good2/camera/depth/image_rect_raw";  // nobody publishes it
  RosTopicSource source(o);
  source.open();
  const std::string e = input_error([&] { source.next(); });
  EXPECT_TRUE(contains(e, "field '/good2/camera/depth/image_rect_raw': no image within")) << e;
}

TEST_F(CameraRosTopicSource, OneMasterPerProcess) {
  const auto publisher = publish("/good3", "good");
  RosTopicSource first(topics("/good3", 20.0));
  first.open();  // roscpp is initialised now, on the test's master
  auto o = topics("/good3", 20.0);
  o.master_uri = "http://127.0.0.1:1/";
  RosTopicSource second(o);
  const std::string e = input_error([&] { second.open(); });
  EXPECT_TRUE(contains(e, "use one ROS master per DrawerBench process")) << e;
}

}  // namespace
}  // namespace drawerbench::camera
