// TRC004 driver against the scripted port mock: init (safe outputs, calibration check, presets),
// encoder reads with unwrap both ways, DAC codes at both ends, arm power, the bounded ADC wait.
#include <gtest/gtest.h>

#include "firmware/drivers/trc004/trc004.hpp"
#include "tests/support/port_mock.hpp"

namespace {
using namespace exo;
using namespace exo::drivers::trc004;
using exo::test::ScriptedPortMock;

constexpr ports::Port kBase = 0x280;
constexpr ports::Port P(unsigned off) { return static_cast<ports::Port>(kBase + off); }

void expect_init(ScriptedPortMock& m, bool calibrated, const std::array<std::uint16_t, 6>& first = {}) {
  m.expect_out16(P(0x2E), 0x0000);  // discrete: arm power off, index arms off
  for (unsigned j = 0; j < 6; ++j) m.expect_out16(P(0x30 + 2 * j), 0x0800);
  m.expect_in16(P(0x0C), calibrated ? 0x0040 : 0x0000);  // probe: no ADC busy
  m.expect_in16(P(0x0C), calibrated ? 0x0040 : 0x0000);
  if (calibrated) {
    m.expect_out16(P(0x2E), 0x0040);
  } else {
    // Probe: the presets read back (high byte), arm moving by a few counts meanwhile; then 0.
    for (unsigned j = 0; j < 6; ++j) m.expect_out16(P(0x20 + 2 * j), 0xA580);
    for (unsigned j = 0; j < 6; ++j) m.expect_in16(P(0x10 + 2 * j), static_cast<std::uint16_t>(0xA580 + 40 * j - 100));
    for (unsigned j = 0; j < 6; ++j) m.expect_out16(P(0x20 + 2 * j), 0x0000);
  }
  for (unsigned j = 0; j < 6; ++j) m.expect_in16(P(0x10 + 2 * j), first[j]);
}

void expect_counts(ScriptedPortMock& m, const std::array<std::uint16_t, 6>& c) {
  for (unsigned j = 0; j < 6; ++j) m.expect_in16(P(0x10 + 2 * j), c[j]);
}

TEST(Trc004, InitUncalibratedPresetsEncoders) {
  ScriptedPortMock m;
  expect_init(m, false);
  Trc004 t(kBase);
  EXPECT_EQ(t.init(m), Status::kOk);
  EXPECT_FALSE(t.calibrated_at_init());
  EXPECT_EQ(t.discrete(), 0u);
}

TEST(Trc004, AnEmptySlotIsNotPresentAfterTheSafeOutputs) {
  ScriptedPortMock m;
  m.expect_out16(P(0x2E), 0x0000);
  for (unsigned j = 0; j < 6; ++j) m.expect_out16(P(0x30 + 2 * j), 0x0800);
  m.expect_in16(P(0x0C), 0xFFFF);  // floating: "ADC busy" with no conversion started
  Trc004 t(kBase);
  EXPECT_EQ(t.init(m), Status::kNotPresent);
  EXPECT_TRUE(m.verify());
  EXPECT_FALSE(t.ready());
  EXPECT_EQ(t.probe().offset, 0x0Cu);
  EXPECT_EQ(t.probe().mask, 0x4000u);
  EXPECT_EQ(t.set_arm_power(true), Status::kNotReady);  // touches no port
}

TEST(Trc004, UncalibratedPresetsThatDoNotReadBackAreVerifyFailedAndStillZeroed) {
  ScriptedPortMock m;
  m.expect_out16(P(0x2E), 0x0000);
  for (unsigned j = 0; j < 6; ++j) m.expect_out16(P(0x30 + 2 * j), 0x0800);
  m.expect_in16(P(0x0C), 0).expect_in16(P(0x0C), 0);
  for (unsigned j = 0; j < 6; ++j) m.expect_out16(P(0x20 + 2 * j), 0xA580);
  for (unsigned j = 0; j < 3; ++j) m.expect_in16(P(0x10 + 2 * j), 0xA580);
  m.expect_in16(P(0x16), 0x2580);  // joint 3's counter does not take its preset (high byte 0x25)
  for (unsigned j = 0; j < 6; ++j) m.expect_out16(P(0x20 + 2 * j), 0x0000);
  Trc004 t(kBase);
  EXPECT_EQ(t.init(m), Status::kVerifyFailed);
  EXPECT_TRUE(m.verify());
  EXPECT_EQ(t.probe().offset, 0x16u);
  EXPECT_EQ(t.probe().read, 0x2580u);
  EXPECT_EQ(t.counters().verify_failed, 1u);
}

TEST(Trc004, InitCalibratedKeepsMarkerAndCounts) {
  ScriptedPortMock m;
  expect_init(m, true, {10, 0xFFFF, 0x8000, 9500, 0x7FFF, 0});
  expect_counts(m, {10, 0xFFFF, 0x8000, 9500, 0x7FFF, 0});
  Trc004 t(kBase);
  ASSERT_EQ(t.init(m), Status::kOk);
  EXPECT_TRUE(t.calibrated_at_init());
  std::array<std::int64_t, 6> q{};
  ASSERT_EQ(t.read_encoders(q), Status::kOk);
  EXPECT_EQ(q, (std::array<std::int64_t, 6>{10, -1, -32768, 9500, 32767, 0}));
}

TEST(Trc004, EncodersUnwrapAcrossThe16BitWrapBothWays) {
  ScriptedPortMock m;
  expect_init(m, false, {0x7F00, 0x8100, 0xFFF0, 0x0010, 0, 0});
  expect_counts(m, {0x8100, 0x7F00, 0x0010, 0xFFF0, 0x4000, 0xC000});
  expect_counts(m, {0x0000, 0x0000, 0x7000, 0x9000, 0xB000, 0x5000});
  Trc004 t(kBase);
  ASSERT_EQ(t.init(m), Status::kOk);
  std::array<std::int64_t, 6> q{};
  ASSERT_EQ(t.read_encoders(q), Status::kOk);
  EXPECT_EQ(q[0], 0x7F00 + 0x200);     // up through +32767 -> -32768
  EXPECT_EQ(q[1], -0x7F00 - 0x200);    // down through -32768 -> +32767
  EXPECT_EQ(q[2], -16 + 32);           // up through 0
  EXPECT_EQ(q[3], 16 - 32);            // down through 0
  EXPECT_EQ(q[4], 0x4000);
  EXPECT_EQ(q[5], -0x4000);
  ASSERT_EQ(t.read_encoders(q), Status::kOk);
  EXPECT_EQ(q[0], 0x10000);  // past what 16 bits hold, upward
  EXPECT_EQ(q[1], -0x10000);  // and downward
  EXPECT_EQ(q[2], 16 + 0x6FF0);
  EXPECT_EQ(q[3], -16 - 0x6FF0);
  EXPECT_EQ(q[4], 0xB000);
  EXPECT_EQ(q[5], -0xB000);
}

TEST(Trc004, DacOffsetBinaryAtBothEndsAndClamped) {
  ScriptedPortMock m;
  expect_init(m, false);
  m.expect_out16(P(0x30), 0x0800)
      .expect_out16(P(0x32), 0x0FFF)
      .expect_out16(P(0x34), 0x0000)
      .expect_out16(P(0x36), 0x0FFF)
      .expect_out16(P(0x38), 0x0000)
      .expect_out16(P(0x3A), 0x0800 + 200);
  Trc004 t(kBase);
  ASSERT_EQ(t.init(m), Status::kOk);
  EXPECT_EQ(t.write_dac(0, 0), Status::kOk);
  EXPECT_EQ(t.write_dac(1, 2047), Status::kOk);
  EXPECT_EQ(t.write_dac(2, -2048), Status::kOk);
  EXPECT_EQ(t.write_dac(3, 2048), Status::kOutOfRange);
  EXPECT_EQ(t.write_dac(4, -2049), Status::kOutOfRange);
  EXPECT_EQ(t.write_dac(5, 200), Status::kOk);
  EXPECT_EQ(t.counters().out_of_range, 2u);
  EXPECT_EQ(t.write_dac(6, 0), Status::kBadArgument);
  // ROBOT.H: -204.8 counts per volt about 0x800.
  EXPECT_DOUBLE_EQ(Trc004::dac_volts(0x0000), 10.0);
  EXPECT_DOUBLE_EQ(Trc004::dac_volts(0x0800), 0.0);
  EXPECT_DOUBLE_EQ(Trc004::dac_volts(0x0FFF), -2047 / 204.8);
}

TEST(Trc004, ArmPowerBitAndStatus) {
  ScriptedPortMock m;
  expect_init(m, true);
  m.expect_out16(P(0x2E), 0x0041).expect_in16(P(0x0C), 0x8040).expect_out16(P(0x2E), 0x0040);
  Trc004 t(kBase);
  ASSERT_EQ(t.init(m), Status::kOk);
  ASSERT_EQ(t.set_arm_power(true), Status::kOk);
  EXPECT_EQ(t.read_status().value, 0x8040);
  ASSERT_EQ(t.set_arm_power(false), Status::kOk);
}

TEST(Trc004, AdcSequenceAndScale) {
  ScriptedPortMock m;
  expect_init(m, false);
  m.expect_out16(P(0x2E), 0x4000)              // enable the done flag
      .expect_out16(P(0x2C), (3 << 7) | 0x50)  // mux 3 + start
      .expect_in16(P(0x0C), 0x4000, 2)         // busy twice
      .expect_in16(P(0x0C), 0x0000)
      .expect_in16(P(0x1C), 0x8009)            // low nibble is not data
      .expect_out16(P(0x2E), 0x0000);
  Trc004 t(kBase);
  ASSERT_EQ(t.init(m), Status::kOk);
  const auto r = t.read_adc(3);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.value, 0x8000);
  EXPECT_NEAR(Trc004::adc_volts(r.value), 0x8000 * 0.0003052, 1e-12);
  EXPECT_NEAR(Trc004::adc_volts(0xFFF0), 19.997, 1e-3);  // top of the range
  EXPECT_EQ(Trc004::adc_volts(0x000F), 0.0);               // bottom
}

TEST(Trc004, AdcTimesOutAfterTheBoundAndReleasesTheFlag) {
  ScriptedPortMock m;
  expect_init(m, false);
  m.expect_out16(P(0x2E), 0x4000).expect_out16(P(0x2C), 0x50).expect_in16(P(0x0C), 0x4000, kAdcPolls).expect_out16(P(0x2E), 0x0000);
  Trc004 t(kBase);
  ASSERT_EQ(t.init(m), Status::kOk);
  EXPECT_EQ(t.read_adc(0).status, Status::kTimeout);
  EXPECT_EQ(t.counters().timeouts, 1u);
  EXPECT_EQ(t.read_adc(8).status, Status::kBadArgument);
}

TEST(Trc004, IndexRegisterRead) {
  ScriptedPortMock m;
  expect_init(m, false);
  m.expect_in16(P(0x0A), 0xFF00);
  Trc004 t(kBase);
  ASSERT_EQ(t.init(m), Status::kOk);
  EXPECT_EQ(t.read_index(5).value, -256);
}

}  // namespace
