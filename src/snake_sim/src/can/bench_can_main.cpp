// bench_can: full command + status cycle rate of all motors on one simulated 1 Mbit/s bus, against the bus limit
// of the same frames from the bit-length model. Writes a JSON report (see --help).
#include <snake_can/bit_timing.h>
#include <snake_can/brake.h>
#include <snake_can/rmd.h>
#include <snake_common/command_line.h>
#include <snake_common/control_loop.h>
#include <snake_sim/can/motor_emulator.h>
#include <snake_sim/can/sim_bus_server.h>

#include <sys/prctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

namespace rmd = snake_can::rmd;
namespace brake = snake_can::brake;
using Clock = std::chrono::steady_clock;

namespace {

struct Args {
  std::string out = "bench/results/can.json";
  double seconds = 3.0;
  int motors = 25;
  double bitrate = 1e6;
  int realtime_priority = 20;
};

Args parse(int argc, char** argv) {
  Args a;
  try {
    snake_common::CommandLine cl(argc, argv);
    while (cl.next()) {
      if (cl.is("-h") || cl.is("--help")) {
        std::printf(
            "usage: bench_can [--out FILE] [--seconds S] [--motors N] [--bitrate BPS] [--realtime-priority P]\n"
            "  runs sim bus + N emulated RMD-L motors in-process; each cycle sends 0xA4 to every motor and\n"
            "  waits for every status reply. Default: --out bench/results/can.json --seconds 3 --motors 25\n"
            "  --realtime-priority 20 (SCHED_FIFO where permitted, as a real driver runs; 0 = normal scheduling)\n");
        std::exit(0);
      }
      if (cl.is("--out")) a.out = cl.value();
      else if (cl.is("--seconds")) a.seconds = cl.number(0.01, 3600.0);
      else if (cl.is("--motors")) a.motors = static_cast<int>(cl.integer(1, 25));
      else if (cl.is("--bitrate")) a.bitrate = cl.number(1.0, 1e7);
      else if (cl.is("--realtime-priority")) a.realtime_priority = static_cast<int>(cl.integer(0, 99));
      else cl.unknown();
    }
  } catch (const snake_common::FlagError& e) {
    std::fprintf(stderr, "bench_can: %s\n", e.what());
    std::exit(2);
  }
  return a;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(std::ceil(p * static_cast<double>(v.size()))) - 1);
  return v[i];
}

/** Reads frames until @p accept returns true or @p deadline passes. */
template <class F>
bool readUntil(snake_can::CanBus& bus, Clock::time_point deadline, F accept) {
  snake_can::Frame f;
  while (Clock::now() < deadline) {
    if (bus.read(f, deadline - Clock::now()) == snake_can::CanStatus::kOk && accept(f)) return true;
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = parse(argc, argv);
  try {
    ::prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);
    // Before any thread starts: the bus and emulator threads inherit the policy.
    const bool realtime = args.realtime_priority > 0 && snake_common::setRealtimePriority(args.realtime_priority);
    snake_sim::can::SimBusOptions bus_options;
    bus_options.socket_path = "@snake_bench_can_" + std::to_string(::getpid());
    bus_options.bitrate = args.bitrate;
    snake_sim::can::SimBusServer server(bus_options);
    server.start();

    snake_sim::can::EmulatorOptions emu;
    emu.bus_uri = server.uri();
    emu.motor_ids.clear();
    for (int id = 1; id <= args.motors; ++id) emu.motor_ids.push_back(id);
    snake_sim::can::MotorEmulator emulator(emu);
    emulator.start();

    auto host = snake_can::openCanBus(server.uri());
    const auto timeout = std::chrono::milliseconds(50);

    // Release the brakes and enable the motors, as the driver does before motion.
    brake::Request release{brake::Command::kSet, 0, 1};
    host->write(brake::encodeRequest(release));
    if (!readUntil(*host, Clock::now() + timeout,
                   [&](const snake_can::Frame& f) { return static_cast<bool>(brake::decodeStatusTo(f, release)); }))
      throw std::runtime_error("the brake controller did not answer");
    for (int id = 1; id <= args.motors; ++id) {
      const rmd::Request run = rmd::simpleRequest(id, rmd::Command::kMotorRun);
      host->write(rmd::encodeRequest(run));
      if (!readUntil(*host, Clock::now() + timeout,
                     [&](const snake_can::Frame& f) { return static_cast<bool>(rmd::decodeReplyTo(f, run)); }))
        throw std::runtime_error("motor " + std::to_string(id) + " did not answer 0x88");
    }

    const double speed_limit = 50.0 * M_PI / 180.0;  // the real arm's 50 dps cap
    std::vector<rmd::Request> sent(args.motors + 1);
    std::vector<Clock::time_point> sent_at(args.motors + 1);
    std::vector<bool> answered(args.motors + 1);
    std::vector<double> latencies;
    uint64_t cycles = 0, bits = 0, missing = 0, rejected = 0;
    const int warmup = 20;
    Clock::time_point t_start{};
    const Clock::time_point t_begin = Clock::now();
    for (int k = 0;; ++k) {
      const Clock::time_point now = Clock::now();
      if (k == warmup) t_start = now;
      if (k >= warmup && now - t_start >= std::chrono::duration<double>(args.seconds)) break;
      if (k < warmup && now - t_begin > std::chrono::seconds(5)) throw std::runtime_error("warm-up does not finish");
      const double t = std::chrono::duration<double>(now - t_begin).count();
      uint64_t cycle_bits = 0;
      for (int id = 1; id <= args.motors; ++id) {
        sent[id] = rmd::positionAbsolute(id, (10.0 * std::sin(2.0 * M_PI * 0.5 * t) + id) * M_PI / 180.0, speed_limit);
        const snake_can::Frame f = rmd::encodeRequest(sent[id]);
        cycle_bits += static_cast<uint64_t>(snake_can::frameBitLength(f));
        answered[id] = false;
        sent_at[id] = Clock::now();
        host->write(f);
      }
      int got = 0;
      std::vector<double> cycle_latency;
      const Clock::time_point deadline = Clock::now() + timeout;
      readUntil(*host, deadline, [&](const snake_can::Frame& f) {
        const Clock::time_point at = Clock::now();
        const uint32_t id = snake_can::frameId(f) - rmd::kBaseId;
        if (id < 1 || id > static_cast<uint32_t>(args.motors) || answered[id]) return false;
        const auto d = rmd::decodeReplyTo(f, sent[id]);
        if (!d) {
          ++rejected;
          return false;
        }
        answered[id] = true;
        cycle_bits += static_cast<uint64_t>(snake_can::frameBitLength(f));
        cycle_latency.push_back(std::chrono::duration<double>(at - sent_at[id]).count());
        return ++got == args.motors;
      });
      if (k < warmup) continue;
      ++cycles;
      bits += cycle_bits;
      missing += static_cast<uint64_t>(args.motors - got);
      latencies.insert(latencies.end(), cycle_latency.begin(), cycle_latency.end());
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - t_start).count();
    emulator.stop();
    const auto bus_stats = server.stats();
    server.stop();

    const double rate = static_cast<double>(cycles) / elapsed;
    const double bits_per_cycle = static_cast<double>(bits) / static_cast<double>(cycles);
    const double limit = args.bitrate / bits_per_cycle;
    // SPEC section 7 bounds for one 8-byte request + reply per motor, without and with worst-case stuffing.
    const snake_can::Frame probe = rmd::encodeRequest(rmd::positionAbsolute(1, 0.0, speed_limit));
    const int pair_min = 2 * snake_can::frameBitLength(probe, snake_can::Stuffing::kNone);
    const int pair_max = 2 * snake_can::frameBitLength(probe, snake_can::Stuffing::kWorstCase);

    FILE* out = std::fopen(args.out.c_str(), "w");
    if (!out) throw std::runtime_error("cannot write " + args.out);
    std::fprintf(out,
                 "{\n"
                 "  \"benchmark\": \"can\",\n"
                 "  \"description\": \"sim bus + %d emulated RMD-L V1.61 motors in-process; one cycle = 0xA4 "
                 "position command to every motor + every STATUS2 reply\",\n"
                 "  \"bitrate_bps\": %.0f,\n"
                 "  \"realtime_priority\": %d,\n"
                 "  \"motors\": %d,\n"
                 "  \"duration_s\": %.3f,\n"
                 "  \"cycles\": %llu,\n"
                 "  \"cycle_rate_hz\": %.2f,\n"
                 "  \"bits_per_cycle\": %.1f,\n"
                 "  \"theoretical_limit_hz\": %.2f,\n"
                 "  \"ratio\": %.4f,\n"
                 "  \"target_ratio\": 0.9,\n"
                 "  \"latency_p50_ms\": %.4f,\n"
                 "  \"latency_p99_ms\": %.4f,\n"
                 "  \"latency_max_ms\": %.4f,\n"
                 "  \"missing_replies\": %llu,\n"
                 "  \"rejected_replies\": %llu,\n"
                 "  \"bus_load\": %.4f,\n"
                 "  \"bus_dropped_overflow\": %llu,\n"
                 "  \"pair_bits_no_stuffing\": %d,\n"
                 "  \"pair_bits_worst_case\": %d,\n"
                 "  \"spec_limit_24_motors_hz\": [%.1f, %.1f]\n"
                 "}\n",
                 args.motors, args.bitrate, realtime ? args.realtime_priority : 0, args.motors, elapsed,
                 static_cast<unsigned long long>(cycles), rate, bits_per_cycle, limit, rate / limit,
                 1e3 * percentile(latencies, 0.5), 1e3 * percentile(latencies, 0.99), 1e3 * percentile(latencies, 1.0),
                 static_cast<unsigned long long>(missing), static_cast<unsigned long long>(rejected),
                 bus_stats.busy_s / std::chrono::duration<double>(Clock::now() - t_begin).count(),
                 static_cast<unsigned long long>(bus_stats.dropped_overflow), pair_min, pair_max,
                 args.bitrate / (24.0 * pair_max), args.bitrate / (24.0 * pair_min));
    std::fclose(out);
    std::printf(
        "bench_can: %.1f cycles/s of %d motors, limit %.1f Hz (%.0f bits/cycle), ratio %.3f, p99 %.3f ms -> %s\n", rate,
        args.motors, limit, bits_per_cycle, rate / limit, 1e3 * percentile(latencies, 0.99), args.out.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_can: %s\n", e.what());
    return 1;
  }
  return 0;
}
