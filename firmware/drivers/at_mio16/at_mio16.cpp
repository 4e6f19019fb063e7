#include "firmware/drivers/at_mio16/at_mio16.hpp"

namespace exo::drivers::at_mio16 {

Status AtMio16::init(ports::PortIo& io) {
  const auto table = init_table();
  probe_ = {};
  const Status s = run_table(io, base_, table, &probe_);
  io_ = s == Status::kOk ? &io : nullptr;
  return counters_.note(s);
}

Result<Sample> AtMio16::read(unsigned channel, unsigned gain_index) {
  if (io_ == nullptr) return {{}, counters_.note(Status::kNotReady)};
  if (channel >= kChannels || gain_index >= kGainCount) return {{}, counters_.note(Status::kBadArgument)};
  const auto mux = static_cast<std::uint16_t>((channel & u16(MuxGain::kChannelMask)) |
                                              ((gain_index << kGainShift) & u16(MuxGain::kGainMask)));
  // The port interface and the status port in locals: a call through io cannot move them, and
  // the poll loop then reloads neither from this object each poll.
  ports::PortIo& io = *io_;
  const ports::Port status_port = port(Reg::kStatus);
  io.out16(port(Reg::kMuxGain), mux);
  io.out16(port(Reg::kStartConvert), 0);
  // Polls until the status shows a result or an error flag, at most kConvertPolls times: a busy
  // poll (neither, most polls are) tests once, and two polls share a loop test.
  constexpr std::uint16_t kDone = kStatusErrorMask | u16(StatusBit::kConvAvail);
  static_assert(kConvertPolls % 2 == 0);
  std::uint16_t st = 0;
  for (unsigned pair = 0; pair < kConvertPolls / 2; ++pair) {
    if (((st = io.in16(status_port)) & kDone) != 0) break;
    if (((st = io.in16(status_port)) & kDone) != 0) break;
  }
  // Error flags first: after an overflow/overrun the FIFO head is not this conversion.
  if ((st & kStatusErrorMask) != 0) {
    io.out16(port(Reg::kAdClear), 0);
    return {{}, counters_.note(Status::kOverflow)};
  }
  if ((st & u16(StatusBit::kConvAvail)) != 0) {
    const std::uint16_t raw = io.in16(port(Reg::kAdFifo));
    Sample s;
    s.counts = to_counts(raw, cfg_.coding);
    s.volts = to_volts(s.counts, gain_index);
    s.at_rail = s.counts <= -kAdcHalfScale || s.counts >= kAdcHalfScale - 1;
    ++conversions_;
    return {s, Status::kOk};
  }
  // A converter that never finishes: clear it so the next read starts clean.
  io.out16(port(Reg::kAdClear), 0);
  return {{}, counters_.note(Status::kTimeout)};
}

}  // namespace exo::drivers::at_mio16
