#include "firmware/drivers/tech80_5312b/tech80_5312b.hpp"

namespace exo::drivers::tech80_5312b {

Status Tech80_5312b::init(ports::PortIo& io) {
  probe_ = {};
  const Status probe = run_table(io, base_, init_table(), &probe_);
  if (probe != Status::kOk) {
    io_ = nullptr;
    return counters_.note(probe);
  }
  io_ = &io;
  for (unsigned ch = 0; ch < kChannels; ++ch) {
    const auto r = read_raw(ch);
    if (!r.ok()) return r.status;
    last_[ch] = static_cast<std::uint32_t>(r.value) & 0xFFFFFFu;
    pos_[ch] = r.value;  // a reset counter reads 0; anything else is where we start
  }
  return Status::kOk;
}

// (read_raw's body, inline in read: the call and its Result once per read less.)
[[gnu::always_inline]] inline Result<std::int32_t> Tech80_5312b::latch_and_read(unsigned ch) {
  if (io_ == nullptr) return {0, counters_.note(Status::kNotReady)};
  if (ch >= kChannels) return {0, counters_.note(Status::kBadArgument)};
  ports::PortIo& io = *io_;  // in a local: the calls through it cannot move it (no reload per access)
  const ports::Port data = port(data_offset(ch));
  // Reset the byte pointer and latch the counter, then three data reads, LSB first.
  io.out8(port(control_offset(ch)), kCmdLatch);
  const std::uint32_t b0 = io.in8(data);
  const std::uint32_t b1 = io.in8(data);
  const std::uint32_t b2 = io.in8(data);
  return {sign_extend24(b0 | (b1 << 8) | (b2 << 16)), Status::kOk};
}

Result<std::int32_t> Tech80_5312b::read_raw(unsigned ch) { return latch_and_read(ch); }

Result<std::int64_t> Tech80_5312b::read(unsigned ch) {
  const auto r = latch_and_read(ch);
  if (!r.ok()) return {0, r.status};
  const auto now = static_cast<std::uint32_t>(r.value) & 0xFFFFFFu;
  pos_[ch] += delta24(now, last_[ch]);
  last_[ch] = now;
  return {pos_[ch], Status::kOk};
}

}  // namespace exo::drivers::tech80_5312b
