/**
 * @file signals.h
 * @brief Clean shutdown of the CAN simulator programs on SIGINT / SIGTERM.
 */
#pragma once

#include <pthread.h>
#include <signal.h>

#include <functional>
#include <thread>

namespace snake_sim {
namespace can {

/**
 * @brief Blocks SIGINT and SIGTERM in every thread started afterwards and returns a detached thread that
 *        calls @p on_signal once either arrives. Call before starting any other thread.
 */
inline void onTerminationSignal(std::function<void()> on_signal) {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([set, on_signal]() {
    int sig = 0;
    sigwait(&set, &sig);
    on_signal();
  }).detach();
}

}  // namespace can
}  // namespace snake_sim
