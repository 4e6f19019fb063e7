#include "firmware/link/surface_stream.hpp"

namespace exo::link {

SurfaceStream::Verdict SurfaceStream::on_frame(const CanFrame& f, std::uint64_t now_ns, SurfaceSample& s,
                                               std::int16_t& jump) {
  if (!decode(f, s)) return Verdict::kBadLength;
  Verdict v = Verdict::kApplied;
  if (seen_ && !stale_) {
    jump = static_cast<std::int16_t>(static_cast<std::uint16_t>(s.seq - last_seq_));
    if (jump <= 0) return Verdict::kDropped;
    if (jump != 1) v = Verdict::kAppliedAfterGap;
  }
  seen_ = true;
  stale_ = false;
  last_seq_ = s.seq;
  last_ns_ = now_ns;
  return v;
}

bool SurfaceStream::went_stale(std::uint64_t now_ns, std::uint16_t stale_ms) {
  if (!seen_ || stale_ || stale_ms == 0 || now_ns - last_ns_ <= static_cast<std::uint64_t>(stale_ms) * 1'000'000u)
    return false;
  stale_ = true;
  return true;
}

bool StatusPdo::due(const NodeStatus& s, bool operational, std::uint64_t now_ns) {
  if (!operational) {
    sent_ = false;  // entering operational again sends at once
    return false;
  }
  if (sent_ && (s == last_ || now_ns - last_ns_ < kStatusInhibitNs)) return false;
  sent_ = true;
  last_ = s;
  last_ns_ = now_ns;
  return true;
}

}  // namespace exo::link
