// rostest of sim_instrument (test/instrument/sim_instrument.test): the node comes up, a client connects, configures
// and triggers frames synthesised from the probe pose in tf; a second client is refused; garbage gets an error and
// the server keeps serving; ~drop_connection closes the session and the client reconnects.
#include <snake_ut/instrument_client.h>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <string>

namespace {

std::uint16_t g_port = 0;

snake_ut::InstrumentClient::Options options(const std::string& name) {
  snake_ut::InstrumentClient::Options o;
  o.port = g_port;
  o.client_name = name;
  o.io_timeout = 10.0;  // a 64-element frame is synthesised on a shared CI core
  return o;
}

snake_ut::AcquisitionConfig acquisition() {
  snake_ut::AcquisitionConfig c;
  c.elements = 16;
  c.samples = 1024;
  return c;
}

}  // namespace

TEST(SimInstrumentNode, ConfigureAndTrigger) {
  snake_ut::InstrumentClient client(options("rostest"));
  client.connect();
  EXPECT_EQ(client.info().model, "snake_sim FMC emulator");
  client.configure(acquisition());
  const snake_ut::FmcFrameMessage f = client.trigger();
  ASSERT_EQ(f.fmc.txCount(), 16);
  ASSERT_EQ(f.fmc.sampleCount(), 1024);
  // The probe sits on the plate: the wedge/steel interface and the back wall echo well above the noise.
  double peak = 0.0;
  for (int t = 0; t < f.fmc.sampleCount(); ++t) {
    peak = std::max(peak, std::abs(static_cast<double>(f.fmc.sample(8, 8, t))));
  }
  EXPECT_GT(peak, 0.05);
  const snake_ut::InstrumentStatus s = client.status();
  EXPECT_EQ(s.frames_sent, 1u);
  EXPECT_TRUE(s.configured);
}

TEST(SimInstrumentNode, SecondClientRefused) {
  snake_ut::InstrumentClient first(options("first"));
  first.connect();
  snake_ut::InstrumentClient second(options("second"));
  try {
    second.connect();
    ADD_FAILURE() << "second client accepted";
  } catch (const snake_ut::InstrumentError& e) {
    EXPECT_EQ(e.kind(), snake_ut::InstrumentErrorKind::kRefused) << e.what();
    EXPECT_EQ(e.remoteCode(), snake_ut::ProtocolErrorCode::kBusy);
  }
  EXPECT_NO_THROW(first.status());
}

TEST(SimInstrumentNode, GarbageGetsAnErrorServerKeepsServing) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(g_port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  const std::string junk = "this is not the instrument protocol\n";
  ASSERT_EQ(::send(fd, junk.data(), junk.size(), MSG_NOSIGNAL), static_cast<ssize_t>(junk.size()));
  snake_ut::StreamParser parser(snake_ut::StreamDirection::kToHost);
  std::optional<snake_ut::ParseEvent> event;
  for (int i = 0; i < 50 && !event; ++i) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    std::uint8_t buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    ASSERT_GT(n, 0);
    parser.feed(buf, static_cast<std::size_t>(n));
    event = parser.next();
  }
  ASSERT_TRUE(event && event->message);
  EXPECT_EQ(event->message->header.type, snake_ut::MessageType::kError);
  EXPECT_EQ(snake_ut::decodeError(event->message->payload).code, snake_ut::ProtocolErrorCode::kBadMagic);
  ::close(fd);
  ros::Duration(0.2).sleep();
  snake_ut::InstrumentClient client(options("after_garbage"));
  client.connect();
  client.configure(acquisition());
  EXPECT_NO_THROW(client.trigger());
}

TEST(SimInstrumentNode, DropConnectionServiceAndReconnect) {
  snake_ut::InstrumentClient client(options("reconnect"));
  client.connect();
  ros::NodeHandle nh;
  ASSERT_TRUE(ros::service::waitForService("/sim_instrument/drop_connection", ros::Duration(10.0)));
  std_srvs::Trigger srv;
  ASSERT_TRUE(ros::service::call("/sim_instrument/drop_connection", srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;
  try {
    client.status();
    ADD_FAILURE() << "status after the drop";
  } catch (const snake_ut::InstrumentError& e) {
    EXPECT_EQ(e.kind(), snake_ut::InstrumentErrorKind::kClosed) << e.what();
  }
  EXPECT_FALSE(client.connected());
  client.connect();
  EXPECT_NO_THROW(client.status());
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_sim_instrument_node");
  ros::NodeHandle nh;
  int port = 0;
  for (int i = 0; i < 300 && !nh.getParam("/sim_instrument/bound_port", port); ++i) ros::Duration(0.1).sleep();
  if (port <= 0) {
    ADD_FAILURE() << "sim_instrument never published ~bound_port";
    return 1;
  }
  g_port = static_cast<std::uint16_t>(port);
  // The frames are synthesised from the true probe pose: wait until it is in tf (the static publisher may start
  // after the instrument) rather than let the first trigger race it.
  tf2_ros::Buffer tf_buffer;
  tf2_ros::TransformListener tf_listener(tf_buffer);
  std::string why;
  if (!tf_buffer.canTransform("odom", "sim/probe", ros::Time(0), ros::Duration(30.0), &why)) {
    ADD_FAILURE() << "no true probe pose odom -> sim/probe in tf: " << why;
    return 1;
  }
  return RUN_ALL_TESTS();
}
