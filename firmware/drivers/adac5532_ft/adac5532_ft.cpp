#include "firmware/drivers/adac5532_ft/adac5532_ft.hpp"

namespace exo::drivers::adac5532_ft {

Status Adac5532Ft::init(ports::PortIo& io) {
  io_ = nullptr;
  probe_ = {};
  if (const Status s = run_table(io, base_, kInitTable, &probe_); s != Status::kOk) return counters_.note(s);
  io_ = &io;  // a card that answers: reads may follow even after a controller fault
  const std::uint16_t st = io.in16(port(u16(Reg::kStatus)));
  if ((st & u16(StatusBit::kFault)) != 0) return counters_.note(Status::kNotReady);
  return Status::kOk;
}

Result<FtSample> Adac5532Ft::read() {
  if (io_ == nullptr) return {{}, counters_.note(Status::kNotReady)};
  ports::PortIo& io = *io_;  // in a local: the calls through it cannot move it (no reload per access)
  const ports::Port status = port(u16(Reg::kStatus));
  io.out16(port(u16(Reg::kControl)), u16(Control::kRequest));
  std::uint16_t st = 0;
  bool ready = false;
  for (unsigned poll = 0; poll < kReadyPolls && !ready; ++poll) {
    st = io.in16(status);
    if ((st & u16(StatusBit::kFault)) != 0) break;
    ready = (st & u16(StatusBit::kReady)) != 0;
  }
  if (!ready) {
    io.out16(port(u16(Reg::kControl)), 0);
    return {{}, counters_.note((st & u16(StatusBit::kFault)) != 0 ? Status::kNotReady : Status::kTimeout)};
  }
  FtSample s;
  bool out_of_range = false;
  for (unsigned k = 0; k < kAxes; ++k) {
    s.raw[k] = static_cast<std::int16_t>(io.in16(port(axis_offset(k))));
    if (s.raw[k] > kMaxValidCounts || s.raw[k] < -kMaxValidCounts) out_of_range = true;
    s.counts[k] = static_cast<std::int32_t>(s.raw[k]) - bias_[k];
  }
  s.sample_status = io.in16(port(u16(Reg::kSampleStatus)));
  io.out16(port(u16(Reg::kControl)), 0);  // release: the controller drops ready
  s.saturated = (s.sample_status & (u16(SampleBit::kAllSaturated) | u16(SampleBit::kControllerError))) != 0;
  ++samples_;
  if (out_of_range) return {s, counters_.note(Status::kOutOfRange)};
  if (s.saturated) return {s, counters_.note(Status::kOverflow)};
  return {s, Status::kOk};
}

Status Adac5532Ft::bias() {
  const auto r = read();
  if (!r.ok()) return r.status;
  bias_ = r.value.raw;
  return Status::kOk;
}

}  // namespace exo::drivers::adac5532_ft
