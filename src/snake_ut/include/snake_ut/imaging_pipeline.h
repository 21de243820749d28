/**
 * @file imaging_pipeline.h
 * @brief ROS-free logic of the ut_imaging node: options from YAML, FMC -> TFM image, the front-wall (coupling)
 *        gate, the dB / 8-bit view, the instrument session with reconnection, and the per-run storage session.
 *
 * Coupling (what FrontWallGate decides), by couplant path:
 * - wedge and immersion: sound reaches the part's front surface through the wedge or the water, and the
 *   interface echo comes back at the time the setup predicts (pulse-echo A-scans h_ee, 2 h_e / c_couplant for
 *   element e at height h_e above the surface). The gate watches that echo: it must reach interface_min_db (re
 *   full scale), else the water path is missing or the probe stands off the part. Its peak is the reported
 *   front-wall amplitude.
 * - contact: the front surface lies on the element faces, so its echo hides in the transmit pulse. The reported
 *   front-wall amplitude is the peak of the first `width` of the record (the front surface under the probe).
 * - all paths: the part must send sound back. The part gate runs from the end of the interface window to the
 *   back-wall time plus `width`; its peak must reach part_min_db. A dry wedge or a lifted contact probe reflects
 *   everything at its own face and leaves this gate empty (noise only).
 * coupled = part gate passed, and for wedge / immersion also the interface gate.
 * Gate amplitudes: the rectified pulse-echo A-scans, aligned on each element's interface time, averaged over the
 * elements and smoothed over one period, peak x pi / 2 (a coherent echo keeps its amplitude, white noise of rms
 * sigma reads about 1.25 sigma). The thresholds must sit above that noise level at the gain in use.
 */
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "snake_ut/errors.h"
#include "snake_ut/image_analysis.h"
#include "snake_ut/instrument_client.h"
#include "snake_ut/mfmc.h"
#include "snake_ut/tfm.h"

namespace snake_ut {

/** @brief The front-wall / coupling gate (see the file comment for what "coupled" means per path). */
struct FrontWallGateOptions {
  bool enabled = true;            ///< false: every frame counts as coupled, amplitudes still measured
  double full_scale = 1.0;        ///< physical amplitude of A/D full scale (int16 frames carry 1 / 2^(bits-1))
  double width = 1.5e-6;          ///< s, interface window (centred on the expected echo) and margins
  double interface_min_db = -30;  ///< dB re full scale the interface echo must reach (wedge, immersion)
  double part_min_db = -35;       ///< dB re full scale the part's echoes must reach (all paths); above the noise

  /** @brief Throws snake_common::OptionsError naming the first invalid key. @param prefix key prefix */
  void validate(const std::string& prefix = "gate") const;
};

/** @brief What the gate measured on one frame. */
struct GateResult {
  bool coupled = false;          ///< see the file comment
  double front_wall_db = -200;   ///< dB re full scale: interface echo (wedge, immersion), record start (contact)
  double part_db = -200;         ///< dB re full scale: peak of the part gate
  double interface_time = 0.0;   ///< s after transmit, expected interface echo of the centre element
  std::string reason;            ///< why not coupled ("" when coupled)
};

/**
 * @brief Runs the gate on the pulse-echo A-scans of a frame. @param fmc frame @param setup acoustic setup
 * @param options gate @return measurements and the decision
 */
GateResult evaluateFrontWallGate(const FmcData& fmc, const AcousticSetup& setup, const FrontWallGateOptions& options);

/** @brief "contact", "wedge" or "immersion". @param type couplant path */
const char* toString(CouplingType type);
/** @brief Mode string of TfmImageInfo: "LL" or "TT" (pulse-echo in the part). @param mode wave mode */
const char* modeString(WaveMode mode);

/**
 * @brief 8-bit dB view: 255 at the maximum (0 dB), 0 at -dynamic_range_db and below, linear in dB between.
 * @param image amplitude image @param dynamic_range_db > 0 @return nz x nx bytes, row-major like the image
 */
std::vector<std::uint8_t> toDecibelView(const TfmImage& image, double dynamic_range_db);

/** @brief One formed frame. */
struct ImagingResult {
  TfmImage image;        ///< amplitude, row = z, column = x
  ImagePeak peak;        ///< image maximum
  GateResult gate;       ///< coupling
  double form_time = 0;  ///< s spent in TfmEngine::form
};

/** @brief FMC -> TFM image + gate with one TfmEngine (its delay tables are built once per setup and grid). */
class ImagingPipeline {
 public:
  /** @brief Validates the setup and options (snake_common::OptionsError). @param config TFM options + acoustic setup
   *  @param gate gate options */
  ImagingPipeline(const TfmConfig& config, const FrontWallGateOptions& gate);

  /** @brief Forms the image of a frame; DataError when the frame does not match the probe. @param fmc frame */
  ImagingResult process(const FmcData& fmc);

  /** @brief The acoustic setup. */
  const AcousticSetup& setup() const { return config_.setup; }
  /** @brief The engine (threads, delay table builds). */
  const TfmEngine& engine() const { return engine_; }

 private:
  TfmConfig config_;
  FrontWallGateOptions gate_;
  TfmEngine engine_;
};

/** @brief Where and whether runs are stored. */
struct StorageOptions {
  bool enabled = true;                 ///< false: `store` requests are refused
  std::string directory = "/tmp/snake_ut";  ///< created when missing
  std::string file_prefix = "ut_run";  ///< file name: FILE_PREFIX_YYYYMMDDTHHMMSSZ.mfmc
  bool images = true;                  ///< also store the TFM images (group USER_TFM)

  /** @brief Throws snake_common::OptionsError naming the first invalid key. @param prefix key prefix */
  void validate(const std::string& prefix = "storage") const;
};

/** @brief One stored frame's bookkeeping. */
struct FrameRecord {
  std::uint32_t frame_index = 0;       ///< instrument frame counter
  std::uint32_t scan_point_index = 0;  ///< caller's scan point
  double stamp = 0.0;                  ///< s since the epoch, acquisition time
  bool pose_valid = false;             ///< pose known (tf answered)
  ProbePose pose;                      ///< probe position and x / y directions in the reference frame
};

/**
 * @brief One MFMC file per run: FMC frames with per-frame probe position and direction in the MFMC sequence,
 *        TFM images with grid, pose and gate results in the USER_TFM group of the same file (mfmc.h).
 *
 * The file is created at the first store() (its sampling, start time and format fix the sequence).
 */
class StorageSession {
 public:
  /** @brief Validates the options (snake_common::OptionsError); creates nothing yet.
   *  @param options @param setup acoustics */
  StorageSession(const StorageOptions& options, const AcousticSetup& setup);

  /** @brief Appends the frame (and its image). Throws MfmcError / DataError. @param fmc frame
   *  @param result its image and gate @param record indices, stamp, pose */
  void store(const FmcData& fmc, const ImagingResult& result, const FrameRecord& record);
  /** @brief File of this run ("" before the first store()). */
  const std::string& path() const { return path_; }
  /** @brief Frames stored. */
  int frames() const { return writer_ ? writer_->frames() : 0; }
  /** @brief Closes the file (a later store() starts a new one). */
  void close();

 private:
  StorageOptions options_;
  AcousticSetup setup_;
  std::string path_;
  std::unique_ptr<MfmcWriter> writer_;
};

/** @brief Reconnection of the instrument session. */
struct ReconnectOptions {
  double initial_delay = 0.5;  ///< s before the first retry
  double max_delay = 5.0;      ///< s, the delay doubles up to this

  /** @brief Throws snake_common::OptionsError naming the first invalid key. @param prefix key prefix */
  void validate(const std::string& prefix = "reconnect") const;
};

/** @brief What the session looks like now (copied under its lock). */
struct SessionState {
  bool connected = false;       ///< connected and configured
  bool released = false;        ///< the instrument ended the idle session (idle timeout, takeover): not an error;
                                ///< the next acquire() opens a new one
  std::string released_reason;  ///< what the instrument said when it ended the session
  InstrumentInfo info;          ///< valid once connected at least once
  bool have_info = false;       ///< info is filled
  std::string last_error;       ///< last failure ("" when none)
  std::uint32_t connects = 0;   ///< successful connect + configure cycles
  std::uint32_t failures = 0;   ///< failed attempts and lost connections
  std::uint32_t releases = 0;   ///< sessions the instrument ended by its lifetime rules
  double retry_in = 0.0;        ///< s until the next attempt when disconnected
};

/**
 * @brief The instrument link: a thread keeps it connected and configured (exponential backoff between
 *        attempts); acquire() triggers one frame from any thread and fails with a message while disconnected.
 *
 * The client is not thread-safe: every use is under one mutex; the state has its own, so state() and a refusal
 * while disconnected never wait for a connection attempt. A timeout, closed or protocol error drops the link
 * and wakes the thread to reconnect. Session lifetime (instrument_protocol.h): while connected the thread looks at
 * the link every 0.25 s; when the instrument ends the idle session (idle_timeout) or another client takes it over
 * (taken_over), the session is released, not failed, and is not reopened until the next acquire() needs it, so an
 * idle node never holds the instrument.
 */
class InstrumentSession {
 public:
  /** @brief Validates everything (snake_common::OptionsError); starts nothing. */
  InstrumentSession(const InstrumentClient::Options& client, const AcquisitionConfig& acquisition,
                    const ReconnectOptions& reconnect);
  ~InstrumentSession();
  InstrumentSession(const InstrumentSession&) = delete;
  InstrumentSession& operator=(const InstrumentSession&) = delete;

  /** @brief Starts the connection thread. */
  void start();
  /** @brief Stops the thread and closes the link. */
  void stop();
  /** @brief One frame; false with *why set when disconnected or the trigger failed. A released session is reopened
   *  first (one connect + configure); a link found closed by this trigger (the instrument dropped it or ended it
   *  while idle) is reconnected and the trigger repeated once.
   *  @param out frame @param why reason on failure */
  bool acquire(FmcFrameMessage* out, std::string* why);
  /** @brief Snapshot of the state. */
  SessionState state() const;
  /** @brief Blocks until connected or the timeout passes. @param timeout s @return connected */
  bool waitConnected(double timeout) const;

 private:
  void run();
  bool acquireOnce(FmcFrameMessage* out, std::string* why, bool* closed_on_use);
  bool reopen(std::string* why);  // clears released, waits for one connection attempt
  void checkLink();               // reads what the idle instrument sent (client_mutex_ taken if free)
  // Called with client_mutex_ held: the link is gone by failure, by the lifetime rules, or by either (from e).
  void fail(const std::string& what);
  void release(const std::string& why);
  void lost(const InstrumentError& e, const std::string& what);

  InstrumentClient client_;
  AcquisitionConfig acquisition_;
  ReconnectOptions reconnect_;
  std::mutex client_mutex_;          // every use of client_
  mutable std::mutex state_mutex_;   // state_, running_
  mutable std::condition_variable cv_;
  SessionState state_;
  bool running_ = false;
  std::thread thread_;
};

/** @brief Everything config/ut_imaging.yaml holds (the node adds only ROS names). */
struct ImagingNodeOptions {
  InstrumentClient::Options instrument;  ///< `instrument:` host, port, timeouts, client_name
  ReconnectOptions reconnect;            ///< `instrument.reconnect:`
  AcquisitionConfig acquisition;         ///< `acquisition:`
  std::string tfm_file;                  ///< `setup.tfm` (relative to the YAML file's folder)
  std::string probe_file;                ///< `setup.probe` (relative to the YAML file's folder)
  TfmConfig tfm;                         ///< loaded from the two files
  FrontWallGateOptions gate;             ///< `gate:`
  double dynamic_range_db = 40.0;        ///< `display.dynamic_range_db`, the 8-bit view's range
  StorageOptions storage;                ///< `storage:`
  double stream_rate = 0.0;              ///< `stream.rate` (Hz), 0: no streaming at start-up
  double stream_max_rate = 20.0;         ///< `stream.max_rate` (Hz), the cap for ~stream and the parameter
  bool stream_store = false;             ///< `stream.store`: streamed frames go to the run file too (needs storage)
  std::string probe_frame = "probe";     ///< `frames.probe`, image frame_id and the tf source
  std::string reference_frame = "odom";  ///< `frames.reference`, the frame of the stored probe pose
  double tf_timeout = 0.2;               ///< `frames.tf_timeout` (s), lookup wait at the acquisition stamp

  /** @brief Throws snake_common::OptionsError naming the first invalid key (also the probe vs acquisition element
   *  count). */
  void validate() const;
};

/** @brief Loads and validates config/ut_imaging.yaml (snake_common::OptionsError naming the file and the key).
 *  @param path YAML file */
ImagingNodeOptions loadImagingNodeOptions(const std::string& path);

}  // namespace snake_ut
