// Board level: the isu_haptic rig through RigIo on the scripted port mock. One full tick reads
// every channel and writes every output at the rig.hpp addresses, with the SI values checked
// against hand-computed conversions from rig.hpp's constants; then limits and safe outputs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>

#include "firmware/app/rig_io.hpp"
#include "firmware/rig/rig.hpp"
#include "tests/support/card_fakes.hpp"
#include "tests/support/port_mock.hpp"

namespace {
using namespace exo;
using exo::app::ActuatorFrame;
using exo::app::RigIo;
using exo::app::SensorFrame;
using exo::test::ScriptedPortMock;

constexpr ports::Port ao(unsigned off) { return static_cast<ports::Port>(rig::kAoRegion.base + off); }
constexpr ports::Port mio(unsigned off) { return static_cast<ports::Port>(rig::kMioRegion.base + off); }
constexpr ports::Port enc(unsigned off) { return static_cast<ports::Port>(rig::kEncRegion.base + off); }
constexpr ports::Port trc(unsigned off) { return static_cast<ports::Port>(rig::kTrcRegion.base + off); }
constexpr ports::Port ft(unsigned off) { return static_cast<ports::Port>(rig::kFtRegion.base + off); }

void ao_dac(ScriptedPortMock& m, unsigned ch, std::uint16_t word) {
  if (ch == 0) m.expect_out16(ao(0x0A), 0x0080).expect_out16(ao(0x0C), word).expect_out16(ao(0x0A), 0);
  else m.expect_out16(ao(0x0C + 2 * ch), word);
}
void enc_read(ScriptedPortMock& m, unsigned ch, std::uint32_t v) {
  m.expect_out8(enc(2 * ch + 1), 0x03);
  for (unsigned b = 0; b < 3; ++b) m.expect_in8(enc(2 * ch), static_cast<std::uint8_t>(v >> (8 * b)));
}
void mio_read(ScriptedPortMock& m, unsigned ch, std::uint16_t raw) {
  m.expect_out16(mio(0x06), static_cast<std::uint16_t>(ch)).expect_out16(mio(0x08), 0).expect_in16(mio(0x00), 0x2000).expect_in16(
      mio(0x16), raw);
}

void expect_rig_init(ScriptedPortMock& m) {
  // AT-AO-10: reset sequence, then all ten DACs to 0 V.
  m.expect_out16(ao(0x0A), 0).expect_out8(ao(0x09), 0x18).expect_out8(ao(0x06), 0x03).expect_out8(ao(0x09), 0x58);
  m.expect_out16(ao(0x02), 0).expect_out16(ao(0x04), 0).expect_in16(ao(0x0C), 0).expect_out16(ao(0x0A), 0x0080);
  m.expect_out16(ao(0x02), 0).expect_out16(ao(0x04), 0).expect_out16(ao(0x00), 0).expect_out16(ao(0x0A), 0);
  m.expect_in16(ao(0x0A), 0x0020);  // probe: no TCINT (FIFO empty)
  for (unsigned ch = 0; ch < 10; ++ch) ao_dac(m, ch, 0);
  // TRC004: arm power off, DACs at 0x800, probe (no ADC busy), uncalibrated -> the probe's
  // presets read back, presets to 0, unwrap origin.
  m.expect_out16(trc(0x2E), 0);
  for (unsigned j = 0; j < 6; ++j) m.expect_out16(trc(0x30 + 2 * j), 0x0800);
  m.expect_in16(trc(0x0C), 0).expect_in16(trc(0x0C), 0);
  for (unsigned j = 0; j < 6; ++j) m.expect_out16(trc(0x20 + 2 * j), 0xA580);
  for (unsigned j = 0; j < 6; ++j) m.expect_in16(trc(0x10 + 2 * j), 0xA580);
  for (unsigned j = 0; j < 6; ++j) m.expect_out16(trc(0x20 + 2 * j), 0);
  for (unsigned j = 0; j < 6; ++j) m.expect_in16(trc(0x10 + 2 * j), 0);
  // AT-MIO-16: straight binary through command register 1 bit 0, then the probe's status read.
  for (const unsigned off : {0x00u, 0x02u, 0x06u, 0x04u, 0x0Cu, 0x14u}) m.expect_out16(mio(off), 0);
  m.expect_out16(mio(0x00), 0x0001).expect_in16(mio(0x00), 0);
  // 5312B: both channels (the probe's pattern through preset, counter and latch after the master
  // reset), then the first readings.
  for (unsigned ch = 0; ch < 2; ++ch) {
    const auto c = enc(2 * ch + 1), d = enc(2 * ch);
    m.expect_out8(c, 0x20).expect_out8(c, 0x01).expect_out8(d, 0x3C).expect_out8(d, 0xA5).expect_out8(d, 0x5A);
    m.expect_out8(c, 0x08).expect_out8(c, 0x03).expect_in8(d, 0x3C).expect_in8(d, 0xA5).expect_in8(d, 0x5A);
    for (const std::uint8_t v : {0x48, 0x80, 0xC3, 0x15}) m.expect_out8(c, v);
  }
  enc_read(m, 0, 0);
  enc_read(m, 1, 0);
  // ADAC 5532: release, probe (not ready), status (no fault).
  m.expect_out16(ft(0x00), 0).expect_in16(ft(0x00), 0).expect_in16(ft(0x00), 0);
}

TEST(RigIo, OneTickReadsEveryChannelAndWritesEveryOutput) {
  ScriptedPortMock m;
  expect_rig_init(m);
  // read_exo: encoders (+2000, -1000 counts), PSDs (+5 V, -10 V rail), coil monitor (+409 counts).
  enc_read(m, 0, 2000);
  enc_read(m, 1, 0xFFFC18);
  mio_read(m, 0, 2048 + 1024);
  mio_read(m, 1, 0);
  mio_read(m, 2, 2048 + 409);
  // read_puma: joint 1 at +1000 counts, joint 4 at 8000 + 1000 (its offset), arm power on.
  const std::array<std::uint16_t, 6> counts{1000, 0, 0, 9000, 0, 0};
  for (unsigned j = 0; j < 6; ++j) m.expect_in16(trc(0x10 + 2 * j), counts[j]);
  m.expect_in16(trc(0x0C), 0x8000);
  // read_ft: one handshake.
  const std::array<std::int16_t, 6> ftc{100, -100, 50, 1000, -1000, 0};
  m.expect_out16(ft(0x00), 1).expect_in16(ft(0x00), 1);
  for (unsigned k = 0; k < 6; ++k) m.expect_in16(ft(0x02 + 2 * k), static_cast<std::uint16_t>(ftc[k]));
  m.expect_in16(ft(0x0E), 0).expect_out16(ft(0x00), 0);
  // write_exo: coil 2 A -> 4 V -> code 819 on DAC0 (group 2); 0.46 N m -> 1 V -> 205 on DAC1;
  // -5 N m clamps to -2 N m -> -4.348 V -> -890 (0xFC86) on DAC2.
  ao_dac(m, rig::kAoCoil, 819);
  ao_dac(m, rig::kAoExoProximal, 205);
  ao_dac(m, rig::kAoExoDistal, 0xFC86);
  // write_puma: 1 N m * 19.99 -> 20 -> 0x814; 200 N m clamps to 186.4 -> 186.4 * -10.97 = -2045 -> 0x003.
  m.expect_out16(trc(0x30), 0x0814).expect_out16(trc(0x32), 0x0003);
  for (unsigned j = 2; j < 6; ++j) m.expect_out16(trc(0x30 + 2 * j), 0x0800);
  m.expect_out16(trc(0x2E), 0x0001);  // arm power enable
  // write_safe: every AO DAC, every TRC DAC, arm power off.
  for (unsigned ch = 0; ch < 10; ++ch) ao_dac(m, ch, 0);
  for (unsigned j = 0; j < 6; ++j) m.expect_out16(trc(0x30 + 2 * j), 0x0800);
  m.expect_out16(trc(0x2E), 0x0000);

  RigIo rio;
  ASSERT_EQ(rio.init(m, stderr), Status::kOk);
  SensorFrame s;
  rio.read_exo(s);
  rio.read_puma(s);
  rio.read_ft(s);
  EXPECT_EQ(s.read_errors, 0u);
  // Exoskeleton: 2000 counts = one motor turn = 1/20 joint turn = 18 deg from home (60, 0 deg).
  EXPECT_NEAR(s.exo_theta_rad[0], (60.0 + 18.0) * rig::kDeg, 1e-12);
  EXPECT_NEAR(s.exo_theta_rad[1], -9.0 * rig::kDeg, 1e-12);
  EXPECT_NEAR(s.psd_err_m[0], 5.0 * 0.6e-3, 1e-12);
  EXPECT_FALSE(s.psd_saturated[0]);
  EXPECT_NEAR(s.psd_err_m[1], -10.0 * 0.6e-3, 1e-12);
  EXPECT_TRUE(s.psd_saturated[1]);
  EXPECT_NEAR(s.coil_current_a, 409 * 10.0 / 2048 * 0.5, 1e-12);
  // PUMA (ROBOT.C scale, offsets, wrist coupling).
  const double q3 = -0.000082663 * 1000;
  EXPECT_NEAR(s.puma_q_rad[0], 0.00010035 * 1000, 1e-12);
  EXPECT_NEAR(s.puma_q_rad[1], -std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(s.puma_q_rad[2], std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(s.puma_q_rad[3], q3, 1e-12);
  EXPECT_NEAR(s.puma_q_rad[4], -q3 * 0.0139037, 1e-12);
  EXPECT_NEAR(s.puma_q_rad[5], -q3 * -0.0130401, 1e-12);
  EXPECT_TRUE(s.arm_power_on);
  // F/T through the diagonal calibration: 0.11 N, 0.22 N, 0.0006 N m per count.
  EXPECT_TRUE(s.ft_valid);
  const std::array<double, 6> f{11.0, -11.0, 11.0, 0.6, -0.6, 0.0};
  for (unsigned i = 0; i < 6; ++i) EXPECT_NEAR(s.ft[i], f[i], 1e-9) << i;

  ActuatorFrame a;
  a.coil_current_a = 2.0;
  a.exo_torque_nm = {0.46, -5.0};
  a.puma_torque_nm = {1.0, 200.0, 0, 0, 0, 0};
  a.arm_power_enable = true;
  rio.write_exo(a);
  rio.write_puma(a);
  rio.write_safe();
  EXPECT_EQ(rio.counters().limit_clamps, 2u);
  EXPECT_EQ(rio.counters().psd_saturated, 1u);
  EXPECT_EQ(rio.counters().write_errors, 0u);
  EXPECT_EQ(rio.driver_errors(), 0u);
  EXPECT_TRUE(m.verify());
}

// The SI ends of each range through the register-model fakes.
TEST(RigIo, CoilCurrentIsLimitedTo5AAnd94N) {
  exo::test::CardFakes f;
  RigIo rio;
  ASSERT_EQ(rio.init(f, stderr), Status::kOk);
  ActuatorFrame a;
  a.coil_current_a = 50.0;
  rio.write_exo(a);
  // 9.4 N / 1.8825 N/A = 4.993 A < 5 A: the force limit binds; 0.5 A/V -> 9.987 V.
  EXPECT_NEAR(f.dac_volts(rig::kAoCoil), 9.4 / rig::kCoilNPerA / 0.5, 20.0 / 4096);
  EXPECT_LE(f.dac_volts(rig::kAoCoil) * rig::kCoilAmpAPerVolt * rig::kCoilNPerA, 9.4 + 0.01);
  a.coil_current_a = -50.0;
  rio.write_exo(a);
  EXPECT_NEAR(f.dac_volts(rig::kAoCoil), -9.4 / rig::kCoilNPerA / 0.5, 20.0 / 4096);
  a.coil_current_a = std::nan("");
  rio.write_exo(a);
  EXPECT_EQ(f.dac_volts(rig::kAoCoil), 0.0);
  EXPECT_EQ(rio.counters().bad_commands, 1u);
  EXPECT_EQ(rio.counters().limit_clamps, 2u);
}

TEST(RigIo, TorqueLimitsAtBothEnds) {
  exo::test::CardFakes f;
  RigIo rio;
  ASSERT_EQ(rio.init(f, stderr), Status::kOk);
  ActuatorFrame a;
  for (const double sign : {1.0, -1.0}) {
    a.exo_torque_nm = {sign * 1e3, sign * 1e3};
    for (unsigned j = 0; j < 6; ++j) a.puma_torque_nm[j] = sign * 1e3;
    rio.write_exo(a);
    rio.write_puma(a);
    for (unsigned i = 0; i < 2; ++i)
      EXPECT_NEAR(f.dac_volts(rig::kAoExoMotor[i]), sign * rig::kExoTorqueLimitNm[i] / rig::kExoNmPerVolt[i], 20.0 / 4096);
    for (unsigned j = 0; j < 6; ++j)
      EXPECT_EQ(f.trc_dac_code(j), 0x800 + RigIo::puma_dac_counts(j, sign * rig::kPumaTorqueLimitNm[j])) << j;
  }
  // Every limit fits inside its DAC (no driver-level clamping needed).
  EXPECT_EQ(rio.counters().write_errors, 0u);
  EXPECT_EQ(rio.trc.counters().out_of_range, 0u);
  EXPECT_EQ(rio.ao.counters().out_of_range, 0u);
}

TEST(RigIo, DriverErrorsAreCountedAndMarkTheFrame) {
  exo::test::CardFakes f;
  RigIo rio;
  ASSERT_EQ(rio.init(f, stderr), Status::kOk);
  f.set_adc_stuck(true);
  f.set_ft_stuck(true);
  SensorFrame s;
  rio.read_exo(s);
  rio.read_ft(s);
  EXPECT_EQ(s.read_errors, 4u);  // two PSDs, the coil monitor, the F/T
  EXPECT_TRUE(s.psd_saturated[0] && s.psd_saturated[1]);
  EXPECT_FALSE(s.ft_valid);
  EXPECT_EQ(rio.counters().read_errors, 4u);
  EXPECT_EQ(rio.driver_errors(), 4u);
}

// Each card taken out in turn (the fakes float its region high): init names that card and only
// it, returns kNotPresent, and every card still present is left with its outputs safe.
TEST(RigIo, AMissingCardIsNamedAndTheOthersStillComeUpSafe) {
  for (const ports::Region& gone : rig::kRegions) {
    exo::test::CardFakes f;
    f.remove_card(gone);
    std::FILE* err = std::tmpfile();
    ASSERT_NE(err, nullptr);
    RigIo rio;
    EXPECT_EQ(rio.init(f, err), Status::kNotPresent) << gone.card;
    EXPECT_FALSE(rio.ready());
    std::rewind(err);
    char line[400] = {};
    ASSERT_NE(std::fgets(line, sizeof line, err), nullptr);
    EXPECT_NE(std::strstr(line, gone.card), nullptr) << line;
    EXPECT_NE(std::strstr(line, "no card answers"), nullptr) << line;
    EXPECT_EQ(std::fgets(line, sizeof line, err), nullptr) << "a second line: " << line;  // only that card
    std::fclose(err);
    // The cards still present answered their probes and hold safe outputs.
    EXPECT_EQ(rio.ao.ready(), gone.base != rig::kAoRegion.base) << gone.card;
    EXPECT_EQ(rio.trc.ready(), gone.base != rig::kTrcRegion.base) << gone.card;
    EXPECT_EQ(rio.mio.ready(), gone.base != rig::kMioRegion.base) << gone.card;
    EXPECT_EQ(rio.enc.ready(), gone.base != rig::kEncRegion.base) << gone.card;
    EXPECT_EQ(rio.ft.ready(), gone.base != rig::kFtRegion.base) << gone.card;
    EXPECT_FALSE(f.arm_power_enabled());
    for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(f.trc_dac_code(j), 0x800) << gone.card;
    for (unsigned ch = 0; ch < 10; ++ch) EXPECT_EQ(f.ao_code(ch), 0) << gone.card;
  }
}

TEST(RigIo, TwoMissingCardsAreBothNamed) {
  exo::test::CardFakes f;
  f.remove_card(rig::kMioRegion);
  f.remove_card(rig::kFtRegion);
  std::FILE* err = std::tmpfile();
  ASSERT_NE(err, nullptr);
  RigIo rio;
  EXPECT_EQ(rio.init(f, err), Status::kNotPresent);
  std::rewind(err);
  char a[400] = {}, b[400] = {};
  ASSERT_NE(std::fgets(a, sizeof a, err), nullptr);
  ASSERT_NE(std::fgets(b, sizeof b, err), nullptr);
  std::fclose(err);
  EXPECT_NE(std::strstr(a, rig::kMioRegion.card), nullptr) << a;
  EXPECT_NE(std::strstr(a, "0x220-0x23f"), nullptr) << a;
  EXPECT_NE(std::strstr(a, "read 0xffff"), nullptr) << a;
  EXPECT_NE(std::strstr(b, rig::kFtRegion.card), nullptr) << b;
}

TEST(RigIo, NotInitialisedTouchesNoPort) {
  ScriptedPortMock m;  // empty script: any access fails
  RigIo rio;
  SensorFrame s;
  rio.read_exo(s);
  rio.read_puma(s);
  rio.read_ft(s);
  rio.write_exo(ActuatorFrame{});
  rio.write_puma(ActuatorFrame{});
  rio.write_safe();
  EXPECT_TRUE(m.verify());
}

}  // namespace
