/**
 * @file sim_protocol.h
 * @brief Wire format of the `sim://` bus (shared by the snake_can client and the snake_sim server).
 *
 * The bus is a Unix-domain SOCK_SEQPACKET socket; every record is one datagram:
 *  - 16 bytes: a `struct can_frame`, in both directions. A client may send an error frame (CAN_ERR_FLAG):
 *    that is fault injection (e.g. CAN_ERR_BUSOFF puts the whole bus bus-off, CAN_ERR_RESTARTED restarts it)
 *    and the server relays it to every other endpoint as its controller's error report.
 *  - 8 bytes: a SimControl record, client to server only, setting options of that endpoint.
 * Any other record size is a protocol error and the server drops the endpoint.
 */
#pragma once

#include <cstdint>

namespace snake_can {

/** @brief Magic of a SimControl record ("SNKC"). */
constexpr uint32_t kSimControlMagic = 0x534E4B43u;
/** @brief SimControl flag: deliver this endpoint's own frames back to it (CAN_RAW_RECV_OWN_MSGS). */
constexpr uint32_t kSimFlagRecvOwn = 1u << 0;

/** @brief Endpoint options record. */
struct SimControl {
  uint32_t magic = kSimControlMagic;
  uint32_t flags = 0;
};
static_assert(sizeof(SimControl) == 8, "SimControl must be 8 bytes");

}  // namespace snake_can
