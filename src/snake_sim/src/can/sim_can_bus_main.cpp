// sim_can_bus: the user-space simulated CAN bus as a standalone program (see sim_bus_server.h).  Started by
// roslaunch (a __name:= argument) it is also a ROS node publishing its real-time figures on /diagnostics.
#include <snake_common/command_line.h>
#include <snake_common/control_loop.h>
#include <snake_sim/can/sim_bus_server.h>

#include "realtime_diagnostics.h"
#include "signals.h"

#include <pthread.h>
#include <sched.h>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace {

namespace sc = snake_sim::can;

void usage(FILE* out) {
  std::fprintf(
      out,
      "usage: sim_can_bus [--socket PATH] [--bitrate BPS] [--socketcand HOST:PORT] [--socketcand-channel NAME]\n"
      "                   [--realtime-priority P] [--batch-window S] [--late-threshold S]\n"
      "  --socket PATH            SOCK_SEQPACKET socket of the bus (default /tmp/snake_can.sock;\n"
      "                           @name = abstract); clients use sim://PATH\n"
      "  --bitrate BPS            bus bit rate for the timing model, (0, 1e7] (default 1000000)\n"
      "  --socketcand HOST:PORT   also serve the socketcand protocol on this IPv4 address (port 0 = any)\n"
      "  --socketcand-channel N   bus name socketcand clients open (default can0)\n"
      "  --realtime-priority P    run under SCHED_FIFO priority P (0..99) where permitted (default 0: normal)\n"
      "  --batch-window S         longest hold of a frame for an endpoint that asked for batched delivery,\n"
      "                           [0, 0.01] s (default 0.001)\n"
      "  --late-threshold S       a frame handed out later than this after it was due is late (default 0.001)\n"
      "Launched by roslaunch (__name:=...), it publishes '<node>: bus' on /diagnostics every second.\n");
}

bool launchedByRos(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strncmp(argv[i], "__name:=", 8) == 0) return true;
  return false;
}

/** Once a second: the real-time window, on /diagnostics when a ROS node, on stderr when real time was lost. */
class Monitor {
 public:
  Monitor(sc::SimBusServer& server, bool ros_node, bool realtime)
      : server_(server), realtime_(realtime), thread_([this, ros_node] { run(ros_node); }) {}
  ~Monitor() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }

 private:
  void run(bool ros_node) {
    // Inherited SCHED_FIFO is the bus loop's; this thread reports and must not compete with it.
    struct sched_param normal {};
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
    std::unique_ptr<snake_sim::nodes::RealtimeDiagnostics> diagnostics;
    if (ros_node) diagnostics = std::make_unique<snake_sim::nodes::RealtimeDiagnostics>();
    std::unique_lock<std::mutex> lock(mutex_);
    auto last_complaint = std::chrono::steady_clock::time_point();
    while (!cv_.wait_for(lock, std::chrono::seconds(1), [this] { return done_; })) {
      const sc::RealtimeWindow w = server_.takeRealtimeWindow();
      const sc::SimBusStats s = server_.stats();
      const double threshold = server_.options().late_threshold;
      const sc::RealtimeVerdict v = sc::judgeRealtime(w, threshold, "frames delivered");
      const auto now = std::chrono::steady_clock::now();
      if (v.level != sc::RealtimeLevel::kOk && now - last_complaint > std::chrono::seconds(10)) {
        std::fprintf(stderr, "sim_can_bus: %s\n", v.message.c_str());
        last_complaint = now;
      }
      if (!diagnostics) continue;
      auto st = snake_sim::nodes::realtimeStatus("bus", server_.uri(), w, s.realtime, threshold, "frames delivered",
                                                 realtime_);
      st.add("endpoints", s.endpoints);
      st.add("bus off", s.bus_off);
      st.add("frames", s.frames);
      st.add("bus load (since start)", s.realtime.seconds > 0 ? s.busy_s / s.realtime.seconds : 0.0);
      st.add("frames per record received", s.records_received ? double(s.frames) / s.records_received : 0.0);
      st.add("deliveries per record sent", s.records_sent ? double(s.deliveries) / s.records_sent : 0.0);
      st.add("dropped (receiver overflow)", s.dropped_overflow);
      st.add("dropped (bus-off)", s.dropped_bus_off);
      st.add("rejected", s.rejected);
      st.add("batch window [ms]", server_.options().batch_window * 1e3);
      diagnostics->publish({st});
    }
  }

  sc::SimBusServer& server_;
  bool realtime_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool done_ = false;
  std::thread thread_;
};

}  // namespace

int main(int argc, char** argv) {
  const bool ros_node = launchedByRos(argc, argv);
  if (ros_node) ros::init(argc, argv, "sim_can_bus", ros::init_options::NoSigintHandler);
  argc = sc::stripRosArguments(argc, argv);
  sc::SimBusOptions options;
  int realtime_priority = 0;
  try {
    snake_common::CommandLine cl(argc, argv);
    while (cl.next()) {
      if (cl.is("--socket")) options.socket_path = cl.value();
      else if (cl.is("--bitrate")) options.bitrate = cl.number(1.0, 1e7);
      else if (cl.is("--socketcand")) {
        options.socketcand_address = cl.value();
        try {
          sc::parseSocketcandAddress(options.socketcand_address);
        } catch (const std::invalid_argument& e) {
          throw snake_common::FlagError("--socketcand", "", e.what());
        }
      } else if (cl.is("--socketcand-channel")) options.socketcand_channel = cl.value();
      else if (cl.is("--realtime-priority")) realtime_priority = static_cast<int>(cl.integer(0, 99));
      else if (cl.is("--batch-window")) options.batch_window = cl.number(0.0, 0.01);
      else if (cl.is("--late-threshold")) options.late_threshold = cl.number(1e-6, 1.0);
      else if (cl.is("-h") || cl.is("--help")) {
        usage(stdout);
        return 0;
      } else {
        cl.unknown();
      }
    }
  } catch (const snake_common::FlagError& e) {
    std::fprintf(stderr, "sim_can_bus: %s\n", e.what());
    usage(stderr);
    return 2;
  }
  const bool realtime = realtime_priority > 0 && snake_common::setRealtimePriority(realtime_priority);
  if (realtime_priority > 0 && !realtime)
    std::fprintf(stderr,
                 "sim_can_bus: SCHED_FIFO %d not permitted (needs CAP_SYS_NICE or an rtprio limit), running with "
                 "normal scheduling: under CPU load frames can come late (see the real-time diagnostics)\n",
                 realtime_priority);
  try {
    sc::SimBusServer server(options);
    sc::TerminationSignals signals([&server] { server.stop(); });
    std::printf("sim_can_bus: serving %s at %.0f bit/s", server.uri().c_str(), options.bitrate);
    if (server.socketcandPort() != 0)
      std::printf(", socketcand on %s (port %u, channel %s)", options.socketcand_address.c_str(),
                  server.socketcandPort(), options.socketcand_channel.c_str());
    std::printf("\n");
    std::fflush(stdout);
    {
      Monitor monitor(server, ros_node, realtime);
      server.run();
    }
    const auto s = server.stats();
    std::printf(
        "sim_can_bus: %llu frames, %llu bits, %llu dropped (overflow), %llu dropped (bus-off), %llu late "
        "(> %.1f ms; lateness %s)\n",
        static_cast<unsigned long long>(s.frames), static_cast<unsigned long long>(s.bits),
        static_cast<unsigned long long>(s.dropped_overflow), static_cast<unsigned long long>(s.dropped_bus_off),
        static_cast<unsigned long long>(s.late_deliveries), options.late_threshold * 1e3,
        s.realtime.lateness.toString().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sim_can_bus: %s\n", e.what());
    return 1;
  }
  if (ros_node) ros::shutdown();
  return 0;
}
