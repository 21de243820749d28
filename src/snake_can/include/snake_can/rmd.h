/**
 * @file rmd.h
 * @brief Codec of the MyActuator RMD-L CAN protocol V1.61 (SPEC section 7), SI units at the API.
 *
 * Transport: CAN 2.0A, 1 Mbit/s; the request to motor `id` (1..32) and its reply both use identifier
 * 0x140 + id; every frame has DLC 8; DATA[0] is the command. Multi-byte fields are little-endian.
 * Reserved bytes (written "--" below) are zero on encode and ignored on decode.
 *
 * | cmd  | request DATA[1..7]                               | reply DATA[1..7]                       |
 * |------|--------------------------------------------------|----------------------------------------|
 * | 0x80 | motor off: -- x7                                 | echo of the request                     |
 * | 0x81 | motor stop: -- x7                                | echo                                    |
 * | 0x88 | motor run: -- x7                                 | echo                                    |
 * | 0x19 | write current position to ROM as zero: -- x7     | -- x5, [6..7] encoder offset uint16     |
 * | 0x92 | read multi-turn angle: -- x7                     | [1..7] angle int64 (low 7 bytes, sign-  |
 * |      |                                                  | extended), 0.01 deg/LSB                 |
 * | 0x9A | read status 1 + error flags: -- x7               | STATUS1 (below)                         |
 * | 0x9B | clear error flags: -- x7                         | STATUS1                                 |
 * | 0x9C | read status 2: -- x7                             | STATUS2 (below)                         |
 * | 0xA2 | speed control: -- x3, [4..7] speed int32         | STATUS2                                 |
 * |      | 0.01 dps/LSB                                     |                                         |
 * | 0xA4 | absolute position with speed limit: --,          | STATUS2                                 |
 * |      | [2..3] max speed uint16 1 dps/LSB, [4..7] angle  |                                         |
 * |      | int32 0.01 deg/LSB                               |                                         |
 * | 0xA8 | incremental position with speed limit: --,       | STATUS2                                 |
 * |      | [2..3] max speed uint16 dps, [4..7] increment    |                                         |
 * |      | int32 0.01 deg/LSB                               |                                         |
 *
 * STATUS1: [1] temperature int8 degC, [2] --, [3..4] voltage uint16 0.1 V/LSB, [5..6] --, [7] error state:
 *   bit 0 low-voltage protection, bit 3 over-temperature protection (V1.61; the other bits are reserved by
 *   MyActuator). bit 7 is this project's emulator-only "encoder fault" flag: real V1.61 firmware leaves it 0,
 *   so a driver may treat any bit set as an error.
 * STATUS2: [1] temperature int8 degC, [2..3] torque current iq int16 -2048..2048 <-> -33..33 A,
 *   [4..5] speed int16 1 dps/LSB, [6..7] encoder uint16 0..16383 (14-bit single turn).
 *
 * Set-zero choice: V1.61 has 0x91 (write a given encoder value to ROM as zero), 0x19 (write the *current*
 * position to ROM as zero) and no RAM-only zero. This codec implements 0x19, the one that needs no prior encoder
 * read. Both write ROM (finite write cycles) and take effect only after the motor is power-cycled, so a
 * driver's "home" should normally store its own offset (read 0x92 and keep it) and use 0x19 only for
 * commissioning.
 *
 * Angles and speeds are those of the motor shaft as the firmware reports them (before any external gearhead).
 * API units: rad, rad/s, A, degC, V. Encoding rounds to the nearest LSB and throws std::out_of_range when a
 * value does not fit its field; decoding never throws: a malformed or unexpected frame becomes a
 * Decoded<>::reject with a reason.
 */
#pragma once

#include <snake_can/can_frame.h>
#include <snake_can/decoded.h>

#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <variant>

namespace snake_can {
namespace rmd {

constexpr uint32_t kBaseId = 0x140;  ///< CAN id = kBaseId + motor id
constexpr int kMinMotorId = 1;
constexpr int kMaxMotorId = 32;
constexpr int kIqRawMax = 2048;          ///< iq raw range -2048..2048
constexpr double kIqMaxAmps = 33.0;      ///< ... corresponds to -33..33 A
constexpr uint16_t kEncoderMax = 16383;  ///< 14-bit encoder

/** @brief Command bytes (DATA[0]). */
enum class Command : uint8_t {
  kWriteZeroToRom = 0x19,
  kMotorOff = 0x80,
  kMotorStop = 0x81,
  kMotorRun = 0x88,
  kReadMultiTurnAngle = 0x92,
  kReadStatus1 = 0x9A,
  kClearErrors = 0x9B,
  kReadStatus2 = 0x9C,
  kSpeedControl = 0xA2,
  kPositionAbsolute = 0xA4,
  kPositionIncrement = 0xA8,
};

/** @brief Name of a command ("position absolute", ...). */
const char* toString(Command c);
/** @brief True if @p byte is a command of this codec. */
bool isKnownCommand(uint8_t byte);

/** @brief CAN identifier of motor @p motor_id; throws std::out_of_range outside 1..32. */
uint32_t canId(int motor_id);

/** @brief Error-state bits of STATUS1 (DATA[7]). */
enum ErrorBits : uint8_t {
  kErrorLowVoltage = 1u << 0,
  kErrorOverTemperature = 1u << 3,
  kErrorEncoder = 1u << 7,  ///< emulator-only, see the file comment
};

/** @brief The error byte for messages, e.g. "0x9 (low voltage, over-temperature)". @param flags STATUS1 DATA[7] */
std::string describeErrorFlags(uint8_t flags);

/// s, one request + reply pair at 1 Mbit/s with worst-case stuffing (270 bits, bit_timing.h): what a driver budgets
/// per exchange when it decides how many requests still fit before its cycle deadline.
constexpr double kPairTimeWorstCase = 270e-6;

// ---- requests ---------------------------------------------------------------------------------------------

/** @brief A request with no parameters (0x80, 0x81, 0x88, 0x19, 0x92, 0x9A, 0x9B, 0x9C). */
struct Simple {
  Command command = Command::kReadStatus2;
};
/** @brief 0xA4: move to @p angle_rad (multi-turn, motor shaft) at no more than @p max_speed_rad_s. */
struct PositionAbsolute {
  double angle_rad = 0.0;
  double max_speed_rad_s = 0.0;  ///< >= 0; 1 dps resolution, at most 65535 dps
};
/** @brief 0xA8: move by @p delta_rad at no more than @p max_speed_rad_s. */
struct PositionIncrement {
  double delta_rad = 0.0;
  double max_speed_rad_s = 0.0;
};
/** @brief 0xA2: run at @p speed_rad_s (0.01 dps resolution). */
struct SpeedControl {
  double speed_rad_s = 0.0;
};

/** @brief One request to one motor. */
struct Request {
  int motor_id = 1;
  std::variant<Simple, PositionAbsolute, PositionIncrement, SpeedControl> body;
  /** @brief The command byte of the body. */
  Command command() const;
};

/** @brief Convenience constructors. */
Request simpleRequest(int motor_id, Command command);
Request positionAbsolute(int motor_id, double angle_rad, double max_speed_rad_s);
Request positionIncrement(int motor_id, double delta_rad, double max_speed_rad_s);
Request speedControl(int motor_id, double speed_rad_s);

/**
 * @brief Encodes a request.
 * @throws std::out_of_range for a bad motor id or a value that does not fit its field;
 *         std::invalid_argument for a Simple body carrying a parameterised command
 */
Frame encodeRequest(const Request& request);
/** @brief Decodes a request (what a motor receives); rejects wrong id range, DLC, format or command. */
Decoded<Request> decodeRequest(const Frame& frame);

// ---- replies ----------------------------------------------------------------------------------------------

/** @brief Reply to 0x80 / 0x81 / 0x88: the firmware echoes the request. */
struct Echo {
  Command command = Command::kMotorRun;
};
/** @brief STATUS1, reply to 0x9A and 0x9B. */
struct Status1 {
  Command command = Command::kReadStatus1;  ///< 0x9A or 0x9B
  double temperature_c = 0.0;               ///< 1 degC resolution, -128..127
  double voltage_v = 0.0;                   ///< 0.1 V resolution
  uint8_t error_state = 0;                  ///< ErrorBits
  bool lowVoltage() const { return error_state & kErrorLowVoltage; }
  bool overTemperature() const { return error_state & kErrorOverTemperature; }
  bool encoderError() const { return error_state & kErrorEncoder; }
};
/** @brief STATUS2, reply to 0x9C, 0xA2, 0xA4, 0xA8. */
struct Status2 {
  Command command = Command::kReadStatus2;
  double temperature_c = 0.0;  ///< 1 degC resolution
  double current_a = 0.0;      ///< torque current, 33/2048 A resolution, -33..33 A
  double speed_rad_s = 0.0;    ///< 1 dps resolution
  uint16_t encoder = 0;        ///< 0..16383
};
/** @brief Reply to 0x92. */
struct MultiTurnAngle {
  double angle_rad = 0.0;  ///< 0.01 deg resolution, 56-bit signed range
};
/** @brief Reply to 0x19. */
struct ZeroWritten {
  uint16_t encoder_offset = 0;  ///< the encoder value now stored as zero
};

/** @brief One reply from one motor. */
struct Reply {
  int motor_id = 1;
  std::variant<Echo, Status1, Status2, MultiTurnAngle, ZeroWritten> body;
  /** @brief The command byte this reply answers. */
  Command command() const;
};

/**
 * @brief Encodes a reply (what the emulated firmware sends).
 * @throws std::out_of_range for a bad motor id or value; std::invalid_argument for a body that cannot answer
 *         its command (e.g. Status2 with command 0x9A)
 */
Frame encodeReply(const Reply& reply);
/** @brief Decodes any well-formed reply; rejects wrong id range, DLC, format, command or out-of-range fields. */
Decoded<Reply> decodeReply(const Frame& frame);
/**
 * @brief Decodes a reply and checks it answers @p sent: same motor, and the command that answers sent's.
 * @return kUnexpectedReply when it is a well-formed reply to something else
 */
Decoded<Reply> decodeReplyTo(const Frame& frame, const Request& sent);

/**
 * @brief Matches replies with the requests still outstanding, per motor, in order.
 *
 * The firmware answers each request once, in order. A reply that answers no outstanding request is rejected
 * (kUnexpectedReply); one that answers a later request than the oldest outstanding marks the older ones lost.
 */
class ReplyMatcher {
 public:
  /** @brief Records that @p request was sent. */
  void sent(const Request& request);
  /** @brief Decodes @p frame and pairs it with its request; rejects what answers nothing outstanding. */
  Decoded<Reply> match(const Frame& frame);
  /** @brief Outstanding requests of @p motor_id. */
  size_t outstanding(int motor_id) const;
  /** @brief Requests found lost (skipped by a later reply) since construction. */
  size_t lost() const { return lost_; }
  /** @brief Forgets the outstanding requests of @p motor_id (after a timeout), or of every motor. */
  void clear(int motor_id);
  void clearAll() { pending_.clear(); }

 private:
  std::map<int, std::deque<Command>> pending_;
  size_t lost_ = 0;
};

}  // namespace rmd
}  // namespace snake_can
