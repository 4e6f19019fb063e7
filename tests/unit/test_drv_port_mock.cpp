// The scripted port mock itself: it must fail, with the step number, the expected and actual
// transaction and the scripting line, whenever the code under test strays from the script.
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <string>

#include "tests/support/port_mock.hpp"

namespace {
using exo::test::ScriptedPortMock;

TEST(PortMock, PassesWhenTheScriptIsFollowed) {
  ScriptedPortMock m;
  m.expect_out16(0x220, 0x1234).expect_in16(0x222, 0xBEEF).expect_in8(0x300, 0x7F, 2).expect_out8(0x301, 0x03);
  m.out16(0x220, 0x1234);
  EXPECT_EQ(m.in16(0x222), 0xBEEF);
  EXPECT_EQ(m.in8(0x300), 0x7F);
  EXPECT_EQ(m.in8(0x300), 0x7F);
  m.out8(0x301, 0x03);
  EXPECT_TRUE(m.verify());
  EXPECT_EQ(m.consumed(), 5u);
}

TEST(PortMock, WrongValueNamesStepExpectedActualAndLine) {
  EXPECT_NONFATAL_FAILURE(
      {
        ScriptedPortMock m;
        m.expect_out16(0x220, 0x0001).expect_out16(0x222, 0x00AA);
        m.out16(0x220, 0x0001);
        m.out16(0x222, 0x00AB);
        (void)m.verify();
      },
      "step 2: expected out16(0x222) <- 0x00aa, actual out16(0x222) <- 0x00ab");
  // The failure is reported at the scripting line (checked through the message's file:line).
  ::testing::TestPartResultArray results;
  int script_line = 0;
  {
    ::testing::ScopedFakeTestPartResultReporter rep(::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD,
                                                    &results);
    ScriptedPortMock m;
    script_line = __LINE__ + 1;
    m.expect_out16(0x220, 0x0001).expect_out16(0x222, 0x00AA);
    m.out16(0x220, 0x0001);
    m.out16(0x222, 0x00AB);
    (void)m.verify();
  }
  ASSERT_EQ(results.size(), 1);
  EXPECT_EQ(results.GetTestPartResult(0).line_number(), script_line);
  EXPECT_NE(std::string(results.GetTestPartResult(0).file_name()).find("test_drv_port_mock.cpp"), std::string::npos);
}

TEST(PortMock, WrongKindOrPortFails) {
  EXPECT_NONFATAL_FAILURE(
      {
        ScriptedPortMock m;
        m.expect_in16(0x220, 0x5);
        (void)m.in8(0x220);
      },
      "step 1: expected in16(0x220) -> 0x0005, actual in8(0x220)");
  EXPECT_NONFATAL_FAILURE(
      {
        ScriptedPortMock m;
        m.expect_out8(0x301, 0x20);
        m.out8(0x303, 0x20);
      },
      "actual out8(0x303)");
}

TEST(PortMock, ExtraAndMissingStepsFail) {
  EXPECT_NONFATAL_FAILURE(
      {
        ScriptedPortMock m;
        m.out16(0x220, 1);
      },
      "step 1: unexpected out16(0x220)");
  EXPECT_NONFATAL_FAILURE(
      {
        ScriptedPortMock m;
        m.expect_out16(0x220, 1).expect_in16(0x222, 2);
        m.out16(0x220, 1);
      },
      "step 2: expected in16(0x222) -> 0x0002, but the code under test stopped after 1 steps");
}

}  // namespace
