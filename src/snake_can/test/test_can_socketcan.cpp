// The SocketCAN backend needs a kernel with AF_CAN and a (v)can interface; it skips, saying why, without.
#include <snake_can/frame_socket_bus.h>

#include <gtest/gtest.h>

using namespace snake_can;

namespace {

/** Opens socketcan://IFACE or explains why it cannot (in @p why). */
std::unique_ptr<CanBus> tryOpen(const std::string& iface, std::string& why) {
  try {
    return openCanBus("socketcan://" + iface);
  } catch (const CanError& e) {
    if (e.status() == CanStatus::kUnsupported) {
      why = std::string(
                "AF_CAN is missing from this kernel (socket(PF_CAN, SOCK_RAW, CAN_RAW) failed with "
                "EAFNOSUPPORT), so SocketCAN cannot be tested here: ") +
            e.what();
    } else {
      why = std::string("no CAN interface '") + iface + "' (create one with: ip link add dev " + iface +
            " type vcan && ip link set up " + iface + "): " + e.what();
    }
    return nullptr;
  }
}

}  // namespace

TEST(SocketCan, ReportsMissingAfCanAsUnsupported) {
  try {
    SocketCanBus bus("vcan0");
    SUCCEED() << "AF_CAN and vcan0 present";
  } catch (const CanError& e) {
    // Whatever the machine lacks, the error is typed and says what is missing.
    EXPECT_TRUE(e.status() == CanStatus::kUnsupported || e.status() == CanStatus::kIoError) << e.what();
    if (e.status() == CanStatus::kUnsupported) {
      EXPECT_NE(std::string(e.what()).find("AF_CAN"), std::string::npos) << e.what();
    }
  }
}

TEST(SocketCan, LoopbackOnVcan) {
  std::string why;
  auto a = tryOpen("vcan0", why);
  if (!a) GTEST_SKIP() << why;
  auto b = tryOpen("vcan0", why);
  ASSERT_TRUE(b) << why;
  b->setFilters({{0x141, CAN_SFF_MASK}});
  a->write(makeFrame(0x142, {1}));
  a->write(makeFrame(0x141, {0xA4, 1, 2}));
  Frame f;
  ASSERT_EQ(b->read(f, std::chrono::milliseconds(200)), CanStatus::kOk);
  EXPECT_TRUE(sameFrame(f, makeFrame(0x141, {0xA4, 1, 2})));
  EXPECT_EQ(a->read(f, std::chrono::milliseconds(20)), CanStatus::kTimeout);  // own frames are off by default
}
