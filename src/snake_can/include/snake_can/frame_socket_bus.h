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
#include <chrono>
#include <cstdint>
#include <deque>
#include <mutex>

namespace snake_can {

/** @brief Shared implementation over a datagram socket of 16-byte can_frame records. */
class FrameSocketBus : public CanBus {
 public:
  using Clock = std::chrono::steady_clock;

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
  /**
   * @brief Takes ownership of the connected, non-blocking socket @p fd.
   * @param batch_records the peer may also send sim batch records (sim_protocol.h), several frames each
   */
  FrameSocketBus(int fd, std::string uri, bool user_space_filter, bool batch_records = false);
  /** @brief Backend hook: pass the error mask on (kernel) — the base keeps its own copy for reporting. */
  virtual void applyErrorMask(can_err_mask_t /*mask*/) {}
  /**
   * @brief Sends one record, waiting up to the write timeout for queue space.
   * @param what the record in words, for the error message
   * @throws CanError as write()
   */
  void sendRecord(const void* data, std::size_t size, const std::string& what);
  /** @brief Throws CanError(kBusOff) while bus-off (error frames pass: they are the simulator's restart). */
  void refuseWhileBusOff(const Frame& frame) const;
  /** @brief Bus time of the frame read() returned last (the receive time where the record carried none). */
  Clock::time_point lastFrameTime() const { return last_time_; }

  FrameFilter filter_;  ///< user-space filter (used when the backend has no kernel filter)
  std::mutex option_mutex_;

 private:
  struct Received {
    Frame frame;
    Clock::time_point time;
  };
  /** Receives one record into rx_; false when the socket has none (EAGAIN). */
  bool receive();

  int fd_;
  std::string uri_;
  bool user_space_filter_;
  bool batch_records_;
  std::atomic<bool> bus_off_{false};
  std::atomic<can_err_mask_t> error_mask_{0};
  std::chrono::nanoseconds write_timeout_{std::chrono::milliseconds(50)};
  std::deque<Received> rx_;  // frames of a batch record not yet returned (reader thread only)
  Clock::time_point last_time_{};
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
  /** @brief A frame with a time (CLOCK_MONOTONIC, the steady clock). */
  struct TimedFrame {
    Frame frame;
    Clock::time_point time;
  };

  /**
   * @brief Connects to the bus server's SOCK_SEQPACKET socket at @p path ("@name": abstract namespace).
   * @throws CanError kIoError when nothing listens there
   */
  explicit SimCanBus(const std::string& path);
  void setFilters(const std::vector<struct can_filter>& filters) override;
  void setReceiveOwn(bool enable) override;
  /** @brief As writeBatch() of one frame: stamped with its write time. */
  void write(const Frame& frame) override;
  /**
   * @brief One batch record per 64 frames, each stamped with the write time: the server arbitrates them from then
   *        on (the controller's transmit queue), however late its thread reads the record.
   */
  void writeBatch(const Frame* frames, std::size_t count) override;

  /**
   * @brief Sends frames that may take part in arbitration only from their time on (a device's reply that is ready
   *        after its firmware latency), in batch records, so a device need not wake up when each one is due.
   * @throws CanError as write()
   */
  void writeTimed(const TimedFrame* frames, std::size_t count);
  /**
   * @brief Asks the server for batched delivery (kSimFlagBatched): frames arrive several per record, up to the
   *        server's batch window after their end on the bus, each with its bus time (lastFrameTime()).
   * @throws CanError(kIoError) when the option cannot be sent
   */
  void setBatchedDelivery(bool enable);
  /** @brief The end of the last read() frame on the bus (batched delivery); its receive time otherwise. */
  Clock::time_point frameTime() const { return lastFrameTime(); }

 private:
  void sendControl();
  uint32_t flags_ = 0;
};

/**
 * @brief Fills a sockaddr_un for @p path ("@name" is the abstract namespace) and returns its length.
 * @throws CanError(kInvalidArgument) when the path is empty or too long
 */
socklen_t makeUnixAddress(const std::string& path, struct sockaddr_un& addr);

}  // namespace snake_can
