/**
 * @file frame_socket_bus.h
 * @brief The two backends whose socket carries whole `struct can_frame` records: SocketCAN and the sim bus.
 *
 * They share read/write/poll, error-frame handling and bus-off tracking (FrameSocketBus); they differ in
 * how the socket is opened and where filters and options are applied (kernel for SocketCAN, user space
 * plus a SimControl record for the sim bus).
 */
#pragma once

#include <snake_can/can_bus.h>

#include <sys/socket.h>
#include <sys/un.h>

#include <atomic>
#include <mutex>

namespace snake_can {

/** @brief Shared implementation over a datagram socket of 16-byte can_frame records. */
class FrameSocketBus : public CanBus {
 public:
  ~FrameSocketBus() override;
  FrameSocketBus(const FrameSocketBus&) = delete;
  FrameSocketBus& operator=(const FrameSocketBus&) = delete;

  void write(const Frame& frame) override;
  CanStatus read(Frame& frame, std::chrono::nanoseconds timeout) override;
  void setErrorMask(can_err_mask_t mask) override;
  void setWriteTimeout(std::chrono::nanoseconds timeout) override { write_timeout_ = timeout; }
  bool busOff() const override { return bus_off_.load(); }
  int fd() const override { return fd_; }
  const std::string& uri() const override { return uri_; }

 protected:
  /** @brief Takes ownership of the connected, non-blocking socket @p fd. */
  FrameSocketBus(int fd, std::string uri, bool user_space_filter);
  /** @brief Backend hook: pass the error mask on (kernel) — the base keeps its own copy for reporting. */
  virtual void applyErrorMask(can_err_mask_t /*mask*/) {}

  FrameFilter filter_;  ///< user-space filter (used when the backend has no kernel filter)
  std::mutex option_mutex_;

 private:
  int fd_;
  std::string uri_;
  bool user_space_filter_;
  std::atomic<bool> bus_off_{false};
  std::atomic<can_err_mask_t> error_mask_{0};
  std::chrono::nanoseconds write_timeout_{std::chrono::milliseconds(50)};
};

/** @brief Raw SocketCAN (PF_CAN, SOCK_RAW, CAN_RAW) on a kernel interface. */
class SocketCanBus : public FrameSocketBus {
 public:
  /**
   * @brief Opens and binds a CAN_RAW socket on @p interface.
   * @throws CanError kUnsupported when the kernel has no AF_CAN (EAFNOSUPPORT), kIoError when the interface
   *         does not exist or the socket cannot be bound
   */
  explicit SocketCanBus(const std::string& interface);
  void setFilters(const std::vector<struct can_filter>& filters) override;
  void setReceiveOwn(bool enable) override;

 protected:
  void applyErrorMask(can_err_mask_t mask) override;
};

/** @brief Client of the snake_sim user-space bus (sim_protocol.h). */
class SimCanBus : public FrameSocketBus {
 public:
  /**
   * @brief Connects to the bus server's SOCK_SEQPACKET socket at @p path ("@name": abstract namespace).
   * @throws CanError kIoError when nothing listens there
   */
  explicit SimCanBus(const std::string& path);
  void setFilters(const std::vector<struct can_filter>& filters) override;
  void setReceiveOwn(bool enable) override;
};

/**
 * @brief Fills a sockaddr_un for @p path ("@name" is the abstract namespace) and returns its length.
 * @throws CanError(kInvalidArgument) when the path is empty or too long
 */
socklen_t makeUnixAddress(const std::string& path, struct sockaddr_un& addr);

}  // namespace snake_can
