/**
 * @file acquisition_workflow.h
 * @brief The ut_imaging node's acquisition workflow without ROS: acquire a frame from the instrument, look up the
 *        probe pose at its stamp, form the TFM image, hand it to a sink (the node publishes it), store it in the
 *        run's MFMC file; once per request or streamed at a rate.
 *
 * The node adapts ROS around it: its services call acquire() and startStream() / stopStream(), its pose provider
 * is a tf lookup, its sink publishes, its diagnostics read status() and session().
 */
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <snake_common/control_loop.h>
#include <snake_common/status.h>

#include "snake_ut/imaging_pipeline.h"

namespace snake_ut {

/** @brief The probe pose at an acquisition stamp as the pose provider found it: reference frame <- probe frame. */
struct StampedProbePose {
  bool valid = false;                               ///< the provider knew the pose
  std::string frame;                                ///< reference frame the pose is given in
  Vec3 position{{0, 0, 0}};                         ///< m
  std::array<double, 4> orientation{{0, 0, 0, 0}};  ///< unit quaternion x, y, z, w; all zero when not valid
  std::string error;                                ///< why the pose is unknown ("" when valid)

  /** @brief The MFMC placement: position and the probe's x and y axes in the reference frame (all zero when not
   *  valid). */
  ProbePose placement() const;
};

/**
 * @brief Returns the probe pose at a stamp (s, on the workflow's clock), or one with valid false and the reason.
 *        Called once per frame, before the image is formed; it may block (a tf wait) and may throw (the
 *        exception's text becomes the reason).
 */
using PoseProvider = std::function<StampedProbePose(double stamp)>;

/** @brief One formed frame, as the sink receives it. */
struct AcquiredImage {
  FmcFrameMessage frame;         ///< the instrument's frame (samples, index)
  ImagingResult result;          ///< image, peak, gate, TFM time
  StampedProbePose pose;         ///< the probe pose at the stamp (maybe invalid)
  std::uint32_t scan_point = 0;  ///< caller's scan point (the stream's frame count for streamed frames)
  double stamp = 0.0;            ///< s on the workflow's clock: the middle of the acquisition
};

/** @brief Receives every formed frame (the node publishes it); called on the acquiring thread, before storage. */
using ImageSink = std::function<void(const AcquiredImage&)>;

/** @brief What one acquisition did. */
struct AcquisitionOutcome {
  bool success = false;  ///< formed (and stored when asked)
  /** @brief "frame N, peak ... at x .. mm, z .. mm; notes" or why it failed. */
  std::string message;
  /** @brief The formed frame (also when only storing failed); null when no image was formed. */
  std::shared_ptr<const AcquiredImage> image;
};

/** @brief The workflow's own state, for diagnostics (copied under its lock). */
struct WorkflowStatus {
  std::uint32_t frames = 0;           ///< frames formed since start
  GateResult last_gate;               ///< gate of the last frame
  double last_form_time = 0.0;        ///< s, TFM time of the last frame
  bool pose_known = true;             ///< the last pose lookup succeeded (true before the first)
  int stored_frames = 0;              ///< frames in the current run file
  std::string storage_path;           ///< current run file ("" before the first stored frame)
  std::string last_error;             ///< last failure of an acquisition ("" when none)
  bool streaming = false;             ///< a stream runs
  double stream_rate = 0.0;           ///< Hz of the running stream (0 when none)
  bool stream_store = false;          ///< the running stream stores every frame
  std::uint64_t stream_overruns = 0;  ///< stream cycles that started a whole period late (frames slower than the rate)
};

/** @brief acquire -> pose -> TFM -> sink -> store, on request or streamed. Thread-safe. */
class AcquisitionWorkflow {
 public:
  /** @brief What the workflow is handed. */
  struct Callbacks {
    PoseProvider pose;  ///< required
    ImageSink sink;     ///< required
    /** @brief Stamps in s (the node: ROS time); empty: the system clock, s since the epoch. */
    std::function<double()> clock;
    /** @brief Optional: the outcome of every streamed acquisition (the node logs failures). */
    std::function<void(const AcquisitionOutcome&)> stream_result;
  };

  /**
   * @brief Validates the options, builds the TFM pipeline, the storage and the instrument session; starts nothing.
   * @throws snake_common::OptionsError naming the key; std::invalid_argument without a pose provider or a sink
   */
  AcquisitionWorkflow(const ImagingNodeOptions& options, Callbacks callbacks);
  ~AcquisitionWorkflow();
  AcquisitionWorkflow(const AcquisitionWorkflow&) = delete;
  AcquisitionWorkflow& operator=(const AcquisitionWorkflow&) = delete;

  /** @brief Starts the instrument session, and the stream when options.stream_rate > 0. */
  void start();
  /** @brief Stops the stream and the session, closes the run file. */
  void stop();

  /**
   * @brief One frame: trigger, pose at its stamp, TFM, sink, and storage when @p store. Serialised with the stream
   *        (they share the instrument). A frame without a known pose is still formed, handed on and stored, with
   *        the pose flagged invalid and the message saying so.
   * @param scan_point caller's index, stored with the frame @param store also append it to the run's MFMC file
   */
  AcquisitionOutcome acquire(std::uint32_t scan_point, bool store);

  /**
   * @brief (Re)starts streaming at @p rate, replacing a running stream; every frame gets the next stream index
   *        as its scan point.
   * @return an error (kOutOfRange: rate outside (0, stream.max_rate]; kNotReady: @p store while storage is
   *         disabled), and nothing changes then
   */
  snake_common::Status startStream(double rate, bool store);
  /** @brief Stops the stream (no frame is taken after it returns). */
  void stopStream();

  /** @brief The workflow's state. */
  WorkflowStatus status() const;
  /** @brief The instrument session's state. */
  SessionState session() const { return session_.state(); }
  /** @brief Blocks until the instrument session is connected or @p timeout s pass. @return connected */
  bool waitForInstrument(double timeout) const { return session_.waitConnected(timeout); }
  /** @brief The options in use. */
  const ImagingNodeOptions& options() const { return options_; }

 private:
  double now() const;
  void noteError(const std::string& what);

  ImagingNodeOptions options_;
  Callbacks callbacks_;
  ImagingPipeline pipeline_;
  StorageSession storage_;
  InstrumentSession session_;

  std::mutex acquire_mutex_;  // one acquisition at a time: pipeline_, storage_
  mutable std::mutex status_mutex_;
  WorkflowStatus status_;

  std::mutex stream_mutex_;  // stream_loop_, stream_thread_
  std::unique_ptr<snake_common::FixedRateLoop> stream_loop_;
  std::thread stream_thread_;
  std::atomic<std::uint32_t> stream_frames_{0};  // streamed frames since construction: their scan points
};

}  // namespace snake_ut
