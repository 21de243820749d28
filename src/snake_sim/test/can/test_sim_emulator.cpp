// Motor and brake emulators on the simulated bus, driven through the real codecs, and their faults.
#include <snake_can/bit_timing.h>
#include <snake_can/brake.h>
#include <snake_can/frame_socket_bus.h>
#include <snake_can/rmd.h>
#include <snake_common/options.h>
#include <snake_sim/can/motor_emulator.h>
#include <snake_sim/can/sim_bus_server.h>

#include <dirent.h>
#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>

using namespace snake_can;
using namespace snake_sim::can;
namespace rmd = snake_can::rmd;
namespace brake = snake_can::brake;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

namespace {

constexpr double kDeg = M_PI / 180.0;

class EmulatorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> n{0};
    SimBusOptions bo;
    bo.socket_path = "@snake_sim_test_emu_" + std::to_string(::getpid()) + "_" + std::to_string(n++);
    server_ = std::make_unique<SimBusServer>(bo);
    server_->start();
    options_.bus_uri = server_->uri();
    options_.motor_ids = {1, 2, 3};
  }
  void startEmulator() {
    emulator_ = std::make_unique<MotorEmulator>(options_);
    emulator_->start();
    host_ = openCanBus(server_->uri());
    const auto until = Clock::now() + std::chrono::seconds(2);
    while (server_->stats().endpoints < 2 && Clock::now() < until) std::this_thread::sleep_for(milliseconds(1));
  }
  void TearDown() override {
    if (emulator_) emulator_->stop();
    if (server_) server_->stop();
  }

  /** Sends @p r and waits for its reply; an empty result when none comes in @p timeout. */
  Decoded<rmd::Reply> transact(const rmd::Request& r, milliseconds timeout = milliseconds(30)) {
    host_->write(rmd::encodeRequest(r));
    const auto deadline = Clock::now() + timeout;
    Frame f;
    while (Clock::now() < deadline) {
      if (host_->read(f, deadline - Clock::now()) != CanStatus::kOk) continue;
      auto d = rmd::decodeReplyTo(f, r);
      if (d) return d;
    }
    return Decoded<rmd::Reply>::reject(DecodeError::kUnexpectedReply, "no reply");
  }

  rmd::Status2 status2(const rmd::Request& r) {
    const auto d = transact(r);
    EXPECT_TRUE(d.ok()) << d.reason();
    return d ? std::get<rmd::Status2>(d.value().body) : rmd::Status2{};
  }

  double angle(int id) {
    const auto d = transact(rmd::simpleRequest(id, rmd::Command::kReadMultiTurnAngle));
    EXPECT_TRUE(d.ok()) << d.reason();
    return d ? std::get<rmd::MultiTurnAngle>(d.value().body).angle_rad : NAN;
  }

  uint8_t errorState(int id) {
    const auto d = transact(rmd::simpleRequest(id, rmd::Command::kReadStatus1));
    EXPECT_TRUE(d.ok()) << d.reason();
    return d ? std::get<rmd::Status1>(d.value().body).error_state : 0xFF;
  }

  brake::Status brakes(uint32_t engage_mask, uint8_t seq) {
    const brake::Request r{brake::Command::kSet, engage_mask, seq};
    host_->write(brake::encodeRequest(r));
    Frame f;
    const auto deadline = Clock::now() + milliseconds(30);
    while (Clock::now() < deadline) {
      if (host_->read(f, deadline - Clock::now()) != CanStatus::kOk) continue;
      const auto d = brake::decodeStatusTo(f, r);
      if (d) return d.value();
    }
    ADD_FAILURE() << "no brake status";
    return {};
  }

  EmulatorOptions options_;
  std::unique_ptr<SimBusServer> server_;
  std::unique_ptr<MotorEmulator> emulator_;
  std::unique_ptr<CanBus> host_;
};

}  // namespace

TEST_F(EmulatorTest, AnswersEveryCommandWithTheFirmwareLatency) {
  startEmulator();
  // Round trip >= request (120 bits here) + reply bits + 0.1 ms firmware latency at 1 Mbit/s.
  const rmd::Request r = rmd::simpleRequest(2, rmd::Command::kReadStatus2);
  const auto t0 = Clock::now();
  const auto d = transact(r);
  const double rtt = std::chrono::duration<double>(Clock::now() - t0).count();
  ASSERT_TRUE(d.ok()) << d.reason();
  const int bits = frameBitLength(rmd::encodeRequest(r)) + frameBitLength(rmd::encodeReply(d.value()));
  EXPECT_GE(rtt, (bits - 2 * kInterframeBits) * 1e-6 + options_.reply_latency_min);
  const auto& s = std::get<rmd::Status2>(d.value().body);
  EXPECT_DOUBLE_EQ(s.temperature_c, 25.0);
  EXPECT_EQ(s.encoder, 0);

  const auto s1 = transact(rmd::simpleRequest(1, rmd::Command::kReadStatus1));
  ASSERT_TRUE(s1.ok());
  EXPECT_NEAR(std::get<rmd::Status1>(s1.value().body).voltage_v, 24.0, 1e-9);
  for (auto c : {rmd::Command::kMotorRun, rmd::Command::kMotorStop, rmd::Command::kMotorOff, rmd::Command::kClearErrors,
                 rmd::Command::kWriteZeroToRom, rmd::Command::kReadMultiTurnAngle})
    EXPECT_TRUE(transact(rmd::simpleRequest(3, c)).ok()) << rmd::toString(c);
  EXPECT_FALSE(transact(rmd::simpleRequest(4, rmd::Command::kReadStatus2), milliseconds(10)).ok());  // not emulated
  host_->write(makeFrame(0x141, {0x9C, 0, 0}));  // malformed: ignored, counted
  host_->write(makeFrame(0x141, {0x55, 0, 0, 0, 0, 0, 0, 0}));
  std::this_thread::sleep_for(milliseconds(10));
  EXPECT_EQ(emulator_->stats().rejected, 2u);
}

// 20 deg at 100 dps with 2000 dps^2: T = 20/100 + 100/2000 = 0.25 s.
TEST_F(EmulatorTest, PositionMoveWithSpeedLimitTakesTheRightTime) {
  startEmulator();
  const auto b = brakes(brake::kAllBrakes & ~brake::bit(1), 1);
  EXPECT_EQ(b.command, brake::Command::kSet);
  std::this_thread::sleep_for(milliseconds(40));  // release time 30 ms
  EXPECT_FALSE(emulator_->brakesHolding() & brake::bit(1));
  const auto t0 = Clock::now();
  const auto s = status2(rmd::positionAbsolute(1, 20.0 * kDeg, 100.0 * kDeg));
  EXPECT_EQ(s.command, rmd::Command::kPositionAbsolute);
  double t_reached = -1;
  double mid_speed = 0;
  while (Clock::now() - t0 < std::chrono::seconds(1)) {
    const double t = std::chrono::duration<double>(Clock::now() - t0).count();
    const auto st = status2(rmd::simpleRequest(1, rmd::Command::kReadStatus2));
    if (t > 0.1 && t < 0.15) mid_speed = st.speed_rad_s;
    if (std::fabs(angle(1) - 20.0 * kDeg) < 0.005 * kDeg) {
      t_reached = t;
      break;
    }
    std::this_thread::sleep_for(milliseconds(2));
  }
  EXPECT_NEAR(t_reached, 0.25, 0.03);
  EXPECT_NEAR(mid_speed, 100.0 * kDeg, 1.0 * kDeg);  // cruising at the limit (1 dps resolution)
  std::this_thread::sleep_for(milliseconds(20));     // the last 0.005 deg take ~2 ms more
  EXPECT_NEAR(emulator_->motor(1).angle, 20.0 * kDeg, 1e-9);
  EXPECT_EQ(emulator_->motor(1).speed, 0.0);
}

TEST_F(EmulatorTest, EngagedBrakeHoldsAndTheMotorDrawsCurrent) {
  startEmulator();
  ASSERT_TRUE(emulator_->brakesHolding() & brake::bit(2));  // power-off brakes hold at power-up
  status2(rmd::positionAbsolute(2, 30.0 * kDeg, 50.0 * kDeg));
  std::this_thread::sleep_for(milliseconds(200));
  const auto s = status2(rmd::simpleRequest(2, rmd::Command::kReadStatus2));
  EXPECT_NEAR(angle(2), 0.0, 1e-9);
  EXPECT_EQ(s.speed_rad_s, 0.0);
  EXPECT_GT(s.current_a, 10.0);  // the position loop pushes against the brake
  // Release: the motor now moves towards the target.
  const auto st = brakes(brake::kAllBrakes & ~brake::bit(2), 2);
  EXPECT_TRUE(st.inTransition());
  std::this_thread::sleep_for(milliseconds(150));
  EXPECT_GT(angle(2), 2.0 * kDeg);
  // Engage again mid-move: the motor stops where the brake caught it.
  brakes(brake::kAllBrakes, 3);
  std::this_thread::sleep_for(milliseconds(30));
  const double caught = angle(2);
  std::this_thread::sleep_for(milliseconds(100));
  EXPECT_NEAR(angle(2), caught, 1e-9);
  EXPECT_LT(caught, 30.0 * kDeg);
}

/** Threads of this process under SCHED_FIFO. */
int realtimeThreads() {
  int n = 0;
  if (DIR* d = ::opendir("/proc/self/task")) {
    while (const dirent* e = ::readdir(d))
      if (e->d_name[0] != '.' && ::sched_getscheduler(std::atoi(e->d_name)) == SCHED_FIFO) ++n;
    ::closedir(d);
  }
  return n;
}

TEST_F(EmulatorTest, RealtimePriorityIsThatOfTheLoopThreadOnly) {
  emulator_ = std::make_unique<MotorEmulator>(options_);
  EXPECT_THROW(emulator_->start(100), std::invalid_argument);
  EXPECT_THROW(emulator_->start(-1), std::invalid_argument);
  const int before = realtimeThreads();
  const bool permitted = emulator_->start(20);
  host_ = openCanBus(server_->uri());
  const auto until = Clock::now() + std::chrono::seconds(2);
  while (server_->stats().endpoints < 2 && Clock::now() < until) std::this_thread::sleep_for(milliseconds(1));
  // The caller keeps its scheduling; where permitted exactly one more thread (the loop) runs SCHED_FIFO.
  EXPECT_EQ(::sched_getscheduler(0), SCHED_OTHER);
  EXPECT_EQ(realtimeThreads(), before + (permitted ? 1 : 0));
  if (!permitted) std::printf("SCHED_FIFO not permitted here: the loop runs with normal scheduling\n");
  // It answers, and motor() (the plant's reader, sharing the priority-inheritance mutex) works beside it.
  const auto reply = transact(rmd::simpleRequest(2, rmd::Command::kReadStatus2));
  EXPECT_TRUE(reply.ok()) << reply.reason();
  EXPECT_TRUE(std::isfinite(emulator_->motor(2).true_angle));
  EXPECT_EQ(emulator_->stats().replies, 1u);
}

TEST_F(EmulatorTest, SilentMotorStopsAnswering) {
  startEmulator();
  EXPECT_TRUE(transact(rmd::simpleRequest(3, rmd::Command::kReadStatus2)).ok());
  emulator_->setSilent(3, true);
  EXPECT_FALSE(transact(rmd::simpleRequest(3, rmd::Command::kReadStatus2)).ok());
  EXPECT_TRUE(transact(rmd::simpleRequest(2, rmd::Command::kReadStatus2)).ok());  // the others still do
  emulator_->setSilent(3, false);
  EXPECT_TRUE(transact(rmd::simpleRequest(3, rmd::Command::kReadStatus2)).ok());
  EXPECT_GE(emulator_->stats().unanswered, 1u);
}

// Loss p on the request and, independently, on the reply: a round trip succeeds with (1-p)^2 = 0.25 at p = 0.5.
TEST_F(EmulatorTest, FrameLossDropsRequestsAndReplies) {
  options_.faults.frame_loss_rate = 0.5;
  options_.seed = 7;
  startEmulator();
  int answered = 0;
  const int n = 200;
  for (int i = 0; i < n; ++i)
    if (transact(rmd::simpleRequest(1, rmd::Command::kReadStatus2), milliseconds(5)).ok()) ++answered;
  EXPECT_GT(answered, n * 0.15);
  EXPECT_LT(answered, n * 0.35);
  emulator_->setFrameLossRate(0.0);
  for (int i = 0; i < 20; ++i) EXPECT_TRUE(transact(rmd::simpleRequest(1, rmd::Command::kReadStatus2)).ok());
}

TEST_F(EmulatorTest, OverTemperatureTripsAndClearsOnlyWhenCool) {
  startEmulator();
  brakes(0, 1);
  std::this_thread::sleep_for(milliseconds(40));
  emulator_->setOverTemperature(1, true);
  EXPECT_EQ(errorState(1), rmd::kErrorOverTemperature);
  const auto s = status2(rmd::positionAbsolute(1, 10.0 * kDeg, 100.0 * kDeg));
  EXPECT_GE(s.temperature_c, 80.0);
  std::this_thread::sleep_for(milliseconds(100));
  EXPECT_NEAR(angle(1), 0.0, 1e-9);  // protection: the command is refused
  auto cleared = transact(rmd::simpleRequest(1, rmd::Command::kClearErrors));
  ASSERT_TRUE(cleared.ok());
  EXPECT_EQ(std::get<rmd::Status1>(cleared.value().body).error_state, rmd::kErrorOverTemperature);
  emulator_->setOverTemperature(1, false);
  cleared = transact(rmd::simpleRequest(1, rmd::Command::kClearErrors));
  ASSERT_TRUE(cleared.ok());
  EXPECT_EQ(std::get<rmd::Status1>(cleared.value().body).error_state, 0);
  status2(rmd::positionAbsolute(1, 10.0 * kDeg, 100.0 * kDeg));
  std::this_thread::sleep_for(milliseconds(250));
  EXPECT_NEAR(angle(1), 10.0 * kDeg, 0.01 * kDeg);
}

TEST_F(EmulatorTest, EncoderErrorFreezesTheReading) {
  options_.faults.encoder_error_motors = {2};
  startEmulator();
  EXPECT_EQ(errorState(2), rmd::kErrorEncoder);
  EXPECT_EQ(errorState(1), 0);
  brakes(0, 1);
  std::this_thread::sleep_for(milliseconds(40));
  status2(rmd::speedControl(2, 100.0 * kDeg));
  std::this_thread::sleep_for(milliseconds(100));
  EXPECT_NE(emulator_->motor(2).mode, MotorMode::kSpeed);  // refused: no encoder, no commutation
  EXPECT_NEAR(emulator_->motor(2).true_angle, 0.0, 1e-9);
  status2(rmd::speedControl(1, 100.0 * kDeg));  // a healthy motor does run
  std::this_thread::sleep_for(milliseconds(50));
  EXPECT_GT(emulator_->motor(1).true_angle, 1.0 * kDeg);
  emulator_->setEncoderError(2, false);
  EXPECT_EQ(
      std::get<rmd::Status1>(transact(rmd::simpleRequest(2, rmd::Command::kClearErrors)).value().body).error_state, 0);
}

TEST_F(EmulatorTest, BusOffSilencesTheBusUntilRestart) {
  startEmulator();
  ASSERT_TRUE(transact(rmd::simpleRequest(1, rmd::Command::kReadStatus2)).ok());
  emulator_->injectBusOff(0.1);
  Frame f;
  ASSERT_EQ(host_->read(f, milliseconds(50)), CanStatus::kBusOff);
  EXPECT_TRUE(host_->busOff());
  EXPECT_THROW(host_->write(rmd::encodeRequest(rmd::simpleRequest(1, rmd::Command::kReadStatus2))), CanError);
  // The restart error frame arrives after ~0.1 s; reading consumes it (the error mask does not ask for it).
  EXPECT_EQ(host_->read(f, milliseconds(200)), CanStatus::kTimeout);
  EXPECT_FALSE(host_->busOff());
  EXPECT_TRUE(transact(rmd::simpleRequest(1, rmd::Command::kReadStatus2)).ok());
}

TEST_F(EmulatorTest, ScheduledBusOffFromOptions) {
  options_.faults.bus_off_at = 0.05;
  options_.faults.bus_off_duration = 0.05;
  startEmulator();
  Frame f;
  host_->setErrorMask(CAN_ERR_RESTARTED);
  ASSERT_EQ(host_->read(f, milliseconds(500)), CanStatus::kBusOff);
  ASSERT_EQ(host_->read(f, milliseconds(500)), CanStatus::kErrorFrame);
  EXPECT_TRUE(decodeErrorFrame(f).restarted);
}

TEST_F(EmulatorTest, BrakeSupplyFaultDropsEveryBrakeIn) {
  startEmulator();
  brakes(0, 1);
  std::this_thread::sleep_for(milliseconds(40));
  EXPECT_EQ(emulator_->brakesHolding(), 0u);
  emulator_->setBrakeSupplyFault(true);
  const auto s = brakes(0, 2);
  EXPECT_TRUE(s.supplyFault());
  EXPECT_EQ(s.holding_mask, brake::kAllBrakes);
}

TEST_F(EmulatorTest, ReportsTheBusGoingAway) {
  startEmulator();
  EXPECT_EQ(emulator_->failure(), "");
  host_.reset();
  server_.reset();  // the bus server exits: the emulator's loop ends with the reason
  const auto until = Clock::now() + std::chrono::seconds(2);
  while (emulator_->failure().empty() && Clock::now() < until) std::this_thread::sleep_for(milliseconds(5));
  EXPECT_NE(emulator_->failure().find("closed"), std::string::npos) << emulator_->failure();
}

TEST(EmulatorOptions, LoadsTheShippedYaml) {
  const EmulatorOptions o = loadEmulatorOptions(SNAKE_SIM_MOTORS_YAML);
  ASSERT_EQ(o.motor_ids.size(), 25u);
  EXPECT_EQ(o.motor_ids.front(), 1);
  EXPECT_EQ(o.motor_ids.back(), 25);
  EXPECT_TRUE(o.brake_controller);
  EXPECT_DOUBLE_EQ(o.reply_latency_min, 0.0001);
  EXPECT_DOUBLE_EQ(o.reply_latency_max, 0.0003);
  EXPECT_NEAR(o.motor.max_speed, 720.0 * kDeg, 1e-12);
  EXPECT_NEAR(o.motor.acceleration, 2000.0 * kDeg, 1e-12);
  EXPECT_NEAR(o.paramsFor(25).load_current, 1.2, 1e-12);
  EXPECT_NEAR(o.paramsFor(25).acceleration, 1000.0 * kDeg, 1e-12);
  EXPECT_NEAR(o.paramsFor(24).load_current, o.motor.load_current, 1e-12);
  EXPECT_DOUBLE_EQ(o.brakes.release_time, 0.03);
  EXPECT_DOUBLE_EQ(o.faults.frame_loss_rate, 0.0);
  EXPECT_LT(o.faults.bus_off_at, 0.0);
}

TEST(EmulatorOptions, ErrorsNameTheFileAndKey) {
  using snake_common::OptionsErrorKind;
  // "<kind> <key path>" of the error parsing @p yaml, "accepted" if none.
  auto error = [](const std::string& yaml) {
    try {
      parseEmulatorOptions(yaml, "test.yaml");
    } catch (const snake_common::OptionsError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("test.yaml: " + e.keyPath(), 0), 0u) << e.what();
      return std::string(snake_common::toString(e.kind())) + " " + e.keyPath();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(error("sim_motors: {motor: {max_speed_deg_s: -1}}"), "out of range sim_motors.motor.max_speed_deg_s");
  EXPECT_EQ(error("sim_motors: {motor: {max_sped_deg_s: 10}}"), "unknown key sim_motors.motor.max_sped_deg_s");
  EXPECT_EQ(error("sim_motors: {motor_ids: [1, 40]}"), "out of range sim_motors.motor_ids");
  EXPECT_EQ(error("sim_motors: {faults: {frame_loss_rate: 2}}"), "out of range sim_motors.faults.frame_loss_rate");
  EXPECT_EQ(error("sim_motors: {faults: {silent_motors: [30]}}"), "out of range sim_motors.faults.silent_motors");
  EXPECT_EQ(error("sim_motors: {reply_latency_s: [0.001]}"), "out of range sim_motors.reply_latency_s");
  EXPECT_EQ(error("sim_motors: {overrides: [{id: 26}]}"), "out of range sim_motors.overrides[0].id");
  EXPECT_EQ(error("sim_motors: {overrides: [{load_current_a: 1}]}"), "missing key sim_motors.overrides[0].id");
  EXPECT_EQ(error("sim_motors: {overrides: [{id: 3, max_current_a: 50}]}"),
            "out of range sim_motors.overrides[0].max_current_a");
  EXPECT_EQ(error("sim_motors: {brakes: {engage_time_s: 20}}"), "out of range sim_motors.brakes.engage_time_s");
  EXPECT_EQ(error("other: {}"), "missing key sim_motors");
  EXPECT_EQ(error("sim_motors: {}\nother: {}"), "unknown key other");
  EXPECT_EQ(error("sim_motors: {seed: abc}"), "wrong type sim_motors.seed");
  EXPECT_EQ(error("sim_motors: {motor: [1]}"), "wrong type sim_motors.motor");
  EXPECT_EQ(error("sim_motors: [unclosed"), "unreadable file ");
  EXPECT_EQ(error("sim_motors: {motor_ids: [5], brakes: {engage_time_s: 0.01}}"), "accepted");
  const EmulatorOptions o = parseEmulatorOptions("sim_motors: {motor_ids: [5], brakes: {engage_time_s: 0.01}}");
  EXPECT_EQ(o.motor_ids, std::vector<int>{5});
  EXPECT_DOUBLE_EQ(o.brakes.engage_time, 0.01);
  EXPECT_DOUBLE_EQ(o.brakes.release_time, BrakeParams().release_time);  // absent keys keep their defaults
}

// The firmware answers one request after the other: with jittered latency, replies still come in order.
TEST_F(EmulatorTest, RepliesOfOneMotorKeepTheRequestOrder) {
  options_.reply_latency_min = 0.0001;
  options_.reply_latency_max = 0.003;  // wide jitter: reordering would show
  startEmulator();
  rmd::ReplyMatcher matcher;
  const rmd::Command cycle[] = {rmd::Command::kReadStatus1, rmd::Command::kReadStatus2,
                                rmd::Command::kReadMultiTurnAngle};
  for (int i = 0; i < 30; ++i) {
    const rmd::Request r = rmd::simpleRequest(1, cycle[i % 3]);
    matcher.sent(r);
    host_->write(rmd::encodeRequest(r));
  }
  Frame f;
  int matched = 0;
  const auto deadline = Clock::now() + milliseconds(500);
  while (matched < 30 && Clock::now() < deadline) {
    if (host_->read(f, deadline - Clock::now()) != CanStatus::kOk) continue;
    ASSERT_TRUE(matcher.match(f).ok()) << toString(f);
    ++matched;
  }
  EXPECT_EQ(matched, 30);
  EXPECT_EQ(matcher.lost(), 0u);
}

// On the simulator's bus a reply starts on the bus exactly when the firmware latency after its request's end says,
// however late the emulator's thread ran: the emulator hands it over with that time (a batched host sees the bus
// times: reply end - request end = latency + the reply's own frame time).
TEST_F(EmulatorTest, OnTheSimBusRepliesStartExactlyAfterTheFirmwareLatency) {
  options_.reply_latency_min = 0.0005;
  options_.reply_latency_max = 0.0005;
  startEmulator();
  SimCanBus host(server_->uri().substr(std::string("sim://").size()));
  host.setBatchedDelivery(true);
  host.setReceiveOwn(true);  // the request's own end on the bus
  const auto until = Clock::now() + std::chrono::seconds(2);
  while (server_->stats().endpoints < 3 && Clock::now() < until) std::this_thread::sleep_for(milliseconds(1));
  for (int id = 1; id <= 3; ++id) {
    const rmd::Request r = rmd::simpleRequest(id, rmd::Command::kReadStatus2);
    host.write(rmd::encodeRequest(r));
    // Request and reply share the motor's id: the request's own copy ends first, the reply after it.
    Frame f;
    ASSERT_EQ(host.read(f, milliseconds(500)), CanStatus::kOk) << id;
    ASSERT_TRUE(sameFrame(f, rmd::encodeRequest(r))) << toString(f);
    const Clock::time_point request_end = host.frameTime();
    ASSERT_EQ(host.read(f, milliseconds(500)), CanStatus::kOk) << id;
    const Clock::time_point reply_end = host.frameTime();
    const auto decoded = rmd::decodeReplyTo(f, r);
    ASSERT_TRUE(decoded.ok()) << toString(f);
    const rmd::Reply reply = decoded.value();
    const double expected =
        0.0005 + (frameBitLength(rmd::encodeReply(reply), Stuffing::kActual) - kInterframeBits) / 1e6;
    EXPECT_NEAR(std::chrono::duration<double>(reply_end - request_end).count(), expected, 2e-6) << "motor " << id;
  }
  const EmulatorStats s = emulator_->stats();
  EXPECT_TRUE(s.batched);
  EXPECT_EQ(s.realtime.events, s.replies);
  EXPECT_GE(s.replies, 3u);
}

// A burst of requests to many motors is answered in few bus writes (one per batch of requests the bus delivered).
TEST_F(EmulatorTest, OnTheSimBusABurstIsAnsweredInFewWrites) {
  options_.motor_ids = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  startEmulator();
  std::vector<Frame> burst;
  std::vector<rmd::Request> requests;
  for (int id = 1; id <= 12; ++id) {
    requests.push_back(rmd::simpleRequest(id, rmd::Command::kReadStatus2));
    burst.push_back(rmd::encodeRequest(requests.back()));
  }
  host_->writeBatch(burst.data(), burst.size());
  rmd::ReplyMatcher matcher;
  for (const auto& r : requests) matcher.sent(r);
  Frame f;
  int matched = 0;
  const auto deadline = Clock::now() + milliseconds(500);
  while (matched < 12 && Clock::now() < deadline)
    if (host_->read(f, deadline - Clock::now()) == CanStatus::kOk && matcher.match(f).ok()) ++matched;
  EXPECT_EQ(matched, 12);
  const EmulatorStats s = emulator_->stats();
  EXPECT_EQ(s.replies, 12u);
  EXPECT_LT(s.records, 12u);  // 12 requests of 120 us arrive in records of up to 1 ms of traffic
  const RealtimeWindow w = emulator_->takeRealtimeWindow();
  EXPECT_EQ(w.events, 12u);
  EXPECT_EQ(emulator_->takeRealtimeWindow().events, 0u);
}
