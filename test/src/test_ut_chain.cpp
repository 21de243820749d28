// rostest (ut_chain.test): the ultrasonic chain end to end, snake_sim's instrument emulator (sim_instrument) and the
// product node snake_ut ut_imaging over TCP. The emulator runs from the .test on a free port (~bound_port); this
// test starts ut_imaging on that port with config/ut_imaging.yaml (host and port overridden) and stops it at the
// end. It publishes the probe poses itself, computed from the scene file: odom -> sim/probe (TRUE, the emulator's)
// on the plate's front face over the defect, z into the plate, x along the element row across the hole's axis, and
// odom -> probe (the product's estimate, ~estimate_offset across the row). Everything expected is derived from the
// scene file and the product's configuration.
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <snake_msgs/AcquireFrame.h>
#include <snake_ut/imaging_pipeline.h>
#include <snake_world/scene.h>
#include <std_srvs/Trigger.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/** @brief Test parameters (ut_chain.test). */
struct ChainParams {
  std::string scene;              ///< scene YAML (plate_behind_wall)
  std::string defect;             ///< id of the side-drilled hole the probe is put over
  std::string ut_imaging_config;  ///< the product's configuration (config/ut_imaging.yaml)
  std::string instrument_node;    ///< the emulator's node name (its ~bound_port, ~drop_connection)
  double row_offset = 0.0;        ///< m, probe moved along its x from the point over the hole
  double estimate_offset = 0.0;   ///< m, the product's probe estimate off the truth along probe y
  double lift = 0.0;              ///< m, probe lifted off the surface along -z
};
ChainParams g_params;

/** @brief What the test needs of the scene: the plate and one side-drilled hole (specimen frame). */
struct PlateWithHole {
  std::string frame;            ///< scene frame (odom)
  Eigen::Isometry3d specimen;   ///< specimen frame in the scene frame; front face z = 0, z into the plate
  double thickness = 0.0;       ///< m
  Eigen::Vector3d hole;         ///< hole centre (a point of its axis), specimen frame
  Eigen::Vector3d hole_axis;    ///< unit
  double hole_radius = 0.0;     ///< m
};

PlateWithHole loadPlateWithHole(const std::string& file, const std::string& defect) {
  const snake_world::Scene scene = snake_world::loadScene(file);
  const snake_world::Specimen& specimen = scene.specimen;
  if (specimen.shape != snake_world::SpecimenShape::kPlate)
    throw std::runtime_error(file + ": specimen is not a plate");
  PlateWithHole p;
  p.frame = scene.frame;
  p.specimen = specimen.pose;
  p.thickness = specimen.thickness;
  for (const snake_world::Defect& d : specimen.defects) {
    if (d.id != defect) continue;
    if (d.type != snake_world::DefectType::kSideDrilledHole) throw std::runtime_error(defect + " is not an SDH");
    p.hole = d.position;
    p.hole_axis = d.axis;
    p.hole_radius = 0.5 * d.diameter;
    return p;
  }
  throw std::runtime_error(file + ": no defect " + defect);
}

/** @brief The probe on the front face over the hole: z into the plate, x = z x axis (the row across the hole). */
Eigen::Isometry3d probeOverHole(const PlateWithHole& p, double row_offset) {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d x = z.cross(p.hole_axis).normalized();
  Eigen::Isometry3d probe = Eigen::Isometry3d::Identity();
  probe.linear().col(0) = x;
  probe.linear().col(1) = z.cross(x);
  probe.linear().col(2) = z;
  probe.translation() = Eigen::Vector3d(p.hole.x(), p.hole.y(), 0.0) + row_offset * x;
  return p.specimen * probe;
}

geometry_msgs::TransformStamped toTransform(const Eigen::Isometry3d& m, const std::string& parent,
                                            const std::string& child) {
  geometry_msgs::TransformStamped t = tf2::eigenToTransform(m);
  t.header.stamp = ros::Time::now();
  t.header.frame_id = parent;
  t.child_frame_id = child;
  return t;
}

/** @brief Brightest pixel of a band of the image, and the RMS of the band away from a point (the background). */
struct ImageFigures {
  double peak = 0.0, peak_x = 0.0, peak_z = 0.0;  ///< linear, m
  double background_rms = 0.0;
  int background_pixels = 0;
};

// The image is row = z (from z0), column = x (from x0), 32FC1.
ImageFigures measure(const sensor_msgs::Image& im, const snake_msgs::TfmImageInfo& info, double z_lo, double z_hi,
                     const Eigen::Vector2d& exclude_centre, double exclude_radius) {
  ImageFigures f;
  const float* a = reinterpret_cast<const float*>(im.data.data());
  double sum2 = 0.0;
  for (std::uint32_t r = 0; r < info.nz; ++r) {
    const double z = info.z0 + r * info.dz;
    if (z < z_lo || z > z_hi) continue;
    for (std::uint32_t c = 0; c < info.nx; ++c) {
      const double x = info.x0 + c * info.dx;
      const double v = a[r * info.nx + c];
      if (v > f.peak) {
        f.peak = v;
        f.peak_x = x;
        f.peak_z = z;
      }
      if ((Eigen::Vector2d(x, z) - exclude_centre).norm() > exclude_radius) {
        sum2 += v * v;
        ++f.background_pixels;
      }
    }
  }
  if (f.background_pixels > 0) f.background_rms = std::sqrt(sum2 / f.background_pixels);
  return f;
}

// Every scalar of a YAML tree that names a sim/ frame, as "key: value".
void collectSimNames(const YAML::Node& n, const std::string& key, std::vector<std::string>* out) {
  if (n.IsMap()) {
    for (const auto& kv : n) collectSimNames(kv.second, key + "." + kv.first.as<std::string>(), out);
  } else if (n.IsSequence()) {
    for (const auto& v : n) collectSimNames(v, key, out);
  } else if (n.IsScalar() && n.as<std::string>().find("sim/") != std::string::npos) {
    out->push_back(key + ": " + n.as<std::string>());
  }
}

/** @brief ut_imaging started on the emulator's port, the probe poses, the images it publishes. */
class Chain {
 public:
  Chain() : listener_(buffer_) {}
  ~Chain() { stop(); }

  /** @brief Reads the emulator's bound port, starts ut_imaging on it and waits for its ~acquire. */
  void start() {
    const std::string port_param = g_params.instrument_node + "/bound_port";
    const Clock::time_point t0 = Clock::now();
    while (!ros::param::get(port_param, port_) && secondsSince(t0) < 30.0) ros::WallDuration(0.1).sleep();
    if (port_ <= 0) throw std::runtime_error("no " + port_param + " after 30 s (sim_instrument not up?)");
    const std::string exe = findUtImaging();
    const std::string config = "_config:=" + g_params.ut_imaging_config, host = "_host:=127.0.0.1",
                      port = "_port:=" + std::to_string(port_), storage = "_storage_directory:=" + storageDir();
    node_ = ::fork();
    if (node_ == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGINT);  // never outlives the test
      ::execl(exe.c_str(), exe.c_str(), "__name:=ut_imaging", config.c_str(), host.c_str(), port.c_str(),
              storage.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    if (node_ < 0) throw std::runtime_error("fork failed");
    std::printf("sim_instrument on port %d; started %s (pid %d) on it\n", port_, exe.c_str(), node_);
    if (!ros::service::waitForService("/ut_imaging/acquire", ros::Duration(30.0)))
      throw std::runtime_error("ut_imaging (" + exe + ") offers no /ut_imaging/acquire after 30 s");
    ros::NodeHandle nh;
    image_sub_ = nh.subscribe<sensor_msgs::Image>("/ut_imaging/image", 2, [this](const sensor_msgs::ImageConstPtr& m) {
      std::lock_guard<std::mutex> l(mutex_);
      image_ = *m;
    });
    for (int i = 0; i < 100 && image_sub_.getNumPublishers() == 0; ++i) ros::WallDuration(0.1).sleep();
  }

  void stop() {
    image_sub_.shutdown();
    if (node_ <= 0) return;
    ::kill(node_, SIGINT);
    if (!exited(node_, 10.0)) {
      ::kill(node_, SIGKILL);
      ::waitpid(node_, nullptr, 0);
    }
    node_ = -1;
    std::filesystem::remove_all(storageDir());
  }

  /** @brief Publishes truth (sim/probe) and estimate (probe) and waits until tf carries them. */
  void setProbe(const Eigen::Isometry3d& truth, const Eigen::Isometry3d& estimate, const std::string& frame) {
    broadcaster_.sendTransform({toTransform(truth, frame, "sim/probe"), toTransform(estimate, frame, "probe")});
    const Clock::time_point t0 = Clock::now();
    while (secondsSince(t0) < 10.0) {
      if (near(frame, "sim/probe", truth) && near(frame, "probe", estimate)) break;
      ros::WallDuration(0.05).sleep();
    }
    ros::WallDuration(0.5).sleep();  // the other nodes' listeners get the same latched message
  }

  /** @brief Calls ~acquire until it succeeds or `timeout` s pass; returns the last call. */
  snake_msgs::AcquireFrame acquire(double timeout, int* calls = nullptr) {
    snake_msgs::AcquireFrame srv;
    const Clock::time_point t0 = Clock::now();
    int n = 0;
    do {
      srv.request.scan_point_index = static_cast<std::uint32_t>(n);
      srv.request.store = false;
      ++n;
      if (ros::service::call("/ut_imaging/acquire", srv) && srv.response.success) break;
      ros::WallDuration(0.2).sleep();
    } while (secondsSince(t0) < timeout);
    if (calls) *calls = n;
    return srv;
  }

  /** @brief The ~image that goes with `info` (same stamp), waiting up to 5 s. */
  bool image(const snake_msgs::TfmImageInfo& info, sensor_msgs::Image* out) {
    for (int i = 0; i < 100; ++i) {
      {
        std::lock_guard<std::mutex> l(mutex_);
        if (image_.header.stamp == info.header.stamp && !image_.data.empty()) {
          *out = image_;
          return true;
        }
      }
      ros::WallDuration(0.05).sleep();
    }
    return false;
  }

 private:
  // Whether the child `pid` exits (and is reaped) within `seconds`.
  static bool exited(pid_t pid, double seconds) {
    const Clock::time_point t0 = Clock::now();
    while (::waitpid(pid, nullptr, WNOHANG) == 0) {
      if (secondsSince(t0) > seconds) return false;
      ros::WallDuration(0.05).sleep();
    }
    return true;
  }

  static std::string storageDir() { return "/tmp/ut_chain_rostest_" + std::to_string(::getpid()); }

  // ut_imaging's executable in the catkin workspaces (devel or install) on CMAKE_PREFIX_PATH.
  static std::string findUtImaging() {
    FILE* p = ::popen("catkin_find --first-only --libexec snake_ut ut_imaging 2>/dev/null", "r");
    if (!p) throw std::runtime_error("cannot run catkin_find");
    char line[4096] = {0};
    const bool got = std::fgets(line, sizeof(line), p) != nullptr;
    ::pclose(p);
    std::string exe = got ? std::string(line) : std::string();
    while (!exe.empty() && (exe.back() == '\n' || exe.back() == '\r')) exe.pop_back();
    if (exe.empty() || ::access(exe.c_str(), X_OK) != 0)
      throw std::runtime_error("catkin_find finds no executable snake_ut/ut_imaging ('" + exe + "')");
    return exe;
  }

  bool near(const std::string& parent, const std::string& child, const Eigen::Isometry3d& want) {
    if (!buffer_.canTransform(parent, child, ros::Time(0))) return false;
    const Eigen::Isometry3d got = tf2::transformToEigen(buffer_.lookupTransform(parent, child, ros::Time(0)));
    return (got.translation() - want.translation()).norm() < 1e-9 &&
           Eigen::Quaterniond(got.linear()).angularDistance(Eigen::Quaterniond(want.linear())) < 1e-9;
  }

  tf2_ros::Buffer buffer_;
  tf2_ros::TransformListener listener_;
  tf2_ros::StaticTransformBroadcaster broadcaster_;
  ros::Subscriber image_sub_;
  std::mutex mutex_;
  sensor_msgs::Image image_;
  pid_t node_ = -1;
  int port_ = 0;
};

std::unique_ptr<Chain> g_chain;
std::string g_start_error;

/** @brief Starts the chain once for all tests (they run in order and share the node). */
class ChainEnvironment : public ::testing::Environment {
 public:
  void SetUp() override {
    try {
      g_chain = std::make_unique<Chain>();
      g_chain->start();
    } catch (const std::exception& e) {
      g_start_error = e.what();
    }
  }
  void TearDown() override { g_chain.reset(); }
};

class UtChain : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(g_start_error.empty()) << g_start_error;
    plate_ = loadPlateWithHole(g_params.scene, g_params.defect);
    truth_ = probeOverHole(plate_, g_params.row_offset);
    estimate_ = truth_ * Eigen::Translation3d(0.0, g_params.estimate_offset, 0.0);
    options_ = snake_ut::loadImagingNodeOptions(g_params.ut_imaging_config);
  }

  void putProbe(double lift) {
    const Eigen::Translation3d up(0.0, 0.0, -lift);
    g_chain->setProbe(truth_ * up, estimate_ * up, plate_.frame);
  }

  PlateWithHole plate_;
  Eigen::Isometry3d truth_, estimate_;
  snake_ut::ImagingNodeOptions options_;  ///< the product's configuration, as ut_imaging loads it
};

// (5) The product never names a frame under sim/: neither its parameters nor its configuration file; the
// emulator does (the chain really runs on truth the product cannot see).
TEST_F(UtChain, ProductNamesNoTruthFrame) {
  std::vector<std::string> names;
  ASSERT_TRUE(ros::param::getParamNames(names));
  int product_params = 0;
  for (const std::string& name : names) {
    if (name.rfind("/ut_imaging/", 0) != 0) continue;
    ++product_params;
    XmlRpc::XmlRpcValue v;
    ASSERT_TRUE(ros::param::get(name, v)) << name;
    if (v.getType() == XmlRpc::XmlRpcValue::TypeString) {
      EXPECT_EQ(static_cast<std::string>(v).find("sim/"), std::string::npos) << name << " = " << std::string(v);
    }
  }
  EXPECT_GE(product_params, 3) << "ut_imaging's parameters (~config, ~host, ~port) not found";
  // Every scalar of the file, whichever option it is (a check of the text, so read raw).
  std::vector<std::string> sim_names;
  collectSimNames(YAML::LoadFile(g_params.ut_imaging_config), g_params.ut_imaging_config, &sim_names);
  for (const std::string& s : sim_names) ADD_FAILURE() << "product configuration names a truth frame: " << s;
  std::string truth_frame;
  ASSERT_TRUE(ros::param::get(g_params.instrument_node + "/probe_frame", truth_frame));
  EXPECT_EQ(truth_frame.rfind("sim/", 0), 0u) << truth_frame;
  EXPECT_NE(options_.probe_frame, truth_frame);
  RecordProperty("product_parameters", product_params);
}

// (1) + (2) Coupled, the image has the grid's size, and its brightest spot between the front-wall and back-wall
// zones is the hole's top (the wall facing the aperture, where the echo comes from) where the scene puts it, well
// above the image background. The pose reported is the product's estimate, not the truth.
TEST_F(UtChain, ImagesTheHoleWhereTheSceneHasIt) {
  putProbe(0.0);
  const Clock::time_point t0 = Clock::now();
  const snake_msgs::AcquireFrame srv = g_chain->acquire(40.0);
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  std::printf("first frame after %.2f s: %s\n", secondsSince(t0), srv.response.message.c_str());
  const snake_msgs::TfmImageInfo& info = srv.response.info;
  EXPECT_TRUE(info.coupled) << srv.response.message;

  // The grid of the product's TFM setup (setup.tfm, loaded with the configuration).
  const snake_ut::ImagingGrid& grid = options_.tfm.tfm.grid;
  EXPECT_EQ(info.nx, static_cast<std::uint32_t>(grid.nx));
  EXPECT_EQ(info.nz, static_cast<std::uint32_t>(grid.nz));
  EXPECT_NEAR(info.x0, grid.x_min, 1e-9);
  EXPECT_NEAR(info.z0, grid.z_min, 1e-9);
  EXPECT_EQ(info.header.frame_id, options_.probe_frame);
  sensor_msgs::Image im;
  ASSERT_TRUE(g_chain->image(info, &im)) << "no ~image with the stamp of the reply";
  EXPECT_EQ(im.encoding, "32FC1");
  ASSERT_EQ(im.width, info.nx);
  ASSERT_EQ(im.height, info.nz);
  ASSERT_EQ(im.data.size(), std::size_t{info.nx} * info.nz * sizeof(float));

  // The hole in the TRUE probe frame, from the scene through the transforms; its top faces the aperture.
  const Eigen::Vector3d centre = truth_.inverse() * (plate_.specimen * plate_.hole);
  ASSERT_LT(std::abs(centre.y()), 1e-9) << "the hole's centre is not in the imaging plane";
  const Eigen::Vector2d top(centre.x(), centre.z() - plate_.hole_radius);
  // Front-wall and back-wall zones: the gate width of the product's configuration, as depth in the part.
  const double zone = 0.5 * options_.gate.width * info.velocity;
  const double lambda = info.velocity / 5.0e6;
  const ImageFigures f = measure(im, info, zone, plate_.thickness - zone, top, 3.0 * lambda);
  ASSERT_GT(f.background_pixels, 100);
  const double ex = f.peak_x - top.x(), ez = f.peak_z - top.y();
  const double snr_db = 20.0 * std::log10(f.peak / f.background_rms);
  std::printf("hole %s: centre x %.3f z %.3f mm in the probe frame, top z %.3f mm; brightest spot x %.3f z %.3f mm "
              "(error x %+.3f z %+.3f mm), SNR %.1f dB (background rms over %d pixels), image peak %.4g, "
              "front wall %.1f dB, search band z %.2f..%.2f mm\n",
              g_params.defect.c_str(), centre.x() * 1e3, centre.z() * 1e3, top.y() * 1e3, f.peak_x * 1e3,
              f.peak_z * 1e3, ex * 1e3, ez * 1e3, snr_db, f.background_pixels, info.peak_amplitude,
              info.front_wall_amplitude, zone * 1e3, (plate_.thickness - zone) * 1e3);
  EXPECT_LT(std::abs(ex), 0.5e-3);
  EXPECT_LT(std::abs(ez), 0.5e-3);
  EXPECT_GE(snr_db, 12.0);
  RecordProperty("peak_error_x_mm", std::to_string(ex * 1e3));
  RecordProperty("peak_error_z_mm", std::to_string(ez * 1e3));
  RecordProperty("snr_db", std::to_string(snr_db));
  RecordProperty("front_wall_db_coupled", std::to_string(info.front_wall_amplitude));

  // The pose in the reply is the product's estimate (odom -> probe), not the truth.
  const geometry_msgs::Point& p = info.probe_pose.pose.position;
  const Eigen::Vector3d reported(p.x, p.y, p.z);
  EXPECT_EQ(info.probe_pose.header.frame_id, options_.reference_frame);
  EXPECT_LT((reported - estimate_.translation()).norm(), 1e-6);
  EXPECT_NEAR((reported - truth_.translation()).norm(), g_params.estimate_offset, 1e-6);
}

// (3) The probe lifted off the surface (beyond the end effector's compliance) is reported not coupled; back on the
// surface it is coupled again.
TEST_F(UtChain, LiftedProbeIsNotCoupled) {
  putProbe(g_params.lift);
  const snake_msgs::AcquireFrame lifted = g_chain->acquire(30.0);
  ASSERT_TRUE(lifted.response.success) << lifted.response.message;
  EXPECT_FALSE(lifted.response.info.coupled) << lifted.response.message;
  putProbe(0.0);
  const snake_msgs::AcquireFrame back = g_chain->acquire(30.0);
  ASSERT_TRUE(back.response.success) << back.response.message;
  EXPECT_TRUE(back.response.info.coupled) << back.response.message;
  std::printf("lifted %.1f mm: coupled %d, front wall %.1f dB (%s); back on the surface: coupled %d, front wall "
              "%.1f dB\n",
              g_params.lift * 1e3, lifted.response.info.coupled, lifted.response.info.front_wall_amplitude,
              lifted.response.message.c_str(), back.response.info.coupled, back.response.info.front_wall_amplitude);
  RecordProperty("front_wall_db_lifted", std::to_string(lifted.response.info.front_wall_amplitude));
}

// (4) After the emulator drops the connection, ut_imaging reconnects and acquires again within 10 s.
TEST_F(UtChain, ReconnectsAfterTheInstrumentDrops) {
  putProbe(0.0);
  ASSERT_TRUE(g_chain->acquire(30.0).response.success);
  std_srvs::Trigger drop;
  ASSERT_TRUE(ros::service::call(g_params.instrument_node + "/drop_connection", drop));
  EXPECT_TRUE(drop.response.success) << "no client was connected: " << drop.response.message;
  const Clock::time_point t0 = Clock::now();
  int calls = 0;
  const snake_msgs::AcquireFrame again = g_chain->acquire(15.0, &calls);
  const double reconnect_s = secondsSince(t0);
  ASSERT_TRUE(again.response.success) << again.response.message;
  EXPECT_LT(reconnect_s, 10.0);
  EXPECT_TRUE(again.response.info.coupled) << again.response.message;
  std::printf("after ~drop_connection: acquiring again after %.2f s (%d calls)\n", reconnect_s, calls);
  RecordProperty("reconnect_s", std::to_string(reconnect_s));
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_ut_chain");
  ros::NodeHandle pnh("~");
  pnh.getParam("scene", g_params.scene);
  pnh.getParam("defect", g_params.defect);
  pnh.getParam("ut_imaging_config", g_params.ut_imaging_config);
  pnh.param<std::string>("instrument_node", g_params.instrument_node, "/sim_instrument");
  pnh.param("row_offset", g_params.row_offset, 0.0015);
  pnh.param("estimate_offset", g_params.estimate_offset, 0.0003);
  pnh.param("lift", g_params.lift, 0.005);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  ::testing::AddGlobalTestEnvironment(new ChainEnvironment);
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  return result;
}
