/**
 * @file realtime_diagnostics.h
 * @brief The simulator nodes' real-time statuses on /diagnostics ("<node>: bus", "<node>: motor emulators", ...):
 *        the verdict of judgeRealtime() as the level and message, the window's and the run's lateness figures as
 *        values. Used by sim_can_bus (when roslaunch starts it) and the plant nodes.
 */
#pragma once

#include <diagnostic_msgs/DiagnosticArray.h>
#include <diagnostic_updater/DiagnosticStatusWrapper.h>
#include <ros/ros.h>
#include <snake_sim/can/realtime_window.h>

#include <string>
#include <vector>

namespace snake_sim {
namespace nodes {

/** @brief "<node>: @p name", the status name diagnostic_updater would give (node name without its slash). */
inline std::string statusName(const std::string& name) {
  std::string node = ros::this_node::getName();
  if (!node.empty() && node[0] == '/') node.erase(0, 1);
  return node + ": " + name;
}

/**
 * @brief A status named "<node>: @p name" judging @p window, with the window's and the run's (@p total) figures.
 * @param events what the timed events are ("frames delivered", "replies sent")
 * @param realtime whether the loop runs under SCHED_FIFO (a WARN reason of its own when not)
 */
inline diagnostic_updater::DiagnosticStatusWrapper realtimeStatus(const std::string& name,
                                                                  const std::string& hardware_id,
                                                                  const can::RealtimeWindow& window,
                                                                  const can::RealtimeWindow& total, double threshold,
                                                                  const std::string& events, bool realtime) {
  diagnostic_updater::DiagnosticStatusWrapper st;
  st.name = statusName(name);
  st.hardware_id = hardware_id;
  const can::RealtimeVerdict v = can::judgeRealtime(window, threshold, events);
  st.summary(static_cast<unsigned char>(v.level), v.message);
  if (!realtime && v.level == can::RealtimeLevel::kOk)
    st.summary(diagnostic_msgs::DiagnosticStatus::WARN,
               "normal scheduling (SCHED_FIFO not permitted): " + v.message + "; under CPU load it may not keep up");
  st.add("real-time scheduling", realtime);
  st.add("late threshold [ms]", threshold * 1e3);
  st.add("window [s]", window.seconds);
  st.add(events + " (window)", window.events);
  st.add("late (window)", window.late);
  st.add("lateness p99 (window) [ms]", window.lateness.quantile(0.99) * 1e3);
  st.add("lateness max (window) [ms]", window.lateness.max() * 1e3);
  st.add("lateness histogram (window)", window.lateness.toString());
  st.add("wake-up lateness histogram (window)", window.wake_lateness.toString());
  st.add(events + " (since start)", total.events);
  st.add("late (since start)", total.late);
  st.add("lateness max (since start) [ms]", total.lateness.max() * 1e3);
  st.add("lateness histogram (since start)", total.lateness.toString());
  st.add("wake-up lateness max (since start) [ms]", total.wake_lateness.max() * 1e3);
  return st;
}

/** @brief Publishes statuses on /diagnostics (the node's own publisher; publish() from any one thread). */
class RealtimeDiagnostics {
 public:
  RealtimeDiagnostics() : pub_(ros::NodeHandle().advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10)) {}
  void publish(const std::vector<diagnostic_msgs::DiagnosticStatus>& statuses) {
    diagnostic_msgs::DiagnosticArray a;
    a.header.stamp = ros::Time::now();
    a.status = statuses;
    pub_.publish(a);
  }

 private:
  ros::Publisher pub_;
};

}  // namespace nodes
}  // namespace snake_sim
