// Internal: the process-wide lock around FFTW's (non thread-safe) planner, defined in signal.cpp.
#pragma once

#include <mutex>

namespace snake_ut {
namespace detail {
std::mutex& fftwPlannerMutex();
}  // namespace detail
}  // namespace snake_ut
