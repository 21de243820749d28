// The ut_imaging workflow without ROS (acquisition_workflow.h) against the fake instrument (fake_instrument.h): one
// frame with its pose from the pose provider, handed to the sink and stored; an unknown pose; no instrument; the
// stream at its rate; reconnection after a drop. And the instrument session's lifetime rules on the client side: a
// session the instrument ends (idle timeout, takeover) is released, not failed, and reopened only when needed.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

#include "fake_instrument.h"
#include "snake_ut/acquisition_workflow.h"

using namespace snake_ut;

namespace {

using Clock = std::chrono::steady_clock;

const std::string kTestDir = SNAKE_UT_TEST_DIR;

std::string tempDir(const std::string& name) {
  const std::string d = (testing::TempDir().empty() ? std::string("/tmp/") : testing::TempDir()) + name;
  std::filesystem::remove_all(d);
  return d;
}

// test/ut_imaging_test.yaml (16 elements, 41 x 61 pixels) on @p port, storing under its own folder.
ImagingNodeOptions options(int port, const std::string& storage) {
  ImagingNodeOptions o = loadImagingNodeOptions(kTestDir + "/ut_imaging_test.yaml");
  o.instrument.port = static_cast<std::uint16_t>(port);
  o.instrument.connect_timeout = 2.0;
  o.instrument.io_timeout = 5.0;
  o.reconnect.initial_delay = 0.05;
  o.reconnect.max_delay = 0.2;
  o.storage.directory = storage;
  return o;
}

// Odom <- probe at (0.1, 0.2, 0.3), yaw 90 deg: the probe's x runs along odom y.
StampedProbePose knownPose() {
  StampedProbePose p;
  p.valid = true;
  p.frame = "odom";
  p.position = {{0.1, 0.2, 0.3}};
  p.orientation = {{0.0, 0.0, std::sqrt(0.5), std::sqrt(0.5)}};
  return p;
}

// What the sink saw, with a wait for a count.
struct Sink {
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<std::uint32_t> scan_points;
  std::vector<StampedProbePose> poses;
  void operator()(const AcquiredImage& a) {
    std::lock_guard<std::mutex> l(mutex);
    scan_points.push_back(a.scan_point);
    poses.push_back(a.pose);
    cv.notify_all();
  }
  std::size_t count() {
    std::lock_guard<std::mutex> l(mutex);
    return scan_points.size();
  }
  bool waitFor(std::size_t n, double timeout) {
    std::unique_lock<std::mutex> l(mutex);
    return cv.wait_for(l, std::chrono::duration<double>(timeout), [&] { return scan_points.size() >= n; });
  }
};

AcquisitionWorkflow::Callbacks callbacks(Sink* sink, PoseProvider pose) {
  AcquisitionWorkflow::Callbacks c;
  c.pose = std::move(pose);
  c.sink = [sink](const AcquiredImage& a) { (*sink)(a); };
  return c;
}

template <typename F>
bool waitUntil(double timeout, F done) {
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout));
  while (!done()) {
    if (Clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

}  // namespace

TEST(StampedProbePose, PlacementIsTheRotatedProbeAxes) {
  const ProbePose p = knownPose().placement();
  EXPECT_DOUBLE_EQ(p.position[1], 0.2);
  EXPECT_NEAR(p.x_direction[0], 0.0, 1e-12);
  EXPECT_NEAR(p.x_direction[1], 1.0, 1e-12);
  EXPECT_NEAR(p.y_direction[0], -1.0, 1e-12);
  EXPECT_NEAR(p.y_direction[1], 0.0, 1e-12);
  const ProbePose unknown = StampedProbePose().placement();
  EXPECT_EQ(unknown.x_direction[0], 0.0);  // all zero: nothing to mistake for a pose
  EXPECT_EQ(unknown.position[0], 0.0);
}

TEST(AcquisitionWorkflow, FormsHandsOnAndStoresAFrameWithItsPose) {
  test::FakeInstrument instrument(kTestDir);
  Sink sink;
  std::vector<double> asked;  // stamps the pose provider was asked for
  AcquisitionWorkflow::Callbacks c = callbacks(&sink, [&](double stamp) {
    asked.push_back(stamp);
    return knownPose();
  });
  c.clock = [] { return 1000.0; };
  AcquisitionWorkflow workflow(options(instrument.port(), tempDir("snake_ut_workflow")), c);
  workflow.start();
  ASSERT_TRUE(workflow.waitForInstrument(10.0)) << workflow.session().last_error;
  const AcquisitionOutcome o = workflow.acquire(7, true);
  ASSERT_TRUE(o.success) << o.message;
  ASSERT_TRUE(o.image);
  // The stamp is the middle of the acquisition: 16 transmissions at 25 kHz after the request.
  ASSERT_EQ(asked.size(), 1u);
  EXPECT_NEAR(asked[0], 1000.0 + 0.5 * 16 / 25e3, 1e-9);
  EXPECT_DOUBLE_EQ(o.image->stamp, asked[0]);
  EXPECT_EQ(o.image->scan_point, 7u);
  EXPECT_TRUE(o.image->pose.valid);
  EXPECT_NEAR(o.image->result.peak.x, test::kFakeHole.x, 0.5e-3);
  EXPECT_NEAR(o.image->result.peak.z, test::kFakeHole.z - 0.5e-3, 0.5e-3);
  EXPECT_TRUE(o.image->result.gate.coupled) << o.image->result.gate.reason;
  ASSERT_EQ(sink.count(), 1u);
  EXPECT_EQ(sink.scan_points[0], 7u);
  EXPECT_EQ(sink.poses[0].frame, "odom");
  const WorkflowStatus st = workflow.status();
  EXPECT_EQ(st.frames, 1u);
  EXPECT_TRUE(st.pose_known);
  EXPECT_EQ(st.stored_frames, 1);
  ASSERT_NE(o.message.find("stored as frame 0 of " + st.storage_path), std::string::npos) << o.message;
  workflow.stop();  // closes the run file
  const MfmcReader reader(st.storage_path);
  ASSERT_EQ(reader.images(), 1);
  MfmcImageRecord rec;
  reader.readImage(0, &rec);
  EXPECT_TRUE(rec.pose_valid);
  EXPECT_EQ(rec.scan_point, 7u);
  EXPECT_NEAR(rec.pose.position[1], 0.2, 1e-12);
  EXPECT_NEAR(rec.pose.x_direction[1], 1.0, 1e-9);  // yaw 90 deg: probe x along odom y
}

TEST(AcquisitionWorkflow, AnUnknownPoseStillGivesTheImageAndSaysWhy) {
  test::FakeInstrument instrument(kTestDir);
  Sink sink;
  int calls = 0;
  AcquisitionWorkflow workflow(options(instrument.port(), tempDir("snake_ut_workflow_nopose")),
                               callbacks(&sink, [&](double) -> StampedProbePose {
                                 if (++calls == 1) throw std::runtime_error("tf: no odom <- probe");
                                 StampedProbePose p = knownPose();
                                 p.valid = false;  // a provider that says no but leaves fields set
                                 p.error = "extrapolation into the future";
                                 return p;
                               }));
  workflow.start();
  ASSERT_TRUE(workflow.waitForInstrument(10.0)) << workflow.session().last_error;
  const AcquisitionOutcome thrown = workflow.acquire(1, true);
  ASSERT_TRUE(thrown.success) << thrown.message;
  EXPECT_NE(thrown.message.find("probe pose unknown (tf: no odom <- probe)"), std::string::npos) << thrown.message;
  const AcquisitionOutcome refused = workflow.acquire(2, true);
  ASSERT_TRUE(refused.success) << refused.message;
  EXPECT_NE(refused.message.find("extrapolation into the future"), std::string::npos) << refused.message;
  ASSERT_TRUE(refused.image);
  EXPECT_FALSE(refused.image->pose.valid);
  EXPECT_EQ(refused.image->pose.frame, "");  // nothing of the refused pose is kept
  EXPECT_EQ(refused.image->pose.orientation[3], 0.0);
  EXPECT_FALSE(workflow.status().pose_known);
  const std::string path = workflow.status().storage_path;
  workflow.stop();
  const MfmcReader reader(path);
  ASSERT_EQ(reader.images(), 2);
  MfmcImageRecord rec;
  reader.readImage(1, &rec);
  EXPECT_FALSE(rec.pose_valid);
  EXPECT_EQ(rec.scan_point, 2u);
}

TEST(AcquisitionWorkflow, WithoutInstrumentFailsWithAMessage) {
  int port;
  {
    test::FakeInstrument gone(kTestDir);
    port = gone.port();
  }
  Sink sink;
  ImagingNodeOptions o = options(port, tempDir("snake_ut_workflow_none"));
  o.instrument.connect_timeout = 0.2;
  AcquisitionWorkflow workflow(o, callbacks(&sink, [](double) { return knownPose(); }));
  workflow.start();
  const AcquisitionOutcome out = workflow.acquire(0, true);
  EXPECT_FALSE(out.success);
  EXPECT_FALSE(out.image);
  EXPECT_NE(out.message.find("instrument not connected"), std::string::npos) << out.message;
  EXPECT_EQ(sink.count(), 0u);
  EXPECT_EQ(workflow.status().last_error, out.message);
  EXPECT_THROW(AcquisitionWorkflow(o, AcquisitionWorkflow::Callbacks{}), std::invalid_argument);
  o.acquisition.elements = 32;  // not the probe's 16
  EXPECT_THROW(AcquisitionWorkflow(o, callbacks(&sink, [](double) { return knownPose(); })),
               snake_common::OptionsError);
}

TEST(AcquisitionWorkflow, StreamsAtItsRateAndStopsWhenAsked) {
  test::FakeInstrument instrument(kTestDir);
  Sink sink;
  ImagingNodeOptions o = options(instrument.port(), tempDir("snake_ut_workflow_stream"));
  o.storage.enabled = false;
  AcquisitionWorkflow workflow(o, callbacks(&sink, [](double) { return knownPose(); }));
  workflow.start();
  ASSERT_TRUE(workflow.waitForInstrument(10.0)) << workflow.session().last_error;
  snake_common::Status s = workflow.startStream(50.0, false);  // above stream.max_rate (20 Hz)
  EXPECT_EQ(s.code(), snake_common::FaultCode::kOutOfRange);
  EXPECT_NE(s.message().find("stream.max_rate"), std::string::npos) << s.message();
  s = workflow.startStream(5.0, true);  // storage disabled
  EXPECT_EQ(s.code(), snake_common::FaultCode::kNotReady);
  EXPECT_FALSE(workflow.status().streaming);
  ASSERT_TRUE(workflow.startStream(10.0, false)) << "stream refused";
  EXPECT_TRUE(workflow.status().streaming);
  EXPECT_DOUBLE_EQ(workflow.status().stream_rate, 10.0);
  ASSERT_TRUE(sink.waitFor(5, 20.0)) << "streamed " << sink.count() << " frames";
  workflow.stopStream();
  EXPECT_FALSE(workflow.status().streaming);
  const std::size_t streamed = sink.count();
  // One frame on request after the stream: it is the only frame after stopStream() returned.
  const AcquisitionOutcome last = workflow.acquire(100, false);
  ASSERT_TRUE(last.success) << last.message;
  std::lock_guard<std::mutex> l(sink.mutex);
  ASSERT_EQ(sink.scan_points.size(), streamed + 1);
  for (std::size_t k = 0; k < streamed; ++k) EXPECT_EQ(sink.scan_points[k], k) << "streamed frame " << k;
  EXPECT_EQ(sink.scan_points.back(), 100u);
}

TEST(AcquisitionWorkflow, ReconnectsAfterTheInstrumentDrops) {
  test::FakeInstrument instrument(kTestDir);
  Sink sink;
  AcquisitionWorkflow workflow(options(instrument.port(), tempDir("snake_ut_workflow_drop")),
                               callbacks(&sink, [](double) { return knownPose(); }));
  workflow.start();
  ASSERT_TRUE(workflow.waitForInstrument(10.0)) << workflow.session().last_error;
  ASSERT_TRUE(workflow.acquire(0, false).success);
  instrument.drop();
  ASSERT_TRUE(waitUntil(5.0, [&] { return !instrument.holding(); }));
  // The next frame finds the link closed; the session reconnects and repeats the trigger: the scan point is kept.
  const AcquisitionOutcome o = workflow.acquire(1, false);
  ASSERT_TRUE(o.success) << o.message;
  EXPECT_EQ(instrument.sessions(), 2);
  EXPECT_EQ(sink.count(), 2u);
}

// ---- the instrument session's lifetime rules, client side ------------------------------------------------------

namespace {

// A session with the fake's 16 elements, retrying fast after a failure.
std::unique_ptr<InstrumentSession> sessionFor(int port) {
  InstrumentClient::Options c;
  c.port = static_cast<std::uint16_t>(port);
  c.client_name = "ut_imaging_test";
  ReconnectOptions rc;
  rc.initial_delay = 0.05;
  rc.max_delay = 0.1;
  AcquisitionConfig a;
  a.elements = 16;
  a.samples = 1600;
  return std::make_unique<InstrumentSession>(c, a, rc);
}

}  // namespace

TEST(InstrumentSessionLifetime, AnIdleSessionEndedByTheInstrumentIsReopenedOnlyWhenNeeded) {
  test::FakeInstrument instrument(kTestDir, 1.0);  // ends a session idle for 1 s
  const std::unique_ptr<InstrumentSession> owned = sessionFor(instrument.port());
  InstrumentSession& session = *owned;
  session.start();
  ASSERT_TRUE(session.waitConnected(10.0)) << session.state().last_error;
  // The instrument says why it ends the session; the session shows it released (not failed) soon after.
  ASSERT_TRUE(waitUntil(10.0, [&] { return session.state().released; }));
  SessionState s = session.state();
  EXPECT_FALSE(s.connected);
  EXPECT_EQ(s.failures, 0u);
  EXPECT_EQ(s.releases, 1u);
  EXPECT_NE(s.released_reason.find("idle_timeout"), std::string::npos) << s.released_reason;
  EXPECT_EQ(instrument.ended(), 1);
  // Released means it does not come back to hold the instrument while idle: no new session for 1 s (20 times the
  // reconnect delay it would use after a failure).
  std::this_thread::sleep_for(std::chrono::seconds(1));
  EXPECT_EQ(instrument.sessions(), 1);
  EXPECT_FALSE(instrument.holding());
  // A frame wanted: one new session (hello, configure), then the trigger.
  FmcFrameMessage frame;
  std::string why;
  ASSERT_TRUE(session.acquire(&frame, &why)) << why;
  EXPECT_EQ(frame.fmc.txCount(), 16);
  EXPECT_EQ(instrument.sessions(), 2);
  s = session.state();
  EXPECT_TRUE(s.connected);
  EXPECT_FALSE(s.released);
  EXPECT_EQ(s.failures, 0u);
  session.stop();
}

TEST(InstrumentSessionLifetime, ASessionTakenOverIsReleasedAndReopenedByTheNextFrame) {
  test::FakeInstrument instrument(kTestDir);
  const std::unique_ptr<InstrumentSession> owned = sessionFor(instrument.port());
  InstrumentSession& session = *owned;
  session.start();
  ASSERT_TRUE(session.waitConnected(10.0)) << session.state().last_error;
  instrument.takeOver();
  ASSERT_TRUE(waitUntil(10.0, [&] { return session.state().released; }));
  EXPECT_NE(session.state().released_reason.find("taken_over"), std::string::npos) << session.state().released_reason;
  EXPECT_EQ(session.state().failures, 0u);
  FmcFrameMessage frame;
  std::string why;
  ASSERT_TRUE(session.acquire(&frame, &why)) << why;
  EXPECT_EQ(instrument.sessions(), 2);
  session.stop();
}
