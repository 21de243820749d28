// CAN 2.0 bit-length model against frames worked out by hand.
#include <snake_can/bit_timing.h>
#include <snake_can/can_error.h>
#include <snake_can/rmd.h>

#include <gtest/gtest.h>

using namespace snake_can;

// Frame 000#  (id 0x000, DLC 0): SOF, 11 id bits, RTR, IDE, r0 and 4 DLC bits are all dominant: 19 zeros.
// The CRC-15 of zeros with initial value 0 is 0, so the stuffed region SOF..CRC is 34 zeros. A stuff bit
// follows every fifth equal bit and starts the next run, so (stuff bits in brackets):
//   00000[1]00000[1]00000[1]00000[1]00000[1]00000[1]0000     -> 6 stuff bits
// Total = 34 + 6 + CRC delimiter 1 + ACK 2 + EOF 7 + interframe 3 = 53 bits.
TEST(BitTiming, AllDominantEmptyFrame) {
  const Frame f = makeFrame(0x000, {});
  const auto bits = stuffedRegionBits(f);
  ASSERT_EQ(bits.size(), 34u);
  for (auto b : bits) EXPECT_EQ(b, 0);
  EXPECT_EQ(countStuffBits(bits), 6);
  EXPECT_EQ(frameBitLength(f), 53);
  EXPECT_EQ(frameBitLength(f, Stuffing::kNone), 47);           // 34 + 13
  EXPECT_EQ(frameBitLength(f, Stuffing::kWorstCase), 47 + 8);  // floor((34 - 1) / 4) = 8
}

// RMD 0xA4 request to motor 1: 141#A400320010270000 (50 dps, 100.00 deg).
// Stuffed region, 34 + 64 = 98 bits: SOF 0 | id 00101000001 | RTR 0 IDE 0 r0 0 | DLC 1000 | data | CRC.
// CRC-15 (poly 0x4599) of the 83 bits before it = 0x0F5D = 000111101011101.  With stuff bits in brackets:
//   00010100000[1]1000100010100100000[1]00000[1]001100100000[1]00000[1]00100000[1]
//   010011100000[1]00000[1]00000[1]0000111101011101                                 -> 9 stuff bits
// Total = 98 + 9 + 13 = 120 bits; no stuffing 111; worst case 111 + floor(97 / 4) = 135.
TEST(BitTiming, RmdPositionRequest) {
  const Frame f = makeFrame(0x141, {0xA4, 0x00, 0x32, 0x00, 0x10, 0x27, 0x00, 0x00});
  auto bits = stuffedRegionBits(f);
  ASSERT_EQ(bits.size(), 98u);
  const std::vector<uint8_t> head(bits.begin(), bits.end() - 15);
  EXPECT_EQ(crc15(head), 0x0F5D);
  EXPECT_EQ(countStuffBits(bits), 9);
  EXPECT_EQ(frameBitLength(f), 120);
  EXPECT_EQ(frameBitLength(f, Stuffing::kNone), 111);
  EXPECT_EQ(frameBitLength(f, Stuffing::kWorstCase), 135);
  EXPECT_DOUBLE_EQ(frameDuration(f, 1e6), 120e-6);
  // SPEC section 7: one request + reply per motor is 222 (our count; SPEC rounds to 228) .. 270 bits.
  EXPECT_EQ(2 * frameBitLength(f, Stuffing::kWorstCase), 270);
  EXPECT_DOUBLE_EQ(rmd::kPairTimeWorstCase, 2 * frameBitLength(f, Stuffing::kWorstCase) / 1e6);  // drivers' budget
}

// 7FF#FFFFFFFFFFFFFFFF: SOF 0, then 11 recessive id bits, RTR/IDE/r0 dominant, DLC 1000, 64 ones.
// CRC = 0x4C89 = 100110010001001.  Stuffed:
//   011111[0]11111[0]1000100011111[0]11111[0] ... (13 runs of 5 ones inside the data) ... 00110010001001
// 15 stuff bits in all: 98 + 15 + 13 = 126.
TEST(BitTiming, AllRecessiveFrame) {
  const Frame f = makeFrame(0x7FF, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF});
  const auto bits = stuffedRegionBits(f);
  EXPECT_EQ(crc15(std::vector<uint8_t>(bits.begin(), bits.end() - 15)), 0x4C89);
  EXPECT_EQ(frameBitLength(f), 126);
}

// Brake command 120#0100000000000005 ... and a status 121#0100000000000005: CRC 0x581E, 13 stuff bits, 124 bits.
TEST(BitTiming, BrakeStatusFrame) {
  const Frame f = makeFrame(0x121, {0x01, 0, 0, 0, 0, 0, 0, 0x05});
  EXPECT_EQ(frameBitLength(f), 124);
}

TEST(BitTiming, RemoteAndExtendedFrames) {
  Frame r = makeFrame(0x123, {});
  r.can_id |= CAN_RTR_FLAG;
  r.can_dlc = 8;  // a remote frame's DLC requests 8 bytes but carries none
  EXPECT_EQ(frameBitLength(r, Stuffing::kNone), 47);
  EXPECT_EQ(stuffedRegionBits(r).size(), 34u);
  const Frame e = makeFrame(0x1ABCDEF, {1, 2, 3, 4, 5, 6, 7, 8}, true);
  EXPECT_EQ(stuffedRegionBits(e).size(), 54u + 64u);
  EXPECT_EQ(frameBitLength(e, Stuffing::kNone), 54 + 64 + 13);
  EXPECT_EQ(frameBitLength(e, Stuffing::kWorstCase), 54 + 64 + 13 + (54 + 64 - 1) / 4);
  const int actual = frameBitLength(e);
  EXPECT_GE(actual, frameBitLength(e, Stuffing::kNone));
  EXPECT_LE(actual, frameBitLength(e, Stuffing::kWorstCase));
}

TEST(BitTiming, StuffBitsNeverExceedWorstCase) {
  for (uint32_t id = 0; id <= 0x7FF; id += 37) {
    for (int dlc = 0; dlc <= 8; ++dlc) {
      uint8_t data[8];
      for (int i = 0; i < 8; ++i) data[i] = static_cast<uint8_t>((id * 31 + i * 97) & (i % 2 ? 0xFF : 0x0F));
      const Frame f = makeFrame(id, data, static_cast<uint8_t>(dlc));
      EXPECT_LE(frameBitLength(f), frameBitLength(f, Stuffing::kWorstCase)) << toString(f);
      EXPECT_GE(frameBitLength(f), frameBitLength(f, Stuffing::kNone)) << toString(f);
    }
  }
}

TEST(BitTiming, ArbitrationFollowsTheWire) {
  const Frame a = makeFrame(0x100, {});
  const Frame b = makeFrame(0x101, {});
  Frame remote = a;
  remote.can_id |= CAN_RTR_FLAG;
  const Frame ext = makeFrame(0x100u << 18, {}, true);  // same base id, extended
  EXPECT_LT(arbitrationKey(a), arbitrationKey(b));
  EXPECT_LT(arbitrationKey(a), arbitrationKey(remote));    // data beats remote
  EXPECT_LT(arbitrationKey(remote), arbitrationKey(ext));  // IDE dominant beats extended
  EXPECT_LT(arbitrationKey(ext), arbitrationKey(b));       // the base id decides first
}

TEST(BitTiming, ErrorFrameHasNoBitLength) { EXPECT_THROW(frameBitLength(makeBusOffFrame()), CanError); }
