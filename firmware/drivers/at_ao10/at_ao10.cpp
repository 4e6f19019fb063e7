#include "firmware/drivers/at_ao10/at_ao10.hpp"

namespace exo::drivers::at_ao10 {

Status AtAo10::init(ports::PortIo& io) {
  io_ = &io;
  probe_ = {};
  const Status probe = run_table(io, base_, kResetTable, &probe_);
  cfg1_ = 0;
  const Status zero = write_all_zero();
  if (probe != Status::kOk) {
    io_ = nullptr;
    return counters_.note(probe);
  }
  return zero;
}

// (write_code's body, inline in write_volts: the call once per write less.)
[[gnu::always_inline]] inline Status AtAo10::put_code(unsigned channel, std::int32_t code) {
  if (io_ == nullptr) return counters_.note(Status::kNotReady);
  if (channel >= kChannels) return counters_.note(Status::kBadArgument);
  if (code < min_code(cfg_.coding) || code > max_code(cfg_.coding)) return counters_.note(Status::kOutOfRange);
  const std::uint16_t word = code_to_word(code, cfg_.coding);
  ports::PortIo& io = *io_;  // in a local: the calls through it cannot move it (no reload per access)
  if (channel == 0) {
    // In group 1, 0x0C is the FIFO: DAC0 is only reachable with GRP2WR set.
    const std::uint16_t cfg1 = cfg1_;
    io.out16(port(u16(Reg::kCfg1)), static_cast<std::uint16_t>(cfg1 | u16(Cfg1::kGrp2Wr)));
    io.out16(port(dac_offset(0)), word);
    io.out16(port(u16(Reg::kCfg1)), cfg1);
  } else {
    io.out16(port(dac_offset(channel)), word);
  }
  last_code_[channel] = code;
  ++writes_;
  return Status::kOk;
}

Status AtAo10::write_code(unsigned channel, std::int32_t code) { return put_code(channel, code); }

Status AtAo10::write_volts(unsigned channel, double volts) {
  // Clamp in the volt domain first: a huge or NaN value must not reach the integer cast.
  const double lo = code_to_volts(min_code(cfg_.coding), cfg_.coding);
  const double hi = code_to_volts(max_code(cfg_.coding), cfg_.coding);
  bool clamped = false;
  std::int32_t code = 0;
  if (!(volts == volts)) {
    clamped = true;  // NaN: 0 V is the only sensible output
  } else if (volts < lo) {
    code = min_code(cfg_.coding);
    clamped = volts < lo - volts_per_lsb(cfg_.coding) / 2;
  } else if (volts > hi) {
    code = max_code(cfg_.coding);
    clamped = volts > hi + volts_per_lsb(cfg_.coding) / 2;
  } else {
    code = volts_to_code_unclamped(volts, cfg_.coding);
  }
  const Status s = put_code(channel, code);
  if (s != Status::kOk) return s;
  return clamped ? counters_.note(Status::kOutOfRange) : Status::kOk;
}

Status AtAo10::write_all_zero() {
  Status first = Status::kOk;
  for (unsigned ch = 0; ch < kChannels; ++ch) {
    const Status s = write_code(ch, 0);
    if (first == Status::kOk) first = s;
  }
  return first;
}

}  // namespace exo::drivers::at_ao10
