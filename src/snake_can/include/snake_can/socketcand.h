/**
 * @file socketcand.h
 * @brief The socketcand TCP protocol in raw mode: message codec and the client backend.
 *
 * Messages are ASCII, each enclosed in `< ... >`. A session in raw mode:
 * @code
 *   server: < hi >
 *   client: < open can0 >          server: < ok >
 *   client: < rawmode >            server: < ok >
 *   client: < send 141 8 A4 0 32 0 10 27 0 0 >       (id hex: 3 digits = 11-bit, 8 digits = 29-bit;
 *                                                     DLC; one hex byte each)
 *   server: < frame 141 1700000000.000123 A4003200102700 00 >   (id, time sec.usec, data as one hex string)
 *   server: < error unknown command >                (on a bad request)
 * @endcode
 * `< echo >` is answered by `< echo >`. Error frames from the bus reach socketcand clients as
 * `< frame ID ... >` with the id carrying CAN_ERR_FLAG as 8 hex digits (2000xxxx), which is how this
 * project's server forwards the simulator's bus-off; clients that do not know it see an unknown extended id.
 */
#pragma once

#include <snake_can/can_bus.h>

#include <atomic>
#include <mutex>
#include <optional>
#include <string>

namespace snake_can {
namespace socketcand {

/** @brief `< send ID DLC B0 B1 ... >` for a frame (error frames cannot be sent: CanError kInvalidArgument). */
std::string formatSend(const Frame& f);
/** @brief `< frame ID SEC.USEC DATA >` for a frame received at @p time_s seconds since the epoch. */
std::string formatFrame(const Frame& f, double time_s);

/** @brief One parsed message: its first word and the rest split at spaces. */
struct Message {
  std::string command;            ///< hi, ok, open, rawmode, send, frame, error, echo, ...
  std::vector<std::string> args;  ///< the words after the command
};

/**
 * @brief Extracts the next complete `< ... >` message from the front of @p buffer (consuming it).
 * @return nothing when the buffer holds no complete message yet
 * @throws CanError(kProtocolError) on garbage between messages or a message longer than 1 KiB
 */
std::optional<Message> takeMessage(std::string& buffer);

/**
 * @brief Parses the frame of a `send` (@p is_send) or `frame` message.
 * @throws CanError(kProtocolError) naming the bad field
 */
Frame parseFrame(const Message& m, bool is_send);

}  // namespace socketcand

/** @brief Client backend: a TCP connection to a socketcand daemon, in raw mode. */
class SocketcandBus : public CanBus {
 public:
  /**
   * @brief Connects, waits for `< hi >`, opens @p channel and switches to raw mode.
   * @param handshake_timeout how long to wait for the TCP connection and for each handshake answer
   * @throws CanError kIoError (cannot connect), kProtocolError (unexpected answer), kTimeout
   */
  SocketcandBus(const std::string& host, uint16_t port, const std::string& channel, std::string uri,
                std::chrono::nanoseconds handshake_timeout = std::chrono::seconds(2));
  ~SocketcandBus() override;

  void write(const Frame& frame) override;
  CanStatus read(Frame& frame, std::chrono::nanoseconds timeout) override;
  void setFilters(const std::vector<struct can_filter>& filters) override;
  void setErrorMask(can_err_mask_t mask) override { error_mask_ = mask; }
  /** @brief socketcand never echoes a client's own frames: enabling this throws CanError(kUnsupported). */
  void setReceiveOwn(bool enable) override;
  void setWriteTimeout(std::chrono::nanoseconds timeout) override { write_timeout_ = timeout; }
  bool busOff() const override { return bus_off_.load(); }
  int fd() const override { return fd_; }
  const std::string& uri() const override { return uri_; }

 private:
  /** @brief Reads more bytes into rx_buffer_, waiting until @p deadline; false on timeout. */
  bool fill(std::chrono::steady_clock::time_point deadline);
  socketcand::Message expect(const std::string& command, std::chrono::nanoseconds timeout);
  void sendAll(const std::string& text);

  int fd_ = -1;
  std::string uri_;
  std::string rx_buffer_;
  std::mutex write_mutex_;
  std::mutex filter_mutex_;
  FrameFilter filter_;
  std::atomic<can_err_mask_t> error_mask_{0};
  std::atomic<bool> bus_off_{false};
  std::chrono::nanoseconds write_timeout_{std::chrono::milliseconds(50)};
};

}  // namespace snake_can
