// rostests of the ut_imaging node. The test process is the instrument (fake_instrument.h): a TCP server speaking
// snake_ut's instrument protocol that synthesises FMC frames of a side-drilled hole with the forward model, and can
// drop the connection on request. ~serve false leaves the port closed (no instrument).
// Each test starts the node itself (on the port it just chose) and stops it afterwards.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <snake_msgs/AcquireFrame.h>
#include <snake_msgs/TfmImageInfo.h>
#include <std_srvs/SetBool.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <csignal>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "fake_instrument.h"
#include "snake_ut/mfmc.h"

using namespace snake_ut;

namespace {

const std::string kConfig = std::string(SNAKE_UT_TEST_DIR) + "/ut_imaging_test.yaml";
const Point2 kHole = test::kFakeHole;

// Calls ~acquire until it succeeds or the timeout passes; returns the last response.
snake_msgs::AcquireFrame acquireUntil(double timeout, bool store = false, std::uint32_t scan_point = 0) {
  snake_msgs::AcquireFrame srv;
  srv.request.scan_point_index = scan_point;
  srv.request.store = store;
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok()) {
    EXPECT_TRUE(ros::service::call("ut_imaging/acquire", srv)) << "the service call itself failed";
    if (srv.response.success || ros::WallTime::now() > end) break;
    ros::WallDuration(0.1).sleep();
  }
  return srv;
}

struct Images {
  std::mutex mutex;
  sensor_msgs::Image image, image_db;
  snake_msgs::TfmImageInfo info;
  int count = 0;
};

}  // namespace

// A port nothing listens on (bound, read, closed).
int freePort() {
  int port = 0;
  ::close(test::listenOnLoopback(&port));
  return port;
}

// The test instrument (or nothing) on a free port, then the node under test started on that port: ports are never
// fixed, so parallel runs on one machine cannot collide.
class UtImaging : public ::testing::Test {
 protected:
  void SetUp() override {
    ros::NodeHandle pnh("~");
    bool serve = true;
    pnh.param("serve", serve, serve);
    if (serve) instrument_ = std::make_unique<test::FakeInstrument>(SNAKE_UT_TEST_DIR);
    port_ = serve ? instrument_->port() : freePort();
    const std::string config = "_config:=" + kConfig, port = "_port:=" + std::to_string(port_);
    node_ = ::fork();
    if (node_ == 0) {
      ::execl(UT_IMAGING_EXE, UT_IMAGING_EXE, "__name:=ut_imaging", config.c_str(), port.c_str(),
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ASSERT_GT(node_, 0);
    ASSERT_TRUE(ros::service::waitForService("ut_imaging/acquire", ros::Duration(30.0)));
    ros::NodeHandle nh;
    const auto keep = [this](sensor_msgs::Image* slot, bool count) {
      return [this, slot, count](const sensor_msgs::ImageConstPtr& m) {
        std::lock_guard<std::mutex> l(images_.mutex);
        *slot = *m;
        if (count) ++images_.count;
      };
    };
    subs_.push_back(nh.subscribe<sensor_msgs::Image>("ut_imaging/image", 2, keep(&images_.image, true)));
    subs_.push_back(nh.subscribe<sensor_msgs::Image>("ut_imaging/image_db", 2, keep(&images_.image_db, false)));
    subs_.push_back(nh.subscribe<snake_msgs::TfmImageInfo>(
        "ut_imaging/info", 2, [this](const snake_msgs::TfmImageInfoConstPtr& m) {
          std::lock_guard<std::mutex> l(images_.mutex);
          images_.info = *m;
        }));
    for (int i = 0; i < 50 && subs_[0].getNumPublishers() == 0; ++i) ros::WallDuration(0.1).sleep();
  }

  void TearDown() override {
    subs_.clear();
    if (node_ > 0) {
      ::kill(node_, SIGINT);
      int status = 0;
      for (int i = 0; i < 100 && ::waitpid(node_, &status, WNOHANG) == 0; ++i) ros::WallDuration(0.1).sleep();
      if (::waitpid(node_, &status, WNOHANG) == 0) {
        ::kill(node_, SIGKILL);
        ::waitpid(node_, &status, 0);
      }
    }
  }

  std::unique_ptr<test::FakeInstrument> instrument_;
  int port_ = 0;
  pid_t node_ = -1;
  std::vector<ros::Subscriber> subs_;
  Images images_;
};

TEST_F(UtImaging, AcquiresTheHoleWithThePose) {
  std::filesystem::remove_all("/tmp/snake_ut_imaging_rostest");
  const auto t0 = std::chrono::steady_clock::now();
  const snake_msgs::AcquireFrame srv = acquireUntil(15.0, true, 7);
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  std::printf("first frame %.2f s after start-up of the test; reply: %s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
              srv.response.message.c_str());
  const snake_msgs::TfmImageInfo& info = srv.response.info;
  EXPECT_EQ(info.nx, 41u);
  EXPECT_EQ(info.nz, 61u);
  EXPECT_NEAR(info.x0, -0.005, 1e-12);
  EXPECT_NEAR(info.dz, 0.25e-3, 1e-12);
  EXPECT_EQ(info.scan_point_index, 7u);
  EXPECT_EQ(info.path, "wedge");
  EXPECT_EQ(info.mode, "LL");
  EXPECT_DOUBLE_EQ(info.velocity, 5900.0);
  EXPECT_TRUE(info.coupled);
  EXPECT_GT(info.front_wall_amplitude, -30.0);
  EXPECT_EQ(info.header.frame_id, "probe");
  // The static tf of the .test: odom -> probe at (0.1, 0.2, 0.3), yaw 90 deg.
  EXPECT_EQ(info.probe_pose.header.frame_id, "odom");
  EXPECT_NEAR(info.probe_pose.pose.position.x, 0.1, 1e-9);
  EXPECT_NEAR(info.probe_pose.pose.position.y, 0.2, 1e-9);
  EXPECT_NEAR(info.probe_pose.pose.position.z, 0.3, 1e-9);
  EXPECT_NEAR(info.probe_pose.pose.orientation.z, std::sqrt(0.5), 1e-6);
  // The published image: 32FC1, row = z, column = x; its maximum is the hole.
  for (int i = 0; i < 50; ++i) {
    {
      std::lock_guard<std::mutex> l(images_.mutex);
      if (images_.count > 0 && !images_.image_db.data.empty()) break;
    }
    ros::WallDuration(0.1).sleep();
  }
  std::lock_guard<std::mutex> l(images_.mutex);
  ASSERT_GT(images_.count, 0);
  const sensor_msgs::Image& im = images_.image;
  EXPECT_EQ(im.encoding, "32FC1");
  ASSERT_EQ(im.width, 41u);
  ASSERT_EQ(im.height, 61u);
  ASSERT_EQ(im.data.size(), 41u * 61u * 4u);
  const float* a = reinterpret_cast<const float*>(im.data.data());
  const std::size_t best = std::max_element(a, a + 41 * 61) - a;
  const double x = info.x0 + (best % 41) * info.dx, z = info.z0 + (best / 41) * info.dz;
  std::printf("image peak at x %.2f mm, z %.2f mm (hole top at %.2f, %.2f mm)\n", x * 1e3, z * 1e3, kHole.x * 1e3,
              (kHole.z - 0.5e-3) * 1e3);
  EXPECT_NEAR(x, kHole.x, 0.5e-3);
  EXPECT_NEAR(z, kHole.z - 0.5e-3, 0.5e-3);
  EXPECT_FLOAT_EQ(a[best], static_cast<float>(info.peak_amplitude));
  EXPECT_EQ(images_.image_db.encoding, "mono8");
  ASSERT_EQ(images_.image_db.data.size(), 41u * 61u);
  EXPECT_EQ(images_.image_db.data[best], 255);
  EXPECT_EQ(images_.info.frame_index, info.frame_index);
  // Stored: one MFMC file with the frame, its pose and its image.
  const std::size_t at = srv.response.message.find("/tmp/snake_ut_imaging_rostest/test_run_");
  ASSERT_NE(at, std::string::npos) << srv.response.message;
  const std::string path = srv.response.message.substr(at, srv.response.message.find(".mfmc", at) + 5 - at);
  const MfmcReader reader(path);
  ASSERT_EQ(reader.images(), 1);
  EXPECT_EQ(reader.sequences().at(0).frames, 1);
  MfmcImageRecord rec;
  reader.readImage(0, &rec);
  EXPECT_TRUE(rec.pose_valid);
  EXPECT_NEAR(rec.pose.position[1], 0.2, 1e-9);
  EXPECT_NEAR(rec.pose.x_direction[1], 1.0, 1e-6);  // yaw 90 deg: probe x along odom y
  EXPECT_EQ(rec.scan_point, 7u);
}

TEST_F(UtImaging, ReconnectsAfterTheInstrumentDrops) {
  ASSERT_TRUE(instrument_);
  snake_msgs::AcquireFrame srv = acquireUntil(15.0);
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  const int sessions = instrument_->sessions();
  instrument_->drop();
  const auto t0 = std::chrono::steady_clock::now();
  ros::WallDuration(0.2).sleep();
  // The first call after the drop finds the link closed; the session reconnects and repeats the trigger, so the
  // scan point is not lost.
  srv = acquireUntil(0.0);
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("acquiring again %.2f s after the drop\n", dt);
  EXPECT_LT(dt, 5.0);
  EXPECT_GT(instrument_->sessions(), sessions);
}

TEST_F(UtImaging, StreamsAndReportsDiagnostics) {
  ASSERT_TRUE(instrument_);
  ASSERT_TRUE(acquireUntil(15.0).response.success);
  ros::NodeHandle nh;
  std::mutex m;
  diagnostic_msgs::DiagnosticStatus instrument_status;
  auto diag = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 10, [&](const diagnostic_msgs::DiagnosticArrayConstPtr& a) {
        std::lock_guard<std::mutex> l(m);
        for (const auto& st : a->status)
          if (st.name.find("instrument") != std::string::npos) instrument_status = st;
      });
  nh.setParam("ut_imaging/stream_rate", 50.0);  // above stream.max_rate: refused
  std_srvs::SetBool on;
  on.request.data = true;
  ASSERT_TRUE(ros::service::call("ut_imaging/stream", on));
  EXPECT_FALSE(on.response.success);
  EXPECT_NE(on.response.message.find("outside"), std::string::npos) << on.response.message;
  nh.setParam("ut_imaging/stream_rate", 4.0);
  ASSERT_TRUE(ros::service::call("ut_imaging/stream", on));
  EXPECT_TRUE(on.response.success) << on.response.message;
  int before = 0;
  {
    std::lock_guard<std::mutex> l(images_.mutex);
    before = images_.count;
  }
  ros::WallDuration(3.0).sleep();
  std_srvs::SetBool off;
  ASSERT_TRUE(ros::service::call("ut_imaging/stream", off));
  int streamed = 0;
  {
    std::lock_guard<std::mutex> l(images_.mutex);
    streamed = images_.count - before;
  }
  std::printf("streamed %d images in 3 s at 4 Hz\n", streamed);
  EXPECT_GE(streamed, 10);  // 12 +- the frame in flight at either end
  EXPECT_LE(streamed, 15);
  ros::WallDuration(0.5).sleep();
  {
    std::lock_guard<std::mutex> l(images_.mutex);
    before = images_.count;
  }
  ros::WallDuration(1.0).sleep();
  {
    std::lock_guard<std::mutex> l(images_.mutex);
    EXPECT_EQ(images_.count, before) << "streaming went on after ~stream false";
  }
  for (int i = 0; i < 50; ++i) {
    {
      std::lock_guard<std::mutex> l(m);
      if (instrument_status.level == diagnostic_msgs::DiagnosticStatus::OK && !instrument_status.name.empty()) break;
    }
    ros::WallDuration(0.1).sleep();
  }
  std::lock_guard<std::mutex> l(m);
  EXPECT_EQ(instrument_status.level, diagnostic_msgs::DiagnosticStatus::OK) << instrument_status.message;
  EXPECT_EQ(instrument_status.hardware_id, "test instrument T-0001");
}

TEST_F(UtImaging, StreamStoresEveryFrameWhenAsked) {
  ASSERT_TRUE(instrument_);
  // The stored frames of a stream are the run file's images between two acquisitions stored before and after it,
  // with consecutive scan point indices (the node's stream frame count).
  auto run_file = [](const snake_msgs::AcquireFrame& srv) {
    const std::size_t at = srv.response.message.find("/tmp/snake_ut_imaging_rostest/test_run_");
    EXPECT_NE(at, std::string::npos) << srv.response.message;
    return at == std::string::npos ? std::string()
                                   : srv.response.message.substr(at, srv.response.message.find(".mfmc", at) + 5 - at);
  };
  const snake_msgs::AcquireFrame first = acquireUntil(15.0, true, 100);
  ASSERT_TRUE(first.response.success) << first.response.message;
  const int before = MfmcReader(run_file(first)).images();
  ros::NodeHandle nh;
  nh.setParam("ut_imaging/stream_rate", 4.0);
  nh.setParam("ut_imaging/stream_store", true);
  std_srvs::SetBool on;
  on.request.data = true;
  ASSERT_TRUE(ros::service::call("ut_imaging/stream", on));
  ASSERT_TRUE(on.response.success) << on.response.message;
  EXPECT_NE(on.response.message.find("storing"), std::string::npos) << on.response.message;
  ros::WallDuration(2.0).sleep();
  std_srvs::SetBool off;
  ASSERT_TRUE(ros::service::call("ut_imaging/stream", off));
  nh.setParam("ut_imaging/stream_store", false);
  const snake_msgs::AcquireFrame last = acquireUntil(15.0, true, 101);
  ASSERT_TRUE(last.response.success) << last.response.message;
  const std::string path = run_file(last);
  ASSERT_EQ(path, run_file(first));
  const MfmcReader reader(path);
  const int streamed = reader.images() - before - 1;
  std::printf("stored stream: %d frames stored in 2 s at 4 Hz\n", streamed);
  EXPECT_GE(streamed, 3);  // 8 expected; a loaded machine may lose a few to the rate
  EXPECT_LE(streamed, 10);
  MfmcImageRecord rec;
  std::uint32_t previous = 0;
  for (int k = before; k < before + streamed; ++k) {
    reader.readImage(k, &rec);
    if (k > before) {
      EXPECT_EQ(rec.scan_point, previous + 1) << "stored frame " << k;
    }
    previous = rec.scan_point;
  }
  reader.readImage(reader.images() - 1, &rec);
  EXPECT_EQ(rec.scan_point, 101u);
}

TEST_F(UtImaging, PublishesWithoutTfAndSaysSo) {
  ASSERT_TRUE(instrument_);
  const snake_msgs::AcquireFrame srv = acquireUntil(15.0, true, 2);
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  EXPECT_NE(srv.response.message.find("probe pose unknown"), std::string::npos) << srv.response.message;
  EXPECT_EQ(srv.response.info.probe_pose.header.frame_id, "");
  EXPECT_EQ(srv.response.info.probe_pose.pose.orientation.w, 0.0);  // all-zero quaternion: invalid
  EXPECT_EQ(srv.response.info.nx, 41u);
  const std::size_t at = srv.response.message.find("/tmp/snake_ut_imaging_rostest/test_run_");
  ASSERT_NE(at, std::string::npos) << srv.response.message;
  const MfmcReader reader(srv.response.message.substr(at, srv.response.message.find(".mfmc", at) + 5 - at));
  MfmcImageRecord rec;
  reader.readImage(reader.images() - 1, &rec);
  EXPECT_FALSE(rec.pose_valid);
  EXPECT_EQ(rec.scan_point, 2u);
}

TEST_F(UtImaging, FailsWithAMessageWithoutInstrument) {
  ASSERT_FALSE(instrument_);
  for (int k = 0; k < 3; ++k) {
    const snake_msgs::AcquireFrame srv = acquireUntil(0.0);
    EXPECT_FALSE(srv.response.success);
    EXPECT_NE(srv.response.message.find("instrument not connected"), std::string::npos) << srv.response.message;
    EXPECT_NE(srv.response.message.find("127.0.0.1:" + std::to_string(port_)), std::string::npos)
        << srv.response.message;
    ros::WallDuration(0.5).sleep();
  }
  EXPECT_TRUE(ros::service::exists("ut_imaging/acquire", false));  // still up
}

TEST_F(UtImaging, InvalidConfigurationExitsNamingTheKey) {
  YAML::Node n = YAML::LoadFile(kConfig);
  n["acquisition"]["elements"] = 32;
  n["setup"]["tfm"] = std::string(SNAKE_UT_TEST_DIR) + "/ut_imaging_test_tfm.yaml";
  n["setup"]["probe"] = std::string(SNAKE_UT_TEST_DIR) + "/ut_imaging_test_probe.yaml";
  const std::string bad = "/tmp/ut_imaging_bad_config.yaml";
  std::ofstream(bad) << n;
  int instance = 0;  // _param:= values stay on the master: a fresh node name per run
  const auto run = [&instance](const std::string& args) {
    const std::string cmd = std::string(UT_IMAGING_EXE) + " __name:=ut_imaging_bad_" + std::to_string(++instance) +
                            " " + args + " 2>&1";
    FILE* p = ::popen(cmd.c_str(), "r");
    std::string out;
    char line[512];
    while (p && std::fgets(line, sizeof(line), p)) out += line;
    const int status = p ? ::pclose(p) : -1;
    return std::make_pair(WIFEXITED(status) ? WEXITSTATUS(status) : -1, out);
  };
  auto [code, out] = run("_config:=" + bad);
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("acquisition.elements"), std::string::npos) << out;
  std::tie(code, out) = run("");
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("~config"), std::string::npos) << out;
  std::tie(code, out) = run("_config:=" + kConfig + " _port:=0");
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("~port"), std::string::npos) << out;
  // Where the instrument is must be said in the file: no default port, even when ~port would override it.
  n["acquisition"]["elements"] = 16;
  n["instrument"].remove("port");
  std::ofstream(bad) << n;
  std::tie(code, out) = run("_config:=" + bad + " _port:=5600");
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("instrument.port: missing key"), std::string::npos) << out;
}

int main(int argc, char** argv) {
  // The node keeps its run's file open (flushed after every frame): read it without HDF5's file lock.
  ::setenv("HDF5_USE_FILE_LOCKING", "FALSE", 1);
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_ut_imaging_node");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int r = RUN_ALL_TESTS();
  ros::shutdown();
  return r;
}
