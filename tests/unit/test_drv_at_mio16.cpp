// AT-MIO-16 driver against the scripted port mock: the exact register sequence of init and of
// one conversion, both codings, error flags, the bounded wait, and scaling at both range ends.
#include <gtest/gtest.h>

#include "firmware/drivers/at_mio16/at_mio16.hpp"
#include "tests/support/port_mock.hpp"

namespace {
using namespace exo;
using namespace exo::drivers::at_mio16;
using exo::test::ScriptedPortMock;

constexpr ports::Port kBase = 0x220;
constexpr ports::Port P(Reg r) { return static_cast<ports::Port>(kBase + static_cast<unsigned>(r)); }

void expect_init(ScriptedPortMock& m, std::uint16_t cmd1, std::uint16_t probe_status = 0x0000) {
  m.expect_out16(P(Reg::kCommand1), 0)
      .expect_out16(P(Reg::kCommand2), 0)
      .expect_out16(P(Reg::kMuxGain), 0)
      .expect_out16(P(Reg::kMuxCounter), 0)
      .expect_out16(P(Reg::kAdClear), 0)
      .expect_out16(P(Reg::kInt2Clear), 0)
      .expect_out16(P(Reg::kCommand1), cmd1)
      .expect_in16(P(Reg::kStatus), probe_status);  // probe: no data, no error after the clear
}

TEST(AtMio16, AnEmptySlotIsNotPresentAndStaysNotReady) {
  ScriptedPortMock m;
  expect_init(m, 0x0001, 0xFFFF);
  AtMio16 adc(kBase, {Coding::kStraightBinary, true});
  EXPECT_EQ(adc.init(m), Status::kNotPresent);
  EXPECT_FALSE(adc.ready());
  EXPECT_EQ(adc.probe().read, 0xFFFFu);
  EXPECT_EQ(adc.probe().mask, 0x2300u);
  EXPECT_EQ(adc.counters().not_ready, 1u);
  EXPECT_EQ(adc.read(0).status, Status::kNotReady);  // no port touched (the script is used up)
  EXPECT_TRUE(m.verify());
}

TEST(AtMio16, DataOrAnErrorAfterTheClearIsVerifyFailed) {
  // Other bits (kDaqProg 0x0800, kDaqStopInt 0x4000) are not the probe's business.
  for (const std::uint16_t st : {0x2000, 0x0200, 0x0100, 0x6B00}) {
    ScriptedPortMock m;
    expect_init(m, 0x0001, st);
    AtMio16 adc(kBase, {Coding::kStraightBinary, true});
    EXPECT_EQ(adc.init(m), Status::kVerifyFailed) << std::hex << st;
    EXPECT_EQ(adc.counters().verify_failed, 1u);
  }
  ScriptedPortMock m;
  expect_init(m, 0x0001, 0x4800);
  AtMio16 adc(kBase, {Coding::kStraightBinary, true});
  EXPECT_EQ(adc.init(m), Status::kOk);
}

TEST(AtMio16, InitSequenceSelectsTheCodingBitAsTheBoardSays) {
  {
    ScriptedPortMock m;
    expect_init(m, 0x0001);  // straight binary, bit set for straight (comedi's reading)
    AtMio16 adc(kBase, {Coding::kStraightBinary, true});
    EXPECT_EQ(adc.init(m), Status::kOk);
  }
  {
    ScriptedPortMock m;
    expect_init(m, 0x0000);
    AtMio16 adc(kBase, {Coding::kTwosComplement, true});
    EXPECT_EQ(adc.init(m), Status::kOk);
  }
  {
    ScriptedPortMock m;
    expect_init(m, 0x0001);  // the bit name's reading: set means two's complement
    AtMio16 adc(kBase, {Coding::kTwosComplement, false});
    EXPECT_EQ(adc.init(m), Status::kOk);
  }
}

TEST(AtMio16, InitTableIsTheInitSequence) {
  AtMio16 adc(kBase, {Coding::kStraightBinary, true});
  const auto t = adc.init_table();
  EXPECT_EQ(t.size(), kInitSteps);
  EXPECT_TRUE(drivers::table_fits(t, kExtent));
  EXPECT_EQ(t[kInitSteps - 2], drivers::RegOp::out16(0x00, 0x0001));
  EXPECT_EQ(t.back(), drivers::RegOp::check16(0x00, 0x2300, 0));  // the probe comes last
}

TEST(AtMio16, OneConversionExactSequenceStraightBinary) {
  ScriptedPortMock m;
  expect_init(m, 0x0001);
  // channel 5, gain index 2 -> 0x0085; two polls without a result, then conversion available.
  m.expect_out16(P(Reg::kMuxGain), 0x0085)
      .expect_out16(P(Reg::kStartConvert), 0)
      .expect_in16(P(Reg::kStatus), 0x0000, 2)
      .expect_in16(P(Reg::kStatus), 0x2000)
      .expect_in16(P(Reg::kAdFifo), 2048 + 1024);
  AtMio16 adc(kBase, {Coding::kStraightBinary, true});
  ASSERT_EQ(adc.init(m), Status::kOk);
  const auto r = adc.read(5, 2);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.value.counts, 1024);
  EXPECT_DOUBLE_EQ(r.value.volts, 1024 * 10.0 / 2048 / 100);  // 0.05 V at gain 100
  EXPECT_FALSE(r.value.at_rail);
  EXPECT_EQ(adc.conversions(), 1u);
}

struct Case {
  Coding coding;
  std::uint16_t raw;
  std::int16_t counts;
  double volts;
  bool rail;
};

class AtMio16Scaling : public ::testing::TestWithParam<Case> {};

TEST_P(AtMio16Scaling, CountsAndVoltsAtBothEndsAndZero) {
  const Case c = GetParam();
  ScriptedPortMock m;
  expect_init(m, c.coding == Coding::kStraightBinary ? 0x0001 : 0x0000);
  m.expect_out16(P(Reg::kMuxGain), 0x0000).expect_out16(P(Reg::kStartConvert), 0).expect_in16(P(Reg::kStatus), 0x2000).expect_in16(
      P(Reg::kAdFifo), c.raw);
  AtMio16 adc(kBase, {c.coding, true});
  ASSERT_EQ(adc.init(m), Status::kOk);
  const auto r = adc.read(0);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.value.counts, c.counts);
  EXPECT_NEAR(r.value.volts, c.volts, 1e-12);
  EXPECT_EQ(r.value.at_rail, c.rail);
}

// Offset binary: 0 = -10 V, 2048 = 0 V, 4095 = +10 V - 1 LSB (4.8828 mV).
// Two's complement: 0x800 = -10 V, 0 = 0 V, 0x7FF = +10 V - 1 LSB; upper nibble ignored.
INSTANTIATE_TEST_SUITE_P(
    BothCodings, AtMio16Scaling,
    ::testing::Values(Case{Coding::kStraightBinary, 0x0000, -2048, -10.0, true},
                      Case{Coding::kStraightBinary, 0x0800, 0, 0.0, false},
                      Case{Coding::kStraightBinary, 0x0FFF, 2047, 10.0 - 20.0 / 4096, true},
                      Case{Coding::kStraightBinary, 0x0801, 1, 20.0 / 4096, false},
                      Case{Coding::kTwosComplement, 0x0800, -2048, -10.0, true},
                      Case{Coding::kTwosComplement, 0x0000, 0, 0.0, false},
                      Case{Coding::kTwosComplement, 0x07FF, 2047, 10.0 - 20.0 / 4096, true},
                      Case{Coding::kTwosComplement, 0xFFFF, -1, -20.0 / 4096, false},
                      Case{Coding::kTwosComplement, 0xF7FF, 2047, 10.0 - 20.0 / 4096, true}));

TEST(AtMio16, OverflowClearsTheConverterAndIsCounted) {
  for (const std::uint16_t flag : {std::uint16_t{0x0200}, std::uint16_t{0x0100}, std::uint16_t{0x2200}}) {
    ScriptedPortMock m;
    expect_init(m, 0x0001);
    m.expect_out16(P(Reg::kMuxGain), 0x0001)
        .expect_out16(P(Reg::kStartConvert), 0)
        .expect_in16(P(Reg::kStatus), flag)
        .expect_out16(P(Reg::kAdClear), 0);
    AtMio16 adc(kBase, {Coding::kStraightBinary, true});
    ASSERT_EQ(adc.init(m), Status::kOk);
    EXPECT_EQ(adc.read(1).status, Status::kOverflow) << std::hex << flag;
    EXPECT_EQ(adc.counters().overflows, 1u);
    EXPECT_EQ(adc.conversions(), 0u);
  }
}

TEST(AtMio16, TimeoutAfterExactlyTheBoundThenClear) {
  ScriptedPortMock m;
  expect_init(m, 0x0001);
  m.expect_out16(P(Reg::kMuxGain), 0x0003)
      .expect_out16(P(Reg::kStartConvert), 0)
      .expect_in16(P(Reg::kStatus), 0x0000, kConvertPolls)
      .expect_out16(P(Reg::kAdClear), 0);
  AtMio16 adc(kBase, {Coding::kStraightBinary, true});
  ASSERT_EQ(adc.init(m), Status::kOk);
  EXPECT_EQ(adc.read(3).status, Status::kTimeout);
  EXPECT_EQ(adc.counters().timeouts, 1u);
}

TEST(AtMio16, BadArgumentsAndNotReadyTouchNoPort) {
  ScriptedPortMock m;
  AtMio16 adc(kBase, {Coding::kStraightBinary, true});
  EXPECT_EQ(adc.read(0).status, Status::kNotReady);
  expect_init(m, 0x0001);
  ASSERT_EQ(adc.init(m), Status::kOk);
  EXPECT_EQ(adc.read(16).status, Status::kBadArgument);
  EXPECT_EQ(adc.read(0, 4).status, Status::kBadArgument);
  EXPECT_EQ(adc.counters().bad_argument, 2u);
  EXPECT_EQ(adc.counters().not_ready, 1u);
}

}  // namespace
