#include <snake_can/bit_timing.h>

#include <snake_can/can_error.h>

namespace snake_can {
namespace {

void pushBits(std::vector<uint8_t>& bits, uint32_t value, int count) {
  for (int i = count - 1; i >= 0; --i) bits.push_back(static_cast<uint8_t>((value >> i) & 1u));
}

void checkTransmittable(const Frame& f) {
  if (isErrorFrame(f)) throw CanError(CanStatus::kInvalidArgument, "an error frame has no bit length on the bus");
  if (f.can_dlc > CAN_MAX_DLEN) throw CanError(CanStatus::kInvalidArgument, "DLC above 8: " + toString(f));
}

}  // namespace

uint16_t crc15(const std::vector<uint8_t>& bits) {
  uint16_t crc = 0;
  for (uint8_t bit : bits) {
    const bool crc_next = (bit != 0) ^ ((crc >> 14) & 1u);
    crc = static_cast<uint16_t>((crc << 1) & 0x7FFFu);
    if (crc_next) crc ^= 0x4599u;
  }
  return crc;
}

std::vector<uint8_t> stuffedRegionBits(const Frame& f) {
  checkTransmittable(f);
  std::vector<uint8_t> bits;
  bits.reserve(54 + 64 + 15);
  const bool rtr = isRemote(f);
  bits.push_back(0);  // SOF, dominant
  if (isExtended(f)) {
    const uint32_t id = frameId(f);
    pushBits(bits, id >> 18, 11);  // base identifier
    bits.push_back(1);             // SRR, recessive
    bits.push_back(1);             // IDE, recessive: extended format
    pushBits(bits, id & 0x3FFFFu, 18);
    bits.push_back(rtr ? 1 : 0);
    bits.push_back(0);  // r1
    bits.push_back(0);  // r0
  } else {
    pushBits(bits, frameId(f), 11);
    bits.push_back(rtr ? 1 : 0);
    bits.push_back(0);  // IDE, dominant: standard format
    bits.push_back(0);  // r0
  }
  pushBits(bits, f.can_dlc, 4);
  if (!rtr) {
    for (int i = 0; i < f.can_dlc; ++i) pushBits(bits, f.data[i], 8);
  }
  pushBits(bits, crc15(bits), 15);
  return bits;
}

int countStuffBits(const std::vector<uint8_t>& bits) {
  int stuffed = 0;
  int run = 0;
  int last = -1;
  for (uint8_t b : bits) {
    if (b == last) {
      ++run;
    } else {
      last = b;
      run = 1;
    }
    if (run == 5) {
      // The inserted complementary bit starts a new run of length one.
      ++stuffed;
      last = !b;
      run = 1;
    }
  }
  return stuffed;
}

int frameBitLength(const Frame& f, Stuffing stuffing) {
  checkTransmittable(f);
  const int data_bits = isRemote(f) ? 0 : 8 * f.can_dlc;
  const int g = isExtended(f) ? 54 : 34;
  const int stuffed_region = g + data_bits;
  int stuff = 0;
  switch (stuffing) {
    case Stuffing::kNone: stuff = 0; break;
    case Stuffing::kWorstCase: stuff = (stuffed_region - 1) / 4; break;
    case Stuffing::kActual: stuff = countStuffBits(stuffedRegionBits(f)); break;
  }
  return stuffed_region + stuff + 10 + kInterframeBits;
}

double frameDuration(const Frame& f, double bitrate, Stuffing stuffing) {
  return frameBitLength(f, stuffing) / bitrate;
}

uint64_t arbitrationKey(const Frame& f) {
  // 32 arbitration bits: base(11) RTR|SRR(1) IDE(1) ext(18) RTR(1); the MSB goes first on the wire.
  const uint32_t id = frameId(f);
  const uint64_t rtr = isRemote(f) ? 1 : 0;
  if (isExtended(f)) {
    return (static_cast<uint64_t>(id >> 18) << 21) | (1ull << 20) | (1ull << 19) |
           (static_cast<uint64_t>(id & 0x3FFFFu) << 1) | rtr;
  }
  return (static_cast<uint64_t>(id) << 21) | (rtr << 20);
}

}  // namespace snake_can
