// sim_can_bus: the user-space simulated CAN bus as a standalone program (see sim_bus_server.h).
#include <snake_sim/can/sim_bus_server.h>

#include "signals.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

namespace {

void usage(FILE* out) {
  std::fprintf(out,
               "usage: sim_can_bus [--socket PATH] [--bitrate BPS] [--socketcand HOST:PORT] [--socketcand-channel NAME]\n"
               "  --socket PATH            SOCK_SEQPACKET socket of the bus (default /tmp/snake_can.sock;\n"
               "                           @name = abstract); clients use sim://PATH\n"
               "  --bitrate BPS            bus bit rate for the timing model (default 1000000)\n"
               "  --socketcand HOST:PORT   also serve the socketcand protocol on this IPv4 address (port 0 = any)\n"
               "  --socketcand-channel N   bus name socketcand clients open (default can0)\n"
               "  --realtime-priority P    run under SCHED_FIFO priority P where permitted (default 0: normal)\n");
}

}  // namespace

int main(int argc, char** argv) {
  argc = snake_sim::can::stripRosArguments(argc, argv);
  snake_sim::can::SimBusOptions options;
  int realtime_priority = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "sim_can_bus: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--socket") options.socket_path = value();
    else if (a == "--bitrate") options.bitrate = std::atof(value().c_str());
    else if (a == "--socketcand") options.socketcand_address = value();
    else if (a == "--socketcand-channel") options.socketcand_channel = value();
    else if (a == "--realtime-priority") realtime_priority = std::atoi(value().c_str());
    else if (a == "-h" || a == "--help") {
      usage(stdout);
      return 0;
    } else {
      std::fprintf(stderr, "sim_can_bus: unknown option %s\n", a.c_str());
      usage(stderr);
      return 2;
    }
  }
  if (realtime_priority > 0 && !snake_sim::can::setRealtimePriority(realtime_priority))
    std::fprintf(stderr, "sim_can_bus: SCHED_FIFO %d not permitted, running with normal scheduling\n", realtime_priority);
  try {
    snake_sim::can::SimBusServer server(options);
    snake_sim::can::TerminationSignals signals([&server] { server.stop(); });
    std::printf("sim_can_bus: serving %s at %.0f bit/s", server.uri().c_str(), options.bitrate);
    if (server.socketcandPort() != 0)
      std::printf(", socketcand on %s (port %u, channel %s)", options.socketcand_address.c_str(),
                  server.socketcandPort(), options.socketcand_channel.c_str());
    std::printf("\n");
    std::fflush(stdout);
    server.run();
    const auto s = server.stats();
    std::printf("sim_can_bus: %llu frames, %llu bits, %llu dropped (overflow), %llu dropped (bus-off)\n",
                static_cast<unsigned long long>(s.frames), static_cast<unsigned long long>(s.bits),
                static_cast<unsigned long long>(s.dropped_overflow), static_cast<unsigned long long>(s.dropped_bus_off));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sim_can_bus: %s\n", e.what());
    return 1;
  }
  return 0;
}
