/**
 * @file brake.h
 * @brief Codec of the arm's brake controller (a project design; it shares the motor bus).
 *
 * The 25 power-off brakes (WSB-1.5N: engaged when unpowered) of motors 1..25 hang on one controller board.
 * Identifiers, chosen below every RMD-L id (0x141..0x160) so a brake command wins arbitration against any
 * motor traffic:
 *  - 0x120 command, host -> controller, DLC 8
 *  - 0x121 status,  controller -> host, DLC 8, one per command
 *
 * Command DATA: [0] command, [1..4] uint32 little-endian mask (bit i-1 = brake of motor i; bits 25..31
 * must be 0), [5..6] 0, [7] sequence number (echoed in the status).
 *   0x01 SET: engage every brake whose bit is 1, release every brake whose bit is 0;
 *   0x02 READ: report only (mask must be 0).
 * Status DATA: [0] the command answered, [1..4] uint32 mask of brakes *holding* now (a brake counts as
 * holding until its release has completed, and only once its engagement has completed), [5] flags:
 * bit 0 a transition is in progress, bit 1 supply fault (all brakes dropped in), [6] 0, [7] sequence echo.
 * Power-up state: all 25 brakes engaged.
 */
#pragma once

#include <snake_can/can_frame.h>
#include <snake_can/decoded.h>

#include <cstdint>

namespace snake_can {
namespace brake {

constexpr uint32_t kCommandId = 0x120;
constexpr uint32_t kStatusId = 0x121;
constexpr int kBrakeCount = 25;
constexpr uint32_t kAllBrakes = (1u << kBrakeCount) - 1u;

/** @brief Command byte. */
enum class Command : uint8_t { kSet = 0x01, kRead = 0x02 };

/** @brief Status flag bits (DATA[5]). */
enum Flags : uint8_t { kFlagInTransition = 1u << 0, kFlagSupplyFault = 1u << 1 };

/** @brief Bit of motor @p motor_id (1..25) in a mask; throws std::out_of_range. */
uint32_t bit(int motor_id);

/** @brief A command to the controller. */
struct Request {
  Command command = Command::kRead;
  uint32_t engage_mask = 0;  ///< kSet: 1 = engage, 0 = release
  uint8_t sequence = 0;
};

/** @brief The controller's status. */
struct Status {
  Command command = Command::kRead;
  uint32_t holding_mask = 0;  ///< brakes holding now
  uint8_t flags = 0;          ///< Flags
  uint8_t sequence = 0;
  bool holding(int motor_id) const { return holding_mask & bit(motor_id); }
  bool inTransition() const { return flags & kFlagInTransition; }
  bool supplyFault() const { return flags & kFlagSupplyFault; }
};

/** @brief Encodes a command; throws std::out_of_range for mask bits above brake 25 or a READ with a mask. */
Frame encodeRequest(const Request& r);
/** @brief Decodes a command (controller side); rejects wrong id, format, DLC, command, reserved mask bits. */
Decoded<Request> decodeRequest(const Frame& f);
/** @brief Encodes a status; throws std::out_of_range for mask bits above brake 25 or unknown flags. */
Frame encodeStatus(const Status& s);
/** @brief Decodes a status (host side); rejects wrong id, format, DLC, command, reserved bits. */
Decoded<Status> decodeStatus(const Frame& f);
/** @brief Decodes a status and checks it answers @p sent (command and sequence). */
Decoded<Status> decodeStatusTo(const Frame& f, const Request& sent);

}  // namespace brake
}  // namespace snake_can
