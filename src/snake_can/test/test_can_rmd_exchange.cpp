// rmd::Exchange, the request/reply cycle both drivers run: matching, the one retry and its bus budget, the extra
// frame of another protocol, rejected frames, and the bus failures it reports instead of throwing.
#include <gtest/gtest.h>

#include <deque>
#include <map>
#include <thread>

#include "snake_can/brake.h"
#include "snake_can/can_error.h"
#include "snake_can/rmd_exchange.h"

namespace sc = snake_can;
namespace rmd = snake_can::rmd;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

namespace {

/// The firmware's answer to a request (the fields do not matter here, only what it answers).
sc::Frame replyTo(const sc::Frame& request) {
  const rmd::Request r = rmd::decodeRequest(request).value();
  rmd::Reply reply;
  reply.motor_id = r.motor_id;
  switch (r.command()) {
    case rmd::Command::kReadStatus1: reply.body = rmd::Status1{rmd::Command::kReadStatus1, 31.0, 24.0, 0}; break;
    case rmd::Command::kReadMultiTurnAngle: reply.body = rmd::MultiTurnAngle{1.5}; break;
    default: reply.body = rmd::Status2{r.command(), 30.0, 0.1, 0.0, 1000}; break;
  }
  return rmd::encodeReply(reply);
}

/// A bus whose "motors" answer every request at once, except the ones the test drops.
class FakeBus : public sc::CanBus {
 public:
  /// How many first copies of requests to (motor id, command) are lost.
  std::map<std::pair<int, rmd::Command>, int> drop;
  std::vector<sc::Frame> written;
  std::deque<sc::Frame> inbox;
  bool bus_off = false;
  bool bus_off_on_read = false;
  bool fail_writes = false;
  bool answer_brake = true;

  /// The caller's thread is preempted this long after its first write (a loaded machine), while the motors answer.
  std::chrono::nanoseconds stall_after_first_write{0};
  /// Frames the bus delivers at their time (another node's traffic, a backlog), besides the motors' answers.
  std::deque<std::pair<Clock::time_point, sc::Frame>> timed;
  /// When each frame of written was written.
  std::vector<Clock::time_point> write_times;

  void write(const sc::Frame& f) override {
    write_times.push_back(Clock::now());
    if (written.empty() && stall_after_first_write.count() > 0) {
      written.push_back(f);
      inbox.push_back(replyTo(f));
      std::this_thread::sleep_for(stall_after_first_write);
      return;
    }
    if (fail_writes) throw sc::CanError(sc::CanStatus::kBufferFull, "transmit queue full");
    written.push_back(f);
    if (sc::frameId(f) == sc::brake::kCommandId) {
      if (!answer_brake) return;
      sc::brake::Status st;
      st.sequence = sc::brake::decodeRequest(f).value().sequence;
      inbox.push_back(sc::brake::encodeStatus(st));
      return;
    }
    const rmd::Request r = rmd::decodeRequest(f).value();
    int& lost = drop[{r.motor_id, r.command()}];
    if (lost > 0) {
      --lost;
      return;
    }
    inbox.push_back(replyTo(f));
  }
  sc::CanStatus read(sc::Frame& f, std::chrono::nanoseconds timeout) override {
    if (bus_off_on_read) return sc::CanStatus::kBusOff;
    if (inbox.empty() && !timed.empty()) {
      if (timed.front().first <= Clock::now() + timeout) {
        std::this_thread::sleep_until(timed.front().first);
        f = timed.front().second;
        timed.pop_front();
        return sc::CanStatus::kOk;
      }
    }
    if (inbox.empty()) {
      std::this_thread::sleep_for(std::min<std::chrono::nanoseconds>(timeout, milliseconds(1)));
      return sc::CanStatus::kTimeout;
    }
    f = inbox.front();
    inbox.pop_front();
    return sc::CanStatus::kOk;
  }
  void setFilters(const std::vector<struct can_filter>&) override {}
  void setErrorMask(can_err_mask_t) override {}
  void setReceiveOwn(bool) override {}
  void setWriteTimeout(std::chrono::nanoseconds) override {}
  bool busOff() const override { return bus_off; }
  int fd() const override { return -1; }
  const std::string& uri() const override { return uri_; }

  int copiesOf(int motor_id, rmd::Command c) const {
    int n = 0;
    for (const auto& f : written) {
      if (sc::frameId(f) == sc::brake::kCommandId) continue;
      const rmd::Request r = rmd::decodeRequest(f).value();
      n += r.motor_id == motor_id && r.command() == c;
    }
    return n;
  }

 private:
  std::string uri_ = "fake://";
};

struct Outcome {
  std::string error;
  std::vector<std::pair<int, rmd::Command>> replies;
  double seconds = 0.0;
};

Outcome run(rmd::Exchange& ex, FakeBus& bus, double retry_s, double deadline_s,
            const rmd::Exchange::FrameHandler& other = rmd::Exchange::FrameHandler()) {
  Outcome r;
  const auto t0 = Clock::now();
  r.error = ex.run(
      bus, t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(retry_s)),
      t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(deadline_s)),
      [&](int index, const rmd::Reply& reply, double rtt) {
        EXPECT_GE(rtt, 0.0);
        r.replies.emplace_back(index, reply.command());
      },
      other);
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

}  // namespace

TEST(RmdExchange, MatchesEveryReplyAndEndsAsSoonAsAllAreAnswered) {
  FakeBus bus;
  rmd::Exchange ex({3, 7});
  ex.add(0, rmd::simpleRequest(3, rmd::Command::kReadStatus2));
  ex.add(0, rmd::simpleRequest(3, rmd::Command::kReadStatus1));
  ex.add(1, rmd::positionAbsolute(7, 0.5, 10.0));
  const Outcome r = run(ex, bus, 0.5, 1.0);
  EXPECT_EQ(r.error, "");
  EXPECT_LT(r.seconds, 0.45);  // did not wait for the retry time
  ASSERT_EQ(r.replies.size(), 3u);
  EXPECT_EQ(r.replies[2], std::make_pair(1, rmd::Command::kPositionAbsolute));
  EXPECT_TRUE(ex.allAnswered(0));
  EXPECT_TRUE(ex.allAnswered(1));
  EXPECT_TRUE(ex.replied(0) && ex.replied(1));
  EXPECT_EQ(ex.unanswered(), 0u);
  EXPECT_EQ(ex.totalRequests(), 3u);
  EXPECT_EQ(ex.rejected(), 0u);
  EXPECT_GT(ex.bits(), 6u * 44u);  // 3 requests + 3 replies, each at least a 44-bit header
  EXPECT_FALSE(ex.extraAnswered());
}

TEST(RmdExchange, ResendsALostRequestOnceAtTheRetryTime) {
  FakeBus bus;
  bus.drop[{3, rmd::Command::kReadStatus1}] = 1;  // the first copy is lost
  bus.drop[{4, rmd::Command::kReadStatus1}] = 2;  // both copies are lost
  rmd::Exchange ex({3, 4});
  ex.add(0, rmd::simpleRequest(3, rmd::Command::kReadStatus1));
  ex.add(1, rmd::simpleRequest(4, rmd::Command::kReadStatus1));
  const Outcome r = run(ex, bus, 0.02, 0.2);
  EXPECT_EQ(r.error, "");
  EXPECT_TRUE(ex.answered(0, 0));
  EXPECT_FALSE(ex.answered(1, 0));
  EXPECT_FALSE(ex.replied(1));
  EXPECT_EQ(ex.unanswered(), 1u);
  EXPECT_EQ(bus.copiesOf(3, rmd::Command::kReadStatus1), 2);
  EXPECT_EQ(bus.copiesOf(4, rmd::Command::kReadStatus1), 2);  // one retry only
  EXPECT_GE(r.seconds, 0.198);                                // waited for the deadline
  EXPECT_LT(r.seconds, 1.0);
}

TEST(RmdExchange, RepliesQueuedWhileTheCallerWasLateStillCount) {
  // The driver's thread loses the CPU right after sending and wakes past the cycle's deadline: the replies are in
  // its queue, so every motor answered (before: all but none were "unanswered", and three such cycles faulted).
  FakeBus bus;
  bus.stall_after_first_write = milliseconds(30);
  rmd::Exchange ex({3, 4, 5});
  for (int i = 0; i < 3; ++i) ex.add(i, rmd::simpleRequest(3 + i, rmd::Command::kReadStatus2));
  const Outcome r = run(ex, bus, 0.005, 0.01);
  EXPECT_EQ(r.error, "");
  EXPECT_GE(r.seconds, 0.03);  // the stall happened
  EXPECT_EQ(r.replies.size(), 3u);
  EXPECT_EQ(ex.unanswered(), 0u);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(ex.replied(i)) << "motor " << 3 + i;
  EXPECT_EQ(bus.copiesOf(3, rmd::Command::kReadStatus2), 1);  // nothing resent past the deadline
}

TEST(RmdExchange, RetriesOnlyWhatTheBusCarriesBeforeTheDeadline) {
  // Of 400 lost requests only as many are resent as the bus carries, request and reply (270 us each), in the time
  // left when the retry sweep starts: at most 20 ms / 270 us = 74 here, however late the sweep runs; and at least
  // one unless the sweep starts more than 19.7 ms late.
  FakeBus bus;
  std::vector<int> ids;
  for (int m = 1; m <= 32; ++m) ids.push_back(m);
  rmd::Exchange ex(ids);
  const rmd::Command commands[] = {rmd::Command::kReadStatus1, rmd::Command::kReadStatus2,
                                   rmd::Command::kReadMultiTurnAngle};
  int lost = 0;
  for (int k = 0; lost < 400; ++k) {
    const int m = k % 32 + 1;
    const rmd::Command c = commands[(k / 32) % 3];
    bus.drop[{m, c}] += 5;
    ex.add(m - 1, rmd::simpleRequest(m, c));
    ++lost;
  }
  run(ex, bus, 0.010, 0.030);
  int resent = static_cast<int>(bus.written.size()) - lost;
  EXPECT_LE(resent, 74);
  EXPECT_GE(resent, 1);
  EXPECT_EQ(ex.unanswered(), 400u);
}

TEST(RmdExchange, UntrustedFramesAreRejectedNotMatched) {
  FakeBus bus;
  rmd::Exchange ex({3});
  ex.add(0, rmd::simpleRequest(3, rmd::Command::kReadStatus2));
  // Queued before the exchange: another command's reply, an unknown motor's, garbage, then the real one.
  bus.inbox.push_back(replyTo(rmd::encodeRequest(rmd::simpleRequest(3, rmd::Command::kReadStatus1))));
  bus.inbox.push_back(replyTo(rmd::encodeRequest(rmd::simpleRequest(9, rmd::Command::kReadStatus2))));
  sc::Frame garbage{};
  garbage.can_id = 0x243;
  garbage.can_dlc = 3;
  bus.inbox.push_back(garbage);
  const Outcome r = run(ex, bus, 0.02, 0.05);
  EXPECT_EQ(r.error, "");
  EXPECT_TRUE(ex.allAnswered(0));
  EXPECT_EQ(r.replies.size(), 1u);
  EXPECT_EQ(ex.rejected(), 3u);
}

TEST(RmdExchange, ALateReplyIsRejectedButShowsTheMotorIsAlive) {
  // A reply to an earlier cycle's request (another command) arrives; this cycle's request is lost twice.
  FakeBus bus;
  bus.drop[{3, rmd::Command::kReadStatus2}] = 2;
  bus.drop[{4, rmd::Command::kReadStatus2}] = 2;
  rmd::Exchange ex({3, 4});
  ex.add(0, rmd::simpleRequest(3, rmd::Command::kReadStatus2));
  ex.add(1, rmd::simpleRequest(4, rmd::Command::kReadStatus2));
  bus.inbox.push_back(replyTo(rmd::encodeRequest(rmd::simpleRequest(3, rmd::Command::kReadStatus1))));
  const Outcome r = run(ex, bus, 0.005, 0.02);
  EXPECT_EQ(r.error, "");
  EXPECT_TRUE(r.replies.empty());
  EXPECT_EQ(ex.rejected(), 1u);
  EXPECT_FALSE(ex.replied(0));  // no fresh data ...
  EXPECT_TRUE(ex.heard(0));     // ... but alive
  EXPECT_FALSE(ex.replied(1));
  EXPECT_FALSE(ex.heard(1));  // silent: nothing from motor 4
}

TEST(RmdExchange, DoesNotResendWhileTheBusStillDelivers) {
  // The retry time comes while frames still arrive (a backlog after a stall, another node's burst): the bus is late,
  // not lossy, and a resend would only lengthen the backlog. The lost request is resent once the bus is quiet.
  FakeBus bus;
  bus.drop[{3, rmd::Command::kReadStatus2}] = 1;
  rmd::Exchange ex({3});
  ex.add(0, rmd::simpleRequest(3, rmd::Command::kReadStatus2));
  const auto t0 = Clock::now();
  sc::Frame other{};
  other.can_id = 0x700;  // not an RMD reply: rejected, but traffic
  other.can_dlc = 8;
  for (int k = 0; k < 100; ++k) bus.timed.emplace_back(t0 + std::chrono::microseconds(100 * k), other);  // 0-9.9 ms
  const Outcome r = run(ex, bus, 0.002, 0.05);
  EXPECT_EQ(r.error, "");
  EXPECT_TRUE(ex.allAnswered(0));
  ASSERT_EQ(bus.write_times.size(), 2u);  // the request and its one resend
  const double resent_at = std::chrono::duration<double>(bus.write_times[1] - t0).count();
  EXPECT_GT(resent_at, 0.0099 + 0.9 * rmd::kPairTimeWorstCase) << "resent while frames still arrived";
  EXPECT_LT(resent_at, 0.04);
  EXPECT_EQ(ex.rejected(), 100u);
}

TEST(RmdExchange, ExtraFrameIsSentFirstAndRetriedUntilItsAnswer) {
  FakeBus bus;
  bus.answer_brake = false;
  rmd::Exchange ex({3});
  ex.add(0, rmd::simpleRequest(3, rmd::Command::kReadStatus2));
  sc::brake::Request br;
  br.command = sc::brake::Command::kRead;
  br.sequence = 42;
  ex.setExtra(sc::brake::encodeRequest(br));
  int offered = 0;
  const auto other = [&](const sc::Frame& f) {
    ++offered;
    if (sc::frameId(f) != sc::brake::kStatusId) return false;
    if (sc::brake::decodeStatus(f).value().sequence == 42) ex.markExtraAnswered();
    return true;
  };
  Outcome r = run(ex, bus, 0.01, 0.2, other);
  EXPECT_EQ(sc::frameId(bus.written.front()), sc::brake::kCommandId);
  EXPECT_FALSE(ex.extraAnswered());
  int brake_copies = 0;
  for (const auto& f : bus.written) brake_copies += sc::frameId(f) == sc::brake::kCommandId;
  EXPECT_EQ(brake_copies, 2);   // sent, then retried once
  EXPECT_GE(r.seconds, 0.198);  // the exchange waited for the brake's answer

  FakeBus answering;
  rmd::Exchange ex2({3});
  ex2.add(0, rmd::simpleRequest(3, rmd::Command::kReadStatus2));
  ex2.setExtra(sc::brake::encodeRequest(br));
  const auto other2 = [&](const sc::Frame& f) {
    if (sc::frameId(f) != sc::brake::kStatusId) return false;
    ex2.markExtraAnswered();
    return true;
  };
  r = run(ex2, answering, 0.5, 1.0, other2);
  EXPECT_TRUE(ex2.extraAnswered());
  EXPECT_TRUE(ex2.allAnswered(0));
  EXPECT_LT(r.seconds, 0.45);
  EXPECT_EQ(ex2.rejected(), 0u);
  EXPECT_GT(offered, 0);
}

TEST(RmdExchange, BusFailuresAreReportedNotThrown) {
  rmd::Exchange ex({3});
  ex.add(0, rmd::simpleRequest(3, rmd::Command::kReadStatus2));
  FakeBus off;
  off.bus_off = true;
  EXPECT_EQ(run(ex, off, 0.01, 0.02).error, "the CAN bus is bus-off (waiting for the controller to restart)");
  EXPECT_TRUE(off.written.empty());

  FakeBus going_off;
  going_off.drop[{3, rmd::Command::kReadStatus2}] = 2;
  going_off.bus_off_on_read = true;
  rmd::Exchange ex2({3});
  ex2.add(0, rmd::simpleRequest(3, rmd::Command::kReadStatus2));
  EXPECT_EQ(run(ex2, going_off, 0.01, 0.02).error, "the CAN bus went bus-off");

  FakeBus full;
  full.fail_writes = true;
  rmd::Exchange ex3({3});
  ex3.add(0, rmd::simpleRequest(3, rmd::Command::kReadStatus2));
  const std::string e = run(ex3, full, 0.01, 0.02).error;
  EXPECT_EQ(e.rfind("CAN bus error: ", 0), 0u) << e;
  EXPECT_NE(e.find("transmit queue full"), std::string::npos) << e;

  EXPECT_THROW(ex3.add(1, rmd::simpleRequest(4, rmd::Command::kReadStatus2)), std::out_of_range);
}
