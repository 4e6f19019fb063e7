// A stand-in for the firmware's control tasks, for the sim board's own tests and benchmark:
// the real drivers over the board's PortIo, one tick at a time - PSD and encoder reads, an
// exoskeleton tracking PD with the gravity terms, a coil spring toward home, PUMA gravity
// hold with arm power on, an F/T read. Only the drivers and rig.hpp: it knows nothing of the
// plant behind the registers. Header-only (the benchmark links no test support objects).
#pragma once
#include <array>
#include <cmath>
#include <cstdint>

#include "firmware/control/puma_rne.hpp"
#include "firmware/drivers/adac5532_ft/adac5532_ft.hpp"
#include "firmware/drivers/at_ao10/at_ao10.hpp"
#include "firmware/drivers/at_mio16/at_mio16.hpp"
#include "firmware/drivers/tech80_5312b/tech80_5312b.hpp"
#include "firmware/drivers/trc004/trc004.hpp"
#include "firmware/rig/rig.hpp"

namespace exo::test {

class SimStandIn {
 public:
  explicit SimStandIn(ports::PortIo& io) : io_(io) {}

  bool init() {
    bool ok = mio_.init(io_) == Status::kOk;
    ok = ao_.init(io_) == Status::kOk && ok;
    ok = enc_.init(io_) == Status::kOk && ok;
    ok = trc_.init(io_) == Status::kOk && ok;
    ok = ft_.init(io_) == Status::kOk && ok;
    ok = trc_.set_arm_power(true) == Status::kOk && ok;
    return ok;
  }

  // One 1 ms tick of reads, control and writes.
  void tick() {
    ++ticks;
    for (unsigned i = 0; i < 2; ++i) {
      const auto r = mio_.read(rig::kMioPsd[i]);
      if (r.ok()) psd_m[i] = r.value.volts * rig::kPsdMetresPerVolt[i];
      else ++read_errors;
      const auto e = enc_.read(rig::kEncExo[i]);
      if (e.ok()) theta[i] = rig::kExoHomeRad[i] + rig::kExoEncoderSign[i] * static_cast<double>(e.value) * rig::kExoRadPerCount[i];
      else ++read_errors;
    }
    // Exoskeleton: drive the PSD error to zero (angle error = arc error / radius).
    constexpr double kRadius[2] = {0.05, 0.03};
    for (unsigned i = 0; i < 2; ++i) {
      const double w = (theta[i] - last_theta[i]) / 1e-3;
      last_theta[i] = theta[i];
      const double tau = 4.0 * psd_m[i] / kRadius[i] - 0.05 * w;
      (void)ao_.write_volts(rig::kAoExoMotor[i], tau / rig::kExoNmPerVolt[i]);
    }
    // Coil: a soft spring toward the home arc position.
    const double force_n = -20.0 * psd_m[0];
    (void)ao_.write_volts(rig::kAoCoil, force_n / rig::kCoilNPerA / rig::kCoilAmpAPerVolt);
    // PUMA every third tick: gravity hold at the measured pose.
    if (ticks % 3 == 0) {
      std::array<std::int64_t, 6> c{};
      if (trc_.read_encoders(c) == Status::kOk) {
        double a[6];
        for (unsigned j = 0; j < 6; ++j) a[j] = static_cast<double>(c[j] - rig::kPumaEncoderOffset[j]) * rig::kPumaRadPerCount[j];
        a[5] -= rig::kPumaWristCoupling[1] * a[3] + rig::kPumaWristCoupling[2] * a[4];  // ROBOT.C order
        a[4] -= rig::kPumaWristCoupling[0] * a[3];
        control::puma::Vec6 q;
        for (int j = 0; j < 6; ++j) q[j] = a[j] + rig::kPumaJointOffsetRad[static_cast<unsigned>(j)];
        puma_q = q;
        const auto g = control::puma::gravity(q);
        for (unsigned j = 0; j < 6; ++j)
          (void)trc_.write_dac(j, static_cast<std::int32_t>(std::lround(g[static_cast<int>(j)] * rig::kPumaDacCountsPerNm[j])));
      }
      const auto f = ft_.read();
      if (f.ok()) ft_counts = f.value.counts;
      else ++read_errors;
    }
  }

  std::uint64_t ticks = 0;
  std::uint32_t read_errors = 0;
  std::array<double, 2> psd_m{}, theta{rig::kExoHomeRad[0], rig::kExoHomeRad[1]}, last_theta{rig::kExoHomeRad[0], rig::kExoHomeRad[1]};
  control::puma::Vec6 puma_q = control::puma::Vec6::Zero();
  std::array<std::int32_t, 6> ft_counts{};

  drivers::at_mio16::AtMio16 mio_{rig::kMioRegion.base, {rig::kMioCoding, rig::kMioCodingBitSetForStraight}};
  drivers::at_ao10::AtAo10 ao_{rig::kAoRegion.base, {rig::kAoCoding}};
  drivers::tech80_5312b::Tech80_5312b enc_{rig::kEncRegion.base};
  drivers::trc004::Trc004 trc_{rig::kTrcRegion.base};
  drivers::adac5532_ft::Adac5532Ft ft_{rig::kFtRegion.base};

 private:
  ports::PortIo& io_;
};

}  // namespace exo::test
