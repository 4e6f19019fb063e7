// Tech-80 5312B (LS7166 model) against the scripted port mock: the per-channel init, the latch
// and 3-byte read, sign extension from bit 23, and unwrapping across the 24-bit wrap both ways.
#include <gtest/gtest.h>

#include "firmware/drivers/tech80_5312b/tech80_5312b.hpp"
#include "tests/support/port_mock.hpp"

namespace {
using namespace exo;
using namespace exo::drivers::tech80_5312b;
using exo::test::ScriptedPortMock;

constexpr ports::Port kBase = 0x300;

void expect_read(ScriptedPortMock& m, unsigned ch, std::uint32_t v24) {
  const auto ctrl = static_cast<ports::Port>(kBase + 2 * ch + 1), data = static_cast<ports::Port>(kBase + 2 * ch);
  m.expect_out8(ctrl, 0x03)  // reset byte pointer + latch
      .expect_in8(data, static_cast<std::uint8_t>(v24))
      .expect_in8(data, static_cast<std::uint8_t>(v24 >> 8))
      .expect_in8(data, static_cast<std::uint8_t>(v24 >> 16));
}

// The probe after the master reset: 0x5AA53C into the preset register LSB first, preset to
// counter, latch, and the three bytes back as the card returns them (`back`).
void expect_probe(ScriptedPortMock& m, unsigned ch, std::uint32_t back = 0x5AA53C, unsigned reads = 3) {
  const auto ctrl = static_cast<ports::Port>(kBase + 2 * ch + 1), data = static_cast<ports::Port>(kBase + 2 * ch);
  m.expect_out8(ctrl, 0x01).expect_out8(data, 0x3C).expect_out8(data, 0xA5).expect_out8(data, 0x5A);
  m.expect_out8(ctrl, 0x08).expect_out8(ctrl, 0x03);
  for (unsigned b = 0; b < reads; ++b) m.expect_in8(data, static_cast<std::uint8_t>(back >> (8 * b)));
}

void expect_init(ScriptedPortMock& m, std::uint32_t first0 = 0, std::uint32_t first1 = 0) {
  for (unsigned ch = 0; ch < kChannels; ++ch) {
    const auto ctrl = static_cast<ports::Port>(kBase + 2 * ch + 1);
    m.expect_out8(ctrl, 0x20);  // master reset
    expect_probe(m, ch);
    m.expect_out8(ctrl, 0x48)  // ICR: A/B enabled
        .expect_out8(ctrl, 0x80)  // OCCR: binary, normal
        .expect_out8(ctrl, 0xC3)  // QR: x4
        .expect_out8(ctrl, 0x15); // reset counter, borrow/carry, byte pointer
  }
  expect_read(m, 0, first0);
  expect_read(m, 1, first1);
}

TEST(Tech80_5312b, InitSequencePerChannelThenFirstReading) {
  ScriptedPortMock m;
  expect_init(m);
  Tech80_5312b e(kBase);
  EXPECT_EQ(e.init(m), Status::kOk);
  EXPECT_EQ(e.position(0), 0);
}

TEST(Tech80_5312b, AnEmptySlotIsNotPresentAndTheProbeStopsAtItsFirstRead) {
  ScriptedPortMock m;
  m.expect_out8(kBase + 1, 0x20);
  expect_probe(m, 0, 0xFFFFFF, 1);  // the floating bus: 0xFF where 0x3C was written
  Tech80_5312b e(kBase);
  EXPECT_EQ(e.init(m), Status::kNotPresent);
  EXPECT_TRUE(m.verify());  // nothing after the failed check
  EXPECT_FALSE(e.ready());
  EXPECT_TRUE(e.probe().failed);
  EXPECT_EQ(e.probe().offset, 0u);
  EXPECT_EQ(e.probe().read, 0xFFu);
  EXPECT_EQ(e.probe().expected, 0x3Cu);
  EXPECT_EQ(e.counters().not_ready, 1u);
  EXPECT_EQ(e.read(0).status, Status::kNotReady);  // and it touches no port afterwards
}

TEST(Tech80_5312b, AWrongReadBackOnTheSecondChannelIsVerifyFailed) {
  ScriptedPortMock m;
  m.expect_out8(kBase + 1, 0x20);
  expect_probe(m, 0);
  for (const std::uint8_t c : {0x48, 0x80, 0xC3, 0x15}) m.expect_out8(kBase + 1, c);
  m.expect_out8(kBase + 3, 0x20);
  expect_probe(m, 1, 0x5AA43C, 2);  // a stuck data bit in the middle byte
  Tech80_5312b e(kBase);
  EXPECT_EQ(e.init(m), Status::kVerifyFailed);
  EXPECT_TRUE(m.verify());
  EXPECT_EQ(e.probe().offset, 2u);
  EXPECT_EQ(e.probe().read, 0xA4u);
  EXPECT_EQ(e.probe().expected, 0xA5u);
  EXPECT_EQ(e.counters().verify_failed, 1u);
}

TEST(Tech80_5312b, ReadIsLsbFirstAndSignExtendedFromBit23) {
  ScriptedPortMock m;
  expect_init(m);
  expect_read(m, 0, 0x123456);
  expect_read(m, 1, 0xFFFFFF);
  expect_read(m, 0, 0x800000);
  expect_read(m, 1, 0x7FFFFF);
  Tech80_5312b e(kBase);
  ASSERT_EQ(e.init(m), Status::kOk);
  EXPECT_EQ(e.read_raw(0).value, 0x123456);
  EXPECT_EQ(e.read_raw(1).value, -1);
  EXPECT_EQ(e.read_raw(0).value, -8388608);
  EXPECT_EQ(e.read_raw(1).value, 8388607);
}

TEST(Tech80_5312b, UnwrapsUpwardThroughThe24BitWrap) {
  ScriptedPortMock m;
  expect_init(m, 0x7FFFF0);  // starts near +2^23
  expect_read(m, 0, 0x800010);  // +0x20 counts, across the sign boundary
  expect_read(m, 0, 0xFFFFF0);
  expect_read(m, 0, 0x000010);  // across the 2^24 wrap
  Tech80_5312b e(kBase);
  ASSERT_EQ(e.init(m), Status::kOk);
  EXPECT_EQ(e.position(0), 0x7FFFF0);
  EXPECT_EQ(e.read(0).value, 0x7FFFF0 + 0x20);
  EXPECT_EQ(e.read(0).value, 0x7FFFF0 + 0x20 + 0x7FFFE0);
  EXPECT_EQ(e.read(0).value, 0x1000010);  // 2^24 + 16: beyond what 24 bits hold
}

TEST(Tech80_5312b, UnwrapsDownwardThroughThe24BitWrap) {
  ScriptedPortMock m;
  expect_init(m, 0, 0x000005);
  expect_read(m, 1, 0xFFFFFB);  // -10
  expect_read(m, 1, 0x800005);  // -0x7FFFF6 more
  expect_read(m, 1, 0x7FFFFF);  // across the sign boundary downward
  Tech80_5312b e(kBase);
  ASSERT_EQ(e.init(m), Status::kOk);
  EXPECT_EQ(e.read(1).value, -5);
  EXPECT_EQ(e.read(1).value, -5 - 0x7FFFF6);
  EXPECT_EQ(e.read(1).value, -5 - 0x7FFFF6 - 6);
  EXPECT_LT(e.position(1), -(std::int64_t{1} << 23));
}

TEST(Tech80_5312b, HelpersAtTheEnds) {
  static_assert(sign_extend24(0x000000) == 0);
  static_assert(sign_extend24(0x7FFFFF) == 8388607);
  static_assert(sign_extend24(0x800000) == -8388608);
  static_assert(sign_extend24(0xFFFFFF) == -1);
  static_assert(sign_extend24(0xFF000001) == 1);  // bits above 23 ignored
  static_assert(delta24(0x000001, 0xFFFFFF) == 2);
  static_assert(delta24(0xFFFFFF, 0x000001) == -2);
  EXPECT_EQ(delta24(0x7FFFFF, 0x000000), 8388607);
}

TEST(Tech80_5312b, BadChannelAndNotReady) {
  ScriptedPortMock m;
  Tech80_5312b e(kBase);
  EXPECT_EQ(e.read(0).status, Status::kNotReady);
  expect_init(m);
  ASSERT_EQ(e.init(m), Status::kOk);
  EXPECT_EQ(e.read(2).status, Status::kBadArgument);
  EXPECT_EQ(e.counters().total(), 2u);
}

}  // namespace
