/**
 * @file signals.h
 * @brief Clean shutdown of the CAN simulator programs on SIGINT / SIGTERM.
 */
#pragma once

#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <cstring>
#include <functional>
#include <thread>

namespace snake_sim {
namespace can {

/**
 * @brief Removes the arguments roslaunch appends to every node (`__name:=...`, `__log:=...`, remappings `a:=b`)
 *        so the CAN simulator programs can be launched from ROS as plain executables.
 * @return the new argc; argv is compacted in place
 */
inline int stripRosArguments(int argc, char** argv) {
  int out = 1;
  for (int i = 1; i < argc; ++i)
    if (std::strstr(argv[i], ":=") == nullptr) argv[out++] = argv[i];
  argv[out] = nullptr;
  return out;
}

/**
 * @brief While alive, SIGINT and SIGTERM call @p on_signal (from a thread of its own) instead of killing the
 *        process. Construct it before starting other threads (they inherit the blocked mask) and destroy it
 *        before what @p on_signal refers to: the destructor joins its thread.
 */
class TerminationSignals {
 public:
  explicit TerminationSignals(std::function<void()> on_signal) {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set_, nullptr);
    thread_ = std::thread([this, on_signal = std::move(on_signal)] {
      int sig = 0;
      sigwait(&set_, &sig);
      if (!done_) on_signal();
    });
  }
  ~TerminationSignals() {
    done_ = true;
    pthread_kill(thread_.native_handle(), SIGTERM);  // ends its sigwait if no signal came
    thread_.join();
  }
  TerminationSignals(const TerminationSignals&) = delete;
  TerminationSignals& operator=(const TerminationSignals&) = delete;

 private:
  sigset_t set_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

}  // namespace can
}  // namespace snake_sim
