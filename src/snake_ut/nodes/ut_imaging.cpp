// ut_imaging node: a thin ROS adapter around snake_ut's AcquisitionWorkflow (acquisition_workflow.h), which does
// acquire -> TFM -> sink -> store and the streaming. The node gives it ROS time, a tf lookup as the pose provider
// and a sink that publishes; it maps the services onto it and reports it on /diagnostics.
//
// Parameters: ~config (config/ut_imaging.yaml, required); optional overrides of the file: ~host, ~port,
// ~storage_directory, ~stream_rate (Hz), ~stream_store (bool).
// Services: ~acquire (snake_msgs/AcquireFrame: one frame per scan point), ~stream (std_srvs/SetBool).
// Topics: ~image (sensor_msgs/Image 32FC1 amplitude, frame_id probe, row = z, column = x), ~image_db (mono8 dB
// view), ~info (snake_msgs/TfmImageInfo), ~fmc_info (snake_msgs/FmcFrameInfo), /diagnostics.
// The probe pose comes from tf (reference <- probe) at the acquisition stamp; nothing under sim/ is read.
#include <diagnostic_updater/diagnostic_updater.h>
#include <diagnostic_updater/update_functions.h>
#include <ros/ros.h>
#include <snake_msgs/AcquireFrame.h>
#include <std_srvs/SetBool.h>
#include <tf2_ros/transform_listener.h>

#include <algorithm>
#include <memory>

#include "snake_ut/conversions.h"

namespace snake_ut {

class UtImagingNode {
 public:
  UtImagingNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh), tf_listener_(tf_buffer_) {}

  /** @brief Loads and validates the options (a message naming the key on failure), starts the workflow. */
  bool init() {
    std::string config;
    if (!pnh_.getParam("config", config)) {
      ROS_FATAL("ut_imaging: parameter ~config (path of ut_imaging.yaml) is required");
      return false;
    }
    ImagingNodeOptions options;
    try {
      options = loadImagingNodeOptions(config);
      std::string host;
      int port = 0;
      if (pnh_.getParam("host", host)) options.instrument.host = host;
      if (pnh_.getParam("port", port)) {
        snake_common::require(port >= 1 && port <= 65535, "~port", "must be in [1, 65535]");
        options.instrument.port = static_cast<std::uint16_t>(port);
      }
      pnh_.getParam("storage_directory", options.storage.directory);
      pnh_.getParam("stream_rate", options.stream_rate);
      pnh_.getParam("stream_store", options.stream_store);
      AcquisitionWorkflow::Callbacks callbacks;
      callbacks.pose = [this](double stamp) { return lookUpProbePose(stamp); };
      callbacks.sink = [this](const AcquiredImage& image) { publish(image); };
      callbacks.clock = [] { return ros::Time::now().toSec(); };
      callbacks.stream_result = [](const AcquisitionOutcome& o) {
        if (!o.success) ROS_WARN_THROTTLE(5.0, "ut_imaging: stream: %s", o.message.c_str());
      };
      workflow_ = std::make_unique<AcquisitionWorkflow>(options, std::move(callbacks));
    } catch (const snake_common::OptionsError& e) {
      ROS_FATAL("ut_imaging: invalid configuration %s: %s", config.c_str(), e.what());
      return false;
    } catch (const std::exception& e) {
      ROS_FATAL("ut_imaging: %s", e.what());
      return false;
    }
    const ImagingNodeOptions& o = workflow_->options();
    image_pub_ = pnh_.advertise<sensor_msgs::Image>("image", 2);
    image_db_pub_ = pnh_.advertise<sensor_msgs::Image>("image_db", 2);
    info_pub_ = pnh_.advertise<snake_msgs::TfmImageInfo>("info", 10);
    fmc_info_pub_ = pnh_.advertise<snake_msgs::FmcFrameInfo>("fmc_info", 10);
    services_.push_back(pnh_.advertiseService("acquire", &UtImagingNode::onAcquire, this));
    services_.push_back(pnh_.advertiseService("stream", &UtImagingNode::onStream, this));

    updater_.setHardwareID(o.instrument.host + ":" + std::to_string(o.instrument.port));
    updater_.add("instrument", this, &UtImagingNode::diagnoseInstrument);
    updater_.add("imaging", this, &UtImagingNode::diagnoseImaging);
    frequency_ = std::make_unique<diagnostic_updater::FrequencyStatus>(
        diagnostic_updater::FrequencyStatusParam(&min_rate_, &max_rate_, 0.5, 10), "frame rate");
    updater_.add(*frequency_);
    diag_timer_ = nh_.createWallTimer(ros::WallDuration(0.5), [this](const ros::WallTimerEvent&) {
      const bool connected = workflow_->session().connected;
      if (connected != last_connected_) updater_.force_update();  // a lost link shows at once
      else updater_.update();
      last_connected_ = connected;
    });

    workflow_->start();
    noteRate(o.stream_rate);
    ROS_INFO("ut_imaging: instrument %s:%u, %s, %d x %d pixels, storage %s", o.instrument.host.c_str(),
             o.instrument.port, toString(o.tfm.setup.couplant.type), o.tfm.tfm.grid.nx, o.tfm.tfm.grid.nz,
             o.storage.enabled ? o.storage.directory.c_str() : "off");
    return true;
  }

  void shutdown() {
    if (workflow_) workflow_->stop();
  }

 private:
  StampedProbePose lookUpProbePose(double stamp) {
    const ImagingNodeOptions& o = workflow_->options();
    try {
      return toStampedProbePose(
          tf_buffer_.lookupTransform(o.reference_frame, o.probe_frame, ros::Time(stamp), ros::Duration(o.tf_timeout)));
    } catch (const tf2::TransformException& e) {
      StampedProbePose unknown;
      unknown.error = "tf " + o.reference_frame + " <- " + o.probe_frame + " at the acquisition stamp: " + e.what();
      return unknown;
    }
  }

  void publish(const AcquiredImage& a) {
    const ImagingNodeOptions& o = workflow_->options();
    std_msgs::Header header;
    header.stamp = ros::Time(a.stamp);
    header.frame_id = o.probe_frame;
    const geometry_msgs::PoseStamped pose = toPoseStamped(a.pose, header.stamp);
    image_pub_.publish(toAmplitudeImage(a.result.image, header));
    image_db_pub_.publish(
        toDecibelImage(toDecibelView(a.result.image, o.dynamic_range_db), a.result.image.grid, header));
    info_pub_.publish(toTfmImageInfo(a.result, o.tfm.setup, header, a.frame.frame_index, a.scan_point, pose));
    fmc_info_pub_.publish(toFmcFrameInfo(a.frame.fmc, header, a.frame.frame_index, a.scan_point, pose));
    frequency_->tick();
  }

  bool onAcquire(snake_msgs::AcquireFrame::Request& req, snake_msgs::AcquireFrame::Response& res) {
    const AcquisitionOutcome o = workflow_->acquire(req.scan_point_index, req.store);
    res.success = o.success;
    res.message = o.message;
    if (o.image) {
      const AcquiredImage& a = *o.image;
      std_msgs::Header header;
      header.stamp = ros::Time(a.stamp);
      header.frame_id = workflow_->options().probe_frame;
      res.info = toTfmImageInfo(a.result, workflow_->options().tfm.setup, header, a.frame.frame_index, a.scan_point,
                                toPoseStamped(a.pose, header.stamp));
    }
    if (res.success) ROS_INFO("ut_imaging: scan point %u: %s", req.scan_point_index, o.message.c_str());
    else ROS_WARN("ut_imaging: scan point %u: %s", req.scan_point_index, o.message.c_str());
    return true;
  }

  bool onStream(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
    const ImagingNodeOptions& o = workflow_->options();
    if (!req.data) {
      workflow_->stopStream();
      noteRate(0.0);
      res.success = true;
      res.message = "streaming stopped";
      return true;
    }
    double rate = o.stream_rate > 0 ? o.stream_rate : std::min(1.0, o.stream_max_rate);
    pnh_.getParam("stream_rate", rate);
    bool store = o.stream_store;
    pnh_.getParam("stream_store", store);
    const snake_common::Status s = workflow_->startStream(rate, store);
    res.success = s.isOk();
    res.message = s ? "streaming at " + std::to_string(rate) + " Hz" + (store ? ", storing every frame" : "")
                    : "~stream_rate / ~stream_store: " + s.message();
    if (s) noteRate(rate);
    return true;
  }

  // The bounds the "frame rate" diagnostic checks against (it reads them through pointers).
  void noteRate(double rate) {
    min_rate_ = rate > 0 ? 0.5 * rate : 0.0;
    max_rate_ = rate > 0 ? 2.0 * rate : 1e9;
  }

  void diagnoseInstrument(diagnostic_updater::DiagnosticStatusWrapper& st) {
    const ImagingNodeOptions& o = workflow_->options();
    const SessionState s = workflow_->session();
    if (s.have_info) updater_.setHardwareID(s.info.model + " " + s.info.serial);
    if (s.connected) {
      st.summary(diagnostic_msgs::DiagnosticStatus::OK, "connected");
    } else if (s.released) {
      st.summaryf(diagnostic_msgs::DiagnosticStatus::OK,
                  "idle, session ended by the instrument (%s); reopened by the next acquisition",
                  s.released_reason.c_str());
    } else {
      st.summaryf(diagnostic_msgs::DiagnosticStatus::ERROR, "disconnected: %s", s.last_error.c_str());
    }
    st.add("host", o.instrument.host + ":" + std::to_string(o.instrument.port));
    st.add("model", s.info.model);
    st.add("serial", s.info.serial);
    st.add("firmware", s.info.firmware);
    st.add("connects", s.connects);
    st.add("failures", s.failures);
    st.add("sessions ended by the instrument", s.releases);
    st.add("retry in (s)", s.retry_in);
    st.add("last error", s.last_error);
  }

  void diagnoseImaging(diagnostic_updater::DiagnosticStatusWrapper& st) {
    const WorkflowStatus w = workflow_->status();
    if (w.frames == 0) st.summary(diagnostic_msgs::DiagnosticStatus::OK, "no frame yet");
    else if (!w.last_gate.coupled)
      st.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "not coupled: %s", w.last_gate.reason.c_str());
    else if (!w.pose_known) st.summary(diagnostic_msgs::DiagnosticStatus::WARN, "probe pose unknown (tf)");
    else st.summary(diagnostic_msgs::DiagnosticStatus::OK, "coupled");
    st.add("frames", w.frames);
    st.add("coupled", w.last_gate.coupled);
    st.add("front wall (dB re FS)", w.last_gate.front_wall_db);
    st.add("part echo (dB re FS)", w.last_gate.part_db);
    st.add("TFM time (s)", w.last_form_time);
    st.add("probe pose from tf", w.pose_known ? "yes" : "no");
    st.add("stored frames", w.stored_frames);
    st.add("storage file", w.storage_path);
    st.add("streaming (Hz)", w.stream_rate);
    st.add("stream overruns", w.stream_overruns);
    st.add("last error", w.last_error);
  }

  ros::NodeHandle nh_, pnh_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  std::unique_ptr<AcquisitionWorkflow> workflow_;
  ros::Publisher image_pub_, image_db_pub_, info_pub_, fmc_info_pub_;
  std::vector<ros::ServiceServer> services_;
  diagnostic_updater::Updater updater_;
  std::unique_ptr<diagnostic_updater::FrequencyStatus> frequency_;
  double min_rate_ = 0.0, max_rate_ = 1e9;
  ros::WallTimer diag_timer_;
  bool last_connected_ = false;
};

}  // namespace snake_ut

int main(int argc, char** argv) {
  ros::init(argc, argv, "ut_imaging");
  snake_ut::UtImagingNode node{ros::NodeHandle(), ros::NodeHandle("~")};
  if (!node.init()) return 1;
  // Service calls take a frame time and a TFM: a second thread keeps diagnostics and tf flowing meanwhile.
  ros::AsyncSpinner spinner(3);
  spinner.start();
  ros::waitForShutdown();
  node.shutdown();
  return 0;
}
