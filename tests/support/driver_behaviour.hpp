// Behavioural driver tests, written once and run against any model of the rig's cards: the
// register-model fakes in tests/support/card_fakes.hpp (tests/unit/test_drv_behaviour.cpp) and
// the sim board's register-level emulators. Unlike the exact-sequence tests (scripted mock),
// these only say what a card presents and what the driver must report.
//
// A Harness is a default-constructible type (a fresh rig at power-up, every card at its
// rig.hpp base address) with this interface:
//
//   exo::ports::PortIo& io();                         port I/O reaching every card
//   // NI AT-MIO-16 (rig::kMioRegion)
//   void set_adc_volts(unsigned ch, double v);        volts at analog input ch (before the gain)
//   void set_adc_stuck(bool);                         conversions never complete
//   void set_adc_overflow(bool);                      status shows A/D overflow
//   // NI AT-AO-10 (rig::kAoRegion)
//   void set_dac_coding(exo::drivers::at_ao10::Coding);  the card's jumpers; called before init
//   double dac_volts(unsigned ch);                    output voltage of DAC ch
//   // Tech-80 5312B (rig::kEncRegion)
//   void set_encoder_counts(unsigned ch, std::int64_t n);  quadrature position of input ch, in
//                                                     counts since power-up (x4); the counter
//                                                     follows it modulo 2^24
//   // TRC004 (rig::kTrcRegion)
//   void set_calibrated(bool);                        status "calibrated" bit at power-up
//   void set_puma_counts(unsigned j, std::int64_t n); quadrature position of joint j in counts
//                                                     since power-up; the 16-bit counter follows
//                                                     it modulo 2^16 (plus any preset)
//   double puma_dac_volts(unsigned j);                DAC j output: (code - 0x800) / -204.8
//   void set_arm_power_switch(bool);                  the arm's own power switch; status
//                                                     "arm power on" = enable bit && switch
//   bool arm_power_enabled();                         discrete "arm power enable" as written
//   void set_puma_adc_volts(unsigned ch, double v);   volts at TRC004 ADC input ch
//   void set_puma_adc_stuck(bool);                    the ADC stays busy
//   // ADAC 5532 + ATI F/T (rig::kFtRegion)
//   void set_ft_counts(const std::array<std::int16_t, 6>&);  the controller's six output words
//   void set_ft_stuck(bool);                          the controller never raises ready
//   void set_ft_saturated(unsigned axis, bool);       gauge saturation flag of an axis
//   void set_ft_fault(bool);                          the controller reports a fault
//   // Every card
//   void remove_card(const exo::ports::Region&);     take the card out of its slot before init:
//                                                     its region decodes nothing (reads all ones)
//
// Use: #include this header in exactly one test .cpp of a binary, then
//   INSTANTIATE_TYPED_TEST_SUITE_P(MyModel, AtMio16Behaviour, ::testing::Types<MyHarness>);
// and likewise for AtAo10Behaviour, Tech80Behaviour, Trc004Behaviour, AdacFtBehaviour.
#pragma once
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "firmware/drivers/adac5532_ft/adac5532_ft.hpp"
#include "firmware/drivers/at_ao10/at_ao10.hpp"
#include "firmware/drivers/at_mio16/at_mio16.hpp"
#include "firmware/drivers/tech80_5312b/tech80_5312b.hpp"
#include "firmware/drivers/trc004/trc004.hpp"
#include "firmware/rig/rig.hpp"

namespace exo::test::behaviour {

namespace mio = drivers::at_mio16;
namespace ao = drivers::at_ao10;
namespace enc = drivers::tech80_5312b;
namespace trc = drivers::trc004;
namespace ft = drivers::adac5532_ft;

inline constexpr double kMioLsbV = 20.0 / 4096.0;  // +-10 V over 12 bits

inline mio::AtMio16 make_mio(mio::Coding coding) {
  return mio::AtMio16(rig::kMioRegion.base, {coding, rig::kMioCodingBitSetForStraight});
}

// Each driver's init on an empty slot: kNotPresent, counted, not ready afterwards (its reads and
// writes then return kNotReady).
template <class H, class D>
void expect_not_present(H& h, const ports::Region& r, D& d) {
  h.remove_card(r);
  EXPECT_EQ(d.init(h.io()), Status::kNotPresent) << r.card;
  EXPECT_TRUE(d.probe().failed) << r.card;
  EXPECT_FALSE(d.ready()) << r.card;
  EXPECT_EQ(d.counters().not_ready, 1u) << r.card;
}

// ------------------------------------------------------------------ AT-MIO-16
template <class H>
class AtMio16Behaviour : public ::testing::Test {
 protected:
  H h;
};
TYPED_TEST_SUITE_P(AtMio16Behaviour);

TYPED_TEST_P(AtMio16Behaviour, ReadsThePresentedVoltageInBothCodings) {
  for (const auto coding : {mio::Coding::kStraightBinary, mio::Coding::kTwosComplement}) {
    auto adc = make_mio(coding);
    ASSERT_EQ(adc.init(this->h.io()), Status::kOk);
    for (const unsigned ch : {rig::kMioPsdProximal, rig::kMioPsdDistal, rig::kMioCoilMonitor}) {
      // Both ends of the range (-FS and +FS - 1 LSB), zero, and values between.
      for (const double v : {-10.0, -4.2, 0.0, 0.0049, 3.3, 10.0 - kMioLsbV}) {
        this->h.set_adc_volts(ch, v);
        const auto r = adc.read(ch);
        ASSERT_EQ(r.status, Status::kOk) << "ch " << ch << " v " << v;
        EXPECT_NEAR(r.value.volts, v, kMioLsbV) << "ch " << ch << " coding " << static_cast<int>(coding);
      }
    }
    EXPECT_EQ(adc.counters().total(), 0u);
  }
}

TYPED_TEST_P(AtMio16Behaviour, GainDividesTheRange) {
  auto adc = make_mio(rig::kMioCoding);
  ASSERT_EQ(adc.init(this->h.io()), Status::kOk);
  this->h.set_adc_volts(rig::kMioPsdProximal, 0.5);
  const auto r = adc.read(rig::kMioPsdProximal, 1);  // gain 10: +-1 V range
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_NEAR(r.value.volts, 0.5, kMioLsbV / 10);
}

TYPED_TEST_P(AtMio16Behaviour, FlagsTheRailsBeyondFullScale) {
  auto adc = make_mio(rig::kMioCoding);
  ASSERT_EQ(adc.init(this->h.io()), Status::kOk);
  this->h.set_adc_volts(rig::kMioPsdDistal, 12.0);
  auto r = adc.read(rig::kMioPsdDistal);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_TRUE(r.value.at_rail);
  EXPECT_NEAR(r.value.volts, 10.0 - kMioLsbV, 1e-9);
  this->h.set_adc_volts(rig::kMioPsdDistal, -12.0);
  r = adc.read(rig::kMioPsdDistal);
  EXPECT_TRUE(r.value.at_rail);
  EXPECT_NEAR(r.value.volts, -10.0, 1e-9);
  this->h.set_adc_volts(rig::kMioPsdDistal, 1.0);
  EXPECT_FALSE(adc.read(rig::kMioPsdDistal).value.at_rail);
}

TYPED_TEST_P(AtMio16Behaviour, TimesOutWhenTheConverterNeverFinishesAndRecovers) {
  auto adc = make_mio(rig::kMioCoding);
  ASSERT_EQ(adc.init(this->h.io()), Status::kOk);
  this->h.set_adc_stuck(true);
  EXPECT_EQ(adc.read(rig::kMioPsdProximal).status, Status::kTimeout);
  EXPECT_EQ(adc.counters().timeouts, 1u);
  this->h.set_adc_stuck(false);
  this->h.set_adc_volts(rig::kMioPsdProximal, 2.0);
  const auto r = adc.read(rig::kMioPsdProximal);
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_NEAR(r.value.volts, 2.0, kMioLsbV);
}

TYPED_TEST_P(AtMio16Behaviour, ReportsAndCountsOverflow) {
  auto adc = make_mio(rig::kMioCoding);
  ASSERT_EQ(adc.init(this->h.io()), Status::kOk);
  this->h.set_adc_overflow(true);
  EXPECT_EQ(adc.read(rig::kMioPsdProximal).status, Status::kOverflow);
  EXPECT_EQ(adc.counters().overflows, 1u);
  this->h.set_adc_overflow(false);
  EXPECT_EQ(adc.read(rig::kMioPsdProximal).status, Status::kOk);
}

TYPED_TEST_P(AtMio16Behaviour, AnEmptySlotIsNotPresent) {
  auto adc = make_mio(rig::kMioCoding);
  expect_not_present(this->h, rig::kMioRegion, adc);
  EXPECT_EQ(adc.read(rig::kMioPsdProximal).status, Status::kNotReady);
}

REGISTER_TYPED_TEST_SUITE_P(AtMio16Behaviour, ReadsThePresentedVoltageInBothCodings, GainDividesTheRange,
                            FlagsTheRailsBeyondFullScale, TimesOutWhenTheConverterNeverFinishesAndRecovers,
                            ReportsAndCountsOverflow, AnEmptySlotIsNotPresent);

// ------------------------------------------------------------------ AT-AO-10
template <class H>
class AtAo10Behaviour : public ::testing::Test {
 protected:
  H h;
};
TYPED_TEST_SUITE_P(AtAo10Behaviour);

TYPED_TEST_P(AtAo10Behaviour, InitLeavesEveryDacAtZeroVolts) {
  this->h.set_dac_coding(ao::Coding::kBipolarTwosComplement);
  ao::AtAo10 dac(rig::kAoRegion.base, {ao::Coding::kBipolarTwosComplement});
  ASSERT_EQ(dac.init(this->h.io()), Status::kOk);
  for (unsigned ch = 0; ch < ao::kChannels; ++ch) EXPECT_NEAR(this->h.dac_volts(ch), 0.0, 1e-9) << ch;
}

TYPED_TEST_P(AtAo10Behaviour, CodesMapToVoltsBipolarOnEveryChannelIncludingDac0) {
  this->h.set_dac_coding(ao::Coding::kBipolarTwosComplement);
  ao::AtAo10 dac(rig::kAoRegion.base, {ao::Coding::kBipolarTwosComplement});
  ASSERT_EQ(dac.init(this->h.io()), Status::kOk);
  const double lsb = 20.0 / 4096.0;
  for (unsigned ch = 0; ch < ao::kChannels; ++ch) {
    for (const double v : {-10.0, -3.0, 0.0, lsb, 5.0, 10.0 - lsb}) {
      ASSERT_EQ(dac.write_volts(ch, v), Status::kOk);
      EXPECT_NEAR(this->h.dac_volts(ch), v, lsb / 2 + 1e-12) << "ch " << ch;
    }
    ASSERT_EQ(dac.write_volts(ch, 0.25 * ch), Status::kOk);  // leave a distinct value per channel
  }
  for (unsigned ch = 0; ch < ao::kChannels; ++ch) EXPECT_NEAR(this->h.dac_volts(ch), 0.25 * ch, lsb / 2) << ch;
}

TYPED_TEST_P(AtAo10Behaviour, CodesMapToVoltsUnipolar) {
  this->h.set_dac_coding(ao::Coding::kUnipolarStraight);
  ao::AtAo10 dac(rig::kAoRegion.base, {ao::Coding::kUnipolarStraight});
  ASSERT_EQ(dac.init(this->h.io()), Status::kOk);
  const double lsb = 10.0 / 4096.0;
  for (const unsigned ch : {0u, 1u, 9u}) {
    for (const double v : {0.0, lsb, 2.5, 10.0 - lsb}) {
      ASSERT_EQ(dac.write_volts(ch, v), Status::kOk);
      EXPECT_NEAR(this->h.dac_volts(ch), v, lsb / 2 + 1e-12) << "ch " << ch;
    }
  }
}

TYPED_TEST_P(AtAo10Behaviour, ClampsAndReportsOutOfRange) {
  this->h.set_dac_coding(ao::Coding::kBipolarTwosComplement);
  ao::AtAo10 dac(rig::kAoRegion.base, {ao::Coding::kBipolarTwosComplement});
  ASSERT_EQ(dac.init(this->h.io()), Status::kOk);
  EXPECT_EQ(dac.write_volts(rig::kAoCoil, 12.0), Status::kOutOfRange);
  EXPECT_NEAR(this->h.dac_volts(rig::kAoCoil), 10.0 - 20.0 / 4096.0, 1e-9);
  EXPECT_EQ(dac.write_volts(rig::kAoCoil, -11.0), Status::kOutOfRange);
  EXPECT_NEAR(this->h.dac_volts(rig::kAoCoil), -10.0, 1e-9);
  EXPECT_EQ(dac.counters().out_of_range, 2u);
}

TYPED_TEST_P(AtAo10Behaviour, AnEmptySlotIsNotPresent) {
  ao::AtAo10 dac(rig::kAoRegion.base, {rig::kAoCoding});
  expect_not_present(this->h, rig::kAoRegion, dac);
  EXPECT_EQ(dac.write_volts(0, 1.0), Status::kNotReady);
}

REGISTER_TYPED_TEST_SUITE_P(AtAo10Behaviour, InitLeavesEveryDacAtZeroVolts, CodesMapToVoltsBipolarOnEveryChannelIncludingDac0,
                            CodesMapToVoltsUnipolar, ClampsAndReportsOutOfRange, AnEmptySlotIsNotPresent);

// ------------------------------------------------------------------ Tech-80 5312B
template <class H>
class Tech80Behaviour : public ::testing::Test {
 protected:
  H h;
};
TYPED_TEST_SUITE_P(Tech80Behaviour);

TYPED_TEST_P(Tech80Behaviour, FollowsThePositionFromZeroAtInit) {
  enc::Tech80_5312b e(rig::kEncRegion.base);
  this->h.set_encoder_counts(0, 500);
  this->h.set_encoder_counts(1, -700);
  ASSERT_EQ(e.init(this->h.io()), Status::kOk);  // init resets the counters: here is zero
  this->h.set_encoder_counts(0, 500 + 1234);
  this->h.set_encoder_counts(1, -700 - 5678);
  EXPECT_EQ(e.read(0).value, 1234);
  EXPECT_EQ(e.read(1).value, -5678);
}

TYPED_TEST_P(Tech80Behaviour, UnwrapsPastTheCounterRangeInBothDirections) {
  enc::Tech80_5312b e(rig::kEncRegion.base);
  ASSERT_EQ(e.init(this->h.io()), Status::kOk);
  // Steps of 3e6 counts (< 2^23) up to 4e7 (> 2^24 + 2^23) and back down to -4e7.
  std::int64_t n = 0;
  for (; n < 40'000'000; n += 3'000'000) {
    this->h.set_encoder_counts(0, n);
    this->h.set_encoder_counts(1, -n);
    ASSERT_EQ(e.read(0).value, n);
    ASSERT_EQ(e.read(1).value, -n);
  }
  for (; n > -40'000'000; n -= 3'000'000) {
    this->h.set_encoder_counts(0, n);
    ASSERT_EQ(e.read(0).value, n);
  }
  EXPECT_LT(n, -(std::int64_t{1} << 24));
}

TYPED_TEST_P(Tech80Behaviour, AnEmptySlotIsNotPresent) {
  enc::Tech80_5312b e(rig::kEncRegion.base);
  expect_not_present(this->h, rig::kEncRegion, e);
  EXPECT_EQ(e.read(0).status, Status::kNotReady);
}

REGISTER_TYPED_TEST_SUITE_P(Tech80Behaviour, FollowsThePositionFromZeroAtInit, UnwrapsPastTheCounterRangeInBothDirections,
                            AnEmptySlotIsNotPresent);

// ------------------------------------------------------------------ TRC004
template <class H>
class Trc004Behaviour : public ::testing::Test {
 protected:
  H h;
};
TYPED_TEST_SUITE_P(Trc004Behaviour);

TYPED_TEST_P(Trc004Behaviour, InitLeavesOutputsSafe) {
  trc::Trc004 t(rig::kTrcRegion.base);
  ASSERT_EQ(t.init(this->h.io()), Status::kOk);
  for (unsigned j = 0; j < trc::kJoints; ++j) EXPECT_NEAR(this->h.puma_dac_volts(j), 0.0, 1e-9) << j;
  EXPECT_FALSE(this->h.arm_power_enabled());
}

TYPED_TEST_P(Trc004Behaviour, UncalibratedCountersStartAtZeroAndUnwrapBothWays) {
  this->h.set_calibrated(false);
  for (unsigned j = 0; j < trc::kJoints; ++j) this->h.set_puma_counts(j, 777);
  trc::Trc004 t(rig::kTrcRegion.base);
  ASSERT_EQ(t.init(this->h.io()), Status::kOk);
  std::array<std::int64_t, 6> q{};
  for (std::int64_t n = 0; n <= 200'000; n += 20'000) {  // steps < 2^15, total > 3 * 2^16
    for (unsigned j = 0; j < trc::kJoints; ++j) this->h.set_puma_counts(j, 777 + (j % 2 ? -n : n));
    ASSERT_EQ(t.read_encoders(q), Status::kOk);
    for (unsigned j = 0; j < trc::kJoints; ++j) ASSERT_EQ(q[j], j % 2 ? -n : n) << "joint " << j;
  }
}

TYPED_TEST_P(Trc004Behaviour, CalibratedArmKeepsItsCount) {
  this->h.set_calibrated(true);
  this->h.set_puma_counts(3, 8000 + 1500);
  trc::Trc004 t(rig::kTrcRegion.base);
  ASSERT_EQ(t.init(this->h.io()), Status::kOk);
  EXPECT_TRUE(t.calibrated_at_init());
  std::array<std::int64_t, 6> q{};
  ASSERT_EQ(t.read_encoders(q), Status::kOk);
  EXPECT_EQ(q[3], 9500);
}

TYPED_TEST_P(Trc004Behaviour, DacCountsMapToVoltsAndClampAtBothEnds) {
  trc::Trc004 t(rig::kTrcRegion.base);
  ASSERT_EQ(t.init(this->h.io()), Status::kOk);
  for (unsigned j = 0; j < trc::kJoints; ++j) {
    ASSERT_EQ(t.write_dac(j, 409), Status::kOk);  // 409 / -204.8 = -1.997 V
    EXPECT_NEAR(this->h.puma_dac_volts(j), 409 / -204.8, 1e-9);
    ASSERT_EQ(t.write_dac(j, -2048), Status::kOk);  // code 0: +10 V
    EXPECT_NEAR(this->h.puma_dac_volts(j), 10.0, 1e-9);
    ASSERT_EQ(t.write_dac(j, 2047), Status::kOk);  // code 0xFFF: -9.995 V
    EXPECT_NEAR(this->h.puma_dac_volts(j), 2047 / -204.8, 1e-9);
    EXPECT_EQ(t.write_dac(j, 5000), Status::kOutOfRange);
    EXPECT_NEAR(this->h.puma_dac_volts(j), 2047 / -204.8, 1e-9);
    EXPECT_EQ(t.write_dac(j, -5000), Status::kOutOfRange);
    EXPECT_NEAR(this->h.puma_dac_volts(j), 10.0, 1e-9);
  }
}

TYPED_TEST_P(Trc004Behaviour, ArmPowerNeedsEnableAndSwitch) {
  trc::Trc004 t(rig::kTrcRegion.base);
  ASSERT_EQ(t.init(this->h.io()), Status::kOk);
  const auto on = [&] { return (t.read_status().value & drivers::u16(trc::StatusBit::kArmPowerOn)) != 0; };
  this->h.set_arm_power_switch(true);
  EXPECT_FALSE(on());
  ASSERT_EQ(t.set_arm_power(true), Status::kOk);
  EXPECT_TRUE(this->h.arm_power_enabled());
  EXPECT_TRUE(on());
  this->h.set_arm_power_switch(false);
  EXPECT_FALSE(on());
  ASSERT_EQ(t.set_arm_power(false), Status::kOk);
  EXPECT_FALSE(this->h.arm_power_enabled());
}

TYPED_TEST_P(Trc004Behaviour, AdcReadsVoltsAndTimesOutWhenBusy) {
  trc::Trc004 t(rig::kTrcRegion.base);
  ASSERT_EQ(t.init(this->h.io()), Status::kOk);
  this->h.set_puma_adc_volts(2, 5.0);
  auto r = t.read_adc(2);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_NEAR(trc::Trc004::adc_volts(r.value), 5.0, 16 * trc::kAdcVoltsPerLsb16);
  this->h.set_puma_adc_stuck(true);
  r = t.read_adc(2);
  EXPECT_EQ(r.status, Status::kTimeout);
  EXPECT_EQ(t.counters().timeouts, 1u);
  this->h.set_puma_adc_stuck(false);
  EXPECT_EQ(t.read_adc(2).status, Status::kOk);
}

TYPED_TEST_P(Trc004Behaviour, AnEmptySlotIsNotPresentCalibratedOrNot) {
  for (const bool calibrated : {false, true}) {
    TypeParam fresh;  // a rig at power-up for each case
    fresh.set_calibrated(calibrated);
    trc::Trc004 t(rig::kTrcRegion.base);
    expect_not_present(fresh, rig::kTrcRegion, t);
    EXPECT_EQ(t.set_arm_power(true), Status::kNotReady);
  }
}

REGISTER_TYPED_TEST_SUITE_P(Trc004Behaviour, InitLeavesOutputsSafe, UncalibratedCountersStartAtZeroAndUnwrapBothWays,
                            CalibratedArmKeepsItsCount, DacCountsMapToVoltsAndClampAtBothEnds, ArmPowerNeedsEnableAndSwitch,
                            AdcReadsVoltsAndTimesOutWhenBusy, AnEmptySlotIsNotPresentCalibratedOrNot);

// ------------------------------------------------------------------ ADAC 5532 + ATI F/T
template <class H>
class AdacFtBehaviour : public ::testing::Test {
 protected:
  H h;
};
TYPED_TEST_SUITE_P(AdacFtBehaviour);

TYPED_TEST_P(AdacFtBehaviour, ReadsSixAxesAndBiases) {
  ft::Adac5532Ft f(rig::kFtRegion.base);
  ASSERT_EQ(f.init(this->h.io()), Status::kOk);
  const std::array<std::int16_t, 6> a{100, -200, 300, -400, 500, -600};
  this->h.set_ft_counts(a);
  auto r = f.read();
  ASSERT_EQ(r.status, Status::kOk);
  for (unsigned k = 0; k < 6; ++k) EXPECT_EQ(r.value.counts[k], a[k]) << k;
  ASSERT_EQ(f.bias(), Status::kOk);
  const std::array<std::int16_t, 6> b{-30000, 30000, 0, 18833, -18833, 1};
  this->h.set_ft_counts(b);
  r = f.read();
  ASSERT_EQ(r.status, Status::kOk);
  for (unsigned k = 0; k < 6; ++k) EXPECT_EQ(r.value.counts[k], b[k] - a[k]) << k;
}

TYPED_TEST_P(AdacFtBehaviour, TimesOutWhenNeverReady) {
  ft::Adac5532Ft f(rig::kFtRegion.base);
  ASSERT_EQ(f.init(this->h.io()), Status::kOk);
  this->h.set_ft_stuck(true);
  EXPECT_EQ(f.read().status, Status::kTimeout);
  EXPECT_EQ(f.counters().timeouts, 1u);
  this->h.set_ft_stuck(false);
  EXPECT_EQ(f.read().status, Status::kOk);
}

TYPED_TEST_P(AdacFtBehaviour, FlagsSaturationRangeAndFault) {
  ft::Adac5532Ft f(rig::kFtRegion.base);
  ASSERT_EQ(f.init(this->h.io()), Status::kOk);
  this->h.set_ft_saturated(2, true);
  auto r = f.read();
  EXPECT_EQ(r.status, Status::kOverflow);
  EXPECT_TRUE(r.value.saturated);
  this->h.set_ft_saturated(2, false);
  this->h.set_ft_counts({0, 0, 0, 0, 0, 31000});
  EXPECT_EQ(f.read().status, Status::kOutOfRange);
  this->h.set_ft_counts({0, 0, 0, 0, 0, 0});
  EXPECT_EQ(f.read().status, Status::kOk);
  this->h.set_ft_fault(true);
  EXPECT_EQ(f.read().status, Status::kNotReady);
  ft::Adac5532Ft g(rig::kFtRegion.base);
  EXPECT_EQ(g.init(this->h.io()), Status::kNotReady);
}

TYPED_TEST_P(AdacFtBehaviour, AnEmptySlotIsNotPresent) {
  ft::Adac5532Ft f(rig::kFtRegion.base);
  expect_not_present(this->h, rig::kFtRegion, f);
  EXPECT_EQ(f.read().status, Status::kNotReady);
}

REGISTER_TYPED_TEST_SUITE_P(AdacFtBehaviour, ReadsSixAxesAndBiases, TimesOutWhenNeverReady, FlagsSaturationRangeAndFault,
                            AnEmptySlotIsNotPresent);

}  // namespace exo::test::behaviour
