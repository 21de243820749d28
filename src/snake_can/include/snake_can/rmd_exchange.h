/**
 * @file rmd_exchange.h
 * @brief One request/reply exchange with several RMD motors on one bus, with one retry of what got lost: the
 *        control cycle (and the transactions) of both the arm and the base driver.
 */
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "snake_can/can_bus.h"
#include "snake_can/rmd.h"

namespace snake_can {
namespace rmd {

/** @brief What a driver knows of one RMD motor from its replies (both drivers extend it). */
struct MotorReadings {
  int id = 0;
  std::string name;
  double angle = 0.0;        ///< rad, multi-turn, motor shaft, as the firmware counts it
  double speed = 0.0;        ///< rad/s, motor shaft, reported
  double current = 0.0;      ///< A
  double temperature = 0.0;  ///< degC
  double voltage = 0.0;      ///< V
  uint16_t encoder = 0;
  uint8_t error_flags = 0;   ///< status-1 error byte
  bool responding = false;   ///< answered in the last cycle
  int missed_cycles = 0;     ///< consecutive cycles without any reply
  int longest_silence = 0;   ///< the longest such run since start: how near a live motor came to the fault
  double round_trip = 0.0;   ///< s, last request -> reply
  bool angle_known = false;  ///< a 0x92 read has anchored the multi-turn angle

  /** @brief Takes a STATUS1 reply (0x9A / 0x9B): temperature, voltage, error flags. @param s1 the reply */
  void apply(const Status1& s1) {
    temperature = s1.temperature_c;
    voltage = s1.voltage_v;
    error_flags = s1.error_state;
  }
};

/**
 * @brief The requests of one cycle or transaction, per motor index in send order, and what became of them.
 *
 * run() first drains a bus that reports bus-off (only reading shows the controller's restart) and gives up while it
 * stays off; it writes the optional extra frame (another protocol on the bus, e.g. the brake controller's request)
 * and every queued request, then reads until all are answered or the deadline passes.  At retry_at (by then the bus
 * has carried every first reply, so what is missing was lost) it resends, once, what is still unanswered, and only
 * as many as the bus can carry with their replies before the deadline (kPairTimeWorstCase each): more would spill
 * into the next cycle and snowball.  It resends only once the bus has gone quiet (no frame for kPairTimeWorstCase):
 * while replies still arrive the bus is late, not lossy (a backlog after a stall, another node's burst), and a resend
 * would only add to the backlog.  A reply is matched to the first unanswered request of its motor with the same
 * command; one that matches nothing (a late duplicate, or not ours) is never trusted and counts as rejected, but
 * a late reply of a known motor still shows that the motor is alive (heard()).
 */
class Exchange {
 public:
  using Clock = std::chrono::steady_clock;
  /// A matched reply: motor index, the decoded reply and its round trip in seconds.
  using ReplyHandler = std::function<void(int index, const Reply& reply, double round_trip)>;
  /// Offered every received frame before it is decoded as an RMD reply; true when it is the other protocol's.
  using FrameHandler = std::function<bool(const Frame& frame)>;

  /** @param motor_ids the CAN motor id of each motor index (the reply's id finds the index) */
  explicit Exchange(std::vector<int> motor_ids);

  /** @brief Queues @p request for motor @p index (0 ... motors() - 1), sent in the order queued. */
  void add(int index, const Request& request);
  /** @brief A frame sent before the requests and retried with them until markExtraAnswered(). */
  void setExtra(const Frame& frame);
  /** @brief The extra frame's answer arrived (called from the FrameHandler). */
  void markExtraAnswered() { extra_answered_ = true; }
  /** @brief True when an extra frame was set and answered. */
  bool extraAnswered() const { return has_extra_ && extra_answered_; }

  /**
   * @brief Sends, waits, retries once and dispatches the replies (see the class comment).
   * @param bus the bus (its CanError is caught and reported)
   * @param retry_at when unanswered requests are resent
   * @param deadline when the exchange ends whatever is missing
   * @param on_reply called for every matched reply
   * @param on_other offered every received frame first (may be empty)
   * @return empty when the exchange ran to its end, otherwise what failed on the bus (bus-off, a CanError)
   */
  std::string run(CanBus& bus, Clock::time_point retry_at, Clock::time_point deadline, const ReplyHandler& on_reply,
                  const FrameHandler& on_other = FrameHandler());

  /** @brief Number of motor indices. */
  int motors() const { return static_cast<int>(ids_.size()); }
  /** @brief Requests queued for motor @p index. */
  std::size_t requests(int index) const { return pending_[index].size(); }
  /** @brief All requests of all motors. */
  std::size_t totalRequests() const;
  /** @brief Whether request @p k (in queue order) of motor @p index was answered. */
  bool answered(int index, std::size_t k) const { return pending_[index][k].answered; }
  /** @brief Every request of motor @p index answered (false when none was queued). */
  bool allAnswered(int index) const;
  /** @brief At least one reply of motor @p index matched. */
  bool replied(int index) const { return replied_[index]; }
  /**
   * @brief Motor @p index sent a valid reply in this exchange, matched or not (a late reply to an earlier request):
   *        it is alive, though only replied() brings fresh data.
   */
  bool heard(int index) const { return replied_[index] || heard_[index]; }
  /** @brief Requests of all motors left without a reply. */
  std::size_t unanswered() const;
  /** @brief Bits on the wire, sent and received (bit_timing.h), for the bus load. */
  uint64_t bits() const { return bits_; }
  /** @brief Received frames that were no RMD reply, came from an unknown motor or matched no request. */
  uint64_t rejected() const { return rejected_; }

 private:
  struct Pending {
    Request request;
    Clock::time_point sent;
    bool answered = false;
    bool retried = false;
  };
  bool done() const;
  void dispatch(const Frame& frame, Clock::time_point now, const ReplyHandler& on_reply, const FrameHandler& on_other);

  std::vector<int> ids_;
  std::vector<std::vector<Pending>> pending_;
  std::vector<bool> replied_;
  std::vector<bool> heard_;
  bool has_extra_ = false;
  bool extra_answered_ = false;
  Frame extra_{};
  uint64_t bits_ = 0;
  uint64_t rejected_ = 0;
};

}  // namespace rmd
}  // namespace snake_can
