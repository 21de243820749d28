#include <snake_sim/can/motor_emulator.h>

#include <snake_can/brake.h>
#include <snake_can/frame_socket_bus.h>
#include <snake_can/rmd.h>

#include <poll.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <map>
#include <mutex>
#include <queue>
#include <random>
#include <stdexcept>
#include <vector>

namespace snake_sim {
namespace can {

namespace rmd = snake_can::rmd;
namespace brake = snake_can::brake;
using snake_can::CanError;
using snake_can::CanStatus;
using snake_can::Frame;
using Clock = std::chrono::steady_clock;

namespace {

struct Motor {
  int id;
  MotorModel model;
  double last_t = 0.0;
  bool silent = false;
};

struct Outgoing {
  double due;
  uint64_t seq;
  Frame frame;
  bool operator>(const Outgoing& o) const { return due > o.due || (due == o.due && seq > o.seq); }
};

}  // namespace

struct MotorEmulator::Impl {
  EmulatorOptions options;
  std::unique_ptr<snake_can::CanBus> bus;
  LoopRunner* runner = nullptr;
  mutable PriorityInheritanceMutex mutex;
  mutable std::map<int, Motor> motors;
  BrakeBank brakes;
  Clock::time_point t0 = Clock::now();
  std::mt19937_64 rng;
  double loss = 0.0;
  std::priority_queue<Outgoing, std::vector<Outgoing>, std::greater<Outgoing>> outgoing;
  uint64_t seq = 0;
  std::map<canid_t, double> last_due;  // per device: when its latest reply is due
  double bus_off_until = -1.0;
  double bus_off_at = -1.0;
  EmulatorStats stats;
  snake_can::SimCanBus* sim = nullptr;                  // the bus when it is the simulator's: batched, timed frames
  std::vector<snake_can::SimCanBus::TimedFrame> batch;  // sim: replies of the record being handled
  std::vector<double> batch_due;                        // ... their due times (s since t0)
  RealtimeWindow window;                                // since the last takeRealtimeWindow()
  double window_start = 0.0;

  explicit Impl(EmulatorOptions o) : options(std::move(o)), brakes(options.brakes), rng(options.seed) {}

  double now() const { return std::chrono::duration<double>(Clock::now() - t0).count(); }
  double toSeconds(Clock::time_point t) const { return std::chrono::duration<double>(t - t0).count(); }
  Clock::time_point toTime(double s) const {
    return t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  }

  /** Counts one reply handed to the bus at @p t, due at @p due. */
  void timeReply(double t, double due) {
    stats.realtime.add(t - due, kLateReplyThreshold);
    window.add(t - due, kLateReplyThreshold);
  }
  void timeWake(double lateness) {
    stats.realtime.wake_lateness.add(std::max(0.0, lateness));
    window.wake_lateness.add(std::max(0.0, lateness));
  }

  bool hasBrake(int id) const { return options.brake_controller && id >= 1 && id <= brake::kBrakeCount; }

  void advance(Motor& m, double t) const {
    while (m.last_t < t) {
      double seg = t;
      const bool braked = hasBrake(m.id);
      if (braked) {
        if (auto next = brakes.nextChange(m.last_t); next && *next < t) seg = *next;
      }
      m.model.advance(seg - m.last_t, braked && brakes.holding(m.id - 1, m.last_t));
      m.last_t = seg;
    }
  }

  void advanceAll(double t) const {
    for (auto& [id, m] : motors) advance(m, t);
  }

  Motor& motor(int id) const {
    auto it = motors.find(id);
    if (it == motors.end()) throw std::out_of_range("motor " + std::to_string(id) + " is not emulated");
    return it->second;
  }

  bool lost() {
    if (loss <= 0.0) return false;
    if (std::uniform_real_distribution<double>(0.0, 1.0)(rng) >= loss) return false;
    ++stats.lost;
    return true;
  }

  void schedule(const Frame& f, double t) {
    if (lost()) return;
    const double latency =
        std::uniform_real_distribution<double>(options.reply_latency_min, options.reply_latency_max)(rng);
    // One firmware answers in order: a reply never overtakes the previous reply of the same device.
    double& last = last_due[f.can_id];
    last = std::max(t + latency, last);
    if (sim) {
      batch.push_back(snake_can::SimCanBus::TimedFrame{f, toTime(last)});
      batch_due.push_back(last);
    } else {
      outgoing.push(Outgoing{last, seq++, f});
    }
  }

  /** sim: hands the replies of one record to the bus in one record, each with its due time. */
  void sendBatch() {
    if (batch.empty()) return;
    const double t = now();
    try {
      sim->writeTimed(batch.data(), batch.size());
      ++stats.records;
      stats.replies += batch.size();
      for (double due : batch_due) timeReply(t, due);
    } catch (const CanError&) {
      stats.write_errors += batch.size();
    }
    batch.clear();
    batch_due.clear();
  }

  static rmd::Status2 status2(const MotorModel& m, rmd::Command c) {
    rmd::Status2 s;
    s.command = c;
    s.temperature_c = std::clamp(std::round(m.temperature()), -128.0, 127.0);
    s.current_a = std::clamp(m.current(), -rmd::kIqMaxAmps, rmd::kIqMaxAmps);
    s.speed_rad_s = std::clamp(m.speed(), -32768.0 * M_PI / 180.0, 32767.0 * M_PI / 180.0);
    s.encoder = m.encoder();
    return s;
  }

  static rmd::Status1 status1(const MotorModel& m, rmd::Command c) {
    rmd::Status1 s;
    s.command = c;
    s.temperature_c = std::clamp(std::round(m.temperature()), -128.0, 127.0);
    s.voltage_v = m.voltage();
    s.error_state = m.errorState();
    return s;
  }

  void handleMotor(Motor& m, const rmd::Request& req, double t) {
    if (m.silent || bus_off_until >= 0) {
      ++stats.unanswered;
      return;
    }
    if (lost()) return;
    ++stats.requests;
    advance(m, t);
    MotorModel& model = m.model;
    rmd::Reply reply;
    reply.motor_id = m.id;
    const rmd::Command c = req.command();
    switch (c) {
      case rmd::Command::kMotorOff:
        model.off();
        reply.body = rmd::Echo{c};
        break;
      case rmd::Command::kMotorStop:
        model.stop();
        reply.body = rmd::Echo{c};
        break;
      case rmd::Command::kMotorRun:
        model.run();
        reply.body = rmd::Echo{c};
        break;
      case rmd::Command::kWriteZeroToRom: reply.body = rmd::ZeroWritten{model.writeZeroToRom()}; break;
      case rmd::Command::kReadMultiTurnAngle: reply.body = rmd::MultiTurnAngle{model.angle()}; break;
      case rmd::Command::kReadStatus1: reply.body = status1(model, c); break;
      case rmd::Command::kClearErrors:
        model.clearErrors();
        reply.body = status1(model, c);
        break;
      case rmd::Command::kReadStatus2: reply.body = status2(model, c); break;
      case rmd::Command::kSpeedControl:
        model.commandSpeed(std::get<rmd::SpeedControl>(req.body).speed_rad_s);
        reply.body = status2(model, c);
        break;
      case rmd::Command::kPositionAbsolute: {
        const auto& p = std::get<rmd::PositionAbsolute>(req.body);
        model.commandPosition(p.angle_rad, p.max_speed_rad_s);
        reply.body = status2(model, c);
        break;
      }
      case rmd::Command::kPositionIncrement: {
        const auto& p = std::get<rmd::PositionIncrement>(req.body);
        model.commandIncrement(p.delta_rad, p.max_speed_rad_s);
        reply.body = status2(model, c);
        break;
      }
    }
    schedule(rmd::encodeReply(reply), t);
  }

  void handleBrake(const Frame& f, double t) {
    const auto d = brake::decodeRequest(f);
    if (!d) {
      ++stats.rejected;
      return;
    }
    if (bus_off_until >= 0) {
      ++stats.unanswered;
      return;
    }
    if (lost()) return;
    ++stats.requests;
    const brake::Request& r = d.value();
    if (r.command == brake::Command::kSet) {
      advanceAll(t);  // the interval before this command ran with the old brake state
      for (int i = 0; i < brake::kBrakeCount; ++i) brakes.command(i, (r.engage_mask >> i) & 1u, t);
    }
    brake::Status s;
    s.command = r.command;
    s.holding_mask = brakes.holdingMask(t);
    s.flags = static_cast<uint8_t>((brakes.inTransition(t) ? brake::kFlagInTransition : 0) |
                                   (brakes.supplyFault() ? brake::kFlagSupplyFault : 0));
    s.sequence = r.sequence;
    schedule(brake::encodeStatus(s), t);
  }

  void handle(const Frame& f, double t) {
    if (options.brake_controller && snake_can::frameId(f) == brake::kCommandId && !snake_can::isExtended(f)) {
      handleBrake(f, t);
      return;
    }
    if (snake_can::isExtended(f) || snake_can::frameId(f) <= rmd::kBaseId ||
        snake_can::frameId(f) > rmd::kBaseId + rmd::kMaxMotorId)
      return;  // another device's traffic
    auto it = motors.find(static_cast<int>(snake_can::frameId(f) - rmd::kBaseId));
    if (it == motors.end()) return;
    const auto d = rmd::decodeRequest(f);
    if (!d) {
      ++stats.rejected;  // the firmware ignores what it cannot parse
      return;
    }
    handleMotor(it->second, d.value(), t);
  }

  void writeFrame(const Frame& f) {
    try {
      bus->write(f);
      if (!snake_can::isErrorFrame(f)) {
        ++stats.replies;
        ++stats.records;
      }
    } catch (const CanError&) {
      ++stats.write_errors;
    }
  }

  void startBusOff(double t, double duration) {
    bus->write(snake_can::makeBusOffFrame(false));
    bus_off_until = t + duration;
    while (!outgoing.empty()) outgoing.pop();  // a controller in bus-off sends nothing
    batch.clear();
    batch_due.clear();
  }

  /** Sends due replies and runs the bus-off schedule; returns the next time something is due (or < 0). */
  double service(double t) {
    if (bus_off_at >= 0 && t >= bus_off_at) {
      const double d = options.faults.bus_off_duration;
      bus_off_at = -1.0;
      try {
        startBusOff(t, d);
      } catch (const CanError&) {
        ++stats.write_errors;
      }
    }
    if (bus_off_until >= 0 && t >= bus_off_until) {
      bus_off_until = -1.0;
      writeFrame(snake_can::makeBusOffFrame(true));
    }
    while (!outgoing.empty() && outgoing.top().due <= t) {
      writeFrame(outgoing.top().frame);
      timeReply(now(), outgoing.top().due);
      outgoing.pop();
    }
    double next = -1.0;
    auto earliest = [&next](double v) {
      if (v >= 0 && (next < 0 || v < next)) next = v;
    };
    if (!outgoing.empty()) earliest(outgoing.top().due);
    earliest(bus_off_until);
    earliest(bus_off_at);
    return next;
  }

  void loop() {
    ::prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);  // reply latencies are ~0.2 ms: keep the timer precise
    double next = -1.0;
    {
      std::lock_guard<PriorityInheritanceMutex> lock(mutex);
      next = service(now());
    }
    while (runner->running()) {
      struct pollfd fds[2] = {{bus->fd(), POLLIN, 0}, {runner->wakeFd(), POLLIN, 0}};
      struct timespec ts;
      struct timespec* timeout = nullptr;
      if (next >= 0) {
        const double left = std::max(0.0, next - now());
        ts.tv_sec = static_cast<time_t>(left);
        ts.tv_nsec = static_cast<long>((left - static_cast<double>(ts.tv_sec)) * 1e9);
        timeout = &ts;
      }
      const int r = ::ppoll(fds, 2, timeout, nullptr);
      if (r < 0 && errno != EINTR) throw CanError(CanStatus::kIoError, "emulator poll failed");
      if (r > 0 && (fds[1].revents & POLLIN)) runner->drain();
      std::lock_guard<PriorityInheritanceMutex> lock(mutex);
      if (next >= 0 && r == 0) timeWake(now() - next);
      if (r > 0 && (fds[0].revents & (POLLIN | POLLERR | POLLHUP))) {
        Frame f;
        for (;;) {
          const CanStatus s = bus->read(f, std::chrono::nanoseconds(0));
          if (s == CanStatus::kTimeout) break;
          if (s != CanStatus::kOk) continue;
          // Error frames here are another endpoint's fault injection: the firmware has nothing to answer.
          const double t = now();
          if (sim) {
            // The request reached the firmware when it ended on the bus, however late this thread woke for it.
            const double ended = toSeconds(sim->frameTime());
            timeWake(t - ended);
            handle(f, std::min(t, ended));
          } else {
            handle(f, t);
          }
        }
        if (sim) sendBatch();
      }
      next = service(now());
    }
  }
};

MotorEmulator::MotorEmulator(EmulatorOptions options, std::unique_ptr<snake_can::CanBus> bus)
    : impl_(std::make_unique<Impl>(std::move(options))) {
  Impl& d = *impl_;
  d.options.validate();
  for (int id : d.options.motor_ids) d.motors.emplace(id, Motor{id, MotorModel(d.options.paramsFor(id))});
  d.loss = d.options.faults.frame_loss_rate;
  for (int id : d.options.faults.silent_motors) d.motor(id).silent = true;
  for (int id : d.options.faults.over_temperature_motors) d.motor(id).model.setOverTemperatureFault(true);
  for (int id : d.options.faults.encoder_error_motors) d.motor(id).model.setEncoderFault(true);
  d.bus_off_at = d.options.faults.bus_off_at;
  d.bus = bus ? std::move(bus) : snake_can::openCanBus(d.options.bus_uri);
  d.sim = dynamic_cast<snake_can::SimCanBus*>(d.bus.get());
  if (d.sim) d.sim->setBatchedDelivery(true);
  d.stats.batched = d.sim != nullptr;
  d.runner = &runner_;
}

MotorEmulator::~MotorEmulator() { stop(); }

void MotorEmulator::run() {
  runner_.run([this] { impl_->loop(); });
}

bool MotorEmulator::start(int realtime_priority) {
  return runner_.start([this] { impl_->loop(); }, realtime_priority);
}

void MotorEmulator::stop() { runner_.stop(); }

MotorSnapshot MotorEmulator::motor(int id) const {
  std::lock_guard<PriorityInheritanceMutex> lock(impl_->mutex);
  const double t = impl_->now();
  Motor& m = impl_->motor(id);
  impl_->advance(m, t);
  MotorSnapshot s;
  s.id = id;
  s.angle = m.model.angle();
  s.true_angle = m.model.trueAngle();
  s.speed = m.model.speed();
  s.current = m.model.current();
  s.temperature = m.model.temperature();
  s.encoder = m.model.encoder();
  s.error_state = m.model.errorState();
  s.mode = m.model.mode();
  s.brake_holding = impl_->hasBrake(id) && impl_->brakes.holding(id - 1, t);
  s.silent = m.silent;
  return s;
}

uint32_t MotorEmulator::brakesHolding() const {
  std::lock_guard<PriorityInheritanceMutex> lock(impl_->mutex);
  return impl_->brakes.holdingMask(impl_->now());
}

EmulatorStats MotorEmulator::stats() const {
  std::lock_guard<PriorityInheritanceMutex> lock(impl_->mutex);
  EmulatorStats s = impl_->stats;
  s.realtime.seconds = impl_->now();
  return s;
}

RealtimeWindow MotorEmulator::takeRealtimeWindow() {
  std::lock_guard<PriorityInheritanceMutex> lock(impl_->mutex);
  RealtimeWindow w = impl_->window;
  const double t = impl_->now();
  w.seconds = t - impl_->window_start;
  impl_->window = RealtimeWindow();
  impl_->window_start = t;
  return w;
}

void MotorEmulator::setFrameLossRate(double p) {
  if (!(p >= 0 && p <= 1)) throw std::invalid_argument("frame loss rate must be in [0, 1]");
  std::lock_guard<PriorityInheritanceMutex> lock(impl_->mutex);
  impl_->loss = p;
}

void MotorEmulator::setSilent(int id, bool silent) {
  std::lock_guard<PriorityInheritanceMutex> lock(impl_->mutex);
  impl_->motor(id).silent = silent;
}

void MotorEmulator::setOverTemperature(int id, bool on) {
  std::lock_guard<PriorityInheritanceMutex> lock(impl_->mutex);
  Motor& m = impl_->motor(id);
  impl_->advance(m, impl_->now());
  m.model.setOverTemperatureFault(on);
}

void MotorEmulator::setEncoderError(int id, bool on) {
  std::lock_guard<PriorityInheritanceMutex> lock(impl_->mutex);
  Motor& m = impl_->motor(id);
  impl_->advance(m, impl_->now());
  m.model.setEncoderFault(on);
}

void MotorEmulator::setSupplyVoltage(int id, double volts) {
  std::lock_guard<PriorityInheritanceMutex> lock(impl_->mutex);
  Motor& m = impl_->motor(id);
  impl_->advance(m, impl_->now());
  m.model.setSupplyVoltage(volts);
}

void MotorEmulator::setLoadCurrent(int id, double amps) {
  std::lock_guard<PriorityInheritanceMutex> lock(impl_->mutex);
  Motor& m = impl_->motor(id);
  impl_->advance(m, impl_->now());
  m.model.setLoadCurrent(amps);
}

void MotorEmulator::setBrakeSupplyFault(bool on) {
  std::lock_guard<PriorityInheritanceMutex> lock(impl_->mutex);
  const double t = impl_->now();
  impl_->advanceAll(t);
  impl_->brakes.setSupplyFault(on, t);
}

void MotorEmulator::injectBusOff(double duration_s) {
  if (!(duration_s > 0)) throw std::invalid_argument("bus-off duration must be > 0");
  {
    std::lock_guard<PriorityInheritanceMutex> lock(impl_->mutex);
    impl_->startBusOff(impl_->now(), duration_s);
  }
  runner_.wake();  // the loop must wake for the restart
}

void MotorEmulator::powerCycle(int id) {
  std::lock_guard<PriorityInheritanceMutex> lock(impl_->mutex);
  Motor& m = impl_->motor(id);
  impl_->advance(m, impl_->now());
  m.model.powerCycle();
}

}  // namespace can
}  // namespace snake_sim
