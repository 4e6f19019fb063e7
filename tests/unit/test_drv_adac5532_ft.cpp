// ADAC 5532 + ATI F/T driver against the scripted port mock: the assumed handshake exactly,
// the bounded wait, saturation/range/fault handling, bias, and counts at both int16 ends.
#include <gtest/gtest.h>

#include <utility>

#include "firmware/drivers/adac5532_ft/adac5532_ft.hpp"
#include "tests/support/port_mock.hpp"

namespace {
using namespace exo;
using namespace exo::drivers::adac5532_ft;
using exo::test::ScriptedPortMock;

constexpr ports::Port kBase = 0x2C0;
constexpr ports::Port P(unsigned off) { return static_cast<ports::Port>(kBase + off); }

// Release, the probe's status read (ready must be clear), the fault check's status read.
void expect_init(ScriptedPortMock& m, std::uint16_t status = 0) {
  m.expect_out16(P(0x00), 0x0000).expect_in16(P(0x00), status).expect_in16(P(0x00), status);
}
void expect_sample(ScriptedPortMock& m, const std::array<std::int16_t, 6>& c, std::uint16_t sample_status = 0,
                   unsigned busy_polls = 0) {
  m.expect_out16(P(0x00), 0x0001);
  if (busy_polls) m.expect_in16(P(0x00), 0x0000, busy_polls);
  m.expect_in16(P(0x00), 0x0001);
  for (unsigned k = 0; k < 6; ++k) m.expect_in16(P(0x02 + 2 * k), static_cast<std::uint16_t>(c[k]));
  m.expect_in16(P(0x0E), sample_status).expect_out16(P(0x00), 0x0000);
}

TEST(AdacFt, HandshakeExactSequence) {
  ScriptedPortMock m;
  expect_init(m);
  expect_sample(m, {1, -2, 3, -4, 5, -6}, 0, 3);
  Adac5532Ft f(kBase);
  ASSERT_EQ(f.init(m), Status::kOk);
  const auto r = f.read();
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.value.counts, (std::array<std::int32_t, 6>{1, -2, 3, -4, 5, -6}));
  EXPECT_EQ(f.samples(), 1u);
}

TEST(AdacFt, CountsAtTheValidEndsAndBeyond) {
  ScriptedPortMock m;
  expect_init(m);
  expect_sample(m, {30000, -30000, 0, 0, 0, 0});
  expect_sample(m, {0, 0, 0, 0, 0, 30001});
  expect_sample(m, {-32768, 0, 0, 0, 0, 0});
  Adac5532Ft f(kBase);
  ASSERT_EQ(f.init(m), Status::kOk);
  EXPECT_EQ(f.read().status, Status::kOk);
  EXPECT_EQ(f.read().status, Status::kOutOfRange);
  const auto r = f.read();
  EXPECT_EQ(r.status, Status::kOutOfRange);
  EXPECT_EQ(r.value.raw[0], -32768);
  EXPECT_EQ(f.counters().out_of_range, 2u);
}

TEST(AdacFt, SaturationAndControllerErrorAreOverflow) {
  ScriptedPortMock m;
  expect_init(m);
  expect_sample(m, {}, 0x0004);
  expect_sample(m, {}, 0x0100);
  Adac5532Ft f(kBase);
  ASSERT_EQ(f.init(m), Status::kOk);
  auto r = f.read();
  EXPECT_EQ(r.status, Status::kOverflow);
  EXPECT_TRUE(r.value.saturated);
  r = f.read();
  EXPECT_EQ(r.status, Status::kOverflow);
  EXPECT_EQ(f.counters().overflows, 2u);
}

TEST(AdacFt, TimeoutReleasesTheRequest) {
  ScriptedPortMock m;
  expect_init(m);
  m.expect_out16(P(0x00), 0x0001).expect_in16(P(0x00), 0x0000, kReadyPolls).expect_out16(P(0x00), 0x0000);
  Adac5532Ft f(kBase);
  ASSERT_EQ(f.init(m), Status::kOk);
  EXPECT_EQ(f.read().status, Status::kTimeout);
  EXPECT_EQ(f.counters().timeouts, 1u);
}

TEST(AdacFt, FaultAtInitAndDuringRead) {
  {
    ScriptedPortMock m;
    expect_init(m, 0x0080);
    Adac5532Ft f(kBase);
    EXPECT_EQ(f.init(m), Status::kNotReady);
  }
  ScriptedPortMock m;
  expect_init(m);
  m.expect_out16(P(0x00), 0x0001).expect_in16(P(0x00), 0x0080).expect_out16(P(0x00), 0x0000);
  Adac5532Ft f(kBase);
  ASSERT_EQ(f.init(m), Status::kOk);
  EXPECT_EQ(f.read().status, Status::kNotReady);
}

TEST(AdacFt, AnEmptySlotIsNotPresentAndReadyAfterReleaseIsVerifyFailed) {
  for (const auto& [st, want] : {std::pair<std::uint16_t, Status>{0xFFFF, Status::kNotPresent}, {0x0001, Status::kVerifyFailed}}) {
    ScriptedPortMock m;
    m.expect_out16(P(0x00), 0x0000).expect_in16(P(0x00), st);
    Adac5532Ft f(kBase);
    EXPECT_EQ(f.init(m), want);
    EXPECT_FALSE(f.ready());
    EXPECT_EQ(f.read().status, Status::kNotReady);  // no port touched
    EXPECT_TRUE(m.verify());
  }
}

TEST(AdacFt, BiasIsSubtractedInCounts) {
  ScriptedPortMock m;
  expect_init(m);
  expect_sample(m, {100, 200, 300, -100, -200, -300});
  expect_sample(m, {101, 190, 300, 30000, -30000, -300});
  Adac5532Ft f(kBase);
  ASSERT_EQ(f.init(m), Status::kOk);
  ASSERT_EQ(f.bias(), Status::kOk);
  const auto r = f.read();
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.value.counts, (std::array<std::int32_t, 6>{1, -10, 0, 30100, -29800, 0}));
  f.clear_bias();
  EXPECT_EQ(f.bias_counts(), (std::array<std::int16_t, 6>{}));
}

}  // namespace
