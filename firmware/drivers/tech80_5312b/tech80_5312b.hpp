// Technology 80 5312B driver (LS7166-class counters, assumed map: see the regs header):
// per-channel init, latch and 3-byte read, sign extension from bit 23, unwrapping to 64 bits.
#pragma once
#include <array>
#include <cstdint>

#include "firmware/core/status.hpp"
#include "firmware/drivers/common/reg_table.hpp"
#include "firmware/drivers/tech80_5312b/tech80_5312b_regs.hpp"
#include "firmware/ports/port_io.hpp"

namespace exo::drivers::tech80_5312b {

// Per-channel init: master reset, the probe (kProbePattern through preset, counter and latch,
// inputs still disabled), A/B inputs enabled, binary counting, x4 quadrature, then counter,
// borrow/carry and byte pointer reset.
constexpr std::uint8_t probe_byte(unsigned b) { return static_cast<std::uint8_t>(kProbePattern >> (8 * b)); }
inline constexpr std::size_t kChannelInitSteps = 14;
constexpr std::array<RegOp, kChannelInitSteps> channel_init_table(unsigned ch) {
  const std::uint16_t c = control_offset(ch), d = data_offset(ch);
  return {RegOp::out8(c, kCmdMasterReset),
          RegOp::out8(c, kCmdResetAddress),
          RegOp::out8(d, probe_byte(0)),
          RegOp::out8(d, probe_byte(1)),
          RegOp::out8(d, probe_byte(2)),
          RegOp::out8(c, kCmdPresetToCounter),
          RegOp::out8(c, kCmdLatch),
          RegOp::check8(d, 0xFF, probe_byte(0)),
          RegOp::check8(d, 0xFF, probe_byte(1)),
          RegOp::check8(d, 0xFF, probe_byte(2)),
          RegOp::out8(c, kCmdInputAB),
          RegOp::out8(c, kCmdOutputBinary),
          RegOp::out8(c, kCmdQuadX4),
          RegOp::out8(c, kCmdResetCounter)};
}
constexpr std::array<RegOp, kChannelInitSteps * kChannels> init_table() {
  std::array<RegOp, kChannelInitSteps * kChannels> t{};
  for (unsigned ch = 0; ch < kChannels; ++ch) {
    const auto c = channel_init_table(ch);
    for (unsigned i = 0; i < c.size(); ++i) t[ch * c.size() + i] = c[i];
  }
  return t;
}
static_assert(table_fits(init_table(), kExtent));
static_assert(probe_byte(0) != 0xFF && probe_byte(1) != 0xFF && probe_byte(2) != 0xFF);

// 24-bit two's complement -> int32.
constexpr std::int32_t sign_extend24(std::uint32_t v) {
  v &= 0xFFFFFFu;
  return (v & 0x800000u) ? static_cast<std::int32_t>(v) - 0x1000000 : static_cast<std::int32_t>(v);
}
// Signed change between two 24-bit readings, assuming less than half a turn of the counter
// (2^23 counts) between reads.
constexpr std::int32_t delta24(std::uint32_t now, std::uint32_t before) {
  return sign_extend24((now - before) & 0xFFFFFFu);
}

class Tech80_5312b {
 public:
  constexpr explicit Tech80_5312b(ports::Port base) : base_(base) {}

  // Initialises and probes every channel and takes the first reading as the unwrap origin (0
  // counts). kNotPresent / kVerifyFailed (the probe pattern did not read back): not ready.
  Status init(ports::PortIo& io);
  // Latches and reads channel `ch`: the 24-bit counter, sign-extended.
  Result<std::int32_t> read_raw(unsigned ch);
  // Latches, reads and unwraps: the 64-bit count since init.
  Result<std::int64_t> read(unsigned ch);

  const DriverCounters& counters() const { return counters_; }
  std::int64_t position(unsigned ch) const { return ch < kChannels ? pos_[ch] : 0; }
  bool ready() const { return io_ != nullptr; }
  const CheckFailure& probe() const { return probe_; }

 private:
  ports::Port port(std::uint16_t off) const { return static_cast<ports::Port>(base_ + off); }
  Result<std::int32_t> latch_and_read(unsigned ch);  // read_raw

  ports::Port base_;
  ports::PortIo* io_ = nullptr;
  CheckFailure probe_{};
  std::array<std::uint32_t, kChannels> last_{};
  std::array<std::int64_t, kChannels> pos_{};
  DriverCounters counters_{};
};

}  // namespace exo::drivers::tech80_5312b
