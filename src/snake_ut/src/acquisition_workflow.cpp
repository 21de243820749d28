#include "snake_ut/acquisition_workflow.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace snake_ut {

ProbePose StampedProbePose::placement() const {
  ProbePose p{{{0, 0, 0}}, {{0, 0, 0}}, {{0, 0, 0}}};
  if (!valid) return p;
  double x = orientation[0], y = orientation[1], z = orientation[2], w = orientation[3];
  const double n = std::sqrt(x * x + y * y + z * z + w * w);
  if (!(n > 0.0)) return p;
  x /= n, y /= n, z /= n, w /= n;
  p.position = position;
  // First and second columns of the rotation matrix of (x, y, z, w).
  p.x_direction = {{1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w)}};
  p.y_direction = {{2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w)}};
  return p;
}

AcquisitionWorkflow::AcquisitionWorkflow(const ImagingNodeOptions& options, Callbacks callbacks)
    : options_((options.validate(), options)),
      callbacks_(std::move(callbacks)),
      pipeline_(options_.tfm, options_.gate),
      storage_(options_.storage, options_.tfm.setup),
      session_(options_.instrument, options_.acquisition, options_.reconnect) {
  if (!callbacks_.pose) throw std::invalid_argument("AcquisitionWorkflow: no pose provider");
  if (!callbacks_.sink) throw std::invalid_argument("AcquisitionWorkflow: no image sink");
}

AcquisitionWorkflow::~AcquisitionWorkflow() { stop(); }

void AcquisitionWorkflow::start() {
  session_.start();
  if (options_.stream_rate > 0) {
    const snake_common::Status s = startStream(options_.stream_rate, options_.stream_store);
    if (!s) throw std::logic_error("AcquisitionWorkflow: " + s.message());  // validate() rules this out
  }
}

void AcquisitionWorkflow::stop() {
  stopStream();
  session_.stop();
  std::lock_guard<std::mutex> lock(acquire_mutex_);
  storage_.close();
}

double AcquisitionWorkflow::now() const {
  if (callbacks_.clock) return callbacks_.clock();
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

void AcquisitionWorkflow::noteError(const std::string& what) {
  std::lock_guard<std::mutex> lock(status_mutex_);
  status_.last_error = what;
}

AcquisitionOutcome AcquisitionWorkflow::acquire(std::uint32_t scan_point, bool store) {
  std::lock_guard<std::mutex> lock(acquire_mutex_);
  AcquisitionOutcome out;
  auto image = std::make_shared<AcquiredImage>();
  image->scan_point = scan_point;
  const double requested = now();
  if (!session_.acquire(&image->frame, &out.message)) {
    noteError(out.message);
    return out;
  }
  // The frame was acquired right after the request: stamp the middle of its acquisition.
  image->stamp = requested + 0.5 * options_.acquisition.acquisitionTime();
  std::string notes;
  try {
    image->pose = callbacks_.pose(image->stamp);
  } catch (const std::exception& e) {
    image->pose = StampedProbePose();
    image->pose.error = e.what();
  }
  if (!image->pose.valid) {
    const std::string why = image->pose.error.empty() ? "the pose provider gave none" : image->pose.error;
    image->pose = StampedProbePose();
    image->pose.error = why;
    notes += "probe pose unknown (" + why + "); image published with an invalid pose; ";
  }
  try {
    image->result = pipeline_.process(image->frame.fmc);
  } catch (const std::exception& e) {
    out.message = std::string("imaging failed: ") + e.what();
    noteError(out.message);
    return out;
  }
  callbacks_.sink(*image);
  out.success = true;
  if (store) {
    try {
      FrameRecord record;
      record.frame_index = image->frame.frame_index;
      record.scan_point_index = scan_point;
      record.stamp = image->stamp;
      record.pose_valid = image->pose.valid;
      record.pose = image->pose.placement();
      storage_.store(image->frame.fmc, image->result, record);
      notes += "stored as frame " + std::to_string(storage_.frames() - 1) + " of " + storage_.path() + "; ";
      std::lock_guard<std::mutex> s(status_mutex_);
      status_.stored_frames = storage_.frames();
      status_.storage_path = storage_.path();
    } catch (const std::exception& e) {
      notes += std::string("storage failed: ") + e.what() + "; ";
      noteError(notes);
      out.success = false;
    }
  }
  const ImagingResult& r = image->result;
  if (!r.gate.coupled) notes += "not coupled: " + r.gate.reason + "; ";
  {
    std::lock_guard<std::mutex> s(status_mutex_);
    status_.last_gate = r.gate;
    status_.last_form_time = r.form_time;
    status_.pose_known = image->pose.valid;
    ++status_.frames;
  }
  out.message = "frame " + std::to_string(image->frame.frame_index) + ", peak " + std::to_string(r.peak.value) +
                " at x " + std::to_string(r.peak.x * 1e3) + " mm, z " + std::to_string(r.peak.z * 1e3) + " mm" +
                (notes.empty() ? "" : "; " + notes.substr(0, notes.size() - 2));
  out.image = std::move(image);
  return out;
}

snake_common::Status AcquisitionWorkflow::startStream(double rate, bool store) {
  using snake_common::FaultCode;
  if (!(std::isfinite(rate) && rate > 0 && rate <= options_.stream_max_rate))
    return snake_common::Status::error(FaultCode::kOutOfRange,
                                       std::to_string(rate) + " Hz is outside (0, " +
                                           std::to_string(options_.stream_max_rate) + "] Hz (stream.max_rate)",
                                       "stream rate");
  if (store && !options_.storage.enabled)
    return snake_common::Status::error(FaultCode::kNotReady, "storage is disabled (storage.enabled: false)",
                                       "storing the stream");
  std::lock_guard<std::mutex> lock(stream_mutex_);
  if (stream_loop_) stream_loop_->stop();
  if (stream_thread_.joinable()) stream_thread_.join();
  stream_loop_ = std::make_unique<snake_common::FixedRateLoop>(rate, 0);
  stream_thread_ = std::thread([this, store, loop = stream_loop_.get()] {
    loop->run([&] {
      const AcquisitionOutcome o = acquire(stream_frames_++, store);
      if (callbacks_.stream_result) callbacks_.stream_result(o);
      std::lock_guard<std::mutex> s(status_mutex_);
      status_.stream_overruns = loop->statistics().overruns;
      return true;
    });
  });
  std::lock_guard<std::mutex> s(status_mutex_);
  status_.streaming = true;
  status_.stream_rate = rate;
  status_.stream_store = store;
  status_.stream_overruns = 0;
  return snake_common::Status::ok();
}

void AcquisitionWorkflow::stopStream() {
  std::lock_guard<std::mutex> lock(stream_mutex_);
  if (stream_loop_) stream_loop_->stop();
  if (stream_thread_.joinable()) stream_thread_.join();
  stream_loop_.reset();
  std::lock_guard<std::mutex> s(status_mutex_);
  status_.streaming = false;
  status_.stream_rate = 0.0;
  status_.stream_store = false;
}

WorkflowStatus AcquisitionWorkflow::status() const {
  std::lock_guard<std::mutex> lock(status_mutex_);
  return status_;
}

}  // namespace snake_ut
