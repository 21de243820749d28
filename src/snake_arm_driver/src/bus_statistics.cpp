#include "snake_arm_driver/bus_statistics.h"

#include <algorithm>
#include <vector>

namespace snake_arm_driver {

void BusStatistics::addRoundTrip(double t, double round_trip) {
  rtt_.emplace_back(t, round_trip);
  round_trips_.add(round_trip);
}

void BusStatistics::endCycle(double t, uint64_t bits) {
  bits_.emplace_back(t, bits);
  while (!bits_.empty() && bits_.front().first < t - window_) bits_.pop_front();
  while (!rtt_.empty() && rtt_.front().first < t - window_) rtt_.pop_front();
}

double BusStatistics::span() const { return bits_.size() > 1 ? bits_.back().first - bits_.front().first : 0.0; }

double BusStatistics::cycleRate() const {
  const double s = span();
  return s > 0.0 ? static_cast<double>(bits_.size() - 1) / s : 0.0;
}

double BusStatistics::busLoad(double bitrate) const {
  const double s = span();
  if (s <= 0.0) return 0.0;
  uint64_t bits = 0;
  for (const auto& b : bits_) bits += b.second;
  return static_cast<double>(bits) / (bitrate * std::max(s, 1e-3));
}

double BusStatistics::roundTripP99() const {
  if (rtt_.empty()) return 0.0;
  std::vector<double> v;
  v.reserve(rtt_.size());
  for (const auto& r : rtt_) v.push_back(r.second);
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(0.99 * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace snake_arm_driver
