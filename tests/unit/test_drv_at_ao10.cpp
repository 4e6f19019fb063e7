// AT-AO-10 driver against the scripted port mock: the manual's reset sequence, DAC0's group-2
// write, both codings, clamping, and the codes at both ends of each range.
#include <gtest/gtest.h>

#include <limits>
#include <utility>

#include "firmware/drivers/at_ao10/at_ao10.hpp"
#include "tests/support/port_mock.hpp"

namespace {
using namespace exo;
using namespace exo::drivers::at_ao10;
using exo::test::ScriptedPortMock;

constexpr ports::Port kBase = 0x1C0;
constexpr ports::Port P(unsigned off) { return static_cast<ports::Port>(kBase + off); }

void expect_dac(ScriptedPortMock& m, unsigned ch, std::uint16_t word) {
  if (ch == 0) {
    m.expect_out16(P(0x0A), 0x0080).expect_out16(P(0x0C), word).expect_out16(P(0x0A), 0x0000);
  } else {
    m.expect_out16(P(0x0C + 2 * ch), word);
  }
}

void expect_init(ScriptedPortMock& m, std::uint16_t zero_word, std::uint16_t probe_status = 0x0020) {
  m.expect_out16(P(0x0A), 0x0000)  // CFG1 = 0
      .expect_out8(P(0x09), 0x18)  // 82C53 counter 1 mode 4
      .expect_out8(P(0x06), 0x03)
      .expect_out8(P(0x09), 0x58)  // counter 2 mode 4
      .expect_out16(P(0x02), 0x0000)  // CFG2
      .expect_out16(P(0x04), 0x0000)  // CFG3
      .expect_in16(P(0x0C), 0x0000)   // FIFO clear
      .expect_out16(P(0x0A), 0x0080)  // group 2
      .expect_out16(P(0x02), 0x0000)  // INT1 clear
      .expect_out16(P(0x04), 0x0000)  // INT2 clear
      .expect_out16(P(0x00), 0x0000)  // DMA TC clear
      .expect_out16(P(0x0A), 0x0000)  // back to group 1
      .expect_in16(P(0x0A), probe_status);  // probe: status without TCINT
  for (unsigned ch = 0; ch < kChannels; ++ch) expect_dac(m, ch, zero_word);
}

TEST(AtAo10, ResetSequenceThenEveryDacToZero) {
  ScriptedPortMock m;
  expect_init(m, 0x0000);
  AtAo10 dac(kBase, {Coding::kBipolarTwosComplement});
  EXPECT_EQ(dac.init(m), Status::kOk);
  EXPECT_EQ(dac.writes(), kChannels);
}

TEST(AtAo10, AMissingOrOddCardStillGetsZeroWrittenAndIsNotReady) {
  for (const auto& [st, want] : {std::pair<std::uint16_t, Status>{0xFFFF, Status::kNotPresent}, {0x0022, Status::kVerifyFailed}}) {
    ScriptedPortMock m;
    expect_init(m, 0x0000, st);  // every DAC still written to 0 V after the failed probe
    AtAo10 dac(kBase, {Coding::kBipolarTwosComplement});
    EXPECT_EQ(dac.init(m), want);
    EXPECT_TRUE(m.verify());
    EXPECT_FALSE(dac.ready());
    EXPECT_EQ(dac.probe().read, st);
    EXPECT_EQ(dac.write_volts(0, 1.0), Status::kNotReady);  // no port touched
    EXPECT_EQ(dac.counters().total(), 2u);
  }
}

TEST(AtAo10, Dac0GoesThroughGroup2AndTheOthersDirect) {
  ScriptedPortMock m;
  expect_init(m, 0x0000);
  expect_dac(m, 0, 0x0123);
  expect_dac(m, 1, 0x0456);
  expect_dac(m, 9, 0xF800);
  AtAo10 dac(kBase, {Coding::kBipolarTwosComplement});
  ASSERT_EQ(dac.init(m), Status::kOk);
  EXPECT_EQ(dac.write_code(0, 0x123), Status::kOk);
  EXPECT_EQ(dac.write_code(1, 0x456), Status::kOk);
  EXPECT_EQ(dac.write_code(9, -2048), Status::kOk);
  EXPECT_EQ(dac.last_code(9), -2048);
}

struct VoltCase {
  Coding coding;
  double volts;
  std::uint16_t word;
  Status status;
};
class AtAo10Volts : public ::testing::TestWithParam<VoltCase> {};

TEST_P(AtAo10Volts, VoltsToWordAtBothEndsZeroAndBeyond) {
  const VoltCase c = GetParam();
  ScriptedPortMock m;
  expect_init(m, 0x0000);
  expect_dac(m, 3, c.word);
  AtAo10 dac(kBase, {c.coding});
  ASSERT_EQ(dac.init(m), Status::kOk);
  EXPECT_EQ(dac.write_volts(3, c.volts), c.status);
}

// Bipolar: 1 LSB = 20 V / 4096 = 4.8828 mV, codes -2048..2047 written sign-extended.
// Unipolar: 1 LSB = 10 V / 4096 = 2.4414 mV, codes 0..4095.
INSTANTIATE_TEST_SUITE_P(
    BothCodings, AtAo10Volts,
    ::testing::Values(VoltCase{Coding::kBipolarTwosComplement, 0.0, 0x0000, Status::kOk},
                      VoltCase{Coding::kBipolarTwosComplement, -10.0, 0xF800, Status::kOk},
                      VoltCase{Coding::kBipolarTwosComplement, 10.0 - 20.0 / 4096, 0x07FF, Status::kOk},
                      VoltCase{Coding::kBipolarTwosComplement, 10.0, 0x07FF, Status::kOutOfRange},
                      VoltCase{Coding::kBipolarTwosComplement, -10.01, 0xF800, Status::kOutOfRange},
                      VoltCase{Coding::kBipolarTwosComplement, 5.0, 0x0400, Status::kOk},
                      VoltCase{Coding::kBipolarTwosComplement, -20.0 / 4096, 0xFFFF, Status::kOk},
                      VoltCase{Coding::kBipolarTwosComplement, 1e300, 0x07FF, Status::kOutOfRange},
                      VoltCase{Coding::kUnipolarStraight, 0.0, 0x0000, Status::kOk},
                      VoltCase{Coding::kUnipolarStraight, 10.0 - 10.0 / 4096, 0x0FFF, Status::kOk},
                      VoltCase{Coding::kUnipolarStraight, 5.0, 0x0800, Status::kOk},
                      VoltCase{Coding::kUnipolarStraight, -1.0, 0x0000, Status::kOutOfRange},
                      VoltCase{Coding::kUnipolarStraight, 11.0, 0x0FFF, Status::kOutOfRange}));

TEST(AtAo10, NanWritesZeroVoltsAndIsCounted) {
  ScriptedPortMock m;
  expect_init(m, 0x0000);
  expect_dac(m, 2, 0x0000);
  AtAo10 dac(kBase, {Coding::kBipolarTwosComplement});
  ASSERT_EQ(dac.init(m), Status::kOk);
  EXPECT_EQ(dac.write_volts(2, std::numeric_limits<double>::quiet_NaN()), Status::kOutOfRange);
  EXPECT_EQ(dac.counters().out_of_range, 1u);
}

TEST(AtAo10, OutOfRangeCodesAndChannelsWriteNothing) {
  ScriptedPortMock m;
  expect_init(m, 0x0000);
  AtAo10 dac(kBase, {Coding::kBipolarTwosComplement});
  ASSERT_EQ(dac.init(m), Status::kOk);
  EXPECT_EQ(dac.write_code(1, 2048), Status::kOutOfRange);
  EXPECT_EQ(dac.write_code(1, -2049), Status::kOutOfRange);
  EXPECT_EQ(dac.write_code(10, 0), Status::kBadArgument);
  AtAo10 uni(kBase, {Coding::kUnipolarStraight});
  EXPECT_EQ(uni.write_code(1, 0), Status::kNotReady);
}

}  // namespace
