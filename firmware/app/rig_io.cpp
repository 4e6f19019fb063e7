#include "firmware/app/rig_io.hpp"

#include <cmath>
#include <utility>

#include "firmware/core/rounding.hpp"

namespace exo::app {
namespace {
void inc(std::uint32_t& c) {
  if (c != UINT32_MAX) ++c;
}

// Row i of the calibration matrix times the counts, k = 0..5 in order, without the products of
// the matrix's zero entries (rig.hpp's matrix is diagonal until a sensor's own is entered). The
// same bits as the full sum: a zero entry's term is a signed zero (the counts are finite), and a
// sum that starts at +0 is never -0 (x + y is -0 only for -0 + -0), so adding it changes nothing.
template <std::size_t i, std::size_t... k>
double ft_row(const std::array<std::int32_t, 6>& counts, std::index_sequence<k...>) {
  double v = 0.0;
  auto term = [&]<std::size_t kk>() {
    if constexpr (rig::kFtCalibration[i][kk] != 0.0) v += rig::kFtCalibration[i][kk] * static_cast<double>(counts[kk]);
  };
  (term.template operator()<k>(), ...);
  return v;
}
}  // namespace

void RigIo::report_init_failure(const ports::Region& r, Status s, const drivers::CheckFailure& why, std::FILE* err) {
  std::fprintf(err, "rig: %s at 0x%03x-0x%03x: %s", r.card, r.base, r.base + r.extent - 1u, to_string(s));
  if (why.failed) {
    const int digits = why.width == drivers::Width::k16 ? 4 : 2;
    std::fprintf(err, " (in%u at +0x%02x read 0x%0*x, a present card shows 0x%0*x under mask 0x%0*x)",
                 why.width == drivers::Width::k16 ? 16u : 8u, why.offset, digits, why.read, digits, why.expected, digits,
                 why.mask);
  }
  if (s == Status::kNotPresent)
    std::fprintf(err, ": an empty ISA slot reads all ones; is the card seated and jumpered to 0x%03x?", r.base);
  std::fputc('\n', err);
}

Status RigIo::init(ports::PortIo& io, std::FILE* err) {
  ready_ = false;
  // Outputs first: the DAC cards come up at 0 V before anything is read. Every card is brought
  // up even after one failed, so that each one present leaves its outputs safe and each
  // failure is named; the first failure is returned.
  struct Step {
    const ports::Region& region;
    Status status;
    const drivers::CheckFailure& why;
  };
  const Step steps[] = {
      {rig::kAoRegion, ao.init(io), ao.probe()},   {rig::kTrcRegion, trc.init(io), trc.probe()},
      {rig::kMioRegion, mio.init(io), mio.probe()}, {rig::kEncRegion, enc.init(io), enc.probe()},
      {rig::kFtRegion, ft.init(io), ft.probe()},
  };
  Status first = Status::kOk;
  for (const Step& s : steps) {
    if (s.status == Status::kOk) continue;
    report_init_failure(s.region, s.status, s.why, err);
    if (first == Status::kOk) first = s.status;
  }
  if (first != Status::kOk) return first;
  arm_power_written_ = true;  // trc.init() wrote arm power off
  arm_power_state_ = false;
  ready_ = true;
  return Status::kOk;
}

void RigIo::note_read(Status st, SensorFrame& s) {
  if (st == Status::kOk) return;
  inc(counters_.read_errors);
  ++s.read_errors;
}
void RigIo::note_write(Status st) {
  if (st != Status::kOk && st != Status::kOutOfRange) inc(counters_.write_errors);
  if (st == Status::kOutOfRange) inc(counters_.limit_clamps);
}
double RigIo::limit(double v, double lim) {
  if (!std::isfinite(v)) {
    inc(counters_.bad_commands);
    return 0.0;
  }
  if (v > lim || v < -lim) {
    inc(counters_.limit_clamps);
    return v > 0 ? lim : -lim;
  }
  return v;
}

double RigIo::exo_joint_rad(unsigned i, std::int64_t counts) {
  return rig::kExoHomeRad[i] + rig::kExoEncoderSign[i] * rig::kExoRadPerCount[i] * static_cast<double>(counts);
}

void RigIo::puma_joints_rad(const std::array<std::int64_t, 6>& counts, std::array<double, 6>& q) {
  for (unsigned j = 0; j < 6; ++j)
    q[j] = rig::kPumaRadPerCount[j] * static_cast<double>(counts[j] - rig::kPumaEncoderOffset[j]);
  // Wrist coupling (ROBOT.C order: joint 6 uses joint 5 before joint 5's own correction).
  q[5] -= q[3] * rig::kPumaWristCoupling[1] + q[4] * rig::kPumaWristCoupling[2];
  q[4] -= q[3] * rig::kPumaWristCoupling[0];
  for (unsigned j = 0; j < 6; ++j) q[j] += rig::kPumaJointOffsetRad[j];
}

std::int32_t RigIo::puma_dac_counts(unsigned j, double torque_nm) {
  return static_cast<std::int32_t>(round_half_away(torque_nm * rig::kPumaDacCountsPerNm[j]));
}

void RigIo::read_exo(SensorFrame& s) {
  if (!ready_) return;
  for (unsigned i = 0; i < 2; ++i) {
    const auto e = enc.read(rig::kEncExo[i]);
    note_read(e.status, s);
    if (e.ok()) s.exo_theta_rad[i] = exo_joint_rad(i, e.value);
  }
  for (unsigned i = 0; i < 2; ++i) {
    const auto p = mio.read(rig::kMioPsd[i], rig::kMioGainIndex);
    note_read(p.status, s);
    if (p.ok()) {
      s.psd_err_m[i] = p.value.volts * rig::kPsdMetresPerVolt[i];
      s.psd_saturated[i] = p.value.at_rail || std::fabs(p.value.volts) > rig::kPsdSaturationV;
    } else {
      s.psd_saturated[i] = true;  // no reading is not a centred coil
    }
    if (s.psd_saturated[i]) inc(counters_.psd_saturated);
  }
  if (rig::kHasCoilMonitor) {
    const auto c = mio.read(rig::kMioCoilMonitor, rig::kMioGainIndex);
    note_read(c.status, s);
    if (c.ok()) s.coil_current_a = c.value.volts * rig::kCoilMonitorAPerVolt;
  }
}

void RigIo::read_puma(SensorFrame& s) {
  if (!ready_) return;
  std::array<std::int64_t, 6> counts{};
  const Status st = trc.read_encoders(counts);
  note_read(st, s);
  if (st == Status::kOk) puma_joints_rad(counts, s.puma_q_rad);
  const auto status = trc.read_status();
  note_read(status.status, s);
  s.arm_power_on = status.ok() && (status.value & drivers::u16(drivers::trc004::StatusBit::kArmPowerOn)) != 0;
  // The pot right after the encoders: the two are read ~10-30 us of bus time apart. An uncalibrated
  // arm's encoders were preset to 0 at init: they and the pots differ by its pose, no comparison.
  s.puma_pot_joint = SensorFrame::kNoPot;
  s.puma_pot_failed = false;
  if (!trc.calibrated_at_init()) return;
  const unsigned j = pot_next_;
  pot_next_ = (pot_next_ + 1) % 6;
  double sum_v = 0.0;
  for (unsigned c = 0; c < rig::kPumaPotConversions; ++c) {
    const auto w = trc.read_adc(j);  // bounded: kAdcPolls status polls
    note_read(w.status, s);
    if (!w.ok()) {
      s.puma_pot_failed = true;
      return;
    }
    sum_v += drivers::trc004::Trc004::adc_volts(w.value);
  }
  s.puma_pot_joint = static_cast<std::uint8_t>(j);
  s.puma_pot_v = sum_v / rig::kPumaPotConversions;
}

void RigIo::read_ft(SensorFrame& s) {
  if (!ready_) return;
  const auto r = ft.read();
  note_read(r.status, s);
  bool valid = r.ok();
  if (r.ok()) {
    ft_same_reads_ = r.value.counts == ft_last_counts_ ? ft_same_reads_ + 1 : 0;
    ft_last_counts_ = r.value.counts;
    if (ft_same_reads_ + 1 >= kFtFrozenReads) valid = false;
    [&]<std::size_t... i>(std::index_sequence<i...>) {
      ((s.ft[i] = ft_row<i>(r.value.counts, std::make_index_sequence<6>{})), ...);
    }(std::make_index_sequence<6>{});
    for (unsigned i = 0; i < 6; ++i)
      if (std::fabs(s.ft[i]) > rig::kFtRange[i]) valid = false;
  }
  s.ft_valid = valid;
  if (!valid) inc(counters_.ft_invalid);
}

void RigIo::write_exo(const ActuatorFrame& a) {
  if (!ready_) return;
  const double coil_a = limit(a.coil_current_a, kCoilCurrentLimitA);
  note_write(ao.write_volts(rig::kAoCoil, coil_a / rig::kCoilAmpAPerVolt));
  for (unsigned i = 0; i < 2; ++i) {
    const double tau = limit(a.exo_torque_nm[i], rig::kExoTorqueLimitNm[i]);
    note_write(ao.write_volts(rig::kAoExoMotor[i], tau / rig::kExoNmPerVolt[i]));
  }
}

void RigIo::write_puma(const ActuatorFrame& a) {
  if (!ready_) return;
  for (unsigned j = 0; j < 6; ++j) {
    const double tau = limit(a.puma_torque_nm[j], rig::kPumaTorqueLimitNm[j]);
    note_write(trc.write_dac(j, puma_dac_counts(j, tau)));
  }
  if (!arm_power_written_ || arm_power_state_ != a.arm_power_enable) {
    note_write(trc.set_arm_power(a.arm_power_enable));
    arm_power_written_ = true;
    arm_power_state_ = a.arm_power_enable;
  }
}

void RigIo::write_safe() {
  if (!ready_) return;
  note_write(ao.write_all_zero());
  note_write(trc.write_all_zero());
  note_write(trc.set_arm_power(false));
  arm_power_written_ = true;
  arm_power_state_ = false;
}

Status RigIo::bias_ft() { return ft.bias(); }

std::uint32_t RigIo::driver_errors() const {
  return mio.counters().total() + ao.counters().total() + enc.counters().total() + trc.counters().total() +
         ft.counters().total();
}

}  // namespace exo::app
