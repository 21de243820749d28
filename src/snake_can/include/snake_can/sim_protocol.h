/**
 * @file sim_protocol.h
 * @brief Wire format of the `sim://` bus (shared by the snake_can client and the snake_sim server).
 *
 * The bus is a Unix-domain SOCK_SEQPACKET socket; every record is one datagram:
 *  - 16 bytes: a `struct can_frame`, in both directions. A client may send an error frame (CAN_ERR_FLAG):
 *    that is fault injection (e.g. CAN_ERR_BUSOFF puts the whole bus bus-off, CAN_ERR_RESTARTED restarts it)
 *    and the server relays it to every other endpoint as its controller's error report.
 *  - 8 bytes: a SimControl record, client to server only, setting options of that endpoint.
 *  - 8 + 24 n bytes (1 <= n <= kSimMaxBatch): a batch record, a SimBatchHeader and n SimTimedFrame, in frame
 *    order: several frames in one system call.
 *    Client to server (any client): each frame's time is the earliest moment it may take part in arbitration
 *    (0 = when the server reads it), e.g. a reply a device will have ready after its firmware latency. Times in the
 *    past are taken as they are: the frame competes from then on, but never starts before the bus is free.
 *    Server to client (only to an endpoint that set kSimFlagBatched): each frame's time is the end of its
 *    end-of-frame on the bus (when a controller would have received it). Such an endpoint gets every frame in batch
 *    records, up to the server's batch window after the frame ended, several at once; an endpoint without the
 *    flag gets every frame alone (16 bytes) at the end of its end-of-frame, as from SocketCAN.
 * Times are nanoseconds of CLOCK_MONOTONIC (std::chrono::steady_clock on Linux), the same clock in every process.
 * Any other record size, or a batch record whose size does not match its count, is a protocol error and the server
 * drops the endpoint.
 */
#pragma once

#include <linux/can.h>

#include <cstddef>
#include <cstdint>

namespace snake_can {

/** @brief Magic of a SimControl record ("SNKC"). */
constexpr uint32_t kSimControlMagic = 0x534E4B43u;
/** @brief SimControl flag: deliver this endpoint's own frames back to it (CAN_RAW_RECV_OWN_MSGS). */
constexpr uint32_t kSimFlagRecvOwn = 1u << 0;
/** @brief SimControl flag: deliver to this endpoint in batch records with bus times (see the file comment). */
constexpr uint32_t kSimFlagBatched = 1u << 1;
/** @brief Magic of a batch record ("SNKB"). */
constexpr uint32_t kSimBatchMagic = 0x534E4B42u;
/** @brief Most frames in one batch record. */
constexpr std::size_t kSimMaxBatch = 64;

/** @brief Endpoint options record. */
struct SimControl {
  uint32_t magic = kSimControlMagic;
  uint32_t flags = 0;
};
static_assert(sizeof(SimControl) == 8, "SimControl must be 8 bytes");

/** @brief Head of a batch record. */
struct SimBatchHeader {
  uint32_t magic = kSimBatchMagic;
  uint32_t count = 0;  ///< frames that follow, 1 .. kSimMaxBatch
};
static_assert(sizeof(SimBatchHeader) == 8, "SimBatchHeader must be 8 bytes");

/** @brief One frame of a batch record with its time (CLOCK_MONOTONIC ns; meaning by direction, see above). */
struct SimTimedFrame {
  struct can_frame frame;
  int64_t time_ns;
};
static_assert(sizeof(SimTimedFrame) == 24, "SimTimedFrame must be 24 bytes");

/** @brief Size of a batch record of @p count frames. */
constexpr std::size_t simBatchRecordSize(std::size_t count) {
  return sizeof(SimBatchHeader) + count * sizeof(SimTimedFrame);
}

}  // namespace snake_can
