// Test rig: an in-process simulated CAN bus and the two wheel drive emulators, configured as sim_base_plant
// configures them (config/sim_motors.yaml's motor model with config/sim_base_plant.yaml's ids, speed and
// acceleration), so that a test injects faults through the emulator's API and reads the true motor angles.
#pragma once

#include <sched.h>
#include <snake_sim/can/emulator_options.h>
#include <snake_sim/can/loop_runner.h>
#include <snake_sim/can/motor_emulator.h>
#include <snake_sim/can/sim_bus_server.h>
#include <snake_sim/plant/base_plant.h>
#include <unistd.h>

#include <memory>
#include <string>

namespace snake_base_driver {
namespace test {

class WheelRig {
 public:
  /** @param name a test name (a unique socket in /tmp), or an absolute socket path */
  explicit WheelRig(const std::string& name) {
    snake_sim::can::SimBusOptions bus;
    bus.socket_path =
        name.rfind('/', 0) == 0 ? name : "/tmp/snake_base_" + name + "_" + std::to_string(::getpid()) + ".sock";
    // The bus and the emulated firmware run under SCHED_FIFO where permitted (inherited by their threads).
    struct sched_param normal {};
    const int old_policy = ::sched_getscheduler(0);
    ::sched_getparam(0, &normal);
    snake_sim::can::setRealtimePriority(25);
    server_ = std::make_unique<snake_sim::can::SimBusServer>(bus);
    server_->start();
    plant_ = snake_sim::plant::loadBasePlantOptions(SNAKE_SIM_BASE_PLANT_YAML);
    snake_sim::can::EmulatorOptions emu =
        snake_sim::plant::wheelDriveEmulatorOptions(plant_, snake_sim::can::loadEmulatorOptions(SNAKE_SIM_MOTORS_YAML));
    emu.bus_uri = server_->uri();
    emulator_ = std::make_unique<snake_sim::can::MotorEmulator>(emu);
    emulator_->start();
    ::sched_setscheduler(0, old_policy, &normal);
  }
  ~WheelRig() {
    emulator_->stop();
    server_->stop();
  }
  std::string uri() const { return server_->uri(); }
  snake_sim::can::MotorEmulator& emulator() { return *emulator_; }
  const snake_sim::plant::BasePlantOptions& plant() const { return plant_; }

 private:
  std::unique_ptr<snake_sim::can::SimBusServer> server_;
  std::unique_ptr<snake_sim::can::MotorEmulator> emulator_;
  snake_sim::plant::BasePlantOptions plant_;
};

}  // namespace test
}  // namespace snake_base_driver
