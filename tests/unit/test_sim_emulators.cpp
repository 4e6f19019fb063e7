// The drivers' behaviour suites (tests/support/driver_behaviour.hpp), unchanged, against the sim
// board's register-level emulators; plus emulator behaviour the suites do not cover (bus time,
// FIFO overflow, counter wrap flags, index latching, the F/T handshake timing).
#include <gtest/gtest.h>

#if __has_include("emu/cards.hpp") && __has_include("tests/support/driver_behaviour.hpp")
#include <array>
#include <cstdint>

#include "boards/sim/emu/cards.hpp"
#include "tests/support/driver_behaviour.hpp"

namespace exo::sim::test {

// Settable connector signals: what a test bench would wire to the cards.
class BenchSignals final : public CardSignals {
 public:
  std::array<double, 16> mio{};
  std::array<std::int64_t, 2> enc{};
  std::array<std::int64_t, 6> puma{};
  std::array<double, 8> trc_adc{};
  bool arm_switch = true;
  std::array<std::int16_t, 6> ft_counts{};
  std::uint16_t ft_sat = 0;
  bool ft_fault_on = false;
  std::array<double, 10> ao_seen{};
  bool arm_enable_seen = false;

  double mio_volts(unsigned ch) override { return mio[ch]; }
  std::int64_t enc_edges(unsigned ch) override { return enc[ch]; }
  std::int64_t puma_counts(unsigned j) override { return puma[j]; }
  double trc_adc_volts(unsigned ch) override { return trc_adc[ch]; }
  bool arm_power_switch() override { return arm_switch; }
  void ft_sample(std::array<std::int16_t, 6>& c, std::uint16_t& s) override {
    c = ft_counts;
    s = ft_sat;
  }
  bool ft_fault() override { return ft_fault_on; }
  void on_ao(unsigned ch, double v) override { ao_seen[ch] = v; }
  void on_puma_dac(unsigned, std::uint16_t) override {}
  void on_arm_power_enable(bool on) override { arm_enable_seen = on; }
};

// The Harness of driver_behaviour.hpp over the emulators.
class EmulatorHarness {
 public:
  EmulatorHarness() : bus_(sig_) { bus_.trc.calibrated_at_power_up = false; }
  ports::PortIo& io() { return bus_; }
  void set_adc_volts(unsigned ch, double v) { sig_.mio.at(ch) = v; }
  void set_adc_stuck(bool s) { bus_.mio.stuck = s; }
  void set_adc_overflow(bool o) { bus_.mio.set_force_overflow(o); }
  void set_dac_coding(drivers::at_ao10::Coding c) { bus_.ao.coding = c; }
  double dac_volts(unsigned ch) const { return bus_.ao.volts(ch); }
  void set_encoder_counts(unsigned ch, std::int64_t n) { sig_.enc.at(ch) = n; }
  void set_calibrated(bool c) { bus_.trc.calibrated_at_power_up = c; }
  void set_puma_counts(unsigned j, std::int64_t n) { sig_.puma.at(j) = n; }
  double puma_dac_volts(unsigned j) const { return bus_.trc.dac_volts(j); }
  void set_arm_power_switch(bool on) { sig_.arm_switch = on; }
  bool arm_power_enabled() const { return (bus_.trc.discrete() & 0x0001) != 0; }
  void set_puma_adc_volts(unsigned ch, double v) { sig_.trc_adc.at(ch) = v; }
  void set_puma_adc_stuck(bool s) { bus_.trc.adc_stuck = s; }
  void set_ft_counts(const std::array<std::int16_t, 6>& c) { sig_.ft_counts = c; }
  void set_ft_stuck(bool s) { bus_.ft.never_ready = s; }
  void set_ft_saturated(unsigned axis, bool s) {
    const auto bit = static_cast<std::uint16_t>(1u << axis);
    sig_.ft_sat = static_cast<std::uint16_t>(s ? (sig_.ft_sat | bit) : (sig_.ft_sat & ~bit));
  }
  void set_ft_fault(bool f) { sig_.ft_fault_on = f; }
  void remove_card(const ports::Region& r) {
    for (std::size_t i = 0; i < rig::kRegions.size(); ++i)
      if (rig::kRegions[i].base == r.base) bus_.removed |= 1u << i;
  }

  CardBus& bus() { return bus_; }
  BenchSignals& sig() { return sig_; }

 private:
  BenchSignals sig_;
  CardBus bus_;
};

}  // namespace exo::sim::test

namespace exo::test::behaviour {
using SimEmulators = ::testing::Types<exo::sim::test::EmulatorHarness>;
INSTANTIATE_TYPED_TEST_SUITE_P(SimEmulators, AtMio16Behaviour, SimEmulators);
INSTANTIATE_TYPED_TEST_SUITE_P(SimEmulators, AtAo10Behaviour, SimEmulators);
INSTANTIATE_TYPED_TEST_SUITE_P(SimEmulators, Tech80Behaviour, SimEmulators);
INSTANTIATE_TYPED_TEST_SUITE_P(SimEmulators, Trc004Behaviour, SimEmulators);
INSTANTIATE_TYPED_TEST_SUITE_P(SimEmulators, AdacFtBehaviour, SimEmulators);
}  // namespace exo::test::behaviour

namespace exo::sim::test {
namespace {
namespace mio = drivers::at_mio16;
namespace enc = drivers::tech80_5312b;
namespace trc = drivers::trc004;
using drivers::u16;
using drivers::u8;

ports::Port at(const ports::Region& r, std::uint16_t off) { return static_cast<ports::Port>(r.base + off); }

TEST(SimMio, ConversionAvailableOnlyAfterTheConversionTimeOfBusCycles) {
  EmulatorHarness h;
  auto& io = h.io();
  h.set_adc_volts(0, 1.0);
  io.out16(at(rig::kMioRegion, 0x06), 0);
  io.out16(at(rig::kMioRegion, 0x08), 0);
  unsigned polls = 0;
  while ((io.in16(at(rig::kMioRegion, 0x00)) & 0x2000) == 0 && polls < 100) ++polls;
  // 10 us at 1 us per access: the start strobe plus about ten status reads.
  EXPECT_GE(polls, 8u);
  EXPECT_LE(polls, 10u);
}

TEST(SimMio, FifoOverflowAndOverrunAreFlaggedAndClearedByAdClear) {
  EmulatorHarness h;
  auto& io = h.io();
  for (unsigned i = 0; i < MioEmu::kFifoDepth + 1; ++i) {
    io.out16(at(rig::kMioRegion, 0x08), 0);
    for (int k = 0; k < 12; ++k) (void)io.in16(at(rig::kMioRegion, 0x00));
  }
  EXPECT_NE(io.in16(at(rig::kMioRegion, 0x00)) & u16(mio::StatusBit::kAdOverflow), 0);
  io.out16(at(rig::kMioRegion, 0x0C), 0);
  EXPECT_EQ(io.in16(at(rig::kMioRegion, 0x00)), 0);
  io.out16(at(rig::kMioRegion, 0x08), 0);
  io.out16(at(rig::kMioRegion, 0x08), 0);  // before the first finished
  EXPECT_NE(io.in16(at(rig::kMioRegion, 0x00)) & u16(mio::StatusBit::kAdOverrun), 0);
}

TEST(SimEnc, CarryAndBorrowFlagTheWrapOfThe24BitCounter) {
  EmulatorHarness h;
  drivers::tech80_5312b::Tech80_5312b e(rig::kEncRegion.base);
  ASSERT_EQ(e.init(h.io()), Status::kOk);
  const auto osr = [&] { return h.io().in8(at(rig::kEncRegion, enc::control_offset(0))); };
  EXPECT_EQ(osr() & u8(enc::Osr::kCarry), 0);
  h.set_encoder_counts(0, (1 << 24) + 5);  // past the top of the counter: it wraps to 5
  EXPECT_NE(osr() & u8(enc::Osr::kCarry), 0);
  h.set_encoder_counts(0, -5);
  EXPECT_NE(osr() & u8(enc::Osr::kBorrow), 0);
  EXPECT_NE(osr() & u8(enc::Osr::kSign), 0);
}

TEST(SimEnc, DisabledInputsFreezeTheCounterAndX1CountsQuarterEdges) {
  EmulatorHarness h;
  auto& io = h.io();
  const auto ctl = at(rig::kEncRegion, enc::control_offset(1));
  const auto data = at(rig::kEncRegion, enc::data_offset(1));
  auto read = [&] {
    io.out8(ctl, enc::kCmdLatch);
    const std::uint32_t b0 = io.in8(data), b1 = io.in8(data), b2 = io.in8(data);
    return b0 | (b1 << 8) | (b2 << 16);
  };
  io.out8(ctl, enc::kCmdMasterReset);  // inputs disabled after a master reset
  h.set_encoder_counts(1, 400);
  EXPECT_EQ(read(), 0u);
  io.out8(ctl, enc::kCmdInputAB);
  io.out8(ctl, static_cast<std::uint8_t>(u8(enc::Select::kQr) | u8(enc::Qr::kX1)));
  h.set_encoder_counts(1, 800);
  EXPECT_EQ(read(), 100u);
}

TEST(SimTrc, IndexPulseLatchesTheCountOncePerMotorRevolutionWhenArmed) {
  EmulatorHarness h;
  trc::Trc004 t(rig::kTrcRegion.base);
  ASSERT_EQ(t.init(h.io()), Status::kOk);
  h.set_puma_counts(2, 900);
  (void)t.read_status();
  h.io().out16(at(rig::kTrcRegion, u16(trc::Reg::kDiscrete)), static_cast<std::uint16_t>(u16(trc::Discrete::kIndexArm0) << 2));
  EXPECT_EQ(t.read_status().value & (u16(trc::StatusBit::kIndexSeen0) << 2), 0);
  h.set_puma_counts(2, 1100);  // passes the index at 1000
  EXPECT_NE(t.read_status().value & (u16(trc::StatusBit::kIndexSeen0) << 2), 0);
  EXPECT_EQ(t.read_index(2).value, 1000);
}

TEST(SimTrc, AnArmedIndexLatchSeesAPassThatEveryOtherAccessSamples) {
  // While a latch waits, each access samples the counters (the card counts continuously): a pass
  // over the index and back between two status reads, seen only by a DAC write in between, latches
  // the count where it passed (the emulator skips the samples only while no latch waits).
  EmulatorHarness h;
  trc::Trc004 t(rig::kTrcRegion.base);
  ASSERT_EQ(t.init(h.io()), Status::kOk);
  h.set_puma_counts(2, 900);
  h.io().out16(at(rig::kTrcRegion, u16(trc::Reg::kDiscrete)), static_cast<std::uint16_t>(u16(trc::Discrete::kIndexArm0) << 2));
  h.set_puma_counts(2, 1100);
  h.io().out16(at(rig::kTrcRegion, trc::dac_offset(0)), trc::kDacZero);
  h.set_puma_counts(2, 900);
  EXPECT_NE(t.read_status().value & (u16(trc::StatusBit::kIndexSeen0) << 2), 0);
  EXPECT_EQ(t.read_index(2).value, 1000);
  // Unarmed, the counter shows its input at the read whatever came between.
  h.io().out16(at(rig::kTrcRegion, u16(trc::Reg::kDiscrete)), 0);
  h.set_puma_counts(2, 5000);
  (void)t.read_status();
  h.set_puma_counts(2, 1234);
  std::array<std::int64_t, trc::kJoints> q{};
  ASSERT_EQ(t.read_encoders(q), Status::kOk);
  EXPECT_EQ(q[2], 1234);
}

TEST(SimBus, EveryAccessCostsOneMicrosecondAndUnmappedPortsFloatHigh) {
  EmulatorHarness h;
  const auto t0 = h.bus().clock.now_ns;
  EXPECT_EQ(h.io().in16(0x3F0), 0xFFFF);
  h.io().out8(0x3F0, 1);
  EXPECT_EQ(h.bus().clock.now_ns - t0, 2 * BusClock::kAccessNs);
  EXPECT_EQ(h.bus().unmapped(), 2u);
}

}  // namespace
}  // namespace exo::sim::test
#endif
