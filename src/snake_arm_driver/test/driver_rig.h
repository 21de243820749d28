// Test rig: an in-process simulated bus, the motor emulators and a bus sniffer that timestamps brake commands.
#pragma once

#include <sched.h>
#include <snake_can/brake.h>
#include <snake_can/can_bus.h>
#include <snake_sim/can/emulator_options.h>
#include <snake_sim/can/loop_runner.h>
#include <snake_sim/can/motor_emulator.h>
#include <snake_sim/can/sim_bus_server.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace snake_arm_driver {
namespace test {

using Clock = std::chrono::steady_clock;

class SimRig {
 public:
  /** @param name a test name (a unique socket in /tmp), or an absolute socket path */
  explicit SimRig(const std::string& name) {
    snake_sim::can::SimBusOptions bus;
    bus.socket_path =
        name.rfind('/', 0) == 0 ? name : "/tmp/snake_driver_" + name + "_" + std::to_string(::getpid()) + ".sock";
    // The bus, the emulated firmware and the sniffer run under SCHED_FIFO where permitted, as the real bus and
    // motors are not slowed down by a loaded host; their threads inherit the policy from this one.
    struct sched_param normal {};
    const int old_policy = ::sched_getscheduler(0);
    ::sched_getparam(0, &normal);
    realtime_ = snake_sim::can::setRealtimePriority(25);
    server_ = std::make_unique<snake_sim::can::SimBusServer>(bus);
    server_->start();
    snake_sim::can::EmulatorOptions emu = snake_sim::can::loadEmulatorOptions(SNAKE_SIM_MOTORS_YAML);
    emu.bus_uri = server_->uri();
    emulator_ = std::make_unique<snake_sim::can::MotorEmulator>(emu);
    emulator_->start();
    sniffer_ = snake_can::openCanBus(server_->uri());
    sniffer_->setFilters({{snake_can::brake::kCommandId, CAN_SFF_MASK}});
    running_ = true;
    thread_ = std::thread([this] { sniff(); });
    ::sched_setscheduler(0, old_policy, &normal);
  }
  ~SimRig() {
    running_ = false;
    if (thread_.joinable()) thread_.join();
    emulator_->stop();
    server_->stop();
  }
  std::string uri() const { return server_->uri(); }
  /** @brief Whether the simulator threads got real-time priority. */
  bool realtime() const { return realtime_; }
  snake_sim::can::MotorEmulator& emulator() { return *emulator_; }

  /** @brief Forget earlier brake commands: the next "engage all" after now is recorded. */
  void armBrakeWatch() {
    std::lock_guard<std::mutex> lock(mutex_);
    armed_ = true;
    engaged_at_ = Clock::time_point{};
  }
  /** @brief When the first "engage all brakes" command after armBrakeWatch() was on the bus (epoch if none). */
  Clock::time_point brakeEngagedAt() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return engaged_at_;
  }

 private:
  void sniff() {
    while (running_) {
      snake_can::Frame f;
      if (sniffer_->read(f, std::chrono::milliseconds(20)) != snake_can::CanStatus::kOk) continue;
      auto r = snake_can::brake::decodeRequest(f);
      if (!r || r.value().command != snake_can::brake::Command::kSet) continue;
      if (r.value().engage_mask != snake_can::brake::kAllBrakes) continue;
      std::lock_guard<std::mutex> lock(mutex_);
      if (armed_ && engaged_at_ == Clock::time_point{}) engaged_at_ = Clock::now();
    }
  }

  std::unique_ptr<snake_sim::can::SimBusServer> server_;
  std::unique_ptr<snake_sim::can::MotorEmulator> emulator_;
  std::unique_ptr<snake_can::CanBus> sniffer_;
  std::atomic<bool> running_{false};
  std::thread thread_;
  mutable std::mutex mutex_;
  bool armed_ = false;
  bool realtime_ = false;
  Clock::time_point engaged_at_{};
};

}  // namespace test
}  // namespace snake_arm_driver
