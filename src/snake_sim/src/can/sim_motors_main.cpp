// sim_motors: the RMD-L motor and brake-controller emulators as a standalone program (see motor_emulator.h).
#include <snake_sim/can/motor_emulator.h>

#include "signals.h"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <sstream>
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

std::vector<int> parseIds(const std::string& s) {
  std::vector<int> ids;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) ids.push_back(std::stoi(item));
  return ids;
}

}  // namespace

int main(int argc, char** argv) {
  argc = snake_sim::can::stripRosArguments(argc, argv);
  try {
    std::string config;  // no built-in path: the program runs the same from the source tree and an install space
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "-h" || a == "--help") {
        usage(stdout);
        return 0;
      }
      // The file is read first, then the other options override it.
      if (a == "--config" && i + 1 < argc) config = argv[i + 1];
    }
    if (config.empty()) {
      std::fprintf(stderr, "sim_motors: --config FILE is required (e.g. config/sim_motors.yaml)\n");
      usage(stderr);
      return 2;
    }
    snake_sim::can::EmulatorOptions o = snake_sim::can::loadEmulatorOptions(config);
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (i + 1 >= argc) {
        std::fprintf(stderr, "sim_motors: unknown option or missing value: %s\n", a.c_str());
        usage(stderr);
        return 2;
      }
      const std::string v = argv[++i];
      if (a == "--config") continue;
      else if (a == "--bus") o.bus_uri = v;
      else if (a == "--seed") o.seed = std::stoull(v);
      else if (a == "--frame-loss") o.faults.frame_loss_rate = std::stod(v);
      else if (a == "--silent") o.faults.silent_motors = parseIds(v);
      else if (a == "--over-temperature") o.faults.over_temperature_motors = parseIds(v);
      else if (a == "--encoder-error") o.faults.encoder_error_motors = parseIds(v);
      else if (a == "--bus-off-at") o.faults.bus_off_at = std::stod(v);
      else if (a == "--bus-off-duration") o.faults.bus_off_duration = std::stod(v);
      else if (a == "--realtime-priority") {
        if (!snake_sim::can::setRealtimePriority(std::stoi(v)))
          std::fprintf(stderr, "sim_motors: SCHED_FIFO %s not permitted, running with normal scheduling\n", v.c_str());
      }
      else {
        std::fprintf(stderr, "sim_motors: unknown option %s\n", a.c_str());
        usage(stderr);
        return 2;
      }
    }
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
