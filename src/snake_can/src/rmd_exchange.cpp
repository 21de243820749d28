#include "snake_can/rmd_exchange.h"

#include <algorithm>
#include <stdexcept>
#include <utility>
#include <vector>

#include "snake_can/bit_timing.h"
#include "snake_can/can_error.h"

namespace snake_can {
namespace rmd {

Exchange::Exchange(std::vector<int> motor_ids)
    : ids_(std::move(motor_ids)), pending_(ids_.size()), replied_(ids_.size(), false), heard_(ids_.size(), false) {}

void Exchange::add(int index, const Request& request) {
  if (index < 0 || index >= motors()) throw std::out_of_range("rmd::Exchange::add: motor index out of range");
  Pending p;
  p.request = request;
  pending_[index].push_back(p);
}

void Exchange::setExtra(const Frame& frame) {
  extra_ = frame;
  has_extra_ = true;
  extra_answered_ = false;
}

std::size_t Exchange::totalRequests() const {
  std::size_t n = 0;
  for (const auto& p : pending_) n += p.size();
  return n;
}

bool Exchange::allAnswered(int index) const {
  const auto& list = pending_[index];
  return !list.empty() && std::all_of(list.begin(), list.end(), [](const Pending& p) { return p.answered; });
}

std::size_t Exchange::unanswered() const {
  std::size_t n = 0;
  for (const auto& list : pending_)
    for (const auto& p : list) n += p.answered ? 0 : 1;
  return n;
}

bool Exchange::done() const {
  if (has_extra_ && !extra_answered_) return false;
  for (const auto& list : pending_)
    for (const auto& p : list)
      if (!p.answered) return false;
  return true;
}

std::string Exchange::run(CanBus& bus, Clock::time_point retry_at, Clock::time_point deadline,
                          const ReplyHandler& on_reply, const FrameHandler& on_other) {
  // A burst goes to the bus in one call (the sim bus carries it in one record): all its frames are queued at once,
  // as a driver's burst of writes is; the bus arbitrates them by id either way.
  std::vector<Frame> burst;
  auto send = [&](const Frame& f) {
    burst.push_back(f);
    bits_ += frameBitLength(f);
  };
  auto flush = [&] {
    if (!burst.empty()) bus.writeBatch(burst.data(), burst.size());
    burst.clear();
  };
  try {
    if (bus.busOff()) {
      // Only reading shows the controller's restart (CAN_ERR_RESTARTED): drain what is queued first.
      Frame f;
      while (bus.read(f, Clock::duration::zero()) != CanStatus::kTimeout) {
      }
      if (bus.busOff()) return "the CAN bus is bus-off (waiting for the controller to restart)";
    }
    if (has_extra_) send(extra_);
    for (auto& list : pending_)
      for (auto& p : list) {
        p.sent = Clock::now();
        send(encodeRequest(p.request));
      }
    flush();
    bool retried = false;
    const auto quiet_gap =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kPairTimeWorstCase));
    Clock::time_point last_rx{};  // the last frame received: the bus is quiet quiet_gap after it
    while (true) {
      const auto now = Clock::now();
      if (done()) break;
      // Past the deadline, what the bus already holds still counts: it is read without waiting, then the exchange
      // ends. When this thread was not scheduled in time (CPU load, a stalled host), the replies wait in its receive
      // queue: those motors did answer, and blaming them for the caller's lateness would fault a healthy bus.
      const bool late = now >= deadline;
      const bool quiet = last_rx == Clock::time_point{} || now - last_rx >= quiet_gap;
      if (!late && !retried && now >= retry_at && quiet) {
        retried = true;
        int budget = static_cast<int>(std::chrono::duration<double>(deadline - now).count() / kPairTimeWorstCase);
        if (has_extra_ && !extra_answered_ && budget-- > 0) send(extra_);
        for (auto& list : pending_)
          for (auto& p : list)
            if (!p.answered && !p.retried && budget-- > 0) {
              p.retried = true;
              p.sent = Clock::now();
              send(encodeRequest(p.request));
            }
        flush();
      }
      const auto until = retried          ? deadline
                         : now < retry_at ? std::min(deadline, retry_at)
                                          : std::min(deadline, std::max(now, last_rx + quiet_gap));
      Frame frame;
      const CanStatus st =
          bus.read(frame, late ? Clock::duration::zero() : std::max(Clock::duration::zero(), until - Clock::now()));
      if (st == CanStatus::kOk) {
        last_rx = Clock::now();
        bits_ += frameBitLength(frame);
        dispatch(frame, Clock::now(), on_reply, on_other);
      } else if (late) {
        break;
      } else if (st == CanStatus::kBusOff) {
        return "the CAN bus went bus-off";
      }
    }
  } catch (const CanError& e) {
    return std::string("CAN bus error: ") + e.what();
  }
  return std::string();
}

void Exchange::dispatch(const Frame& frame, Clock::time_point now, const ReplyHandler& on_reply,
                        const FrameHandler& on_other) {
  if (on_other && on_other(frame)) return;
  const auto decoded = decodeReply(frame);
  if (!decoded) {
    ++rejected_;
    return;
  }
  const Reply& reply = decoded.value();
  const auto id = std::find(ids_.begin(), ids_.end(), reply.motor_id);
  Pending* match = nullptr;
  const int index = static_cast<int>(id - ids_.begin());
  if (id != ids_.end()) {
    for (auto& p : pending_[index])
      if (!p.answered && p.request.command() == reply.command()) {
        match = &p;
        break;
      }
  }
  if (!match) {  // a reply to nothing we are waiting for (a late duplicate, or not ours): never trusted
    if (id != ids_.end()) heard_[index] = true;  // ... but the motor is alive
    ++rejected_;
    return;
  }
  match->answered = true;
  replied_[index] = true;
  if (on_reply) on_reply(index, reply, std::chrono::duration<double>(now - match->sent).count());
}

}  // namespace rmd
}  // namespace snake_can
