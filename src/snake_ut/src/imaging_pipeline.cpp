#include "snake_ut/imaging_pipeline.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>

#include "options_util.h"

namespace snake_ut {

namespace {

double toDb(double amplitude, double full_scale) {
  return amplitude > 0.0 ? 20.0 * std::log10(amplitude / full_scale) : -200.0;
}

// Echo amplitude in a gate, robust to noise: the rectified pulse-echo A-scans (e, e), each shifted by its own
// reference time t_ref[e], are averaged over the elements and smoothed over one period of the centre
// frequency; the peak of that trace times pi / 2 (the mean of |sin|) reads as the echo's amplitude. A coherent
// echo keeps its level, white noise drops to about 1.25 sigma instead of the 3.5 sigma a raw peak would show.
// The gate spans [t_ref[e] + a, t_ref[e] + b]; -1 when it misses the record on every element.
double gateAmplitude(const FmcData& fmc, const std::vector<double>& t_ref, double a, double b, double fc) {
  const double fs = fmc.samplingRate();
  const int n = static_cast<int>(t_ref.size());
  const int length = std::max(1, static_cast<int>(std::floor((b - a) * fs)) + 1);
  std::vector<double> sum(length, 0.0);
  std::vector<int> count(length, 0);
  for (int e = 0; e < n; ++e) {
    const int first = static_cast<int>(std::lround((t_ref[e] + a - fmc.startTime()) * fs));
    for (int k = std::max(0, -first); k < length && first + k < fmc.sampleCount(); ++k) {
      sum[k] += std::fabs(fmc.sample(e, e, first + k));
      ++count[k];
    }
  }
  const int period = std::max(1, static_cast<int>(std::lround(fs / fc)));
  double best = -1.0, window = 0.0;
  int window_count = 0;
  for (int k = 0; k < length; ++k) {
    if (count[k] == 0) continue;
    window += sum[k] / count[k];
    ++window_count;
    if (k >= period && count[k - period] > 0) {
      window -= sum[k - period] / count[k - period];
      --window_count;
    }
    if (window_count == period || (length < period && k == length - 1))
      best = std::max(best, M_PI / 2 * window / window_count);
  }
  return best;
}

}  // namespace

void FrontWallGateOptions::validate(const std::string& prefix) const {
  detail::require(std::isfinite(full_scale) && full_scale > 0, detail::joinKey(prefix, "full_scale"),
                  "must be > 0");
  detail::require(std::isfinite(width) && width > 0 && width < 1e-3, detail::joinKey(prefix, "width"),
                  "must be in (0, 1 ms)");
  detail::require(std::isfinite(interface_min_db) && interface_min_db <= 0,
                  detail::joinKey(prefix, "interface_min_db"), "must be <= 0 dB re full scale");
  detail::require(std::isfinite(part_min_db) && part_min_db <= 0, detail::joinKey(prefix, "part_min_db"),
                  "must be <= 0 dB re full scale");
}

GateResult evaluateFrontWallGate(const FmcData& fmc, const AcousticSetup& setup, const FrontWallGateOptions& o) {
  GateResult r;
  const std::vector<Point2> elements = setup.elementPositions();
  const int n = std::min({fmc.txCount(), fmc.rxCount(), static_cast<int>(elements.size())});
  if (n < 1) throw DataError("front-wall gate: the frame has no pulse-echo A-scans");
  const bool contact = setup.couplant.type == CouplingType::kContact;
  const double c1 = setup.couplant.velocity, c_part = setup.specimen.c_l;
  // Pulse-echo specular paths are normal to the planar surfaces: straight down through couplant and part.
  std::vector<double> t_interface(n);
  double part_time = 0.0;  // interface to back wall and back
  for (int e = 0; e < n; ++e) {
    const double surface = setup.surface.heightAt(elements[e].x);
    t_interface[e] = contact ? fmc.startTime() : 2.0 * std::max(0.0, surface - elements[e].z) / c1;
    part_time = std::max(part_time, 2.0 * (setup.specimen.thickness - surface) / c_part);
  }
  r.interface_time = contact ? 0.0 : t_interface[n / 2];
  const double fc = setup.probe.centre_frequency, w = o.width;
  const double interface_peak = contact ? gateAmplitude(fmc, t_interface, 0.0, w, fc)
                                        : gateAmplitude(fmc, t_interface, -0.5 * w, 0.5 * w, fc);
  const double part_peak = contact ? gateAmplitude(fmc, t_interface, w, part_time + w, fc)
                                   : gateAmplitude(fmc, t_interface, 0.5 * w, part_time + w, fc);
  r.front_wall_db = toDb(std::max(0.0, interface_peak), o.full_scale);
  r.part_db = toDb(std::max(0.0, part_peak), o.full_scale);
  if (!contact && interface_peak < 0.0) {
    r.reason = "the interface echo (expected at " + std::to_string(r.interface_time * 1e6) +
               " us) is outside the record";
  } else if (!contact && r.front_wall_db < o.interface_min_db) {
    r.reason = "no interface echo: " + std::to_string(r.front_wall_db) + " dB < " + std::to_string(o.interface_min_db) +
               " dB re full scale (couplant path missing or probe off the part)";
  } else if (part_peak < 0.0) {
    r.reason = "the part gate is outside the record";
  } else if (r.part_db < o.part_min_db) {
    r.reason = "no echo from the part: " + std::to_string(r.part_db) + " dB < " + std::to_string(o.part_min_db) +
               " dB re full scale (no sound enters the part)";
  }
  r.coupled = !o.enabled || r.reason.empty();
  return r;
}

const char* toString(CouplingType type) {
  switch (type) {
    case CouplingType::kContact:
      return "contact";
    case CouplingType::kWedge:
      return "wedge";
    case CouplingType::kImmersion:
      return "immersion";
  }
  return "unknown";
}

const char* modeString(WaveMode mode) { return mode == WaveMode::kShear ? "TT" : "LL"; }

std::vector<std::uint8_t> toDecibelView(const TfmImage& image, double dynamic_range_db) {
  if (!(dynamic_range_db > 0)) throw DataError("dB view: the dynamic range must be > 0 dB");
  std::vector<float> db = image.amplitude;
  toDecibel(db, static_cast<float>(-dynamic_range_db));
  std::vector<std::uint8_t> out(db.size());
  for (std::size_t i = 0; i < db.size(); ++i) {
    const double v = 255.0 * (1.0 + db[i] / dynamic_range_db);
    out[i] = static_cast<std::uint8_t>(std::lround(std::min(255.0, std::max(0.0, v))));
  }
  return out;
}

ImagingPipeline::ImagingPipeline(const TfmConfig& config, const FrontWallGateOptions& gate)
    : config_(config), gate_(gate), engine_(config.tfm) {
  config_.setup.validate();
  gate_.validate();
}

ImagingResult ImagingPipeline::process(const FmcData& fmc) {
  const int n = config_.setup.probe.elements;
  if (fmc.txCount() != n || fmc.rxCount() != n)
    throw DataError("frame is " + std::to_string(fmc.txCount()) + " x " + std::to_string(fmc.rxCount()) +
                    " A-scans but the probe has " + std::to_string(n) + " elements");
  ImagingResult r;
  const auto t0 = std::chrono::steady_clock::now();
  r.image = engine_.form(fmc, config_.setup);
  r.form_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.peak = findPeak(r.image);
  r.gate = evaluateFrontWallGate(fmc, config_.setup, gate_);
  return r;
}

void StorageOptions::validate(const std::string& prefix) const {
  detail::require(!enabled || !directory.empty(), detail::joinKey(prefix, "directory"), "must not be empty");
  detail::require(!file_prefix.empty() && file_prefix.find('/') == std::string::npos,
                  detail::joinKey(prefix, "file_prefix"),
                  "must be a non-empty file name without '/'");
}

StorageSession::StorageSession(const StorageOptions& options, const AcousticSetup& setup)
    : options_(options), setup_(setup) {
  options_.validate();
  setup_.validate();
}

void StorageSession::store(const FmcData& fmc, const ImagingResult& result, const FrameRecord& record) {
  if (!options_.enabled) throw DataError("storage is disabled (storage.enabled: false)");
  if (!writer_) {
    std::error_code ec;
    std::filesystem::create_directories(options_.directory, ec);
    if (ec) throw MfmcError("cannot create the storage directory " + options_.directory + ": " + ec.message());
    char stamp[32];
    const std::time_t now = static_cast<std::time_t>(record.stamp > 0 ? record.stamp : std::time(nullptr));
    std::tm utc{};
    gmtime_r(&now, &utc);
    std::strftime(stamp, sizeof(stamp), "%Y%m%dT%H%M%SZ", &utc);
    std::string path = options_.directory + "/" + options_.file_prefix + "_" + stamp + ".mfmc";
    for (int k = 2; std::filesystem::exists(path); ++k)  // two runs within one second
      path = options_.directory + "/" + options_.file_prefix + "_" + stamp + "_" + std::to_string(k) + ".mfmc";
    writer_ = std::make_unique<MfmcWriter>(path, setup_, fmc.samplingRate(), fmc.startTime(), fmc.sampleCount(),
                                           fmc.format());
    path_ = path;
  }
  const ProbePose zero{{{0, 0, 0}}, {{0, 0, 0}}, {{0, 0, 0}}};
  writer_->append(fmc, record.pose_valid ? record.pose : zero);
  if (options_.images) {
    MfmcImageRecord image_record;
    image_record.frame = writer_->frames() - 1;
    image_record.scan_point = record.scan_point_index;
    image_record.stamp = record.stamp;
    image_record.pose_valid = record.pose_valid;
    image_record.pose = record.pose;
    image_record.coupled = result.gate.coupled;
    image_record.front_wall_db = result.gate.front_wall_db;
    writer_->appendImage(result.image, image_record, setup_.partVelocity(), toString(setup_.couplant.type),
                         modeString(setup_.mode));
  }
}

void StorageSession::close() {
  if (writer_) writer_->close();
  writer_.reset();
  path_.clear();
}

void ReconnectOptions::validate(const std::string& prefix) const {
  detail::require(std::isfinite(initial_delay) && initial_delay > 0 && initial_delay <= 60,
                  detail::joinKey(prefix, "initial_delay"), "must be in (0, 60] s");
  detail::require(std::isfinite(max_delay) && max_delay >= initial_delay && max_delay <= 600,
                  detail::joinKey(prefix, "max_delay"), "must be in [initial_delay, 600] s");
}

InstrumentSession::InstrumentSession(const InstrumentClient::Options& client, const AcquisitionConfig& acquisition,
                                     const ReconnectOptions& reconnect)
    : client_(client), acquisition_(acquisition), reconnect_(reconnect) {
  acquisition_.validate();
  reconnect_.validate();
  state_.last_error = "not connected yet";
}

InstrumentSession::~InstrumentSession() { stop(); }

void InstrumentSession::start() {
  std::lock_guard<std::mutex> lock(state_mutex_);
  if (running_) return;
  running_ = true;
  thread_ = std::thread([this] { run(); });
}

void InstrumentSession::stop() {
  {
    std::lock_guard<std::mutex> lock(state_mutex_);
    running_ = false;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  std::lock_guard<std::mutex> client_lock(client_mutex_);
  client_.close();
  std::lock_guard<std::mutex> lock(state_mutex_);
  state_.connected = false;
}

void InstrumentSession::fail(const std::string& what) {
  client_.close();
  std::lock_guard<std::mutex> lock(state_mutex_);
  state_.connected = false;
  state_.last_error = what;
  ++state_.failures;
  cv_.notify_all();
}

void InstrumentSession::release(const std::string& why) {
  client_.close();
  std::lock_guard<std::mutex> lock(state_mutex_);
  state_.connected = false;
  state_.released = true;
  state_.released_reason = why;
  ++state_.releases;
  cv_.notify_all();
}

void InstrumentSession::lost(const InstrumentError& e, const std::string& what) {
  if (endsSession(e.remoteCode())) {
    release(what);
  } else {
    fail(what);
  }
}

void InstrumentSession::checkLink() {
  std::unique_lock<std::mutex> client_lock(client_mutex_, std::try_to_lock);
  if (!client_lock.owns_lock() || !client_.connected()) return;  // a request in flight finds a closure itself
  if (const std::optional<InstrumentError> e = client_.checkSession()) lost(*e, e->what());
}

void InstrumentSession::run() {
  // While connected the link is looked at this often: an instrument that ends an idle session says so unasked,
  // and the state should show it then, not at the next trigger.
  constexpr std::chrono::milliseconds kCheckPeriod(250);
  double delay = reconnect_.initial_delay;
  while (true) {
    bool connected = false;
    {
      std::unique_lock<std::mutex> lock(state_mutex_);
      // Released: nothing to do until acquire() wants the instrument again (reopen()) or stop().
      cv_.wait(lock, [this] { return !running_ || state_.connected || !state_.released; });
      if (!running_) return;
      if (state_.connected) {
        cv_.wait_for(lock, kCheckPeriod, [this] { return !running_ || !state_.connected; });
        if (!running_) return;
        connected = state_.connected;
      }
      if (!connected && state_.released) continue;
    }
    if (connected) {
      checkLink();
      continue;
    }
    // The client is busy for at most connect_timeout + io_timeout here; state() and the decision in acquire()
    // take only the state lock, so diagnostics and refusals never wait for an attempt.
    bool ok = false;
    {
      std::lock_guard<std::mutex> client_lock(client_mutex_);
      try {
        client_.connect();
        acquisition_.checkAgainst(client_.info());
        client_.configure(acquisition_);
        ok = true;
      } catch (const std::exception& e) {
        fail(std::string("connecting to ") + client_.options().host + ":" + std::to_string(client_.options().port) +
             ": " + e.what());
      }
      if (ok) {
        std::lock_guard<std::mutex> lock(state_mutex_);
        state_.connected = true;
        state_.info = client_.info();
        state_.have_info = true;
        state_.last_error.clear();
        state_.retry_in = 0.0;
        ++state_.connects;
        delay = reconnect_.initial_delay;  // a session that comes up restarts the backoff
        cv_.notify_all();
        continue;
      }
    }
    std::unique_lock<std::mutex> lock(state_mutex_);
    state_.retry_in = delay;
    cv_.wait_for(lock, std::chrono::duration<double>(delay), [this] { return !running_; });
    delay = std::min(reconnect_.max_delay, 2.0 * delay);
  }
}

bool InstrumentSession::reopen(std::string* why) {
  std::unique_lock<std::mutex> lock(state_mutex_);
  if (state_.connected) return true;
  if (!running_) {
    *why = "instrument not connected (the session is stopped)";
    return false;
  }
  state_.released = false;
  cv_.notify_all();
  // One attempt: connect + hello + configure, or its failure; a busy instrument fails at once, not after the wait.
  const std::uint32_t failures = state_.failures;
  const double wait = client_.options().connect_timeout + client_.options().io_timeout;
  if (cv_.wait_for(lock, std::chrono::duration<double>(wait),
                   [&] { return !running_ || state_.connected || state_.failures != failures; }) &&
      state_.connected)
    return true;
  *why = "instrument not connected (" +
         (state_.failures != failures ? state_.last_error : "not reconnected within " + std::to_string(wait) + " s") +
         ")";
  return false;
}

bool InstrumentSession::acquire(FmcFrameMessage* out, std::string* why) {
  bool released = false;
  {
    std::lock_guard<std::mutex> lock(state_mutex_);
    released = state_.released;
  }
  // The instrument ended the idle session (idle timeout, or another client took it over): open a new one now.
  if (released && !reopen(why)) return false;
  bool closed_on_use = false;
  if (acquireOnce(out, why, &closed_on_use)) return true;
  if (!closed_on_use) return false;
  // The link was found closed only now (the instrument restarted, dropped us or ended the session while idle).
  // Reconnect (one connect + configure) and try this scan point once more instead of failing it.
  std::string again;
  if (!reopen(&again)) {
    *why += "; " + again;
    return false;
  }
  if (acquireOnce(out, &again, &closed_on_use)) return true;
  *why += "; after reconnecting: " + again;
  return false;
}

bool InstrumentSession::acquireOnce(FmcFrameMessage* out, std::string* why, bool* closed_on_use) {
  *closed_on_use = false;
  {
    std::lock_guard<std::mutex> lock(state_mutex_);
    if (!state_.connected) {
      *why = "instrument not connected (" + state_.last_error + ")";
      return false;
    }
  }
  std::lock_guard<std::mutex> client_lock(client_mutex_);
  if (!client_.connected()) {  // dropped between the check and the lock
    *why = "instrument not connected (the link dropped)";
    *closed_on_use = true;
    return false;
  }
  try {
    *out = client_.trigger();
    return true;
  } catch (const InstrumentError& e) {
    *why = std::string("trigger failed (") + toString(e.kind()) + "): " + e.what();
    *closed_on_use = e.kind() == InstrumentErrorKind::kClosed;
    if (!client_.connected()) {
      lost(e, *why);
    } else {
      std::lock_guard<std::mutex> lock(state_mutex_);
      state_.last_error = *why;
    }
  } catch (const std::exception& e) {
    *why = std::string("trigger failed: ") + e.what();
    fail(*why);
  }
  return false;
}

SessionState InstrumentSession::state() const {
  std::lock_guard<std::mutex> lock(state_mutex_);
  return state_;
}

bool InstrumentSession::waitConnected(double timeout) const {
  std::unique_lock<std::mutex> lock(state_mutex_);
  return cv_.wait_for(lock, std::chrono::duration<double>(timeout), [this] { return state_.connected; });
}

void ImagingNodeOptions::validate() const {
  instrument.validate("instrument");
  reconnect.validate("instrument.reconnect");
  acquisition.validate("acquisition");
  tfm.setup.validate();
  tfm.tfm.validate("tfm");
  gate.validate("gate");
  storage.validate("storage");
  detail::require(static_cast<int>(acquisition.elements) == tfm.setup.probe.elements, "acquisition.elements",
                  "must equal the probe's element count (" + std::to_string(tfm.setup.probe.elements) + ")");
  detail::require(std::isfinite(dynamic_range_db) && dynamic_range_db > 0 && dynamic_range_db <= 200,
                  "display.dynamic_range_db", "must be in (0, 200] dB");
  detail::require(std::isfinite(stream_max_rate) && stream_max_rate > 0 && stream_max_rate <= 100,
                  "stream.max_rate", "must be in (0, 100] Hz");
  detail::require(std::isfinite(stream_rate) && stream_rate >= 0 && stream_rate <= stream_max_rate, "stream.rate",
                  "must be in [0, stream.max_rate] Hz");
  detail::require(!stream_store || storage.enabled, "stream.store", "needs storage.enabled: true");
  detail::require(!probe_frame.empty() && probe_frame.rfind("sim/", 0) != 0, "frames.probe",
                  "must be a non-empty frame outside sim/ (ground truth is for tests only)");
  detail::require(!reference_frame.empty() && reference_frame.rfind("sim/", 0) != 0, "frames.reference",
                  "must be a non-empty frame outside sim/ (ground truth is for tests only)");
  detail::require(std::isfinite(tf_timeout) && tf_timeout >= 0 && tf_timeout <= 5, "frames.tf_timeout",
                  "must be in [0, 5] s");
}

namespace {

std::string resolve(const std::string& base_dir, const std::string& file) {
  return file.empty() || file[0] == '/' ? file : base_dir + "/" + file;
}

}  // namespace

ImagingNodeOptions loadImagingNodeOptions(const std::string& path) {
  using snake_common::OptionsReader;
  const OptionsReader root = OptionsReader::fromFile(path);
  ImagingNodeOptions o;
  // Where the instrument is must be said: a default address would silently talk to whatever listens there.
  const OptionsReader in = root.map("instrument");
  o.instrument.host = in.get<std::string>("host");
  o.instrument.port = static_cast<std::uint16_t>(in.getInt("port", 1, 65535));
  o.instrument.connect_timeout = in.get<double>("connect_timeout", o.instrument.connect_timeout);
  o.instrument.io_timeout = in.get<double>("io_timeout", o.instrument.io_timeout);
  o.instrument.client_name = in.get<std::string>("client_name", o.instrument.client_name);
  if (in.has("reconnect")) {
    const OptionsReader rc = in.map("reconnect");
    o.reconnect.initial_delay = rc.get<double>("initial_delay", o.reconnect.initial_delay);
    o.reconnect.max_delay = rc.get<double>("max_delay", o.reconnect.max_delay);
  }

  // The aperture is the probe's (checked against it in validate()); the other settings have safe defaults.
  const OptionsReader acq = root.map("acquisition");
  o.acquisition.elements = static_cast<std::uint16_t>(acq.getInt("elements", 1, kMaxElements));
  o.acquisition.samples = static_cast<std::uint32_t>(
      acq.getInt("samples", 1, static_cast<int>(kMaxSamplesPerAscan), static_cast<int>(o.acquisition.samples)));
  o.acquisition.sampling_rate = acq.get<double>("sampling_rate", o.acquisition.sampling_rate);
  o.acquisition.start_time = acq.get<double>("start_time", o.acquisition.start_time);
  o.acquisition.gain_db = acq.get<double>("gain_db", o.acquisition.gain_db);
  o.acquisition.bits = static_cast<std::uint8_t>(acq.getInt("bits", 8, 16, o.acquisition.bits));
  o.acquisition.prf = acq.get<double>("prf", o.acquisition.prf);

  const OptionsReader setup = root.map("setup");
  const std::string dir = std::filesystem::path(path).parent_path().string();
  o.tfm_file = resolve(dir.empty() ? "." : dir, setup.get<std::string>("tfm"));
  o.probe_file = resolve(dir.empty() ? "." : dir, setup.get<std::string>("probe"));
  o.tfm = loadTfmConfigFiles(o.tfm_file, o.probe_file);

  if (root.has("gate")) {
    const OptionsReader gate = root.map("gate");
    o.gate.enabled = gate.get<bool>("enabled", o.gate.enabled);
    o.gate.full_scale = gate.get<double>("full_scale", o.gate.full_scale);
    o.gate.width = gate.get<double>("width", o.gate.width);
    o.gate.interface_min_db = gate.get<double>("interface_min_db", o.gate.interface_min_db);
    o.gate.part_min_db = gate.get<double>("part_min_db", o.gate.part_min_db);
  }
  if (root.has("display")) o.dynamic_range_db = root.map("display").get<double>("dynamic_range_db", o.dynamic_range_db);
  if (root.has("storage")) {
    const OptionsReader storage = root.map("storage");
    o.storage.enabled = storage.get<bool>("enabled", o.storage.enabled);
    o.storage.directory = storage.get<std::string>("directory", o.storage.directory);
    o.storage.file_prefix = storage.get<std::string>("file_prefix", o.storage.file_prefix);
    o.storage.images = storage.get<bool>("images", o.storage.images);
  }
  if (root.has("stream")) {
    const OptionsReader stream = root.map("stream");
    o.stream_rate = stream.get<double>("rate", o.stream_rate);
    o.stream_max_rate = stream.get<double>("max_rate", o.stream_max_rate);
    o.stream_store = stream.get<bool>("store", o.stream_store);
  }
  if (root.has("frames")) {
    const OptionsReader frames = root.map("frames");
    o.probe_frame = frames.get<std::string>("probe", o.probe_frame);
    o.reference_frame = frames.get<std::string>("reference", o.reference_frame);
    o.tf_timeout = frames.get<double>("tf_timeout", o.tf_timeout);
  }
  root.finish();
  detail::validateIn(root, [&] { o.validate(); });
  return o;
}

}  // namespace snake_ut
