// A transport moves CanFrames between this process and the bus or serial line. Every call is
// non-blocking and does a bounded amount of work: receive() makes at most one read() system
// call and returns at most one frame or event; send() only queues; flush() writes what the
// device accepts now. Implementations: SocketCanTransport (socketcan.hpp) and
// SlcanStreamTransport (slcan_stream.hpp: a serial device or a pseudo-terminal).
#pragma once
#include <cstdint>

#include "firmware/core/fault.hpp"
#include "firmware/core/status.hpp"
#include "firmware/link/frame.hpp"
#include "firmware/link/protocol.hpp"

namespace exo::link {

struct Rx {
  // kSkipped: something was read but carries nothing for the caller (more may be waiting).
  enum class Kind : std::uint8_t { kNone, kFrame, kEvent, kError, kSkipped };
  Kind kind = Kind::kNone;
  CanFrame frame{};
  LinkEvent event = LinkEvent::kCount;  // kEvent: what happened (already answered, e.g. BEL)
  Status status = Status::kOk;          // kError: the read failed
};

struct TransportCounters {
  Counter rx_frames, tx_frames, tx_dropped, rx_bytes, tx_bytes, read_errors, write_errors;
  Counter malformed_lines, overlong_lines, error_frames, bus_off, error_passive, rx_overruns;
  Counter bell_replies;  // host side: the device answered BEL
  Counter replies_suppressed;  // device side: BEL answers not sent by their rate limit
};

class Transport {
 public:
  virtual ~Transport() = default;
  virtual Rx receive() = 0;
  // Queues a frame. kOverflow: the queue is full and the frame was dropped (counted);
  // kBadArgument: an invalid frame, dropped (counted in tx_dropped too);
  // kNotReady: the peer cannot take frames now (SLCAN channel closed, CAN bus-off).
  virtual Status send(const CanFrame& f) = 0;
  virtual void flush() = 0;
  // The channel carries frames: SLCAN opened by `O` (device side), CAN not bus-off.
  virtual bool ready() const = 0;
  virtual int fd() const = 0;
  virtual void close() = 0;
  const TransportCounters& counters() const { return counters_; }

 protected:
  TransportCounters counters_{};
};

}  // namespace exo::link
