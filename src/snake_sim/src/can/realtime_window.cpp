#include <snake_sim/can/realtime_window.h>

#include <algorithm>
#include <cstdio>

namespace snake_sim {
namespace can {

void RealtimeWindow::add(double lateness_s, double threshold) {
  const double l = std::max(0.0, lateness_s);
  ++events;
  lateness.add(l);
  if (l > threshold) ++late;
}

RealtimeVerdict judgeRealtime(const RealtimeWindow& w, double threshold, const std::string& events) {
  RealtimeVerdict v;
  char buf[320];
  if (w.late == 0) {
    std::snprintf(buf, sizeof buf, "real time kept: %llu %s in %.1f s, worst %.2f ms late",
                  static_cast<unsigned long long>(w.events), events.c_str(), w.seconds, w.lateness.max() * 1e3);
    v.message = buf;
    return v;
  }
  v.level = w.lateness.max() >= kRealtimeErrorLateness ? RealtimeLevel::kError : RealtimeLevel::kWarn;
  std::snprintf(buf, sizeof buf,
                "cannot keep real time: %llu of %llu %s more than %.1f ms late in the last %.1f s (worst %.2f ms); a "
                "reply a driver misses now is the simulator's doing, not a device's",
                static_cast<unsigned long long>(w.late), static_cast<unsigned long long>(w.events), events.c_str(),
                threshold * 1e3, w.seconds, w.lateness.max() * 1e3);
  v.message = buf;
  return v;
}

}  // namespace can
}  // namespace snake_sim
