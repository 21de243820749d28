// sim_motors: the RMD-L motor and brake-controller emulators as a standalone program (see motor_emulator.h).
#include <snake_can/rmd.h>
#include <snake_common/command_line.h>
#include <snake_common/control_loop.h>
#include <snake_sim/can/motor_emulator.h>

#include "signals.h"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <string>

namespace {

void usage(FILE* out) {
  std::fprintf(out,
               "usage: sim_motors --config FILE [--bus URI] [--seed N] [--frame-loss P] [--silent IDS]\n"
               "                  [--over-temperature IDS] [--encoder-error IDS] [--bus-off-at S]\n"
               "                  [--bus-off-duration S] [--realtime-priority P]\n"
               "  --config FILE   options YAML (config/sim_motors.yaml of the repository or of share/snake_bringup)\n"
               "  --bus URI       bus to join, overrides the file (e.g. sim:///tmp/snake_can.sock)\n"
               "  IDS             comma-separated motor ids, e.g. 3,7\n"
               "  --frame-loss P  probability each request / reply is lost\n"
               "  --bus-off-at S  put the bus bus-off S seconds after start, for --bus-off-duration S\n"
               "  --realtime-priority P  run under SCHED_FIFO priority P where permitted (default 0: normal)\n");
}

}  // namespace

int main(int argc, char** argv) {
  argc = snake_sim::can::stripRosArguments(argc, argv);
  try {
    std::string config;  // no built-in path: the program runs the same from the source tree and an install space
    snake_sim::can::EmulatorOptions o;
    int priority = 0;
    try {
      // The file is read first, then the other options override it.
      snake_common::CommandLine first(argc, argv);
      while (first.next()) {
        if (first.is("-h") || first.is("--help")) {
          usage(stdout);
          return 0;
        }
        if (first.is("--config")) config = first.value();
      }
      if (config.empty()) throw snake_common::FlagError("--config", "", "is required (e.g. config/sim_motors.yaml)");
      o = snake_sim::can::loadEmulatorOptions(config);
      const int max_id = snake_can::rmd::kMaxMotorId;
      snake_common::CommandLine cl(argc, argv);
      while (cl.next()) {
        if (cl.is("--config")) cl.value();
        else if (cl.is("--bus")) o.bus_uri = cl.value();
        else if (cl.is("--seed")) o.seed = static_cast<uint64_t>(cl.integer(0, std::numeric_limits<long long>::max()));
        else if (cl.is("--frame-loss")) o.faults.frame_loss_rate = cl.number(0.0, 1.0);
        else if (cl.is("--silent")) o.faults.silent_motors = cl.integers(1, max_id);
        else if (cl.is("--over-temperature")) o.faults.over_temperature_motors = cl.integers(1, max_id);
        else if (cl.is("--encoder-error")) o.faults.encoder_error_motors = cl.integers(1, max_id);
        else if (cl.is("--bus-off-at")) o.faults.bus_off_at = cl.number(0.0, 1e9);
        else if (cl.is("--bus-off-duration")) o.faults.bus_off_duration = cl.number(1e-6, 1e9);
        else if (cl.is("--realtime-priority")) priority = static_cast<int>(cl.integer(0, 99));
        else cl.unknown();
      }
    } catch (const snake_common::FlagError& e) {
      std::fprintf(stderr, "sim_motors: %s\n", e.what());
      usage(stderr);
      return 2;
    }
    if (priority > 0 && !snake_common::setRealtimePriority(priority))
      std::fprintf(stderr, "sim_motors: SCHED_FIFO %d not permitted, running with normal scheduling\n", priority);
    snake_sim::can::MotorEmulator emulator(o);
    snake_sim::can::TerminationSignals signals([&emulator] { emulator.stop(); });
    std::printf("sim_motors: %zu motors%s on %s\n", o.motor_ids.size(), o.brake_controller ? " + brakes" : "",
                o.bus_uri.c_str());
    std::fflush(stdout);
    emulator.run();
    const auto s = emulator.stats();
    std::printf("sim_motors: %llu requests, %llu replies, %llu rejected, %llu lost\n",
                static_cast<unsigned long long>(s.requests), static_cast<unsigned long long>(s.replies),
                static_cast<unsigned long long>(s.rejected), static_cast<unsigned long long>(s.lost));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sim_motors: %s\n", e.what());
    return 1;
  }
  return 0;
}
