// The surface stream (RPDO1): sequence checks and staleness. A jump forward is a gap (the
// sample is used), a repeated or older sequence is dropped so that the surface never moves
// back in time; no sample within the staleness bound makes the stream stale, and the next
// sample starts a new stream (no gap counted for it).
#pragma once
#include <cstdint>

#include "firmware/link/protocol.hpp"

namespace exo::link {

class SurfaceStream {
 public:
  enum class Verdict : std::uint8_t { kApplied, kAppliedAfterGap, kDropped, kBadLength };
  // jump: the sequence difference when not 1 (gap or drop).
  Verdict on_frame(const CanFrame& f, std::uint64_t now_ns, SurfaceSample& s, std::int16_t& jump);
  // True once when the stream goes stale (stale_ms 0: never).
  bool went_stale(std::uint64_t now_ns, std::uint16_t stale_ms);
  void reset() { seen_ = stale_ = false; }
  bool stale() const { return seen_ && stale_; }
  std::uint16_t last_seq() const { return last_seq_; }

 private:
  bool seen_ = false, stale_ = false;
  std::uint16_t last_seq_ = 0;
  std::uint64_t last_ns_ = 0;
};

// When the status TPDO goes out: in operational, on entering it and on any change, no more
// often than the inhibit time (so that a counter climbing under a flood costs one frame per
// kStatusInhibitNs, not one per tick).
class StatusPdo {
 public:
  bool due(const NodeStatus& s, bool operational, std::uint64_t now_ns);
  void reset() { sent_ = false; }

 private:
  NodeStatus last_{};
  bool sent_ = false;
  std::uint64_t last_ns_ = 0;
};

}  // namespace exo::link
