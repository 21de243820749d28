/**
 * @file bit_timing.h
 * @brief Bit length of classic CAN frames on the wire, from the real bits (CRC-15 and bit stuffing).
 *
 * A CAN 2.0A data frame is, in transmission order:
 *   SOF(1) ID(11) RTR(1) IDE(1) r0(1) DLC(4) DATA(8*n) CRC(15)          -- 34 + 8n bits, bit-stuffed
 *   CRC-delimiter(1) ACK-slot(1) ACK-delimiter(1) EOF(7)                 -- 10 bits, never stuffed
 *   interframe space (3 bits of intermission) before the next frame may start.
 * A 2.0B (29-bit) frame has SOF(1) BASE-ID(11) SRR(1) IDE(1) EXT-ID(18) RTR(1) r1(1) r0(1) DLC(4) DATA CRC(15):
 *   54 + 8n stuffed bits. A remote frame carries no data bits whatever its DLC.
 * After five equal consecutive bits in the stuffed region the transmitter inserts one complementary bit,
 * which itself counts towards the next run. Worst case: floor((g + 8n - 1) / 4) stuff bits, g = 34 or 54.
 *
 * So an 8-byte 2.0A frame is 34 + 64 + 10 + 3 = 111 bits without stuffing and 111 + 24 = 135 bits in the
 * worst case; a request + reply pair is 222..270 bits (SPEC section 7 quotes 228..270).
 */
#pragma once

#include <snake_can/can_frame.h>

#include <cstdint>
#include <vector>

namespace snake_can {

/** @brief Number of intermission bits counted after each frame. */
constexpr int kInterframeBits = 3;

/** @brief How stuff bits are counted. */
enum class Stuffing {
  kNone,       ///< no stuff bits (lower bound)
  kActual,     ///< the stuff bits this very frame needs, from its real bit sequence and CRC
  kWorstCase,  ///< the maximum any frame of this length and format can need
};

/** @brief CRC-15/CAN (polynomial 0x4599, initial value 0) of a bit sequence (one bit per element, 0/1). */
uint16_t crc15(const std::vector<uint8_t>& bits);

/** @brief The unstuffed bits from SOF to the last CRC bit, in transmission order (one bit per element). */
std::vector<uint8_t> stuffedRegionBits(const Frame& f);

/** @brief Stuff bits a transmitter inserts into @p bits (SOF..CRC). */
int countStuffBits(const std::vector<uint8_t>& bits);

/**
 * @brief Bits the frame occupies on the bus, including the 3-bit interframe space.
 * @param f data or remote frame (error frames are not transmitted as frames: throws CanError(kInvalidArgument))
 * @param stuffing how to count stuff bits
 */
int frameBitLength(const Frame& f, Stuffing stuffing = Stuffing::kActual);

/** @brief Seconds the frame occupies the bus at @p bitrate bit/s (frameBitLength / bitrate). */
double frameDuration(const Frame& f, double bitrate, Stuffing stuffing = Stuffing::kActual);

/**
 * @brief Arbitration priority key: a lower key wins arbitration.
 *
 * Built from the arbitration-field bits as they appear on the wire (base id, RTR/SRR, IDE, extended id,
 * RTR), dominant 0 winning, so a 2.0A data frame beats a remote frame and any 2.0B frame of the same base id.
 */
uint64_t arbitrationKey(const Frame& f);

}  // namespace snake_can
