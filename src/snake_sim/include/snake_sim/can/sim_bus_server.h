/**
 * @file sim_bus_server.h
 * @brief The user-space simulated CAN bus: relays frames between endpoints like vcan, with 1 Mbit/s timing.
 *
 * Endpoints connect to a Unix SOCK_SEQPACKET socket (snake_can/sim_protocol.h; clients use
 * snake_can::SimCanBus, i.e. `sim://PATH`) or, optionally, to a socketcand-compatible TCP port
 * (`socketcand://HOST:PORT/CHANNEL`, raw mode), so outside CAN tools can join.
 *
 * Timing model: the bus is one shared medium. A frame written by an endpoint waits in a queue; whenever the
 * bus is idle the pending frame with the lowest arbitration key (snake_can::arbitrationKey: lowest id wins)
 * starts, occupies the bus for frameBitLength(frame, actual stuffing) / bitrate seconds (3-bit interframe
 * space included) and is delivered to every other endpoint when its end-of-frame has been sent — never
 * earlier. A frame written while the bus is idle starts at once. Every queued frame competes on its own, as
 * if each endpoint had one transmit mailbox per frame (so the frames of a multi-motor emulator endpoint
 * arbitrate like the separate nodes they stand for); vcan itself has no arbitration at all. The schedule runs on
 * virtual time, so a late wake-up of the server delays delivery but never shortens the bus time of later frames.
 *
 * Delivery is like vcan with CAN_RAW_LOOPBACK on and CAN_RAW_RECV_OWN_MSGS off: a sender does not receive its
 * own frame unless it asked (SimControl kSimFlagRecvOwn). An endpoint whose receive buffer is full loses the
 * frame (counted in Stats::dropped_overflow), as a SocketCAN socket whose rx queue overflows.
 *
 * Error frames written by an endpoint are fault injection: they are relayed at once to every other endpoint;
 * CAN_ERR_BUSOFF puts the bus bus-off (queued and later data frames are dropped) until CAN_ERR_RESTARTED.
 *
 * Batching (snake_can/sim_protocol.h): an endpoint may write several frames in one batch record, each with the
 * time from which it may take part in arbitration (a device's reply that will be ready after its firmware latency);
 * the schedule above is unchanged, the frames only cost the endpoint and the server one system call. An endpoint
 * that asks for batched delivery (an emulator of many devices) gets the frames that ended on the bus in one record,
 * each with its end time, at most SimBusOptions::batch_window after the oldest of them ended, or at once when the
 * bus falls idle (nothing to wait for). Other endpoints (a driver) get every frame alone at its end, as before.
 *
 * Real time: the server measures how late it hands frames out (after the end of their end-of-frame, plus the batch
 * window for batched endpoints) and how late its loop wakes; a copy handed out more than late_threshold late is
 * counted (SimBusStats::late_deliveries, takeRealtimeWindow()): when the host cannot give the simulator the CPU it
 * needs, the simulator says so instead of letting a driver see a live motor as dead.
 */
#pragma once

#include <snake_can/can_frame.h>
#include <snake_sim/can/loop_runner.h>
#include <snake_sim/can/realtime_window.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>

namespace snake_sim {
namespace can {

/** @brief Options of the bus server (sim_can_bus command line). */
struct SimBusOptions {
  std::string socket_path = "/tmp/snake_can.sock";  ///< "@name": Linux abstract socket
  double bitrate = 1e6;                             ///< bit/s, > 0
  std::string socketcand_address;                   ///< "HOST:PORT" to serve socketcand ("" = none; port 0 = any)
  std::string socketcand_channel = "can0";          ///< the bus name socketcand clients must open
  double batch_window = 1e-3;    ///< s, [0, 0.01]: longest hold of a frame for a batched endpoint (0 = none)
  double late_threshold = 1e-3;  ///< s, (0, 1]: a frame handed out later than this after it was due is late
  /** @brief Throws std::invalid_argument naming the bad option and its value. */
  void validate() const;
};

/**
 * @brief Splits a socketcand listen address "IPV4-ADDRESS:PORT" (port 0 = any free one).
 * @return the host and the port
 * @throws std::invalid_argument saying what is wrong with @p address (no colon, port not an integer in 0..65535,
 *         host not a dotted IPv4 address)
 */
std::pair<std::string, uint16_t> parseSocketcandAddress(const std::string& address);

/** @brief Counters of the bus since start. */
struct SimBusStats {
  uint64_t frames = 0;            ///< data/remote frames transmitted on the bus
  uint64_t bits = 0;              ///< their bits (with actual stuffing and interframe space)
  double busy_s = 0.0;            ///< bus time they occupied
  uint64_t deliveries = 0;        ///< frame copies handed to endpoints
  uint64_t dropped_overflow = 0;  ///< copies lost to a full endpoint buffer
  uint64_t dropped_bus_off = 0;   ///< frames lost because the bus was bus-off
  uint64_t rejected = 0;          ///< malformed records / socketcand requests refused
  size_t endpoints = 0;           ///< endpoints connected now
  bool bus_off = false;           ///< the bus is bus-off now
  uint64_t records_received = 0;  ///< records read from sim endpoints (a batch record of many frames counts once)
  uint64_t records_sent = 0;      ///< records written to sim endpoints
  uint64_t late_deliveries = 0;   ///< frame copies handed out more than late_threshold after they were due
  RealtimeWindow realtime;        ///< since start: delivery lateness of every copy, the loop's wake-up lateness
};

/** @brief The bus server. */
class SimBusServer {
 public:
  /**
   * @brief Validates the options and binds the sockets (an existing socket file at the path is replaced).
   * @throws std::invalid_argument for bad options, snake_can::CanError when a socket cannot be bound
   */
  explicit SimBusServer(SimBusOptions options);
  /** @brief Stops the loop and removes the socket file. */
  ~SimBusServer();
  SimBusServer(const SimBusServer&) = delete;
  SimBusServer& operator=(const SimBusServer&) = delete;

  /** @brief Runs the event loop in the calling thread until stop(). */
  void run();
  /** @brief Runs the event loop in a background thread. */
  void start();
  /** @brief Asks the loop to end (thread-safe) and joins the background thread if start() made one. */
  void stop();
  /** @brief Why a background loop ended early ("" while it runs or after a clean stop). */
  std::string failure() const { return runner_.failure(); }

  /** @brief The TCP port the socketcand endpoint listens on (0 when none). */
  uint16_t socketcandPort() const { return socketcand_port_; }
  /** @brief The `sim://` URI of this bus. */
  std::string uri() const { return "sim://" + options_.socket_path; }
  /** @brief A snapshot of the counters. */
  SimBusStats stats() const;
  /**
   * @brief What the loop measured since the previous call (or since start), and starts a new window: events are
   *        frame copies handed out, late those later than late_threshold, lateness per copy.
   */
  RealtimeWindow takeRealtimeWindow();
  const SimBusOptions& options() const { return options_; }

 private:
  struct Impl;
  SimBusOptions options_;
  uint16_t socketcand_port_ = 0;
  std::unique_ptr<Impl> impl_;
  LoopRunner runner_;
};

}  // namespace can
}  // namespace snake_sim
