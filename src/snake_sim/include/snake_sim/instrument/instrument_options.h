/**
 * @file instrument_options.h
 * @brief Typed options of the phased-array instrument emulator (server, probe/specimen geometry, faults), loadable
 *        from config/sim_instrument.yaml. Missing, unknown, wrongly typed and out-of-range keys fail with a
 *        snake_common::OptionsError naming the file and the full key, e.g. "sim_instrument.geometry.compliance_m".
 */
#pragma once

#include <snake_ut/forward_model.h>
#include <snake_ut/instrument_protocol.h>

#include <cstdint>
#include <string>

namespace snake_sim {
namespace instrument {

/** @brief TCP server and instrument identity. */
struct ServerOptions {
  std::string bind_address = "127.0.0.1";  ///< numeric IPv4 address to listen on ("0.0.0.0": every interface)
  int port = 5600;                         ///< TCP port; 0 picks a free one (see InstrumentServer::port())
  snake_ut::InstrumentInfo info{"snake_sim FMC emulator",
                                "SIM-0001",
                                "1.0.0",
                                snake_ut::kInstrumentProtocolVersion,
                                64,
                                16384,
                                100e6,
                                25e3};  ///< sent in the hello reply; limits enforced on configure
  double link_rate = 1e9;               ///< bit/s of the host link (Gigabit Ethernet), for the frame transfer time
  bool emulate_timing = true;           ///< hold each frame until acquisition (elements / PRF) + transfer time elapsed
  double message_timeout = 2.0;         ///< s a started message may take to complete before a timeout error drops it
  double send_timeout = 5.0;            ///< s a frame may wait for the client to take it before the session is dropped
  double temperature = 38.0;            ///< deg C reported in status
  double refused_linger = 0.2;          ///< s a refused connection is drained before it is closed (so "busy" arrives)
  double idle_timeout = 60.0;           ///< s without a request after which a session is closed (error idle_timeout)
  double takeover_idle = 10.0;  ///< s idle after which a new client's hello takes the session over (<= idle_timeout)

  /** @brief Throws snake_common::OptionsError (no file) naming the first invalid field. @param prefix key prefix */
  void validate(const std::string& prefix = "sim_instrument") const;
};

/** @brief How the true probe pose against the specimen becomes the 2-D acoustic scene. */
struct GeometryOptions {
  double compliance = 0.002;           ///< m: the end effector closes a gap up to this; beyond it the probe is lifted
  double max_tilt = 0.1745329252;      ///< rad (10 deg): probe z against the surface normal beyond it loses coupling
  double elevation_beam_width = 0.0;   ///< m, one-way -6 dB width across the element row; 0: the probe's elevation
  double min_elevation_factor = 1e-3;  ///< defects whose two-way elevation factor is below this are left out

  /** @brief Throws snake_common::OptionsError (no file) naming the first invalid field. @param prefix key prefix */
  void validate(const std::string& prefix = "sim_instrument.geometry") const;
};

/** @brief Faults active from the start (the node also sets them at run time). */
struct FaultOptions {
  bool stop_answering = false;  ///< read requests but answer none
  int corrupt_frames = 0;       ///< the next N frames go out with a payload byte flipped after the CRC

  /** @brief Throws snake_common::OptionsError (no file) naming the first invalid field. @param prefix key prefix */
  void validate(const std::string& prefix = "sim_instrument.faults") const;
};

/** @brief The whole config/sim_instrument.yaml. */
struct SimInstrumentConfig {
  ServerOptions server;      ///< sim_instrument.* (server keys)
  GeometryOptions geometry;  ///< sim_instrument.geometry
  FaultOptions faults;       ///< sim_instrument.faults
};

/**
 * @brief Loads and validates config/sim_instrument.yaml.
 * @throws snake_common::OptionsError naming the file and the key (kind kFile when it cannot be read or parsed)
 */
SimInstrumentConfig loadSimInstrumentConfig(const std::string& path);

}  // namespace instrument
}  // namespace snake_sim
