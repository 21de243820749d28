/**
 * @file instrument_client.h
 * @brief Host-side client of the phased-array instrument (real module or the snake_sim emulator): POSIX TCP,
 *        every wait bounded by poll(), typed errors (InstrumentError, instrument_protocol.h).
 *
 * One request at a time, replies matched by request id; not thread-safe (use it from one thread).
 * After kTimeout, kClosed or kProtocol the connection is closed (a late reply would desynchronise the stream):
 * connected() turns false and the caller reconnects with connect(). kRemote and kConfig leave it open.
 * Each connect() opens a new session on the instrument: configure() again before trigger().
 * Session lifetime (instrument_protocol.h): the instrument ends an idle session with error idle_timeout, or when
 * another client takes it over with taken_over; the client reports either as kClosed with that remoteCode()
 * (endsSession() is true), from the request that finds it or from checkSession() while idle.
 */
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "snake_ut/instrument_protocol.h"

namespace snake_ut {

/** @brief Client of the instrument protocol. */
class InstrumentClient {
 public:
  /** @brief Connection options. */
  struct Options {
    std::string host = "127.0.0.1";       ///< numeric IPv4/IPv6 address or host name
    std::uint16_t port = 5600;            ///< TCP port (not 0)
    double connect_timeout = 2.0;         ///< s, TCP connect + hello/info exchange, (0, 60]
    double io_timeout = 2.0;              ///< s, each request until its complete reply, (0, 60]
    std::string client_name = "snake_ut"; ///< sent in hello (1..kMaxNameLength bytes)

    /** @brief Throws snake_common::OptionsError naming the first invalid field. @param prefix key prefix */
    void validate(const std::string& prefix = "instrument") const;
  };

  /** @brief Validates the options (snake_common::OptionsError); does not connect. @param options connection options */
  explicit InstrumentClient(const Options& options);
  ~InstrumentClient();
  InstrumentClient(const InstrumentClient&) = delete;
  InstrumentClient& operator=(const InstrumentClient&) = delete;

  /**
   * @brief TCP connect + hello/info exchange (version check); closes a previous connection first, and the
   *        connection again on any failure (connected() is then false).
   * @throws InstrumentError kConnect (no TCP connection), kTimeout, kRefused (busy), kProtocol (bad reply or
   *         protocol version other than kInstrumentProtocolVersion), kClosed, kRemote
   */
  void connect();
  /** @brief Whether a session is open (connect() succeeded and no fatal error since). */
  bool connected() const { return fd_ >= 0; }
  /** @brief Closes the connection (no-op when closed). */
  void close();
  /** @brief Identification and limits from the hello reply; throws InstrumentError(kClosed) before connect(). */
  const InstrumentInfo& info() const;

  /**
   * @brief Sends the acquisition configuration and waits for the ack.
   * @throws snake_common::OptionsError from config.validate(); InstrumentError kConfig (beyond info() limits, or
   *         refused by the instrument: remoteCode kInvalidConfig), kRemote (other error reply), kTimeout, kClosed,
   *         kProtocol
   */
  void configure(const AcquisitionConfig& config);
  /** @brief The last configuration the instrument accepted (frame time, bytes). */
  const ConfigureAck& lastAck() const { return ack_; }

  /**
   * @brief Triggers one FMC acquisition and returns the frame; io_timeout applies to the whole reply.
   * @throws InstrumentError kRemote (e.g. not_configured), kTimeout, kClosed, kProtocol (frame shape other than
   *         configured)
   */
  FmcFrameMessage trigger();

  /** @brief Queries the instrument state. @throws InstrumentError kRemote, kTimeout, kClosed, kProtocol */
  InstrumentStatus status();

  /**
   * @brief Between requests, without blocking: reads what the instrument sent unsolicited and finds whether it
   *        closed the session (idle timeout, takeover, hang-up). Closes the connection when it did.
   * @return nothing while the session is open; else the error (kClosed, with remoteCode() idle_timeout or
   *         taken_over where the instrument said why; kProtocol for anything else it sent unasked)
   */
  std::optional<InstrumentError> checkSession();

  /** @brief The options in use. */
  const Options& options() const { return options_; }

 private:
  Message request(MessageType type, const std::vector<std::uint8_t>& payload, MessageType expected,
                  double timeout);
  Message receive(std::uint32_t request_id, double timeout);
  void sendAll(const std::vector<std::uint8_t>& bytes, double timeout);
  [[noreturn]] void fail(InstrumentErrorKind kind, const std::string& what,
                         ProtocolErrorCode code = ProtocolErrorCode::kNone);

  Options options_;
  int fd_ = -1;
  bool have_info_ = false;
  InstrumentInfo info_;
  ConfigureAck ack_;
  bool configured_ = false;
  AcquisitionConfig config_;
  std::uint32_t next_request_id_ = 1;
  StreamParser parser_{StreamDirection::kToHost};
};

}  // namespace snake_ut
