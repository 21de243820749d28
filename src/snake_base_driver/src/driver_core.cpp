#include "snake_base_driver/driver_core.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace snake_base_driver {

namespace rmd = snake_can::rmd;
using snake_can::CanError;
using snake_common::Fault;
using snake_common::FaultCode;
using snake_common::Status;

const char* toString(BaseState s) {
  switch (s) {
    case BaseState::kStarting: return "starting";
    case BaseState::kRunning: return "running";
    case BaseState::kStopped: return "stopped";
    case BaseState::kFault: return "fault";
  }
  return "?";
}

namespace {
constexpr double kTwoPi = 2.0 * M_PI;
constexpr int kEncoderCounts = rmd::kEncoderMax + 1;
constexpr double kRecoverTimeout = 1.0;  ///< s for both motors to pass the check after recover()
}  // namespace

BaseDriverCore::BaseDriverCore(const BaseDriverOptions& options, std::unique_ptr<snake_can::CanBus> bus)
    : options_(options),
      bus_(std::move(bus)),
      kinematics_(options.wheel_radius, options.wheel_separation),
      odometry_(options) {
  options_.validate();
  t0_ = Clock::now();
  for (int i = 0; i < kWheels; ++i) {
    motors_[i].id = motorId(i);
    motors_[i].name = i == kLeft ? "left" : "right";
  }
  bus_->setFilters({{rmd::canId(options_.left.id), CAN_SFF_MASK}, {rmd::canId(options_.right.id), CAN_SFF_MASK}});
  bus_->setErrorMask(CAN_ERR_BUSOFF | CAN_ERR_CRTL);
  bus_->setWriteTimeout(std::chrono::milliseconds(2));
  snapshot_.motors = motors_;
  snapshot_.fault = Fault{FaultCode::kNotReady, "waiting for the first cycle", "", -1};
}

BaseDriverCore::~BaseDriverCore() { stop(); }

double BaseDriverCore::seconds(Clock::time_point t) const { return std::chrono::duration<double>(t - t0_).count(); }

std::string BaseDriverCore::motorLabel(int i) const {
  return "motor " + std::to_string(motors_[i].id) + " (" + motors_[i].name + ")";
}

void BaseDriverCore::start() {
  if (loop_) return;
  loop_ = std::make_unique<snake_common::FixedRateLoop>(options_.cycle_rate, options_.realtime_priority);
  running_ = true;
  thread_ = std::thread([this] {
    loop_->run([this] {
      cycle();
      return true;
    });
    leaveStanding();
  });
}

void BaseDriverCore::stop() {
  if (!running_.exchange(false)) return;
  loop_->stop();
  if (thread_.joinable()) thread_.join();
}

void BaseDriverCore::leaveStanding() {
  for (int i = 0; i < kWheels; ++i) {
    try {
      bus_->write(rmd::encodeRequest(rmd::simpleRequest(motorId(i), rmd::Command::kMotorStop)));
    } catch (const CanError&) {
    }
  }
}

void BaseDriverCore::setCycleCallback(std::function<void(const Snapshot&)> cb) {
  Lock lock(mutex_);
  callback_ = std::move(cb);
}

Snapshot BaseDriverCore::snapshot() const {
  Lock lock(mutex_);
  return snapshot_;
}

snake_common::CycleStatistics BaseDriverCore::loopStatistics() const {
  return loop_ ? loop_->statistics() : snake_common::CycleStatistics();
}

CommandOutcome BaseDriverCore::setVelocity(double v, double omega) {
  CommandOutcome out;
  if (!std::isfinite(v) || !std::isfinite(omega)) {
    const bool linear = !std::isfinite(v);
    std::ostringstream why;
    why << (linear ? v : omega) << " is not finite (command ignored; the watchdog keeps counting)";
    out.result = CommandResult::kRejected;
    out.status = Status::error(FaultCode::kInvalidArgument, why.str(), linear ? "linear velocity" : "angular velocity");
    Lock lock(mutex_);
    ++commands_rejected_;
    return out;
  }
  const Twist2D limited = limitTwist({v, omega}, options_);
  if (limited.v != v || limited.omega != omega) {
    std::ostringstream why;
    std::string subject;
    if (std::fabs(v) > options_.max_linear_velocity) {
      subject = "linear velocity";
      why << v << " m/s exceeds the limit " << options_.max_linear_velocity << " m/s; ";
    }
    if (std::fabs(omega) > options_.max_angular_velocity) {
      why << (subject.empty() ? "" : "angular velocity ") << omega << " rad/s exceeds the limit "
          << options_.max_angular_velocity << " rad/s; ";
      if (subject.empty()) subject = "angular velocity";
    }
    if (subject.empty()) {
      subject = "wheel speed";
      why << "a wheel would exceed its top speed " << options_.maxWheelSpeed() << " rad/s; ";
    }
    why << "clamped to (" << limited.v << " m/s, " << limited.omega << " rad/s)";
    out.result = CommandResult::kClamped;
    out.status = Status::error(FaultCode::kOutOfRange, why.str(), subject);
  }
  Lock lock(mutex_);
  if (out.result == CommandResult::kClamped) ++commands_clamped_;
  target_ = limited;
  last_command_ = Clock::now();
  have_command_ = true;
  return out;
}

bool BaseDriverCore::waitForControlThread(const std::function<bool()>& done, double timeout) const {
  // Polling, not a condition variable: the control thread must never take a lock a waiting normal thread may hold.
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout));
  while (true) {
    {
      Lock lock(mutex_);
      if (done()) return true;
    }
    if (Clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

Status BaseDriverCore::stopMotion() {
  uint64_t done = 0;
  {
    Lock lock(mutex_);
    if (!running_) return Status::error(FaultCode::kNotReady, "the driver's control thread is not running");
    stop_request_ = true;
    done = stops_done_;
  }
  if (!waitForControlThread([&] { return stops_done_ != done; }, 1.0))
    return Status::error(FaultCode::kTimeout, "the control thread did not answer within 1 s");
  return Status::ok();
}

Status BaseDriverCore::recover() {
  uint64_t done = 0;
  {
    Lock lock(mutex_);
    if (!running_) return Status::error(FaultCode::kNotReady, "the driver's control thread is not running");
    if (snapshot_.state == BaseState::kRunning && !stop_request_) return Status::ok();
    recover_request_ = true;
    done = recovers_done_;
  }
  if (!waitForControlThread([&] { return recovers_done_ != done; }, kRecoverTimeout + 1.0))
    return Status::error(FaultCode::kTimeout, "the control thread did not answer in time");
  Lock lock(mutex_);
  return recover_result_;
}

// ---- control thread -------------------------------------------------------------------------------------------

bool BaseDriverCore::exchange(snake_can::rmd::Exchange& ex, Clock::time_point retry_at, Clock::time_point deadline) {
  const std::string error = ex.run(*bus_, retry_at, deadline, [&](int i, const rmd::Reply& reply, double round_trip) {
    handleReply(i, reply, round_trip, Clock::now());
  });
  frames_rejected_ += ex.rejected();  // every exchange is new: all its rejections are this run's
  if (error.empty()) return true;
  if (state_ != BaseState::kFault) stopNow(BaseState::kFault, Fault{FaultCode::kBus, error, "bus", -1});
  return false;
}

void BaseDriverCore::handleReply(int i, const rmd::Reply& reply, double round_trip, Clock::time_point now) {
  WheelMotorStatus& m = motors_[i];
  m.round_trip = round_trip;
  figures_.addRoundTrip(seconds(now), round_trip);
  round_trip_.add(round_trip);
  if (const auto* s2 = std::get_if<rmd::Status2>(&reply.body)) {
    trackEncoder(i, *s2, now);
  } else if (const auto* s1 = std::get_if<rmd::Status1>(&reply.body)) {
    m.apply(*s1);
    m.status1_seen = true;
  } else if (const auto* a = std::get_if<rmd::MultiTurnAngle>(&reply.body)) {
    if (state_ == BaseState::kStarting) {
      m.angle = a->angle_rad;
      m.angle_known = true;
      encoder_seen_[i] = false;  // the next status 2 sets the encoder baseline against this angle
    }
  }
}

void BaseDriverCore::trackEncoder(int i, const rmd::Status2& s2, Clock::time_point now) {
  WheelMotorStatus& m = motors_[i];
  if (m.angle_known && encoder_seen_[i]) {
    // The encoder gives the angle modulo one turn; the turn count is the one nearest to what the mean reported
    // speed predicts over the time since the previous reading.
    const double dt = std::chrono::duration<double>(now - encoder_time_[i]).count();
    const double predicted = 0.5 * (m.speed + s2.speed_rad_s) * dt * kEncoderCounts / kTwoPi;
    const int raw = static_cast<int>(s2.encoder) - static_cast<int>(m.encoder);
    const double delta = raw + kEncoderCounts * std::round((predicted - raw) / kEncoderCounts);
    m.angle += delta * kTwoPi / kEncoderCounts;
  }
  if (m.angle_known) {
    encoder_seen_[i] = true;
    encoder_updated_[i] = true;
  }
  encoder_time_[i] = now;
  m.encoder = s2.encoder;
  m.speed = s2.speed_rad_s;
  m.temperature = s2.temperature_c;
  m.current = s2.current_a;
}

void LastSecondFigures::addCycle(double t, uint64_t bits) {
  cycles_.emplace_back(t, bits);
  bits_ += bits;
  while (cycles_.front().first < t - 1.0) {
    bits_ -= cycles_.front().second;
    cycles_.pop_front();
  }
  while (!round_trips_.empty() && round_trips_.front().first < t - 1.0) round_trips_.pop_front();
}

double LastSecondFigures::roundTripP99() const {
  if (round_trips_.empty()) return 0.0;
  std::vector<double> v;
  v.reserve(round_trips_.size());
  for (const auto& r : round_trips_) v.push_back(r.second);
  const auto k = v.begin() + std::min(v.size() - 1, static_cast<size_t>(0.99 * v.size()));
  std::nth_element(v.begin(), k, v.end());
  return *k;
}

void BaseDriverCore::updateOdometry() {
  // Both wheels from readings of the same cycle; a wheel that missed a reply is caught up with the next one.
  if (!odometry_valid_ || !encoder_updated_[kLeft] || !encoder_updated_[kRight]) return;
  const double dl = wheelSign(kLeft) * (motors_[kLeft].angle - odom_angle_[kLeft]) / options_.gear_ratio;
  const double dr = wheelSign(kRight) * (motors_[kRight].angle - odom_angle_[kRight]) / options_.gear_ratio;
  odometry_.update(dl, dr);
  odom_angle_[kLeft] = motors_[kLeft].angle;
  odom_angle_[kRight] = motors_[kRight].angle;
}

void BaseDriverCore::stopNow(BaseState state, const Fault& why) {
  state_ = state;
  fault_ = why;
  commanded_ = Twist2D();
  stop_pending_ = true;  // 0x81 to both motors in place of the next cycle's requests (<= 1 period)
}

Fault BaseDriverCore::motorFault(int i) const {
  const WheelMotorStatus& m = motors_[i];
  std::ostringstream why;
  FaultCode code = FaultCode::kNone;
  if (state_ == BaseState::kStarting ? !m.angle_known || !m.status1_seen || !encoder_seen_[i]
                                     : m.missed_cycles >= options_.max_missed_cycles) {
    code = FaultCode::kNoReply;
    why << "does not answer";
    if (state_ != BaseState::kStarting) why << " (" << m.missed_cycles << " cycles)";
  } else if (m.error_flags) {
    code = FaultCode::kDevice;
    why << "reports error flags " << rmd::describeErrorFlags(m.error_flags);
  } else if (m.temperature >= options_.max_temperature) {
    code = FaultCode::kDevice;
    why << "is too hot (" << m.temperature << " degC, limit " << options_.max_temperature << " degC)";
  }
  if (code == FaultCode::kNone) return Fault();
  return Fault{code, why.str(), motorLabel(i), m.id};
}

void BaseDriverCore::monitor() {
  for (int i = 0; i < kWheels; ++i) motors_[i].fault = motorFault(i);
  for (int i = 0; i < kWheels; ++i) {
    if (motors_[i].fault.code != FaultCode::kNone) {
      stopNow(BaseState::kFault, motors_[i].fault);
      return;
    }
  }
}

void BaseDriverCore::finishRecover(const Status& result) {
  recovering_ = false;
  recover_answer_ = result;
  recover_answered_ = true;  // handed over with the cycle's snapshot, so the caller sees the state it reports
}

void BaseDriverCore::checkStartup(Clock::time_point now) {
  Fault first;
  for (int i = 0; i < kWheels; ++i) {
    motors_[i].fault = motorFault(i);
    const Fault& f = motors_[i].fault;
    if (f.code == FaultCode::kNone) continue;
    if (first.code == FaultCode::kNone) first = f;
    else first.message += "; also " + f.describe();
  }
  if (first.code == FaultCode::kNone) {
    for (int i = 0; i < kWheels; ++i) {
      if (!odometry_valid_) start_angle_[i] = motors_[i].angle;
      odom_angle_[i] = motors_[i].angle;  // a rotation while a motor was not tracked is not odometry
    }
    odometry_valid_ = true;
    state_ = BaseState::kRunning;
    fault_ = Fault();
    commanded_ = Twist2D();
    if (recovering_) finishRecover(Status::ok());
    return;
  }
  fault_ = first;
  if (recovering_ && now >= recover_deadline_) {
    state_ = BaseState::kFault;
    finishRecover(Status(first));
  }
}

void BaseDriverCore::cycle() {
  const auto start = Clock::now();
  const double dt = 1.0 / options_.cycle_rate;
  const auto period = std::chrono::duration<double>(dt);
  Twist2D target;
  bool watchdog = false;
  double command_age = -1.0;
  {
    Lock lock(mutex_);
    if (stop_request_) {
      stop_request_ = false;
      if (state_ != BaseState::kFault)
        stopNow(BaseState::kStopped,
                Fault{FaultCode::kNotReady, "stopped on request: both motors hold until recover", "", -1});
      stop_answered_ = true;
    }
    if (recover_request_) {
      recover_request_ = false;
      if (state_ == BaseState::kRunning) {
        finishRecover(Status::ok());
      } else {
        // Clear the error flags and check both motors again, re-anchoring their angles.
        state_ = BaseState::kStarting;
        recovering_ = true;
        recover_deadline_ =
            start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kRecoverTimeout));
        clear_errors_ = true;
        for (auto& m : motors_) {
          m.angle_known = false;
          m.status1_seen = false;
          m.error_flags = 0;
          m.missed_cycles = 0;
        }
      }
    }
    if (have_command_) command_age = std::chrono::duration<double>(start - last_command_).count();
    watchdog = !have_command_ || command_age > options_.cmd_timeout;
    if (!watchdog) target = target_;
  }
  commanded_ = state_ == BaseState::kRunning ? rampTwist(commanded_, target, dt, options_) : Twist2D();
  const WheelSpeeds wheels = kinematics_.toWheels(commanded_);

  snake_can::rmd::Exchange ex({motorId(kLeft), motorId(kRight)});
  for (int i = 0; i < kWheels; ++i) {
    const int id = motorId(i);
    auto add = [&](const rmd::Request& r) { ex.add(i, r); };
    if (stop_pending_) {
      add(rmd::simpleRequest(id, rmd::Command::kMotorStop));
      motors_[i].commanded_speed = 0.0;
    } else if (state_ == BaseState::kRunning) {
      const double speed = wheelSign(i) * (i == kLeft ? wheels.left : wheels.right) * options_.gear_ratio;
      motors_[i].commanded_speed = speed;
      add(rmd::speedControl(id, speed));
    } else if (state_ == BaseState::kStarting) {
      if (clear_errors_) add(rmd::simpleRequest(id, rmd::Command::kClearErrors));
      if (!motors_[i].angle_known) add(rmd::simpleRequest(id, rmd::Command::kReadMultiTurnAngle));
      add(rmd::simpleRequest(id, rmd::Command::kReadStatus1));
      add(rmd::simpleRequest(id, rmd::Command::kReadStatus2));
    } else {
      add(rmd::simpleRequest(id, rmd::Command::kReadStatus2));
    }
    if (state_ != BaseState::kStarting && i == status1_next_) add(rmd::simpleRequest(id, rmd::Command::kReadStatus1));
  }
  status1_next_ = (status1_next_ + 1) % kWheels;
  stop_pending_ = false;
  clear_errors_ = false;
  encoder_updated_ = {false, false};

  // The reply window counts from sending, not from the wake-up: time the thread spent before (a late wake-up, the
  // shared lock) must not eat into the motors' time to answer.
  const auto sent = Clock::now();
  auto at = [&](double fraction) { return sent + std::chrono::duration_cast<Clock::duration>(period * fraction); };
  const auto deadline = at(options_.reply_timeout_fraction);
  const bool ok = exchange(ex, at(options_.retry_fraction), deadline);
  const auto now = Clock::now();
  const std::size_t missing = ex.unanswered();
  replies_missed_ += missing;
  if (missing > 0 && ok) {
    // The exchange waited to its deadline: how late the control thread got round to ending it tells whether a
    // missing reply is the driver's doing (it was not running) or the bus's and the motor's (nothing came).
    const double late = std::chrono::duration<double>(now - deadline).count();
    exchange_end_.add(std::max(0.0, late));
    if (late > kLateExchangeEnd) replies_missed_driver_late_ += missing;
  }
  for (int i = 0; i < kWheels; ++i) {
    motors_[i].responding = ex.replied(i);
    motors_[i].missed_cycles = ex.heard(i) ? 0 : motors_[i].missed_cycles + 1;
    motors_[i].longest_silence = std::max(motors_[i].longest_silence, motors_[i].missed_cycles);
  }
  if (ok) {
    updateOdometry();
    if (state_ == BaseState::kStarting) checkStartup(now);
    else if (state_ == BaseState::kRunning) monitor();
    else
      for (int i = 0; i < kWheels; ++i) motors_[i].fault = motorFault(i);
  }

  figures_.addCycle(seconds(now), ex.bits());
  ++cycle_count_;

  Snapshot s;
  s.state = state_;
  s.fault = fault_;
  s.time = now;
  s.cycle = cycle_count_;
  s.pose = odometry_.pose();
  s.pose_covariance = odometry_.covariance();
  s.distance = odometry_.distance();
  WheelSpeeds measured;
  measured.left = wheelSign(kLeft) * motors_[kLeft].speed / options_.gear_ratio;
  measured.right = wheelSign(kRight) * motors_[kRight].speed / options_.gear_ratio;
  s.measured = kinematics_.toTwist(measured);
  s.commanded = commanded_;
  s.target = target;
  for (int i = 0; i < kWheels; ++i) {
    s.wheel_angle[i] =
        odometry_valid_ ? wheelSign(i) * (motors_[i].angle - start_angle_[i]) / options_.gear_ratio : 0.0;
    s.wheel_speed[i] = i == kLeft ? measured.left : measured.right;
  }
  s.motors = motors_;
  s.watchdog_fired = watchdog;
  s.command_age = command_age;
  s.cycle_rate = figures_.cycleRate();
  s.bus_load = figures_.bitRate() / options_.bitrate;
  s.round_trip_p99 = figures_.roundTripP99();
  s.frames_rejected = frames_rejected_;
  s.replies_missed = replies_missed_;
  s.replies_missed_driver_late = replies_missed_driver_late_;
  s.round_trip = round_trip_;
  s.exchange_end = exchange_end_;
  s.odometry_valid = odometry_valid_;
  std::function<void(const Snapshot&)> cb;
  {
    Lock lock(mutex_);
    s.commands_rejected = commands_rejected_;
    s.commands_clamped = commands_clamped_;
    snapshot_ = s;
    cb = callback_;
    if (stop_answered_) ++stops_done_;
    if (recover_answered_) {
      recover_result_ = recover_answer_;
      ++recovers_done_;
    }
  }
  stop_answered_ = recover_answered_ = false;
  if (cb) cb(s);
}

}  // namespace snake_base_driver
