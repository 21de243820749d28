/**
 * @file instrument_server.h
 * @brief ROS-free TCP server of the phased-array instrument emulator, speaking snake_ut's instrument protocol
 *        (protocol: src/snake_sim/README.md).
 *
 * One client at a time, with the session lifetime rules of snake_ut/instrument_protocol.h: a session idle for
 * ServerOptions::idle_timeout is closed with error idle_timeout; a hello on a new connection takes over a session
 * idle for more than ServerOptions::takeover_idle (the holder gets taken_over), else the newcomer gets "busy" in
 * reply to its first message (or after message_timeout without one) and is closed. Every message is validated; bad
 * ones get an error reply and the session goes on. A trigger is answered after the time the real module takes
 * (elements / PRF acquisition + frame bytes at the link rate) when timing is emulated.
 * Faults for tests: drop the connection, stop answering, corrupt the next frames.
 */
#pragma once

#include <snake_sim/instrument/instrument_options.h>
#include <snake_ut/fmc.h>
#include <snake_ut/instrument_protocol.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace snake_sim {
namespace instrument {

/**
 * @brief Produces one FMC frame (int16) for a configuration; may throw std::exception, which the client sees as an
 *        error reply "internal" with the exception's text. Called from the server thread.
 */
using FrameSource = std::function<snake_ut::FmcData(const snake_ut::AcquisitionConfig& config, std::uint32_t frame)>;

/** @brief Counters of the server since start(). */
struct ServerStats {
  std::uint64_t sessions = 0;           ///< clients accepted
  std::uint64_t refused = 0;            ///< connections refused as busy
  std::uint64_t idle_closed = 0;        ///< sessions closed by the idle timeout
  std::uint64_t taken_over = 0;         ///< sessions ended by another client's hello
  std::uint64_t frames_sent = 0;        ///< fmc_frame messages sent
  std::uint64_t errors_sent = 0;        ///< error messages sent (busy included)
  std::uint64_t messages_received = 0;  ///< complete, valid messages received
  bool client_connected = false;        ///< a session is open
  std::string client_name;              ///< from the hello of the open session
  double client_idle = 0.0;             ///< s since the open session's last request or reply (0 without one)
  std::string last_error;               ///< text of the last error sent
  double last_frame_time = 0.0;         ///< s, acquisition + transfer time of the last frame
};

/** @brief The emulator's TCP server. */
class InstrumentServer {
 public:
  /**
   * @brief Validates the options (snake_common::OptionsError); does not listen yet.
   * @param options server  @param source frames
   */
  InstrumentServer(const ServerOptions& options, FrameSource source);
  ~InstrumentServer();
  InstrumentServer(const InstrumentServer&) = delete;
  InstrumentServer& operator=(const InstrumentServer&) = delete;

  /** @brief Binds, listens and starts the server thread. @throws std::runtime_error naming the address on failure */
  void start();
  /** @brief Closes every connection and joins the thread (also done by the destructor). */
  void stop();
  /** @brief The bound port (after start(); the chosen one when the options asked for 0). */
  std::uint16_t port() const;

  /** @brief Fault: closes the open session at once (the client sees the connection closed). */
  void dropConnection();
  /** @brief Fault: while set, requests are read and never answered. */
  void setStopAnswering(bool enable);
  /** @brief Fault: the next @p count frames go out with one payload byte flipped (the client sees bad CRC). */
  void corruptNextFrames(int count);

  /** @brief A copy of the counters. */
  ServerStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace instrument
}  // namespace snake_sim
