/**
 * @file can_bus.h
 * @brief The CanBus interface and its factory: one API over SocketCAN, the simulated bus and socketcand.
 *
 * Backends, chosen by URI (openCanBus()):
 *  - `socketcan://IFACE`                raw SocketCAN (PF_CAN/CAN_RAW) on a kernel interface, e.g. can0;
 *  - `sim://PATH`                       the user-space simulated bus of snake_sim: a Unix SOCK_SEQPACKET socket
 *                                       carrying the same 16-byte `struct can_frame` records (PATH absolute, so
 *                                       `sim:///tmp/snake_can.sock`; `sim://@name` is a Linux abstract socket);
 *  - `socketcand://HOST:PORT/CHANNEL`   a socketcand daemon (or sim_can_bus --socketcand) in raw mode over TCP.
 *
 * Threading: one thread may read while another writes; two concurrent readers (or writers) are not supported.
 */
#pragma once

#include <snake_can/can_error.h>
#include <snake_can/can_frame.h>

#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace snake_can {

/** @brief A classic CAN bus endpoint. */
class CanBus {
 public:
  virtual ~CanBus() = default;

  /**
   * @brief Queues one frame for transmission, waiting up to the write timeout for queue space.
   * @throws CanError kBusOff (controller bus-off), kBufferFull / kTimeout (no queue space in time),
   *         kInterfaceDown, kClosed, kInvalidArgument (DLC > 8), kIoError
   */
  virtual void write(const Frame& frame) = 0;

  /**
   * @brief Queues @p count frames for transmission in this order, as write() each (the default does exactly
   *        that); a backend may carry them in fewer system calls (the sim bus: one record of up to 64 frames).
   * @throws CanError as write(); the frames before the one that failed may have been sent
   */
  virtual void writeBatch(const Frame* frames, std::size_t count);

  /**
   * @brief Waits up to @p timeout for the next frame that passes the filters.
   * @param frame receives the frame (also the error frame for kErrorFrame / kBusOff)
   * @param timeout zero polls without blocking
   * @return kOk (a data or remote frame), kTimeout, kErrorFrame (an error frame the error mask asked for),
   *         kBusOff (the controller went bus-off, reported whatever the error mask; writes fail until a
   *         CAN_ERR_RESTARTED error frame arrives)
   * @throws CanError kClosed, kProtocolError, kIoError
   */
  virtual CanStatus read(Frame& frame, std::chrono::nanoseconds timeout) = 0;

  /**
   * @brief Like read() but a timeout, an error frame or bus-off become a CanError.
   * @throws CanError kTimeout, kErrorFrame, kBusOff and all read() errors
   */
  Frame readOrThrow(std::chrono::nanoseconds timeout);

  /**
   * @brief Receive only frames matching these CAN_RAW_FILTER-style filters (see FrameFilter).
   * @param filters an empty list receives no data frames
   */
  virtual void setFilters(const std::vector<struct can_filter>& filters) = 0;

  /**
   * @brief Which error-frame classes read() reports (CAN_ERR_* bits; 0, the default, reports none).
   *
   * Bus-off is tracked whatever the mask: write() throws kBusOff while the controller is off.
   */
  virtual void setErrorMask(can_err_mask_t mask) = 0;

  /** @brief Also receive the frames this endpoint sends (CAN_RAW_RECV_OWN_MSGS; off by default). */
  virtual void setReceiveOwn(bool enable) = 0;

  /** @brief How long write() waits for queue space before it throws (default 50 ms). */
  virtual void setWriteTimeout(std::chrono::nanoseconds timeout) = 0;

  /** @brief True while the controller is bus-off (seen by an error frame, not yet restarted). */
  virtual bool busOff() const = 0;

  /**
   * @brief A file descriptor that becomes readable when read() may have a frame, for poll/epoll loops.
   *
   * Readable does not guarantee a frame (it may be filtered out or, for socketcand, incomplete): call
   * read() with a zero timeout until it returns kTimeout.
   */
  virtual int fd() const = 0;

  /** @brief The URI this bus was opened with. */
  virtual const std::string& uri() const = 0;
};

/** @brief The parts of a bus URI. */
struct CanUri {
  enum class Scheme { kSocketCan, kSim, kSocketcand };
  Scheme scheme = Scheme::kSim;
  std::string interface;  ///< socketcan: the kernel interface (can0)
  std::string path;       ///< sim: the socket path ("@name" for the abstract namespace)
  std::string host;       ///< socketcand: host name or address
  uint16_t port = 0;      ///< socketcand: TCP port
  std::string channel;    ///< socketcand: the bus name on the daemon (can0)
};

/**
 * @brief Parses a bus URI.
 * @throws CanError(kInvalidArgument) naming what is wrong
 */
CanUri parseCanUri(const std::string& uri);

/**
 * @brief Opens the backend the URI names and connects it.
 * @throws CanError kInvalidArgument (bad URI), kUnsupported (no AF_CAN), kIoError / kProtocolError (cannot connect)
 */
std::unique_ptr<CanBus> openCanBus(const std::string& uri);

/**
 * @brief openCanBus(), retried while the bus is not there yet (a simulated bus or socketcand server that starts
 *        later, an interface still down): every @p retry_period until it opens or @p keep_trying() says stop.
 * @param on_retry told of each failure that a retry may cure (for a throttled log); may be empty
 * @return the bus, or nullptr when keep_trying() returned false first
 * @throws CanError kInvalidArgument (bad URI) or kUnsupported (no AF_CAN) at once: no retry cures those
 */
std::unique_ptr<CanBus> openCanBusRetrying(const std::string& uri, const std::function<bool()>& keep_trying,
                                           const std::function<void(const CanError&)>& on_retry,
                                           std::chrono::nanoseconds retry_period = std::chrono::milliseconds(200));

}  // namespace snake_can
