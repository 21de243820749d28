// ut_imaging node: a thin ROS adapter around snake_ut's imaging core (imaging_pipeline.h).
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

#include <atomic>
#include <memory>
#include <mutex>
#include <thread>

#include "snake_ut/conversions.h"
#include "snake_ut/imaging_pipeline.h"

namespace snake_ut {

class UtImagingNode {
 public:
  UtImagingNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh), tf_listener_(tf_buffer_) {}

  /** @brief Loads and validates the options (a message naming the key on failure), starts the link. */
  bool init() {
    std::string config;
    if (!pnh_.getParam("config", config)) {
      ROS_FATAL("ut_imaging: parameter ~config (path of ut_imaging.yaml) is required");
      return false;
    }
    try {
      options_ = loadImagingNodeOptions(config);
      std::string host;
      int port = 0;
      if (pnh_.getParam("host", host)) options_.instrument.host = host;
      if (pnh_.getParam("port", port)) {
        if (port < 1 || port > 65535) throw ConfigError("~port", "must be in [1, 65535]");
        options_.instrument.port = static_cast<std::uint16_t>(port);
      }
      pnh_.getParam("storage_directory", options_.storage.directory);
      pnh_.getParam("stream_rate", options_.stream_rate);
      pnh_.getParam("stream_store", options_.stream_store);
      options_.validate();
      pipeline_ = std::make_unique<ImagingPipeline>(options_.tfm, options_.gate);
      storage_ = std::make_unique<StorageSession>(options_.storage, options_.tfm.setup);
      session_ = std::make_unique<InstrumentSession>(options_.instrument, options_.acquisition, options_.reconnect);
    } catch (const ConfigError& e) {
      ROS_FATAL("ut_imaging: invalid configuration %s: %s", config.c_str(), e.what());
      return false;
    } catch (const std::exception& e) {
      ROS_FATAL("ut_imaging: %s", e.what());
      return false;
    }
    image_pub_ = pnh_.advertise<sensor_msgs::Image>("image", 2);
    image_db_pub_ = pnh_.advertise<sensor_msgs::Image>("image_db", 2);
    info_pub_ = pnh_.advertise<snake_msgs::TfmImageInfo>("info", 10);
    fmc_info_pub_ = pnh_.advertise<snake_msgs::FmcFrameInfo>("fmc_info", 10);
    services_.push_back(pnh_.advertiseService("acquire", &UtImagingNode::onAcquire, this));
    services_.push_back(pnh_.advertiseService("stream", &UtImagingNode::onStream, this));

    updater_.setHardwareID(options_.instrument.host + ":" + std::to_string(options_.instrument.port));
    updater_.add("instrument", this, &UtImagingNode::diagnoseInstrument);
    updater_.add("imaging", this, &UtImagingNode::diagnoseImaging);
    frequency_ = std::make_unique<diagnostic_updater::FrequencyStatus>(
        diagnostic_updater::FrequencyStatusParam(&min_rate_, &max_rate_, 0.5, 10), "frame rate");
    updater_.add(*frequency_);
    diag_timer_ = nh_.createWallTimer(ros::WallDuration(0.5), [this](const ros::WallTimerEvent&) {
      const bool connected = session_->state().connected;
      if (connected != last_connected_) updater_.force_update();  // a lost link shows at once
      else updater_.update();
      last_connected_ = connected;
    });

    session_->start();
    setStreaming(options_.stream_rate, options_.stream_store);
    ROS_INFO("ut_imaging: instrument %s:%u, %s, %d x %d pixels, storage %s", options_.instrument.host.c_str(),
             options_.instrument.port, toString(options_.tfm.setup.couplant.type), options_.tfm.tfm.grid.nx,
             options_.tfm.tfm.grid.nz, options_.storage.enabled ? options_.storage.directory.c_str() : "off");
    return true;
  }

  void shutdown() {
    setStreaming(0.0, false);
    if (session_) session_->stop();
    std::lock_guard<std::mutex> lock(acquire_mutex_);
    if (storage_) storage_->close();
  }

 private:
  // One frame: trigger, tf, TFM, publish, store. Serialised: the service and the stream share the instrument.
  bool acquireOnce(std::uint32_t scan_point, bool store, snake_msgs::TfmImageInfo* info, std::string* message) {
    std::lock_guard<std::mutex> lock(acquire_mutex_);
    FmcFrameMessage frame;
    const ros::Time requested = ros::Time::now();
    if (!session_->acquire(&frame, message)) {
      noteError(*message);
      return false;
    }
    // The frame was acquired right after the request: stamp the middle of its acquisition.
    const ros::Time stamp = requested + ros::Duration(0.5 * options_.acquisition.acquisitionTime());
    std::string notes;
    geometry_msgs::PoseStamped pose = invalidPose(stamp);
    try {
      pose = toPoseStamped(tf_buffer_.lookupTransform(options_.reference_frame, options_.probe_frame, stamp,
                                                      ros::Duration(options_.tf_timeout)));
    } catch (const tf2::TransformException& e) {
      notes += "probe pose unknown (tf " + options_.reference_frame + " <- " + options_.probe_frame +
               " at the acquisition stamp: " + e.what() + "); image published with an invalid pose; ";
      tf_ok_ = false;
    }
    if (poseValid(pose)) tf_ok_ = true;
    ImagingResult result;
    try {
      result = pipeline_->process(frame.fmc);
    } catch (const std::exception& e) {
      *message = std::string("imaging failed: ") + e.what();
      noteError(*message);
      return false;
    }
    std_msgs::Header header;
    header.stamp = stamp;
    header.frame_id = options_.probe_frame;
    *info = toTfmImageInfo(result, options_.tfm.setup, header, frame.frame_index, scan_point, pose);
    image_pub_.publish(toAmplitudeImage(result.image, header));
    image_db_pub_.publish(toDecibelImage(toDecibelView(result.image, options_.dynamic_range_db), result.image.grid,
                                         header));
    info_pub_.publish(*info);
    fmc_info_pub_.publish(toFmcFrameInfo(frame.fmc, header, frame.frame_index, scan_point, pose));
    frequency_->tick();
    bool ok = true;
    if (store) {
      try {
        FrameRecord record;
        record.frame_index = frame.frame_index;
        record.scan_point_index = scan_point;
        record.stamp = stamp.toSec();
        record.pose_valid = poseValid(pose);
        if (record.pose_valid) record.pose = toProbePose(pose);
        storage_->store(frame.fmc, result, record);
        notes += "stored as frame " + std::to_string(storage_->frames() - 1) + " of " + storage_->path() + "; ";
        std::lock_guard<std::mutex> s(status_mutex_);
        stored_frames_ = storage_->frames();
        storage_path_ = storage_->path();
      } catch (const std::exception& e) {
        notes += std::string("storage failed: ") + e.what() + "; ";
        noteError(notes);
        ok = false;
      }
    }
    if (!result.gate.coupled) notes += "not coupled: " + result.gate.reason + "; ";
    {
      std::lock_guard<std::mutex> s(status_mutex_);
      last_result_ = result.gate;
      last_form_time_ = result.form_time;
      ++frames_;
    }
    *message = "frame " + std::to_string(frame.frame_index) + ", peak " + std::to_string(result.peak.value) +
               " at x " + std::to_string(result.peak.x * 1e3) + " mm, z " + std::to_string(result.peak.z * 1e3) +
               " mm" + (notes.empty() ? "" : "; " + notes.substr(0, notes.size() - 2));
    return ok;
  }

  bool onAcquire(snake_msgs::AcquireFrame::Request& req, snake_msgs::AcquireFrame::Response& res) {
    std::string message;
    res.success = acquireOnce(req.scan_point_index, req.store, &res.info, &message);
    res.message = message;
    if (res.success) ROS_INFO("ut_imaging: scan point %u: %s", req.scan_point_index, message.c_str());
    else ROS_WARN("ut_imaging: scan point %u: %s", req.scan_point_index, message.c_str());
    return true;
  }

  bool onStream(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
    double rate = options_.stream_rate > 0 ? options_.stream_rate : std::min(1.0, options_.stream_max_rate);
    pnh_.getParam("stream_rate", rate);
    bool store = options_.stream_store;
    pnh_.getParam("stream_store", store);
    if (req.data && !(rate > 0 && rate <= options_.stream_max_rate)) {
      res.success = false;
      res.message = "~stream_rate " + std::to_string(rate) + " Hz is outside (0, " +
                    std::to_string(options_.stream_max_rate) + "] Hz";
      return true;
    }
    if (req.data && store && !options_.storage.enabled) {
      res.success = false;
      res.message = "~stream_store is true but storage is disabled (storage.enabled: false)";
      return true;
    }
    setStreaming(req.data ? rate : 0.0, store);
    res.success = true;
    res.message = req.data ? "streaming at " + std::to_string(rate) + " Hz" + (store ? ", storing every frame" : "")
                           : "streaming stopped";
    return true;
  }

  void setStreaming(double rate, bool store) {
    std::lock_guard<std::mutex> lock(stream_mutex_);
    streaming_ = false;
    if (stream_thread_.joinable()) stream_thread_.join();
    min_rate_ = rate > 0 ? 0.5 * rate : 0.0;
    max_rate_ = rate > 0 ? 2.0 * rate : 1e9;
    if (rate <= 0) return;
    streaming_ = true;
    stream_thread_ = std::thread([this, rate, store] {
      ros::WallRate r(rate);
      while (streaming_ && ros::ok()) {
        snake_msgs::TfmImageInfo info;
        std::string message;
        // Scan point index of a streamed frame: the node's stream frame count, over all streams of this run.
        if (!acquireOnce(stream_frames_++, store, &info, &message))
          ROS_WARN_THROTTLE(5.0, "ut_imaging: stream: %s", message.c_str());
        r.sleep();
      }
    });
  }

  void noteError(const std::string& e) {
    std::lock_guard<std::mutex> s(status_mutex_);
    last_error_ = e;
  }

  void diagnoseInstrument(diagnostic_updater::DiagnosticStatusWrapper& st) {
    const SessionState s = session_->state();
    if (s.have_info) updater_.setHardwareID(s.info.model + " " + s.info.serial);
    if (s.connected) st.summary(diagnostic_msgs::DiagnosticStatus::OK, "connected");
    else st.summaryf(diagnostic_msgs::DiagnosticStatus::ERROR, "disconnected: %s", s.last_error.c_str());
    st.add("host", options_.instrument.host + ":" + std::to_string(options_.instrument.port));
    st.add("model", s.info.model);
    st.add("serial", s.info.serial);
    st.add("firmware", s.info.firmware);
    st.add("connects", s.connects);
    st.add("failures", s.failures);
    st.add("retry in (s)", s.retry_in);
    st.add("last error", s.last_error);
  }

  void diagnoseImaging(diagnostic_updater::DiagnosticStatusWrapper& st) {
    std::lock_guard<std::mutex> s(status_mutex_);
    if (frames_ == 0) st.summary(diagnostic_msgs::DiagnosticStatus::OK, "no frame yet");
    else if (!last_result_.coupled) st.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "not coupled: %s",
                                                last_result_.reason.c_str());
    else if (!tf_ok_) st.summary(diagnostic_msgs::DiagnosticStatus::WARN, "probe pose unknown (tf)");
    else st.summary(diagnostic_msgs::DiagnosticStatus::OK, "coupled");
    st.add("frames", frames_);
    st.add("coupled", last_result_.coupled);
    st.add("front wall (dB re FS)", last_result_.front_wall_db);
    st.add("part echo (dB re FS)", last_result_.part_db);
    st.add("TFM time (s)", last_form_time_);
    st.add("probe pose from tf", tf_ok_ ? "yes" : "no");
    st.add("stored frames", stored_frames_);
    st.add("storage file", storage_path_);
    st.add("last error", last_error_);
  }

  ros::NodeHandle nh_, pnh_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  ImagingNodeOptions options_;
  std::unique_ptr<ImagingPipeline> pipeline_;
  std::unique_ptr<StorageSession> storage_;
  std::unique_ptr<InstrumentSession> session_;
  ros::Publisher image_pub_, image_db_pub_, info_pub_, fmc_info_pub_;
  std::vector<ros::ServiceServer> services_;
  diagnostic_updater::Updater updater_;
  std::unique_ptr<diagnostic_updater::FrequencyStatus> frequency_;
  double min_rate_ = 0.0, max_rate_ = 1e9;
  ros::WallTimer diag_timer_;
  bool last_connected_ = false;
  std::mutex acquire_mutex_, status_mutex_;
  std::atomic<bool> streaming_{false};
  std::uint32_t stream_frames_ = 0;  // streamed frames since start-up (only the stream thread touches it)
  std::thread stream_thread_;
  std::atomic<bool> tf_ok_{true};
  GateResult last_result_;
  double last_form_time_ = 0.0;
  std::uint32_t frames_ = 0;
  int stored_frames_ = 0;
  std::string last_error_, storage_path_;
  std::mutex stream_mutex_;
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
