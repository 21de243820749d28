#include "snake_arm_driver/driver_core.h"

#include <snake_can/brake.h>

#include <algorithm>
#include <cmath>
#include <future>
#include <sstream>

namespace snake_arm_driver {

namespace rmd = snake_can::rmd;
namespace brake = snake_can::brake;
using snake_can::CanError;
using snake_can::CanStatus;
using snake_can::Frame;

const char* toString(DriverState s) {
  switch (s) {
    case DriverState::kUninitialized: return "uninitialized";
    case DriverState::kEnabling: return "enabling";
    case DriverState::kEnabled: return "enabled";
    case DriverState::kDisabled: return "disabled";
    case DriverState::kFault: return "fault";
  }
  return "?";
}

DriverCore::DriverCore(const DriverOptions& options, const snake_kinematics::ArmModel& model,
                       std::unique_ptr<Transmission> transmission, std::unique_ptr<snake_can::CanBus> bus)
    : options_(options),
      model_(model),
      dof_names_(model.jointNames()),
      transmission_(std::move(transmission)),
      bus_(std::move(bus)),
      home_store_(options_.home_file),
      brakes_(options_.brake_release_delay, options_.brake_engage_lead, options_.max_missed_cycles) {
  options_.validate();
  t0_ = Clock::now();
  for (int i = 0; i < kMotors; ++i) {
    motors_[i].id = options_.motorId(i);
    motors_[i].name = motorName(i);
  }
  // Only the frames of our motors and of the brake controller.
  std::vector<struct can_filter> filters;
  for (int i = 0; i < kMotors; ++i) filters.push_back({rmd::canId(options_.motorId(i)), CAN_SFF_MASK});
  filters.push_back({brake::kStatusId, CAN_SFF_MASK});
  bus_->setFilters(filters);
  bus_->setErrorMask(CAN_ERR_BUSOFF | CAN_ERR_CRTL);
  bus_->setWriteTimeout(std::chrono::milliseconds(2));
  loadHome();
  snapshot_.homed = homed_;
  snapshot_.home_error = home_error_;
}

DriverCore::~DriverCore() { stop(); }

double DriverCore::seconds(Clock::time_point t) const { return std::chrono::duration<double>(t - t0_).count(); }

void DriverCore::start() {
  if (running_.exchange(true)) return;
  loop_ = std::make_unique<snake_common::FixedRateLoop>(options_.cycle_rate, options_.realtime_priority);
  thread_ = std::thread(&DriverCore::run, this);
}

void DriverCore::stop() {
  if (!running_.load()) return;
  std::string msg;
  halt(&msg);  // from any state: brakes engage now, motors switch off brake_engage_lead later
  std::this_thread::sleep_for(std::chrono::duration<double>(options_.brake_engage_lead + 0.05));
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

void DriverCore::setCycleCallback(std::function<void(const Snapshot&)> cb) {
  std::lock_guard<std::mutex> lock(mutex_);
  callback_ = std::move(cb);
}

Snapshot DriverCore::snapshot() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return snapshot_;
}

bool DriverCore::runOnThread(const std::function<bool(std::string*)>& fn, std::string* message) {
  if (!running_) {
    *message = "the driver's control thread is not running";
    return false;
  }
  // The task may reference the caller's stack: it runs only if the caller still waits, and a caller never
  // leaves while its task runs.
  struct Shared {
    std::mutex m;
    std::condition_variable cv;
    bool started = false, done = false, abandoned = false, ok = false;
    std::string message;
  };
  auto shared = std::make_shared<Shared>();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    tasks_.push_back([fn, shared] {
      {
        std::lock_guard<std::mutex> l(shared->m);
        if (shared->abandoned) return;
        shared->started = true;
      }
      std::string m;
      const bool ok = fn(&m);
      std::lock_guard<std::mutex> l(shared->m);
      shared->ok = ok;
      shared->message = m;
      shared->done = true;
      shared->cv.notify_all();
    });
  }
  std::unique_lock<std::mutex> l(shared->m);
  if (!shared->cv.wait_for(l, std::chrono::seconds(5), [&] { return shared->done; })) {
    if (!shared->started) {
      shared->abandoned = true;
      *message = "the control thread did not answer within 5 s";
      return false;
    }
    shared->cv.wait(l, [&] { return shared->done; });
  }
  *message = shared->message;
  return shared->ok;
}

// ---- control thread -------------------------------------------------------------------------------------------

void DriverCore::run() {
  // The cycle sleeps most of the time; real-time priority (where permitted) keeps its wake-ups on time on a loaded
  // PC. The loop keeps absolute deadlines and starts no burst of catch-up cycles after an overrun.
  loop_->run([this] {
    std::deque<std::function<void()>> tasks;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      tasks.swap(tasks_);
    }
    for (auto& t : tasks) t();
    cycle();
    return running_.load();
  });
  // Leave the arm safe: brakes engaged, and only then, brake_engage_lead later, the motors off.
  try {
    sendBrakes(brake::kAllBrakes);
    std::this_thread::sleep_for(std::chrono::duration<double>(options_.brake_engage_lead));
    for (int i = 0; i < kMotors; ++i)
      bus_->write(rmd::encodeRequest(rmd::simpleRequest(options_.motorId(i), rmd::Command::kMotorOff)));
  } catch (const CanError&) {
  }
}

snake_can::rmd::Exchange DriverCore::newExchange() const {
  std::vector<int> ids(kMotors);
  for (int i = 0; i < kMotors; ++i) ids[i] = options_.motorId(i);
  return snake_can::rmd::Exchange(std::move(ids));
}

bool DriverCore::exchange(snake_can::rmd::Exchange& ex, Clock::time_point retry_at, Clock::time_point deadline,
                          const brake::Request* brake_request) {
  if (brake_request) ex.setExtra(brake::encodeRequest(*brake_request));
  const std::string error = ex.run(
      *bus_, retry_at, deadline,
      [&](int index, const rmd::Reply& reply, double round_trip) {
        handleReply(index, reply, round_trip, Clock::now());
      },
      [&](const Frame& frame) { return handleBrakeFrame(ex, frame, brake_request); });
  frames_rejected_ += ex.rejected();  // every exchange is new: all its rejections are this run's
  if (error.empty()) return true;
  bus_error_ = error;
  bus_fault_ = error;
  if (state_ != DriverState::kFault) haltNow(bus_error_);
  return false;
}

bool DriverCore::handleBrakeFrame(snake_can::rmd::Exchange& ex, const Frame& frame, const brake::Request* sent) {
  if (snake_can::frameId(frame) != brake::kStatusId) return false;
  // Any valid status is the controller's current state (the answer to a SET sent outside the cycle too).
  auto st = brake::decodeStatus(frame);
  if (!st) {
    ++frames_rejected_;
    return true;
  }
  if (sent && st.value().sequence == sent->sequence) ex.markExtraAnswered();
  brakes_.onStatus(st.value());
  return true;
}

void DriverCore::handleReply(int index, const rmd::Reply& reply, double round_trip, Clock::time_point now) {
  MotorStatus& m = motors_[index];
  m.round_trip = round_trip;
  bus_stats_.addRoundTrip(seconds(now), round_trip);
  if (const auto* s2 = std::get_if<rmd::Status2>(&reply.body)) {
    trackers_[index].onEncoder(s2->encoder, m);
    m.temperature = s2->temperature_c;
    m.current = s2->current_a;
    m.speed = s2->speed_rad_s;
  } else if (const auto* s1 = std::get_if<rmd::Status1>(&reply.body)) {
    m.apply(*s1);
  } else if (const auto* a = std::get_if<rmd::MultiTurnAngle>(&reply.body)) {
    trackers_[index].onMultiTurnAngle(a->angle_rad, m);
  }
}

void DriverCore::sendBrakes(uint32_t engage_mask) {
  // The brakes are the safety function: their command goes out now, not with the next cycle.
  bus_->write(brake::encodeRequest(brakes_.command(engage_mask, Clock::now())));
}

void DriverCore::haltNow(const std::string& fault) {
  trajectory_running_ = false;
  streaming_ = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (traj_status_.outcome == TrajectoryOutcome::kRunning) {
      traj_status_.outcome = TrajectoryOutcome::kAborted;
      traj_status_.message = fault.empty() ? "halted" : fault;
    }
  }
  if (!fault.empty()) {
    state_ = DriverState::kFault;
    fault_ = fault;
  } else if (state_ != DriverState::kFault) {
    state_ = DriverState::kDisabled;
  }
  // The brakes first and at once (highest CAN priority); the motors stop with the next cycle, <= 1 period later.
  oneshot_ = OneShot::kStop;
  try {
    sendBrakes(brake::kAllBrakes);
  } catch (const CanError& e) {
    if (fault_.empty()) fault_ = std::string("CAN bus error while halting: ") + e.what();
    state_ = DriverState::kFault;
  }
  for (int i = 0; i < kMotors; ++i) target_[i] = motors_[i].angle;
  brakes_.scheduleMotorsOff(Clock::now());
}

void DriverCore::cycle() {
  const auto start = Clock::now();
  const auto period = std::chrono::duration<double>(1.0 / options_.cycle_rate);
  snake_can::rmd::Exchange ex = newExchange();
  const OneShot sent_oneshot = addRequests(ex, start);
  brake::Request brake_request = brakes_.cycleRequest();
  const auto retry_at = start + std::chrono::duration_cast<Clock::duration>(period * options_.retry_fraction);
  const auto deadline = start + std::chrono::duration_cast<Clock::duration>(period * options_.reply_timeout_fraction);
  exchange(ex, retry_at, deadline, &brake_request);
  accountReplies(ex, sent_oneshot);
  updateJoints();
  const auto end = Clock::now();
  monitorSafety(end);
  stepEnabling(end);
  bus_stats_.endCycle(seconds(end), ex.bits());
  ++cycle_count_;
  publish(end);
}

DriverCore::OneShot DriverCore::addRequests(snake_can::rmd::Exchange& ex, Clock::time_point now) {
  if (bus_silent_) {
    // Nobody answers: one probe a cycle (the pending one-shot waits) rather than a backlog on a saturated bus.
    ex.add(probe_next_, rmd::simpleRequest(options_.motorId(probe_next_), rmd::Command::kReadStatus2));
    probe_next_ = (probe_next_ + 1) % kMotors;
    return OneShot::kNone;
  }
  const bool moving = state_ == DriverState::kEnabled || state_ == DriverState::kEnabling;
  if (moving) stepTrajectory(now);
  for (int i = 0; i < kMotors; ++i) {
    const int id = options_.motorId(i);
    if (oneshot_ != OneShot::kNone) {
      const rmd::Command c = oneshot_ == OneShot::kRun    ? rmd::Command::kMotorRun
                             : oneshot_ == OneShot::kStop ? rmd::Command::kMotorStop
                                                          : rmd::Command::kMotorOff;
      ex.add(i, rmd::simpleRequest(id, c));
    } else {
      ex.add(i, moving ? rmd::positionAbsolute(id, target_[i], options_.max_motor_speed)
                       : rmd::simpleRequest(id, rmd::Command::kReadStatus2));
    }
  }
  const OneShot sent = oneshot_;
  oneshot_ = OneShot::kNone;
  for (int k = 0; k < options_.status1_per_cycle; ++k) {
    const int i = (status1_next_ + k) % kMotors;
    ex.add(i, rmd::simpleRequest(options_.motorId(i), rmd::Command::kReadStatus1));
  }
  status1_next_ = (status1_next_ + options_.status1_per_cycle) % kMotors;
  if (cycle_count_ % 5 == 0) {  // re-anchor one motor's multi-turn angle every 5th cycle (each every 1.25 s)
    ex.add(angle_next_, rmd::simpleRequest(options_.motorId(angle_next_), rmd::Command::kReadMultiTurnAngle));
    angle_next_ = (angle_next_ + 1) % kMotors;
  }
  return sent;
}

void DriverCore::accountReplies(const snake_can::rmd::Exchange& ex, OneShot sent_oneshot) {
  // A one-shot mode command is repeated until every motor has acknowledged it (unless a newer one replaced it).
  if (sent_oneshot != OneShot::kNone && oneshot_ == OneShot::kNone) {
    for (int i = 0; i < kMotors; ++i)
      if (!ex.answered(i, 0)) oneshot_ = sent_oneshot;
  }
  brakes_.endCycle(ex.extraAnswered());
  replies_missed_ += ex.unanswered();
  if (bus_silent_) {
    bool any = ex.extraAnswered();
    for (int i = 0; i < kMotors; ++i) any = any || ex.heard(i);
    if (any) bus_silent_ = false;  // the bus carries frames again: full cycles (and the pending stop) resume
  }
  for (int i = 0; i < kMotors; ++i) {
    MotorStatus& m = motors_[i];
    m.responding = ex.replied(i);  // fresh data this cycle; a late reply (heard) only shows the motor is alive
    m.missed_cycles = ex.heard(i) ? 0 : m.missed_cycles + 1;
    m.longest_silence = std::max(m.longest_silence, m.missed_cycles);
    m.brake_holding = brakes_.holding() & brake::bit(m.id);
  }
  // The brakes have held for brake_engage_lead: switch the motors off.
  if (brakes_.motorsOffDue(Clock::now())) oneshot_ = OneShot::kOff;
}

void DriverCore::stepEnabling(Clock::time_point now) {
  if (state_ != DriverState::kEnabling) return;
  switch (brakes_.enablingStep(now)) {
    case BrakeSequencer::Enabling::kHolding: break;
    case BrakeSequencer::Enabling::kRelease: try { sendBrakes(0);
      } catch (const CanError& e) {
        haltNow(std::string("CAN bus error releasing the brakes: ") + e.what());
      }
      break;
    case BrakeSequencer::Enabling::kReleased: state_ = DriverState::kEnabled; break;
    case BrakeSequencer::Enabling::kFailed: {
      const snake_common::Fault f = brakes_.enablingFault();
      haltNow(f.subject + " " + f.message);
      break;
    }
  }
}

void DriverCore::publish(Clock::time_point end) {
  const snake_common::CycleStatistics loop = loop_ ? loop_->statistics() : snake_common::CycleStatistics{};
  std::function<void(const Snapshot&)> cb;
  Snapshot snap;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    snapshot_.state = state_;
    snapshot_.fault = fault_;
    snapshot_.stamp = seconds(end);
    snapshot_.cycle = cycle_count_;
    snapshot_.joints = joints_;
    snapshot_.joint_velocities = joint_velocities_;
    snapshot_.motors = motors_;
    snapshot_.brake_holding_mask = brakes_.holding();
    snapshot_.homed = homed_;
    snapshot_.home_error = home_error_;
    snapshot_.cycle_rate = bus_stats_.cycleRate();
    snapshot_.bus_load = bus_stats_.busLoad(options_.bitrate);
    snapshot_.round_trip_p99 = bus_stats_.roundTripP99();
    snapshot_.frames_rejected = frames_rejected_;
    snapshot_.replies_missed = replies_missed_;
    snapshot_.trajectory_active = trajectory_running_;
    snapshot_.realtime = loop.realtime;
    snapshot_.streaming = streaming_;
    snapshot_.loop = loop;
    snapshot_.bus_fault = bus_fault_;
    snapshot_.stale_frames_dropped = stale_dropped_;
    cb = callback_;
    snap = snapshot_;
  }
  if (cb) cb(snap);
}

std::string DriverCore::busSilence() const {
  // One motor at its limit while most of the others missed this cycle too: the bus, not the motor. (A dead motor
  // leaves the others answering; frame loss of a few per cent leaves a motor or two without a reply in a cycle.)
  int dead = 0, missed_now = 0;
  for (const MotorStatus& m : motors_) {
    if (m.missed_cycles >= options_.max_missed_cycles) ++dead;
    if (m.missed_cycles >= 1) ++missed_now;
  }
  if (dead == 0 || 2 * missed_now <= kMotors) return "";
  std::ostringstream o;
  o.precision(3);
  o << "CAN bus fault: " << missed_now << " of " << kMotors << " motors"
    << (brakes_.missedCycles() >= 1 ? " and the brake controller" : "") << " did not answer this cycle, " << dead
    << " for " << options_.max_missed_cycles << " cycles: the bus is overloaded (e.g. flooded with "
    << "higher-priority frames) or disconnected; own bus load " << 100.0 * bus_stats_.busLoad(options_.bitrate)
    << " %, replies missed " << replies_missed_ << ", frames rejected " << frames_rejected_;
  return o.str();
}

uint64_t DriverCore::dropStaleFrames() {
  uint64_t n = 0;
  Frame f;
  try {
    // Bounded: a bus that still delivers a stream is not stale, and the next exchange sorts it out.
    while (n < 10000 && bus_->read(f, Clock::duration::zero()) == CanStatus::kOk) ++n;
  } catch (const CanError&) {
  }
  stale_dropped_ += n;
  return n;
}

void DriverCore::updateJoints() {
  bool known = true;
  MotorVector m;
  for (int i = 0; i < kMotors; ++i) {
    known = known && motors_[i].angle_known;
    m[i] = motors_[i].angle - zero_[i];
  }
  if (!known) return;
  const DofVector previous = joints_;
  try {
    joints_ = transmission_->toJoints(m, joints_);
  } catch (const std::exception& e) {
    joints_ = previous;
    if (state_ == DriverState::kEnabled || state_ == DriverState::kEnabling)
      haltNow(std::string("joint angles cannot be computed from the motor angles: ") + e.what());
    return;
  }
  const double dt = 1.0 / options_.cycle_rate;
  joint_velocities_ = 0.7 * joint_velocities_ + 0.3 * (joints_ - previous) / dt;  // light low-pass of the difference
}

void DriverCore::monitorSafety(Clock::time_point now) {
  if (state_ != DriverState::kEnabled && state_ != DriverState::kEnabling) return;
  const std::string silence = busSilence();
  if (!silence.empty()) {
    bus_fault_ = silence;
    haltNow(silence);
    bus_silent_ = true;
    return;
  }
  for (const MotorStatus& m : motors_) {
    const snake_common::Fault f = motorFault(m, options_);
    if (f.code != snake_common::FaultCode::kNone) {
      haltNow(f.subject + " " + f.message);
      return;
    }
  }
  const snake_common::Fault brake_fault = brakes_.check(now);
  if (brake_fault.code != snake_common::FaultCode::kNone) {
    haltNow(brake_fault.subject + " " + brake_fault.message);
    return;
  }
  if (streaming_) {
    const double gap = std::chrono::duration<double>(now - last_stream_).count();
    if (gap > options_.command_timeout) {
      std::ostringstream why;
      why << "command stream stopped: no command for " << gap << " s (limit " << options_.command_timeout << " s)";
      haltNow(why.str());
    }
  }
}

void DriverCore::stepTrajectory(Clock::time_point now) {
  if (state_ != DriverState::kEnabled) return;
  if (streaming_) {
    const MotorVector m = transmission_->toMotors(stream_target_);
    for (int i = 0; i < kMotors; ++i) target_[i] = zero_[i] + m[i];
    return;
  }
  if (!trajectory_running_) return;
  const double t = std::chrono::duration<double>(now - trajectory_start_).count();
  const TrajectoryFollower::Step step = follower_.step(t, joints_);
  const TrajectoryOutcome outcome = step.outcome;
  const DofVector& desired = step.desired;
  if (outcome == TrajectoryOutcome::kRunning || outcome == TrajectoryOutcome::kSucceeded) {
    const MotorVector m = transmission_->toMotors(desired);
    for (int i = 0; i < kMotors; ++i) target_[i] = zero_[i] + m[i];
  } else {
    for (int i = 0; i < kMotors; ++i) target_[i] = motors_[i].angle;  // hold where it is
  }
  if (outcome != TrajectoryOutcome::kRunning) trajectory_running_ = false;
  std::lock_guard<std::mutex> lock(mutex_);
  traj_status_.time = t;
  traj_status_.desired = desired;
  traj_status_.desired_velocity = step.velocity;
  traj_status_.actual = joints_;
  if (outcome != TrajectoryOutcome::kRunning) {
    traj_status_.outcome = outcome;
    traj_status_.message = step.message;
  }
}

// ---- transactions (run on the control thread) -----------------------------------------------------------------

bool DriverCore::checkMotors(bool clear_errors, std::string* message) {
  const auto period = std::chrono::duration<double>(1.0 / options_.cycle_rate);
  std::array<bool, kMotors> ok{};
  std::array<bool, kMotors> answered{};
  for (int attempt = 0; attempt < 3; ++attempt) {
    snake_can::rmd::Exchange ex = newExchange();
    for (int i = 0; i < kMotors; ++i) {
      if (ok[i]) continue;
      const int id = options_.motorId(i);
      if (clear_errors) ex.add(i, rmd::simpleRequest(id, rmd::Command::kClearErrors));
      for (auto cmd : {rmd::Command::kReadStatus1, rmd::Command::kReadMultiTurnAngle, rmd::Command::kReadStatus2})
        ex.add(i, rmd::simpleRequest(id, cmd));
    }
    // About 0.3 ms of bus time per request and reply, plus the cycle period as margin.
    const auto busy = std::chrono::duration<double>(3e-4 * ex.totalRequests()) + period;
    const auto start = Clock::now();
    if (!exchange(ex, start + std::chrono::duration_cast<Clock::duration>(busy),
                  start + std::chrono::duration_cast<Clock::duration>(busy * 1.5))) {
      *message = bus_error_;
      return false;
    }
    for (int i = 0; i < kMotors; ++i) {
      if (ok[i]) continue;
      const bool all = ex.allAnswered(i);
      answered[i] = answered[i] || all;
      ok[i] = all && motors_[i].error_flags == 0 && motors_[i].temperature < options_.max_temperature;
    }
  }
  std::ostringstream bad;
  for (int i = 0; i < kMotors; ++i) {
    if (ok[i]) continue;
    const MotorStatus& m = motors_[i];
    if (!bad.str().empty()) bad << "; ";
    bad << "motor " << m.id << " (" << m.name << ") ";
    if (!answered[i]) {
      bad << "does not answer";
    } else if (m.error_flags) {
      bad << "reports error flags 0x" << std::hex << int(m.error_flags) << std::dec;
    } else {
      bad << "is too hot (" << m.temperature << " degC)";
    }
  }
  if (!bad.str().empty()) {
    *message = bad.str();
    return false;
  }
  // The reference of the joint angles is taken once: re-taking it here (each recover) would shift the joints and
  // their limits by wherever the arm stopped.
  if (!zero_set_) zeroHere();
  updateJoints();
  return true;
}

void DriverCore::zeroHere() {
  for (int i = 0; i < kMotors; ++i) zero_[i] = motors_[i].angle;
  zero_set_ = true;
}

std::string DriverCore::jogRefusal(const DofVector& q) const {
  if (homed_) return "";
  for (int j = 0; j < kDof; ++j) {
    const double jog = j == 0 ? kUnhomedJogFeed : kUnhomedJogJoint;
    if (std::fabs(q[j]) <= jog + 1e-9) continue;
    std::ostringstream o;
    o << "refused: not homed (no valid zero pose: call ~home with the arm at its zero pose, or load a home file); "
      << "until then motion stays within a jog of " << (j == 0 ? jog * 1e3 : jog * 180.0 / 3.14159265358979323846)
      << (j == 0 ? " mm" : " deg") << " of the start-up pose, and " << dof_names_[j] << " would go to "
      << (j == 0 ? q[j] * 1e3 : q[j] * 180.0 / 3.14159265358979323846) << (j == 0 ? " mm" : " deg");
    return o.str();
  }
  return "";
}

bool DriverCore::init(std::string* message) {
  if (!startEnabling(message)) return false;
  // Success means ready for motion: the motors hold and every brake has released.
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(options_.brake_release_delay + 2.0));
  while (Clock::now() < end) {
    const Snapshot s = snapshot();
    if (s.state == DriverState::kEnabled) return true;
    if (s.state == DriverState::kFault) {
      *message = "enabling failed: " + s.fault;
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  *message = "enabling did not finish (brakes still holding?)";
  return false;
}

bool DriverCore::startEnabling(std::string* message) {
  return runOnThread(
      [this](std::string* msg) {
        if (state_ == DriverState::kEnabled || state_ == DriverState::kEnabling) {
          *msg = "already enabled";
          return true;
        }
        if (state_ == DriverState::kFault) {
          *msg = "in fault (" + fault_ + "): call recover";
          return false;
        }
        if (!checkMotors(false, msg)) {
          *msg = "start-up check refused to enable: " + *msg;
          fault_ = *msg;
          return false;
        }
        std::string zero_note;
        if (!homed_ && home_at_first_init_) {
          zeroHere();  // the arm is known to be at its zero pose now (the simulator's start): homed, not persisted
          homed_ = true;
          updateJoints();
          zero_note = " (homed at init: zero pose = the pose now, not written to the home file)";
        } else if (!homed_) {
          zero_note = " (not homed: joints relative to the start-up pose, motion limited to a jog around it)";
        }
        home_at_first_init_ = false;
        for (int i = 0; i < kMotors; ++i) target_[i] = motors_[i].angle;
        oneshot_ = OneShot::kRun;  // the next cycle switches every motor on; the following ones hold target_
        fault_.clear();
        state_ = DriverState::kEnabling;
        brakes_.beginEnabling(Clock::now());
        *msg = "all 25 motors answer without errors; enabling" + zero_note;
        return true;
      },
      message);
}

bool DriverCore::halt(std::string* message) {
  return runOnThread(
      [this](std::string* msg) {
        haltNow("");
        *msg = "halted: motors stopped, brakes engaged";
        return true;
      },
      message);
}

bool DriverCore::recover(std::string* message) {
  return runOnThread(
             [this](std::string* msg) {
               if (state_ == DriverState::kEnabled || state_ == DriverState::kEnabling) {
                 *msg = "nothing to recover: enabled";
                 return true;
               }
               const std::string previous = fault_;
               dropStaleFrames();  // replies to requests from before the fault must not answer the check
               if (!checkMotors(true, msg)) {
                 *msg = "recover refused: " + *msg;
                 state_ = DriverState::kFault;
                 fault_ = *msg;
                 return false;
               }
               state_ = DriverState::kDisabled;
               fault_.clear();
               bus_fault_.clear();
               bus_silent_ = false;
               return true;
             },
             message) &&
         init(message);
}

bool DriverCore::home(std::string* message) {
  return runOnThread(
      [this](std::string* msg) {
        if (trajectory_running_ || streaming_) {
          *msg = "refused: the arm is moving";
          return false;
        }
        for (int i = 0; i < kMotors; ++i) {
          if (!motors_[i].angle_known) {
            *msg = "refused: motor " + std::to_string(motors_[i].id) + " angle unknown (run init first)";
            return false;
          }
        }
        zeroHere();
        homed_ = true;
        joints_.setZero();
        return saveHome(msg);
      },
      message);
}

bool DriverCore::setBrakes(bool engage, const std::vector<int>& motor_ids, std::string* message) {
  return runOnThread(
      [this, engage, motor_ids](std::string* msg) {
        uint32_t mask = 0;
        for (int id : motor_ids) {
          if (id < 1 || id > brake::kBrakeCount) {
            *msg = "no brake for motor id " + std::to_string(id);
            return false;
          }
          mask |= brake::bit(id);
        }
        if (motor_ids.empty()) mask = brake::kAllBrakes;
        if (!engage && state_ != DriverState::kEnabled) {
          *msg = std::string("refused: brakes release only while the motors hold (state ") + toString(state_) + ")";
          return false;
        }
        if (engage && (trajectory_running_ || streaming_)) {
          *msg = "refused: the arm is moving";
          return false;
        }
        try {
          sendBrakes(engage ? (brakes_.commanded() | mask) : (brakes_.commanded() & ~mask));
        } catch (const CanError& e) {
          *msg = e.what();
          return false;
        }
        *msg = engage ? "brakes engaged" : "brakes released";
        return true;
      },
      message);
}

std::string DriverCore::checkTolerances(const Tolerances& tolerances) const {
  // NaN compares false with everything: taken as a tolerance it would silently mean "no tolerance".
  for (int j = 0; j < kDof; ++j) {
    if (std::isnan(tolerances.path[j])) return "refused: the path tolerance of " + dof_names_[j] + " is not a number";
    if (std::isnan(tolerances.goal[j])) return "refused: the goal tolerance of " + dof_names_[j] + " is not a number";
  }
  if (std::isnan(tolerances.goal_time)) return "refused: the goal time tolerance is not a number";
  return "";
}

std::string DriverCore::checkMotorSpeeds(const Trajectory& t) const {
  // Motor speeds at instants along the interpolated path: the joint velocity mapped through the transmission by a
  // central difference, exact to first order whatever the trajectory's length (a difference of successive
  // samples misses a move shorter than the sample step). At least 32 instants a piece and one a cycle, at most
  // 20,000 in all, so the check stays short however long the goal is.
  const std::vector<double>& times = t.times();
  const double period = 1.0 / options_.cycle_rate;
  std::vector<std::size_t> per_piece(times.size() > 1 ? times.size() - 1 : 0);
  std::size_t total = 0;
  for (std::size_t k = 0; k < per_piece.size(); ++k) {
    per_piece[k] = std::max<std::size_t>(32, static_cast<std::size_t>(std::ceil((times[k + 1] - times[k]) / period)));
    total += per_piece[k];
  }
  const double scale = total > 20000 ? 20000.0 / static_cast<double>(total) : 1.0;
  for (std::size_t k = 0; k < per_piece.size(); ++k) {
    const std::size_t n =
        std::max<std::size_t>(32, static_cast<std::size_t>(scale * static_cast<double>(per_piece[k])));
    const double t0 = times[k], h = times[k + 1] - times[k];
    for (std::size_t i = 0; i <= n; ++i) {
      const double s = t0 + h * static_cast<double>(i) / static_cast<double>(n);
      DofVector v;
      const DofVector q = t.sample(s, &v);
      const double vmax = v.cwiseAbs().maxCoeff();
      if (vmax == 0.0) continue;
      const double dt = 1e-5 / vmax;  // a step of 1e-5 rad (m) along the path
      const MotorVector m = (transmission_->toMotors(q + dt * v) - transmission_->toMotors(q - dt * v)) / (2.0 * dt);
      for (int j = 0; j < kMotors; ++j) {
        const double speed = std::fabs(m[j]);
        if (speed > 0.9 * options_.max_motor_speed) {
          std::ostringstream o;
          o << "too fast: motor " << options_.motorId(j) << " (" << motorName(j) << ") would need "
            << speed * 180.0 / 3.14159265358979323846 << " deg/s at t = " << s << " s (limit 90 % of "
            << options_.max_motor_speed * 180.0 / 3.14159265358979323846 << ")";
          return o.str();
        }
      }
    }
  }
  return "";
}

std::string DriverCore::motionRefusal() const {
  if (state_ != DriverState::kEnabled)
    return std::string("refused: the driver is ") + toString(state_) + (fault_.empty() ? "" : " (" + fault_ + ")");
  if (!brakes_.released()) {
    std::ostringstream o;
    o << "refused: brakes engaged (holding mask 0x" << std::hex << brakes_.holding() << ")";
    return o.str();
  }
  return "";
}

uint64_t DriverCore::startTrajectory(const std::vector<std::string>& names, const std::vector<RawPoint>& points,
                                     const Tolerances& tolerances, TrajectoryStatus* status) {
  // Validation and the speed check run here, in the caller's thread, from the arm's latest position: the control
  // thread only installs a checked trajectory.
  const Snapshot snap = snapshot();
  Trajectory t;
  TrajectoryError err;
  std::string message;
  if (!t.build(model_, names, points, snap.joints, &err, &message)) {
    status->outcome =
        err == TrajectoryError::kInvalidJoints ? TrajectoryOutcome::kInvalidJoints : TrajectoryOutcome::kInvalidGoal;
    status->message = message;
    return 0;
  }
  if (t.duration() > kMaxTrajectoryDuration) {
    status->outcome = TrajectoryOutcome::kInvalidGoal;
    status->message = "refused: longer than " + std::to_string(int(kMaxTrajectoryDuration)) + " s";
    return 0;
  }
  message = checkTolerances(tolerances);
  if (message.empty()) message = checkMotorSpeeds(t);
  if (!message.empty()) {
    status->outcome = TrajectoryOutcome::kInvalidGoal;
    status->message = message;
    return 0;
  }
  uint64_t id = 0;
  runOnThread(
      [&, t](std::string* msg) {
        *msg = motionRefusal();
        // The path is monotone between its points (PCHIP): its extremes are at the points.
        for (double tk : t.times())
          if (msg->empty()) *msg = jogRefusal(t.sample(tk));
        if (!msg->empty()) return false;
        streaming_ = false;
        {
          std::lock_guard<std::mutex> lock(mutex_);
          if (traj_status_.outcome == TrajectoryOutcome::kRunning && trajectory_running_) {
            traj_status_.outcome = TrajectoryOutcome::kPreempted;
            traj_status_.message = "replaced by a new trajectory";
          }
          id = next_traj_id_++;
          traj_status_ = TrajectoryStatus();
          traj_status_.id = id;
          traj_status_.desired = joints_;
          traj_status_.actual = joints_;
        }
        Tolerances resolved = tolerances;
        for (int j = 0; j < kDof; ++j) {
          if (resolved.path[j] <= 0.0) resolved.path[j] = j == 0 ? 0.002 : options_.default_path_tolerance;
          if (resolved.goal[j] <= 0.0) resolved.goal[j] = j == 0 ? 0.0005 : options_.default_goal_tolerance;
        }
        if (resolved.goal_time < 0.0) resolved.goal_time = options_.default_goal_time_tolerance;
        follower_ = TrajectoryFollower(t, resolved, dof_names_);
        trajectory_start_ = Clock::now();
        trajectory_running_ = true;
        return true;
      },
      &message);
  if (id == 0) {
    status->outcome = TrajectoryOutcome::kInvalidGoal;
    status->message = message;
    return 0;
  }
  *status = trajectoryStatus(id);
  return id;
}

TrajectoryStatus DriverCore::trajectoryStatus(uint64_t id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  TrajectoryStatus s = traj_status_;
  if (id != s.id) {
    s.outcome = TrajectoryOutcome::kPreempted;
    s.message = "replaced by a newer trajectory";
  }
  return s;
}

void DriverCore::cancelTrajectory(uint64_t id) {
  std::string msg;
  runOnThread(
      [this, id](std::string*) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (traj_status_.id == id && trajectory_running_) {
          trajectory_running_ = false;
          traj_status_.outcome = TrajectoryOutcome::kPreempted;
          traj_status_.message = "canceled";
          for (int i = 0; i < kMotors; ++i) target_[i] = motors_[i].angle;
        }
        return true;
      },
      &msg);
}

bool DriverCore::streamCommand(const std::vector<std::string>& names, const std::vector<double>& positions,
                               std::string* message) {
  return runOnThread(
      [this, names, positions](std::string* msg) {
        *msg = motionRefusal();
        if (!msg->empty()) return false;
        if (trajectory_running_) {
          *msg = "refused: a trajectory is running";
          return false;
        }
        RawPoint p;
        p.time_from_start = options_.command_timeout;  // validation only: a stream point is a target, not a path
        p.positions = positions;
        Trajectory t;
        TrajectoryError err;
        const DofVector from = streaming_ ? stream_target_ : joints_;
        if (!t.build(model_, names, {p}, from, &err, msg)) return false;
        *msg = jogRefusal(t.goal());
        if (!msg->empty()) return false;
        // A stream is a sequence of small steps: one that the motors could not make within the period of the slowest
        // documented stream (50 Hz) is refused rather than run at each motor's own speed cap (which would move the
        // coupled cables out of step). The watchdog is longer than that period, for jitter, and must not widen it.
        const MotorVector step = transmission_->toMotors(t.goal()) - transmission_->toMotors(from);
        const double needed = step.cwiseAbs().maxCoeff() / kSlowestStreamPeriod;
        if (needed > options_.max_motor_speed) {
          std::ostringstream o;
          o << "refused: step too large (motors would need " << needed * 180.0 / 3.14159265358979323846
            << " deg/s to follow it within " << kSlowestStreamPeriod << " s, one period of a 50 Hz stream)";
          *msg = o.str();
          return false;
        }
        stream_target_ = t.goal();
        streaming_ = true;
        last_stream_ = Clock::now();
        return true;
      },
      message);
}

// ---- home file --------------------------------------------------------------------------------------------------

void DriverCore::loadHome() {
  MotorVector z;
  const snake_common::Status st = home_store_.load(&z);
  if (st) {
    zero_ = z;
    zero_set_ = true;
    homed_ = true;
    home_error_.clear();
  } else if (st.code() != snake_common::FaultCode::kNotReady) {
    home_error_ = st.message();  // a file that is there but refused (names file and key): not homed, and why
  }
}

bool DriverCore::saveHome(std::string* message) {
  const snake_common::Status st = home_store_.save(zero_);
  if (!st) {
    *message = st.message();
    return false;
  }
  home_error_.clear();
  *message = home_store_.persistent() ? "zero pose stored in " + home_store_.path()
                                      : "zero pose set (not persisted: no home_file)";
  return true;
}

}  // namespace snake_arm_driver
