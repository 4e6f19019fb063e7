#include "firmware/drivers/trc004/trc004.hpp"

namespace exo::drivers::trc004 {

Status Trc004::init(ports::PortIo& io) {
  io_ = nullptr;
  probe_ = {};
  discrete_ = 0;
  dac_.fill(kDacZero);
  if (const Status s = run_table(io, base_, init_head_table(), &probe_); s != Status::kOk) return counters_.note(s);
  const std::uint16_t st = io.in16(port(u16(Reg::kStatus)));
  calibrated_ = (st & u16(StatusBit::kCalibrated)) != 0;
  if (calibrated_) {
    io.out16(port(u16(Reg::kDiscrete)), u16(Discrete::kCalibrated));  // keep the calibration marker
    discrete_ = u16(Discrete::kCalibrated);
  } else {
    const Status s = run_table(io, base_, preset_probe_table(), &probe_);
    // Presets to 0 also after a failed read-back: the counters then start where ROBOT.C's do.
    const Status zero = run_table(io, base_, preset_zero_table());
    if (s != Status::kOk) return counters_.note(s);
    if (zero != Status::kOk) return counters_.note(zero);
  }
  io_ = &io;
  for (unsigned j = 0; j < kJoints; ++j) {
    last_[j] = io.in16(port(count_offset(j)));
    pos_[j] = static_cast<std::int16_t>(last_[j]);
  }
  return Status::kOk;
}

Status Trc004::read_encoders(std::array<std::int64_t, kJoints>& out) {
  if (io_ == nullptr) return counters_.note(Status::kNotReady);
  ports::PortIo& io = *io_;  // in a local: the calls through it cannot move it (no reload per access)
  for (unsigned j = 0; j < kJoints; ++j) {
    const std::uint16_t now = io.in16(port(count_offset(j)));
    pos_[j] += delta16(now, last_[j]);
    last_[j] = now;
    out[j] = pos_[j];
  }
  return Status::kOk;
}

Result<std::uint16_t> Trc004::read_status() {
  if (io_ == nullptr) return {0, counters_.note(Status::kNotReady)};
  return {io_->in16(port(u16(Reg::kStatus))), Status::kOk};
}

Result<std::int16_t> Trc004::read_index(unsigned joint) {
  if (io_ == nullptr) return {0, counters_.note(Status::kNotReady)};
  if (joint >= kJoints) return {0, counters_.note(Status::kBadArgument)};
  return {static_cast<std::int16_t>(io_->in16(port(index_offset(joint)))), Status::kOk};
}

Status Trc004::write_dac(unsigned joint, std::int32_t offset_counts) {
  if (io_ == nullptr) return counters_.note(Status::kNotReady);
  if (joint >= kJoints) return counters_.note(Status::kBadArgument);
  std::int32_t code = static_cast<std::int32_t>(kDacZero) + offset_counts;
  bool clamped = false;
  if (code < kDacMin) {
    code = kDacMin;
    clamped = true;
  } else if (code > kDacMax) {
    code = kDacMax;
    clamped = true;
  }
  dac_[joint] = static_cast<std::uint16_t>(code);
  io_->out16(port(dac_offset(joint)), dac_[joint]);
  return clamped ? counters_.note(Status::kOutOfRange) : Status::kOk;
}

Status Trc004::write_all_zero() {
  if (io_ == nullptr) return counters_.note(Status::kNotReady);
  Status first = Status::kOk;
  for (unsigned j = 0; j < kJoints; ++j) {
    const Status s = write_dac(j, 0);  // 0 counts cannot clamp: kOk, kept general anyway
    if (first == Status::kOk) first = s;
  }
  return first;
}

Status Trc004::set_arm_power(bool enable) {
  if (io_ == nullptr) return counters_.note(Status::kNotReady);
  const auto bit = u16(Discrete::kArmPowerEnable);
  write_discrete(static_cast<std::uint16_t>(enable ? (discrete_ | bit) : (discrete_ & ~bit)));
  return Status::kOk;
}

void Trc004::write_discrete(std::uint16_t v) {
  discrete_ = v;
  io_->out16(port(u16(Reg::kDiscrete)), v);
}

Result<std::uint16_t> Trc004::read_adc(unsigned channel) {
  if (io_ == nullptr) return {0, counters_.note(Status::kNotReady)};
  if (channel >= kAdcChannels) return {0, counters_.note(Status::kBadArgument)};
  const auto mask = u16(Discrete::kAdcDoneMask);
  write_discrete(static_cast<std::uint16_t>(discrete_ | mask));
  ports::PortIo& io = *io_;  // in a local: the calls through it cannot move it (no reload per poll)
  const ports::Port status = port(u16(Reg::kStatus));
  io.out16(port(u16(Reg::kAdcMux)), static_cast<std::uint16_t>((channel << kAdcMuxShift) | kAdcCommand));
  bool done = false;
  for (unsigned poll = 0; poll < kAdcPolls && !done; ++poll) {
    done = (io.in16(status) & u16(StatusBit::kAdcBusy)) == 0;
  }
  std::uint16_t word = 0;
  if (done) word = static_cast<std::uint16_t>(io.in16(port(u16(Reg::kAdcValue))) & kAdcValueMask);
  write_discrete(static_cast<std::uint16_t>(discrete_ & ~mask));
  if (!done) return {0, counters_.note(Status::kTimeout)};
  return {word, Status::kOk};
}

}  // namespace exo::drivers::trc004
