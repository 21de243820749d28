/**
 * @file realtime_window.h
 * @brief How late the simulator's real-time loops ran over a window (the bus server's frame deliveries, the motor
 *        emulators' replies), and the verdict the nodes publish on /diagnostics: a simulator that cannot keep real
 *        time on a loaded machine says so, rather than look like a dead motor to a driver.
 */
#pragma once

#include <snake_common/control_loop.h>

#include <cstdint>
#include <string>

namespace snake_sim {
namespace can {

/** @brief Lateness of a loop's timed events over a window (or since start). */
struct RealtimeWindow {
  double seconds = 0.0;                           ///< length of the window
  uint64_t events = 0;                            ///< timed events (frames handed out, replies sent)
  uint64_t late = 0;                              ///< events later than the threshold
  snake_common::DurationHistogram lateness;       ///< per event: how late it was (s, >= 0)
  snake_common::DurationHistogram wake_lateness;  ///< the loop's timed wake-ups: after their planned time (s)

  /** @brief Counts one event @p lateness_s late (negative: early, counted as 0), late when above @p threshold. */
  void add(double lateness_s, double threshold);
};

/** @brief Worst lateness from which a window is an error: half a 100 Hz cycle, enough for a driver to miss replies. */
constexpr double kRealtimeErrorLateness = 5e-3;

/** @brief Level of a verdict (the same order as diagnostic_msgs/DiagnosticStatus OK, WARN, ERROR). */
enum class RealtimeLevel { kOk = 0, kWarn = 1, kError = 2 };

/** @brief What a window says about real time, in words. */
struct RealtimeVerdict {
  RealtimeLevel level = RealtimeLevel::kOk;
  std::string message;
};

/**
 * @brief Judges a window: OK when no event was late; WARN when some were later than @p threshold; ERROR when the
 *        worst reached kRealtimeErrorLateness.
 * @param events what the events are, plural ("frames delivered", "replies sent")
 * @return e.g. "cannot keep real time: 12 of 5600 frames delivered more than 1 ms late in the last 1.0 s (worst
 *         3.2 ms); a reply missed now is the simulator's doing, not a motor's"
 */
RealtimeVerdict judgeRealtime(const RealtimeWindow& window, double threshold, const std::string& events);

}  // namespace can
}  // namespace snake_sim
