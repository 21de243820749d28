// sim_instrument: the phased-array instrument emulator.  A TCP server of snake_ut's instrument protocol (the one the
// client speaks with the real module) whose FMC frames are synthesised from the TRUE probe pose (tf, under sim/)
// against the scene's specimen and its defects.  Thin: everything but tf, services and diagnostics is in
// snake_sim_instrument (ROS-free).
#include "path_param.h"

#include <snake_sim/instrument/instrument_options.h>
#include <snake_sim/instrument/instrument_server.h>
#include <snake_sim/instrument/probe_view.h>
#include <snake_ut/tfm.h>
#include <snake_world/scene.h>

#include <malloc.h>

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <std_srvs/SetBool.h>
#include <std_srvs/Trigger.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_listener.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <string>

namespace si = snake_sim::instrument;

int main(int argc, char** argv) {
  // Each frame passes through three 16 MiB buffers (samples, encoded frame, message). glibc raises its mmap threshold
  // to the size of a freed mapping, so after the first frame these came from the heap and a whole frame could stay
  // resident between acquisitions (the soak saw the floor step up by 32 MiB under load). A fixed threshold keeps them
  // mapped and returned to the system when freed: RSS between frames stays at its floor.
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
  ros::init(argc, argv, "sim_instrument");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  const std::string probe_frame = pnh.param<std::string>("probe_frame", "sim/probe");
  const double tf_timeout = pnh.param("tf_timeout", 0.2);
  const int port = pnh.param("port", -1);                   // -1: the config file's
  const double compliance = pnh.param("compliance", -1.0);  // m; < 0: the config file's

  si::SimInstrumentConfig config;
  snake_world::Scene scene;
  std::unique_ptr<si::FrameSynthesizer> synth;
  try {
    const std::string config_file = snake_sim::requiredPathParam(pnh, "config", "config/sim_instrument.yaml");
    const std::string scene_file = snake_sim::requiredPathParam(pnh, "scene", "config/scenes/plate_behind_wall.yaml");
    const std::string probe_file = snake_sim::requiredPathParam(pnh, "probe_config", "config/probe_5l64.yaml");
    const std::string tfm_file = snake_sim::requiredPathParam(pnh, "tfm_config", "config/tfm.yaml");
    config = si::loadSimInstrumentConfig(config_file);
    if (port >= 0) config.server.port = port;
    if (compliance >= 0.0) config.geometry.compliance = compliance;
    config.server.validate("~");
    config.geometry.validate("~");
    scene = snake_world::loadScene(scene_file);
    const snake_ut::TfmConfig tfm = snake_ut::loadTfmConfigFiles(tfm_file, probe_file);
    const snake_ut::ForwardModelOptions model = snake_ut::loadForwardModelFile(tfm_file);
    if (config.server.info.max_elements > tfm.setup.probe.elements) {
      throw std::invalid_argument(config_file + ": sim_instrument.limits.max_elements " +
                                  std::to_string(config.server.info.max_elements) + " above the probe's " +
                                  std::to_string(tfm.setup.probe.elements) + " elements (" + probe_file + ")");
    }
    synth = std::make_unique<si::FrameSynthesizer>(scene.specimen, tfm.setup, model, config.geometry);
  } catch (const std::exception& e) {
    ROS_FATAL("sim_instrument: %s", e.what());
    return 1;
  }

  tf2_ros::Buffer tf_buffer;
  tf2_ros::TransformListener tf_listener(tf_buffer);
  std::mutex view_mutex;
  si::ProbeView last_view;
  bool have_view = false;
  std::uint64_t pushed_frames = 0;  // frames taken with the end effector bottomed out (the arm pushing on the part)
  double pushed_max = 0.0;          // m, the deepest push past the compliance so far
  const snake_world::Pose specimen_inverse = scene.specimen.pose.inverse();
  auto bottomedOut = [&](const si::ProbeView& v) {
    char text[160];
    std::snprintf(text, sizeof text, "probe bottomed out: pressed %.1f mm past the %.1f mm compliance", v.pushed * 1e3,
                  config.geometry.compliance * 1e3);
    return std::string(text);
  };
  auto source = [&](const snake_ut::AcquisitionConfig& acquisition, std::uint32_t frame) {
    geometry_msgs::TransformStamped t;
    try {
      t = tf_buffer.lookupTransform(scene.frame, probe_frame, ros::Time(0), ros::Duration(tf_timeout));
    } catch (const tf2::TransformException& e) {
      throw std::runtime_error("no probe pose " + scene.frame + " -> " + probe_frame + ": " + e.what());
    }
    const snake_world::Pose probe_in_specimen = specimen_inverse * tf2::transformToEigen(t);
    si::ProbeView view;
    snake_ut::FmcData fmc = synth->synthesize(probe_in_specimen, acquisition, frame, &view);
    std::lock_guard<std::mutex> lock(view_mutex);
    last_view = view;
    have_view = true;
    if (view.pushed > 0.0) {
      ++pushed_frames;
      pushed_max = std::max(pushed_max, view.pushed);
      ROS_WARN_THROTTLE(1.0, "sim_instrument: %s", bottomedOut(view).c_str());
    }
    return fmc;
  };

  si::InstrumentServer server(config.server, source);
  try {
    server.start();
  } catch (const std::exception& e) {
    ROS_FATAL("sim_instrument: %s", e.what());
    return 1;
  }
  if (config.faults.stop_answering) server.setStopAnswering(true);
  if (config.faults.corrupt_frames > 0) server.corruptNextFrames(config.faults.corrupt_frames);
  pnh.setParam("bound_port", static_cast<int>(server.port()));
  ROS_INFO("sim_instrument: %s on %s:%u, scene %s, probe pose %s -> %s", config.server.info.model.c_str(),
           config.server.bind_address.c_str(), server.port(), scene.name.c_str(), scene.frame.c_str(),
           probe_frame.c_str());

  ros::ServiceServer drop_srv = pnh.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
      "drop_connection", [&](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
        const bool had_client = server.stats().client_connected;
        server.dropConnection();
        res.success = had_client;
        res.message = had_client ? "connection dropped" : "no client connected";
        return true;
      });
  ros::ServiceServer fault_srv = pnh.advertiseService<std_srvs::SetBool::Request, std_srvs::SetBool::Response>(
      "set_fault", [&](std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
        server.setStopAnswering(req.data);
        res.success = true;
        res.message = req.data ? "stopped answering" : "answering again";
        return true;
      });
  ros::ServiceServer corrupt_srv = pnh.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
      "corrupt_frame", [&](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
        server.corruptNextFrames(1);
        res.success = true;
        res.message = "the next frame goes out corrupted";
        return true;
      });

  diagnostic_updater::Updater updater;
  updater.setHardwareID("sim_instrument:" + std::to_string(server.port()));
  updater.add("instrument", [&](diagnostic_updater::DiagnosticStatusWrapper& stat) {
    const si::ServerStats s = server.stats();
    si::ProbeView view;
    bool viewed;
    std::uint64_t pushed_count;
    double pushed_deepest;
    {
      std::lock_guard<std::mutex> lock(view_mutex);
      view = last_view;
      viewed = have_view;
      pushed_count = pushed_frames;
      pushed_deepest = pushed_max;
    }
    if (viewed && view.pushed > 0.0) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, bottomedOut(view));
    } else if (viewed && !view.coupled) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "coupling lost: " + view.reason);
    } else {
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, s.client_connected ? "serving " + s.client_name : "idle");
    }
    stat.add("port", server.port());
    stat.add("sessions", s.sessions);
    stat.add("refused (busy)", s.refused);
    stat.add("closed idle", s.idle_closed);
    stat.add("taken over", s.taken_over);
    stat.add("client idle (s)", s.client_idle);
    stat.add("frames sent", s.frames_sent);
    stat.add("errors sent", s.errors_sent);
    stat.add("last error", s.last_error);
    stat.add("frame time (ms)", s.last_frame_time * 1e3);
    if (viewed) {
      stat.add("probe gap (mm)", view.gap * 1e3);
      stat.add("probe tilt (deg)", view.tilt * 180.0 / M_PI);
      stat.add("defects in view", view.defects.size());
    }
    stat.add("frames bottomed out", pushed_count);
    stat.add("deepest push past compliance (mm)", pushed_deepest * 1e3);
  });

  ros::Rate rate(10.0);
  while (ros::ok()) {
    ros::spinOnce();
    updater.update();
    rate.sleep();
  }
  server.stop();
  return 0;
}
