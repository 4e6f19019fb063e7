// CiA 301 conformance of the node through its link task (SocketCAN stand-in, tests/support/
// link_rig.hpp): every object of the table reads with the table's type; 0x1001 follows the
// latched faults and agrees with every EMCY's register byte; 0x1003 lists the EMCYs and
// clears on 0; the abort codes for range, read-only, missing objects and wrong sizes; NMT
// resets restore the parameters they should; heartbeats are 1 byte and follow the state
// within one period; the status TPDO goes out on change, no more often than its inhibit time.
#include <gtest/gtest.h>

#include "firmware/link/od_table.hpp"
#include "tests/support/link_rig.hpp"

using namespace exo;
using namespace exo::link;
using namespace exo::test;
using exo::app::SupervisorState;
namespace ab = sdo::abort_code;

TEST(Conformance, EveryObjectReadsWithItsTableType) {
  CanRig r;
  for (const od::Entry& e : od::kEntries) {
    for (unsigned s = e.sub; s <= e.sub_last; ++s) {
      const auto sub = static_cast<std::uint8_t>(s);
      std::uint32_t v = 0;
      unsigned size = 0;
      if (e.type == od::Type::kString) {
        EXPECT_FALSE(r.upload_string(e.index, sub).empty()) << std::hex << e.index;
      } else if (e.type == od::Type::kDomain) {
        EXPECT_FALSE(r.read(e.index, sub, v));
        EXPECT_EQ(v, ab::kWriteOnly);
      } else {
        ASSERT_TRUE(r.read(e.index, sub, v, &size)) << std::hex << e.index << ":" << s << " abort 0x" << v;
        EXPECT_EQ(size, od::size_of(e.type)) << std::hex << e.index << ":" << s;
        if (e.var == od::Var::kConst) {
          EXPECT_EQ(v, od::default_for(e, 1)) << std::hex << e.index << ":" << s;
        }
      }
    }
  }
  std::uint32_t v = 0;
  ASSERT_TRUE(r.read(0x1000, 0, v));
  EXPECT_EQ(v, 0u);  // no CiA device profile
  ASSERT_TRUE(r.read(0x1014, 0, v));
  EXPECT_EQ(v, 0x81u);
  ASSERT_TRUE(r.read(0x1018, 2, v));
  EXPECT_EQ(v, 2u);  // the sim board's product code
  ASSERT_TRUE(r.read(0x1200, 1, v));
  EXPECT_EQ(v, 0x601u);
  ASSERT_TRUE(r.read(0x1017, 0, v));
  EXPECT_EQ(v, 100u);
}

TEST(Conformance, ErrorRegisterFollowsTheLatchAndEveryEmcy) {
  CanRig r;
  std::uint32_t reg = 1;
  ASSERT_TRUE(r.read(0x1001, 0, reg));
  EXPECT_EQ(reg, 0u);
  r.sup.report(Fault::kCoilOverCurrent);
  r.step();
  auto out = r.drain();
  const CanFrame* em = CanRig::find(out, 0x081);
  ASSERT_NE(em, nullptr);
  ASSERT_TRUE(r.read(0x1001, 0, reg));
  EXPECT_EQ(reg, error_register::kGeneric | error_register::kCurrent);
  EXPECT_EQ(em->data[2], reg);  // the EMCY's register byte is 0x1001
  r.sup.report(Fault::kCoilI2t);
  r.step();
  out = r.drain();
  em = CanRig::find(out, 0x081);
  ASSERT_NE(em, nullptr);
  ASSERT_TRUE(r.read(0x1001, 0, reg));
  EXPECT_EQ(reg, error_register::kGeneric | error_register::kCurrent | error_register::kTemperature);
  EXPECT_EQ(em->data[2], reg);
  // A link event latches nothing: its EMCY carries 0x1001 as it is.
  out = r.exchange(make_frame(0x301, 8));
  em = CanRig::find(out, 0x081);
  ASSERT_NE(em, nullptr);
  EXPECT_EQ(em->data[2], reg);
  r.nmt(NmtCommand::kResetNode);
  out = r.drain();
  ASSERT_TRUE(r.read(0x1001, 0, reg));
  EXPECT_EQ(reg, 0u);  // zero exactly when nothing is latched
  EXPECT_TRUE(CanRig::has_emcy(out, 0x0000));
}

TEST(Conformance, PreDefinedErrorFieldListsEmcysNewestFirstAndClearsOnZero) {
  CanRig r;
  std::uint32_t v = 9;
  ASSERT_TRUE(r.read(0x1003, 0, v));
  EXPECT_EQ(v, 0u);
  r.sup.report(Fault::kCoilOverCurrent);
  r.step();
  r.sup.report(Fault::kPumaPowerLost);
  r.step();
  ASSERT_TRUE(r.read(0x1003, 0, v));
  EXPECT_EQ(v, 2u);
  ASSERT_TRUE(r.read(0x1003, 1, v));
  EXPECT_EQ(v & 0xFFFFu, emcy_code::kVoltage);  // the newest
  EXPECT_EQ(v >> 24, static_cast<unsigned>(Fault::kPumaPowerLost));
  ASSERT_TRUE(r.read(0x1003, 2, v));
  EXPECT_EQ(v & 0xFFFFu, emcy_code::kOutputOverCurrent);
  EXPECT_EQ(r.write(0x1003, 0, 1, 1), ab::kValueTooHigh);  // only 0 clears
  EXPECT_EQ(r.write(0x1003, 1, 0, 4), ab::kReadOnly);
  EXPECT_EQ(r.write(0x1003, 0, 0, 1), 0u);
  ASSERT_TRUE(r.read(0x1003, 0, v));
  EXPECT_EQ(v, 0u);
}

TEST(Conformance, AbortCodesForRangeAccessMissingAndLength) {
  CanRig r;
  std::uint32_t v = 0;
  EXPECT_EQ(r.write(0x1000, 0, 5, 4), ab::kReadOnly);
  EXPECT_EQ(r.write(0x1001, 0, 0, 1), ab::kReadOnly);
  EXPECT_EQ(r.write(0x1018, 1, 5, 4), ab::kReadOnly);
  EXPECT_FALSE(r.read(0x1234, 0, v));
  EXPECT_EQ(v, ab::kNoObject);
  EXPECT_EQ(r.write(0x1234, 0, 0, 4), ab::kNoObject);
  EXPECT_FALSE(r.read(0x1018, 9, v));
  EXPECT_EQ(v, ab::kNoSubIndex);
  // 0x1017 is UNSIGNED16: an expedited download indicating 1 or 4 bytes is a length mismatch.
  EXPECT_EQ(r.write(0x1017, 0, 200, 1), ab::kLength);
  EXPECT_EQ(r.write(0x1017, 0, 200, 4), ab::kLength);
  EXPECT_EQ(r.write(0x1017, 0, 5, 2), ab::kValueTooLow);
  EXPECT_EQ(r.write(0x1017, 0, 20000, 2), ab::kValueTooHigh);
  EXPECT_EQ(r.write(0x1017, 0, 200, 0), 0u);  // size not indicated: the object's own is taken
  ASSERT_TRUE(r.read(0x1017, 0, v));
  EXPECT_EQ(v, 200u);
  EXPECT_EQ(r.write(0x1017, 0, 0, 2), 0u);  // 0: heartbeat off
  EXPECT_EQ(r.write(0x2101, 0, 0, 2), ab::kValueTooLow);
  EXPECT_EQ(r.write(0x2100, 0, 60001, 2), ab::kValueTooHigh);
  EXPECT_EQ(r.write(0x1016, 1, (1u << 16) | 500, 4), ab::kRange);  // the host cannot be this node
  EXPECT_EQ(r.write(0x1016, 1, (0x7Fu << 16) | 5, 4), ab::kValueTooLow);
  EXPECT_EQ(r.write(0x1016, 1, 0x01000000u | (0x7Fu << 16), 4), ab::kValueTooHigh);  // reserved bits
  EXPECT_FALSE(r.read(0x2200, 1, v));
  EXPECT_EQ(v, ab::kWriteOnly);
}

TEST(Conformance, ResetsRestoreTheirParameters) {
  CanRig r;
  const std::uint32_t moved = (0x20u << 16) | 300;
  EXPECT_EQ(r.write(0x1016, 1, moved, 4), 0u);
  EXPECT_EQ(r.write(0x1017, 0, 50, 2), 0u);
  EXPECT_EQ(r.write(0x2100, 0, 3, 2), 0u);
  r.nmt(NmtCommand::kResetCommunication);  // the communication parameters only
  std::uint32_t v = 0;
  ASSERT_TRUE(r.read(0x1016, 1, v));
  EXPECT_EQ(v, 0x007F01F4u);
  ASSERT_TRUE(r.read(0x1017, 0, v));
  EXPECT_EQ(v, 100u);
  ASSERT_TRUE(r.read(0x2100, 0, v));
  EXPECT_EQ(v, 3u);
  EXPECT_EQ(r.write(0x1016, 1, moved, 4), 0u);
  EXPECT_EQ(r.write(0x1017, 0, 50, 2), 0u);
  r.nmt(NmtCommand::kResetNode);  // and the application's
  ASSERT_TRUE(r.read(0x1016, 1, v));
  EXPECT_EQ(v, 0x007F01F4u);
  ASSERT_TRUE(r.read(0x1017, 0, v));
  EXPECT_EQ(v, 100u);
  ASSERT_TRUE(r.read(0x2100, 0, v));
  EXPECT_EQ(v, kDefaultTelemetryDividerCan);
  // The real host (127) is watched again: its heartbeat arms the watchdog.
  CanFrame hb = make_frame(0x77F, 1);
  hb.data[0] = 0x05;
  r.exchange(hb);
  EXPECT_TRUE(r.link.host_watch_armed());
}

// A consumer that drops every heartbeat not 1 byte long (CANopenNode's) sees each state
// change within one heartbeat period.
TEST(Conformance, HeartbeatsAreOneByteAndFollowTheStateWithinAPeriod) {
  CanRig r;
  auto next_state_within_period = [&](NmtCommand c) {
    r.nmt(c);
    for (int ms = 0; ms <= 100; ++ms) {
      for (const CanFrame& f : r.drain()) {
        if (f.id != 0x701) continue;
        EXPECT_EQ(f.len, 1u);
        if (f.len == 1 && f.data[0] != 0x00) return static_cast<int>(f.data[0]);
      }
      r.step();
    }
    return -1;
  };
  EXPECT_EQ(next_state_within_period(NmtCommand::kStart), 0x05);
  EXPECT_EQ(next_state_within_period(NmtCommand::kStop), 0x04);
  EXPECT_EQ(next_state_within_period(NmtCommand::kPreOperational), 0x7F);
  r.nmt(NmtCommand::kResetCommunication);
  const auto out = r.drain();
  const CanFrame* boot = CanRig::find(out, 0x701);
  ASSERT_NE(boot, nullptr);
  EXPECT_EQ(boot->len, 1u);
  EXPECT_EQ(boot->data[0], 0x00);
  // The host's heartbeat must be 1 byte too.
  r.exchange(make_frame(0x77F, 8));
  EXPECT_EQ(r.count(LinkCounter::kBadLengths), 1u);
  EXPECT_FALSE(r.link.host_watch_armed());
}

TEST(Conformance, StatusTpdoOnEnteringOperationalAndOnChangeOnly) {
  CanRig r;
  for (int i = 0; i < 50; ++i) r.step();
  EXPECT_EQ(CanRig::find(r.drain(), 0x681), nullptr);  // not in pre-operational
  r.nmt(NmtCommand::kStart);
  auto out = r.drain();
  const CanFrame* st = CanRig::find(out, 0x681);
  ASSERT_NE(st, nullptr);
  NodeStatus s;
  ASSERT_TRUE(decode(*st, s));
  EXPECT_EQ(s.supervisor_state, static_cast<std::uint8_t>(SupervisorState::kActive));
  EXPECT_EQ(s.nmt_state, 0x05);
  EXPECT_EQ(s.first_cause, 0xFF);
  int n = 0;
  for (int i = 0; i < 200; ++i) {
    r.step();
    for (const CanFrame& f : r.drain()) n += f.id == 0x681;
  }
  EXPECT_EQ(n, 0);  // nothing changed
  r.sup.report(Fault::kPassivityGuard);
  r.step();
  out = r.drain();
  st = CanRig::find(out, 0x681);
  ASSERT_NE(st, nullptr);
  ASSERT_TRUE(decode(*st, s));
  EXPECT_EQ(s.fault_bits, 1u << static_cast<unsigned>(Fault::kPassivityGuard));
  EXPECT_EQ(s.first_cause, static_cast<std::uint8_t>(Fault::kPassivityGuard));
  std::uint32_t v = 0;
  ASSERT_TRUE(r.read(0x2000, 2, v));  // the same values over SDO
  EXPECT_EQ(v, s.fault_bits);
  // A link error counter climbing every tick: one status TPDO per 10 ms inhibit time at most.
  n = 0;
  for (int i = 0; i < 100; ++i) {
    r.put(make_frame(0x301, 8));
    r.step();
    for (const CanFrame& f : r.drain()) n += f.id == 0x681;
  }
  EXPECT_GE(n, 5);
  EXPECT_LE(n, 11);
}
