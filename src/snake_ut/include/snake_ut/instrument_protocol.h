/**
 * @file instrument_protocol.h
 * @brief Binary protocol between the host and the phased-array instrument (real module or emulator): framing,
 *        typed messages, limits, little-endian codec and the stream parser.
 *
 * Every message is a 20-byte header followed by the payload; all integers are little-endian, doubles are IEEE-754
 * binary64 sent as their little-endian 64-bit pattern:
 * @code
 *   offset size field
 *        0    4 magic           0x54554E53 (the bytes "SNUT")
 *        4    2 version         kInstrumentProtocolVersion
 *        6    2 type            MessageType
 *        8    4 request_id      chosen by the host; a reply carries the id of its request (0: unsolicited)
 *       12    4 payload_length  bytes after the header, <= maxPayload(type)
 *       16    4 payload_crc     CRC-32 (IEEE 802.3, reflected 0xEDB88320) of the payload bytes
 * @endcode
 * Strings are u16 length + bytes (no terminator), each with its own limit. The full layout of every payload,
 * the error codes and the version policy are in src/snake_sim/README.md.
 *
 * Session lifetime (version 2). One session per TCP connection and one session at a time; a session starts with
 * hello and lasts until either side closes the connection. Idle means: no request received from the host since the
 * instrument's last reply (or since hello).
 * - Idle timeout: the instrument closes a session idle for its idle timeout (the emulator: idle_timeout_s, 60 s),
 *   first sending error idle_timeout (request id 0, the text says how long it was idle).
 * - Takeover: a hello on a new connection while a session is open takes the instrument over when that session has
 *   been idle for more than the takeover time (the emulator: takeover_idle_s, 10 s): the holder gets error
 *   taken_over (request id 0, the text names the newcomer) and is closed, the newcomer gets info. Otherwise the
 *   newcomer gets error busy (naming the holder, how long it has been idle and the takeover time) and is closed;
 *   so does a new connection that sends no hello within the message timeout.
 * - The host: a session closed with idle_timeout or taken_over is lost, not failed (InstrumentErrorKind::kClosed
 *   with that remote code). The host opens a new one (connect, hello, configure) when it needs the instrument
 *   again; it must not reconnect at once only to hold the instrument while idle.
 */
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "snake_ut/fmc.h"

namespace snake_ut {

/** @brief Protocol version spoken by this library (header field `version`). */
constexpr std::uint16_t kInstrumentProtocolVersion = 2;
/** @brief Header magic: the bytes 'S' 'N' 'U' 'T' read as a little-endian u32. */
constexpr std::uint32_t kInstrumentMagic = 0x54554E53u;
/** @brief Header size in bytes. */
constexpr std::size_t kInstrumentHeaderSize = 20;
/** @brief Payload limit of every message but fmc_frame (bytes). */
constexpr std::uint32_t kMaxControlPayload = 4096;
/** @brief Most elements an aperture may have (the module's channel count). */
constexpr std::uint16_t kMaxElements = 128;
/** @brief Most samples per A-scan. */
constexpr std::uint32_t kMaxSamplesPerAscan = 16384;
/** @brief Most samples in one FMC frame (elements^2 x samples): 128 x 128 x 2048 = 32 Mi samples, 64 MiB. */
constexpr std::uint64_t kMaxFrameSamples = 128ull * 128ull * 2048ull;
/** @brief Size of the fmc_frame payload before the samples (bytes). */
constexpr std::uint32_t kFmcFrameFixedSize = 48;
/** @brief Payload limit of an fmc_frame message (bytes). */
constexpr std::uint32_t kMaxFramePayload = kFmcFrameFixedSize + static_cast<std::uint32_t>(2 * kMaxFrameSamples);
/** @brief Limit of the identification strings (model, serial, firmware, client name), bytes. */
constexpr std::size_t kMaxNameLength = 64;
/** @brief Limit of an error text or a status state, bytes. */
constexpr std::size_t kMaxTextLength = 256;

/** @brief Message types (header field `type`). Requests go host -> instrument, replies instrument -> host. */
enum class MessageType : std::uint16_t {
  kHello = 0x0001,          ///< host -> instrument: client version and name; first message of a session
  kInfo = 0x0002,           ///< instrument -> host: identification and limits (reply to hello)
  kConfigure = 0x0010,      ///< host -> instrument: AcquisitionConfig
  kAck = 0x0011,            ///< instrument -> host: configuration accepted, with the frame time it implies
  kTrigger = 0x0020,        ///< host -> instrument: acquire one FMC frame (empty payload)
  kFmcFrame = 0x0021,       ///< instrument -> host: one FMC frame, int16 samples
  kStatusRequest = 0x0030,  ///< host -> instrument: status query (empty payload)
  kStatus = 0x0031,         ///< instrument -> host: InstrumentStatus
  kError = 0x00F0,          ///< instrument -> host: error code + text (reply to a bad request, or unsolicited)
};

/** @brief Short lower-case name of a message type ("hello", "fmc_frame", ...; "unknown" otherwise). */
const char* toString(MessageType type);
/** @brief Whether @p value is one of the MessageType values. */
bool isKnownMessageType(std::uint16_t value);
/** @brief Payload limit of a message type (kMaxFramePayload for fmc_frame, kMaxControlPayload otherwise). */
std::uint32_t maxPayload(MessageType type);

/** @brief Error codes carried by an error message. */
enum class ProtocolErrorCode : std::uint16_t {
  kNone = 0,                ///< no remote error (locally detected failures)
  kBadMagic = 1,            ///< header magic wrong: bytes skipped up to the next magic
  kUnsupportedVersion = 2,  ///< header version is not the receiver's
  kUnknownType = 3,         ///< header type unknown, or not valid in this direction
  kOversized = 4,           ///< payload_length above the type's limit
  kBadCrc = 5,              ///< payload CRC mismatch: the message is dropped
  kMalformed = 6,           ///< payload does not decode (wrong size, bad string length, bad value)
  kNotConfigured = 7,       ///< trigger before a successful configure
  kInvalidConfig = 8,       ///< configure refused (value out of the instrument's limits); text names the field
  kBusy = 9,                ///< another client holds the instrument; the connection is closed after this
  kHelloRequired = 10,      ///< a request other than hello opened the session
  kTimeout = 11,            ///< a message started but did not complete in time
  kInternal = 12,           ///< the instrument failed (e.g. frame synthesis); the session continues
  kIdleTimeout = 13,        ///< unsolicited: the session was idle too long and is closed after this (version 2)
  kTakenOver = 14,          ///< unsolicited: another client's hello took the idle session over; closed after this
};

/** @brief Whether @p code ends the session by the lifetime rules (idle_timeout, taken_over): lost, not failed. */
bool endsSession(ProtocolErrorCode code);

/** @brief Short lower-case name of an error code ("bad_magic", "busy", ...; "unknown" otherwise). */
const char* toString(ProtocolErrorCode code);

/** @brief What kind of failure an InstrumentError reports. */
enum class InstrumentErrorKind {
  kConnect,   ///< TCP connection could not be made (refused, unreachable, bad host)
  kTimeout,   ///< no (complete) answer within the timeout
  kClosed,    ///< the peer closed the connection (remoteCode idle_timeout / taken_over when it said why), or the
              ///< client is not connected
  kProtocol,  ///< the peer broke the protocol (bad framing, CRC, unexpected reply, version mismatch)
  kRefused,   ///< the instrument refused the session (busy: another client holds it)
  kRemote,    ///< the instrument answered with an error message (see remoteCode())
  kConfig,    ///< the acquisition configuration was refused (locally against the limits, or remotely)
};

/** @brief Short lower-case name of an error kind ("connect", "timeout", ...). */
const char* toString(InstrumentErrorKind kind);

/** @brief Exception of the instrument protocol and client: typed kind and, for remote errors, the code. */
class InstrumentError : public std::runtime_error {
 public:
  /**
   * @brief Builds the error.
   * @param kind what went wrong
   * @param what human-readable detail
   * @param remote_code error code sent by the instrument (kNone when detected locally)
   */
  InstrumentError(InstrumentErrorKind kind, const std::string& what,
                  ProtocolErrorCode remote_code = ProtocolErrorCode::kNone);
  /** @brief The typed kind. */
  InstrumentErrorKind kind() const { return kind_; }
  /** @brief Code of the instrument's error message, or kNone. */
  ProtocolErrorCode remoteCode() const { return remote_code_; }

 private:
  InstrumentErrorKind kind_;
  ProtocolErrorCode remote_code_;
};

/** @brief Identification and limits of the instrument (info payload). */
struct InstrumentInfo {
  std::string model;                   ///< e.g. "snake_sim FMC emulator" (<= kMaxNameLength bytes)
  std::string serial;                  ///< serial number (<= kMaxNameLength bytes)
  std::string firmware;                ///< firmware version (<= kMaxNameLength bytes)
  std::uint16_t protocol_version = 0;  ///< version the instrument speaks
  std::uint16_t max_elements = 0;      ///< channels (<= kMaxElements)
  std::uint32_t max_samples = 0;       ///< samples per A-scan (<= kMaxSamplesPerAscan)
  double max_sampling_rate = 0.0;      ///< Hz
  double max_prf = 0.0;                ///< Hz
};

/** @brief What "configure" sends. */
struct AcquisitionConfig {
  std::uint16_t elements = 64;  ///< active aperture (FMC is elements x elements), 1..kMaxElements
  std::uint32_t samples = 2048; ///< per A-scan, 1..kMaxSamplesPerAscan, elements^2 x samples <= kMaxFrameSamples
  double sampling_rate = 60e6;  ///< Hz, (0, 1 GHz]
  double start_time = 0.0;      ///< s after transmit, [0, 1 ms]
  double gain_db = 20.0;        ///< receiver gain, [-20, 80] dB
  std::uint8_t bits = 12;       ///< A/D resolution, 8..16
  double prf = 25e3;            ///< pulse repetition frequency (Hz), (0, 100 kHz]

  /** @brief Throws snake_common::OptionsError naming the first invalid field. @param prefix key prefix */
  void validate(const std::string& prefix = "acquisition") const;
  /** @brief Throws InstrumentError(kConfig) naming the first field beyond the instrument's @p info limits. */
  void checkAgainst(const InstrumentInfo& info) const;
  /** @brief Acquisition time of one frame: elements transmissions at the PRF (s). */
  double acquisitionTime() const { return elements / prf; }
  /** @brief Bytes of one fmc_frame message, header included. */
  std::uint64_t frameMessageBytes() const;
};

/** @brief Instrument state (status payload). */
struct InstrumentStatus {
  std::uint32_t frames_sent = 0;  ///< fmc_frame messages sent in this session
  std::uint32_t errors = 0;       ///< error messages sent in this session
  double temperature = 0;         ///< board temperature (deg C)
  bool configured = false;        ///< a configure was accepted
  std::string state;              ///< free text, e.g. "idle", "configured" (<= kMaxTextLength bytes)
};

/** @brief One FMC frame as sent by the instrument. */
struct FmcFrameMessage {
  std::uint32_t frame_index = 0;  ///< counts triggers since configure
  double instrument_time = 0;     ///< s on the instrument's clock at the end of the acquisition
  FmcData fmc;                    ///< int16 samples with their scale
};

/** @brief hello payload. */
struct HelloRequest {
  std::uint16_t protocol_version = kInstrumentProtocolVersion;  ///< version the host speaks
  std::string client_name;                                      ///< <= kMaxNameLength bytes
};

/** @brief ack payload. */
struct ConfigureAck {
  double frame_time = 0.0;          ///< s, acquisition + transfer time of one frame
  std::uint32_t frame_bytes = 0;    ///< bytes of one fmc_frame message, header included
};

/** @brief error payload. */
struct ErrorMessage {
  ProtocolErrorCode code = ProtocolErrorCode::kInternal;  ///< what went wrong
  std::string text;                                       ///< detail (<= kMaxTextLength bytes, cut if longer)
};

/** @brief Decoded message header. */
struct MessageHeader {
  std::uint16_t version = kInstrumentProtocolVersion;  ///< protocol version
  MessageType type = MessageType::kError;              ///< message type
  std::uint32_t request_id = 0;                        ///< request id (0: unsolicited)
  std::uint32_t payload_length = 0;                    ///< payload bytes
  std::uint32_t payload_crc = 0;                       ///< CRC-32 of the payload
};

/** @brief A complete, CRC-checked message. */
struct Message {
  MessageHeader header;               ///< header
  std::vector<std::uint8_t> payload;  ///< payload bytes
};

/** @brief CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, init and final xor 0xFFFFFFFF). */
std::uint32_t crc32(const std::uint8_t* data, std::size_t size);

/**
 * @brief Header + payload bytes of one message.
 * @throws InstrumentError(kProtocol) when the payload exceeds maxPayload(type)
 */
std::vector<std::uint8_t> encodeMessage(MessageType type, std::uint32_t request_id,
                                        const std::vector<std::uint8_t>& payload);

/**
 * @brief Decodes a 20-byte header without judging it (magic, version, type are returned as found).
 * @param data at least kInstrumentHeaderSize bytes
 * @param magic receives the magic field
 * @param raw_type receives the type field as sent
 */
MessageHeader decodeHeader(const std::uint8_t* data, std::uint32_t* magic, std::uint16_t* raw_type);

/// @name Typed payload codecs
/// Encoders throw InstrumentError(kProtocol) on values the format cannot carry (strings over their limit,
/// frames over the limits or in float format). Decoders throw InstrumentError(kProtocol, remoteCode kMalformed)
/// naming the field on a payload that is too short, too long, or carries a bad length or value.
/// @{
std::vector<std::uint8_t> encodeHello(const HelloRequest& hello);
HelloRequest decodeHello(const std::vector<std::uint8_t>& payload);
std::vector<std::uint8_t> encodeInfo(const InstrumentInfo& info);
InstrumentInfo decodeInfo(const std::vector<std::uint8_t>& payload);
std::vector<std::uint8_t> encodeConfigure(const AcquisitionConfig& config);
/** @brief Decodes the fields only; the caller validates the values (AcquisitionConfig::validate). */
AcquisitionConfig decodeConfigure(const std::vector<std::uint8_t>& payload);
std::vector<std::uint8_t> encodeAck(const ConfigureAck& ack);
ConfigureAck decodeAck(const std::vector<std::uint8_t>& payload);
std::vector<std::uint8_t> encodeStatus(const InstrumentStatus& status);
InstrumentStatus decodeStatus(const std::vector<std::uint8_t>& payload);
std::vector<std::uint8_t> encodeError(const ErrorMessage& error);
ErrorMessage decodeError(const std::vector<std::uint8_t>& payload);
/** @brief fmc_frame payload: needs int16 data within kMaxElements / kMaxSamplesPerAscan / kMaxFrameSamples. */
std::vector<std::uint8_t> encodeFmcFrame(const FmcFrameMessage& frame);
FmcFrameMessage decodeFmcFrame(const std::vector<std::uint8_t>& payload);
/** @brief Throws InstrumentError(kProtocol, kMalformed) unless @p payload is empty (trigger, status request). */
void expectEmptyPayload(const std::vector<std::uint8_t>& payload, MessageType type);
/// @}

/** @brief Which way a stream flows: decides which message types a parser accepts. */
enum class StreamDirection {
  kToInstrument,  ///< hello, configure, trigger, status request
  kToHost,        ///< info, ack, fmc_frame, status, error
};

/** @brief Whether @p type may travel in @p direction. */
bool allowedIn(MessageType type, StreamDirection direction);

/** @brief One result of the stream parser: a message, or a framing error to report. */
struct ParseEvent {
  std::optional<Message> message;  ///< set for a complete, valid message
  ProtocolErrorCode error = ProtocolErrorCode::kNone;  ///< set (not kNone) for a framing error
  std::string detail;                                  ///< what was wrong
  std::uint32_t request_id = 0;  ///< request id of the bad message when its header was readable, else 0
};

/**
 * @brief Incremental parser of a byte stream into messages; never throws on bad input.
 *
 * Recovery: a header with a bad magic, version or type or an oversized length yields one error event and the
 * parser skips ahead to the next occurrence of the magic (garbage produces one error per run of garbage); a CRC
 * mismatch yields an error and drops that message. When next() is called until it returns nothing after each
 * feed(), buffered bytes never exceed kInstrumentHeaderSize plus the current message's limit (and the last feed).
 */
class StreamParser {
 public:
  /** @brief Parser for one direction. @param direction which message types are valid */
  explicit StreamParser(StreamDirection direction);

  /** @brief Appends received bytes. @param data bytes @param size count */
  void feed(const std::uint8_t* data, std::size_t size);
  /** @brief Next message or error, or nothing until more bytes arrive. */
  std::optional<ParseEvent> next();
  /** @brief Bytes held but not yet returned. */
  std::size_t buffered() const { return buffer_.size() - start_; }
  /** @brief Whether a message has started (some of its bytes are buffered) but not completed. */
  bool midMessage() const { return buffered() > 0; }
  /** @brief Drops all buffered bytes. */
  void clear();

 private:
  void compact();

  StreamDirection direction_;
  std::vector<std::uint8_t> buffer_;
  std::size_t start_ = 0;
  bool resync_ = false;  // skipping garbage: the error for this run was already reported
};

}  // namespace snake_ut
