// The link's protocol pieces one by one (firmware/link): the object table and its SDO view
// (the order of the checks and their abort codes), the NMT slave and heartbeats, the EMCY
// reporter's rate limit and history, the surface stream's sequence rules, the scene upload's
// commit-or-nothing, and the SDO server's handlers.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "firmware/link/emcy_reporter.hpp"
#include "firmware/link/nmt_slave.hpp"
#include "firmware/link/od_access.hpp"
#include "firmware/link/od_table.hpp"
#include "firmware/link/scene_codec.hpp"
#include "firmware/link/scene_upload.hpp"
#include "firmware/link/surface_stream.hpp"
#include "tests/support/link_rig.hpp"

using namespace exo;
using namespace exo::link;
namespace ab = sdo::abort_code;

namespace {
constexpr std::uint64_t kMs = 1'000'000;

struct Store final : VarStore {
  std::uint32_t last_set = 0, sets = 0;
  std::uint32_t get(od::Var, std::uint8_t arg) override { return 40u + arg; }
  std::uint32_t set(od::Var, std::uint8_t, std::uint32_t v) override {
    last_set = v;
    ++sets;
    return 0;
  }
  const char* get_string(od::Var) override { return "name"; }
  std::uint32_t write_domain(od::Var, const std::uint8_t*, std::size_t) override { return 0; }
};
}  // namespace

TEST(OdTable, LookupNamesAndCounts) {
  ASSERT_NE(od::find(0x2001, od::kLinkCounterCount), nullptr);
  EXPECT_EQ(od::find(0x2001, od::kLinkCounterCount + 1), nullptr);
  EXPECT_EQ(od::find(0x1234, 0), nullptr);
  EXPECT_NE(od::object_of(0x1018), nullptr);
  char b[64];
  EXPECT_STREQ(od::element_name(*od::find(0x2001, 1), 1, b, sizeof b), "link rx_frames");
  EXPECT_STREQ(od::element_name(*od::find(0x2003, 25), 25, b, sizeof b), "app puma_power_off_reads");
  EXPECT_STREQ(od::element_name(*od::find(0x1003, 3), 3, b, sizeof b), "Standard error field 3");
  EXPECT_EQ(od::product_code("isu_haptic"), 1u);
  EXPECT_EQ(od::product_code("sim"), 2u);
  // The mandatory objects of CiA 301 are in the table.
  for (std::uint16_t i : {0x1000, 0x1001, 0x1018}) EXPECT_NE(od::object_of(i), nullptr) << i;
}

TEST(OdAccess, ChecksInCiA301OrderBeforeTheStoreSeesAValue) {
  Store st;
  TableDictionary d(st);
  d.set_node(5);
  std::uint32_t v = 0;
  std::uint8_t size = 0;
  EXPECT_EQ(d.read(0x1234, 0, v, size), ab::kNoObject);
  EXPECT_EQ(d.read(0x1018, 7, v, size), ab::kNoSubIndex);
  EXPECT_EQ(d.read(0x2200, 1, v, size), ab::kWriteOnly);
  EXPECT_EQ(d.read(0x1014, 0, v, size), 0u);
  EXPECT_EQ(v, 0x85u);  // node-relative constant
  EXPECT_EQ(size, 4u);
  EXPECT_EQ(d.read(0x2001, 3, v, size), 0u);
  EXPECT_EQ(v, 42u);  // arg = sub - first sub
  EXPECT_EQ(d.write(0x1000, 0, 1, 4), ab::kReadOnly);
  EXPECT_EQ(d.write(0x1017, 0, 1, 4), ab::kLength);
  EXPECT_EQ(d.write(0x1017, 0, 9, 2), ab::kValueTooLow);
  EXPECT_EQ(d.write(0x1017, 0, 10001, 2), ab::kValueTooHigh);
  EXPECT_EQ(st.sets, 0u);  // none of these reached the store
  EXPECT_EQ(d.write(0x1017, 0, 0x12340000u | 250, 0), 0u);  // not indicated: the low 2 bytes
  EXPECT_EQ(st.last_set, 250u);
  EXPECT_STREQ(d.read_string(0x1008, 0), "name");
  EXPECT_EQ(d.read_string(0x1017, 0), nullptr);
  EXPECT_TRUE(d.is_domain(0x2200, 1));
  EXPECT_FALSE(d.is_domain(0x2201, 1));
}

TEST(NmtSlave, DecodesCommandsAndRestoresCommParams) {
  NmtSlave n;
  CommParams p;
  p.host = 0x70;
  n.configure(3, p);
  NmtCommand c{};
  CanFrame f = make_frame(0, 2);
  f.data[0] = 0x01;
  f.data[1] = 3;
  EXPECT_EQ(n.decode_nmt(f, c), NmtSlave::Rx::kCommand);
  EXPECT_EQ(c, NmtCommand::kStart);
  f.data[1] = 4;
  EXPECT_EQ(n.decode_nmt(f, c), NmtSlave::Rx::kNotOurs);
  f.data[1] = 0;  // all nodes
  f.data[0] = 0x55;
  EXPECT_EQ(n.decode_nmt(f, c), NmtSlave::Rx::kUnknownCommand);
  f.len = 1;
  EXPECT_EQ(n.decode_nmt(f, c), NmtSlave::Rx::kBadLength);
  const CanFrame boot = n.boot(0);
  EXPECT_EQ(boot.id, 0x703u);
  EXPECT_EQ(boot.len, 1u);
  EXPECT_EQ(boot.data[0], 0x00);
  EXPECT_EQ(n.set_host_heartbeat((3u << 16) | 500), ab::kRange);
  EXPECT_EQ(n.set_host_heartbeat((0x10u << 16) | 300), 0u);
  n.set_heartbeat_ms(20);
  n.restore_comm_params();
  EXPECT_EQ(n.params().host, 0x70);  // the power-on value: the --link host
  EXPECT_EQ(n.params().heartbeat_ms, kDefaultHeartbeatMs);
}

TEST(NmtSlave, HostWatchArmsOnAHeartbeatAndEndsOnGoodbyeOrTimeout) {
  NmtSlave n;
  n.configure(1, CommParams{});
  CanFrame hb = make_frame(0x77F, 1);
  hb.data[0] = 0x05;
  EXPECT_TRUE(n.on_host_heartbeat(hb, 0));
  EXPECT_TRUE(n.host_watch_armed());
  EXPECT_FALSE(n.host_lost(500 * kMs));
  EXPECT_TRUE(n.host_lost(501 * kMs));
  EXPECT_FALSE(n.host_lost(600 * kMs));  // once
  EXPECT_TRUE(n.on_host_heartbeat(hb, 700 * kMs));
  hb.data[0] = 0x04;
  EXPECT_TRUE(n.on_host_heartbeat(hb, 710 * kMs));
  EXPECT_FALSE(n.host_lost(5000 * kMs));
  hb.len = 2;
  EXPECT_FALSE(n.on_host_heartbeat(hb, 0));
}

TEST(EmcyReporter, OneEmcyPerFaultErrorResetAndRateLimitedEvents) {
  EmcyReporter r;
  CanFrame out[4];
  const std::uint32_t bits = 1u << static_cast<unsigned>(Fault::kHeartbeatLost);
  ASSERT_EQ(r.on_faults(bits, 5, 3, 1, out, 4), 1u);
  EXPECT_EQ(get_u16(out[0].data.data()), emcy_code::kHeartbeatLost);
  EXPECT_EQ(out[0].data[2], EmcyReporter::error_register(bits));
  EXPECT_EQ(r.on_faults(bits, 5, 3, 1, out, 4), 0u);  // already reported
  ASSERT_EQ(r.on_faults(0, 0xFF, 1, 1, out, 4), 1u);  // cleared
  EXPECT_EQ(get_u16(out[0].data.data()), 0u);
  EXPECT_EQ(out[0].data[3], kEmcyKindReset);
  CanFrame f;
  EXPECT_TRUE(r.on_event(LinkEvent::kUnknownId, 0x301, 0, 1, 0, 1, f));
  EXPECT_FALSE(r.on_event(LinkEvent::kUnknownId, 0x301, 0, 1, 99 * kMs, 1, f));
  EXPECT_TRUE(r.on_event(LinkEvent::kBadLength, 0, 0, 1, 99 * kMs, 1, f));  // per kind
  EXPECT_TRUE(r.on_event(LinkEvent::kUnknownId, 0x301, 0, 1, 100 * kMs, 1, f));
  EXPECT_EQ(r.history_count(), 4u);  // the error reset is not an error
  EXPECT_EQ(r.history(0) >> 24, kEmcyKindLinkBase + static_cast<unsigned>(LinkEvent::kUnknownId));
  EXPECT_EQ(r.history(3) & 0xFFFFu, emcy_code::kHeartbeatLost);  // the oldest
  for (int i = 0; i < 20; ++i) (void)r.on_event(LinkEvent::kBadLength, 0, 0, 1, (200 + 100 * i) * kMs, 1, f);
  EXPECT_EQ(r.history_count(), od::kErrorHistoryLen);
  r.clear_history();
  EXPECT_EQ(r.history_count(), 0u);
}

TEST(SurfaceStream, GapsDropsAndStaleness) {
  SurfaceStream s;
  SurfaceSample x;
  std::int16_t jump = 0;
  EXPECT_EQ(s.on_frame(encode(SurfaceSample{0.01, 0, 7}, 1), 0, x, jump), SurfaceStream::Verdict::kApplied);
  EXPECT_EQ(s.on_frame(encode(SurfaceSample{0.02, 0, 8}, 1), kMs, x, jump), SurfaceStream::Verdict::kApplied);
  EXPECT_EQ(s.on_frame(encode(SurfaceSample{0.03, 0, 11}, 1), 2 * kMs, x, jump), SurfaceStream::Verdict::kAppliedAfterGap);
  EXPECT_EQ(jump, 3);
  EXPECT_EQ(s.on_frame(encode(SurfaceSample{0.04, 0, 10}, 1), 3 * kMs, x, jump), SurfaceStream::Verdict::kDropped);
  CanFrame bad = encode(SurfaceSample{0.04, 0, 12}, 1);
  bad.len = 6;
  EXPECT_EQ(s.on_frame(bad, 3 * kMs, x, jump), SurfaceStream::Verdict::kBadLength);
  EXPECT_FALSE(s.went_stale(52 * kMs, 50));
  EXPECT_TRUE(s.went_stale(53 * kMs, 50));
  EXPECT_FALSE(s.went_stale(90 * kMs, 50));
  EXPECT_TRUE(s.stale());
  EXPECT_EQ(s.on_frame(encode(SurfaceSample{0.05, 0, 2}, 1), 91 * kMs, x, jump), SurfaceStream::Verdict::kApplied);
}

TEST(SceneUpload, CommitsOnlyAnAdmittedScene) {
  SceneUpload u;
  std::vector<std::uint8_t> b = exo::test::blob_of(exo::test::wall_scene(2000));
  EXPECT_EQ(u.accept(b.data(), b.size(), SceneOffer{}), 0u);
  EXPECT_EQ(u.generation(), 1u);
  EXPECT_STREQ(u.refusal(), "none");
  SceneOffer refuse;
  refuse.offer = [](void*, const control::Scene& x) {
    control::SceneError e{};
    control::set_error(e, Status::kOutOfRange, 0, "floor", "k_npm", x.prims[0].wall.k_npm, 1000, "above K_max");
    return e;
  };
  EXPECT_EQ(u.accept(b.data(), b.size(), refuse) & 0xFFFF0000u, ab::kSceneAdmission);
  EXPECT_EQ(u.generation(), 1u);
  EXPECT_NE(std::strstr(u.refusal(), "floor.k_npm"), nullptr);
  b[12] ^= 1;
  EXPECT_EQ(u.accept(b.data(), b.size(), SceneOffer{}), ab::kCrc);
  EXPECT_EQ(u.refused(), 2u);
  EXPECT_NEAR(u.scene().prims[0].wall.k_npm, 2000, 1e-12);  // untouched
}

TEST(SdoServer, ExpeditedSizeIndicatedOrNotReachesTheDictionary) {
  struct Od final : ObjectDictionary {
    std::uint8_t size = 99;
    std::uint32_t read(std::uint16_t, std::uint8_t, std::uint32_t& v, std::uint8_t& s) override {
      v = 0xBEEF;
      s = 2;
      return 0;
    }
    std::uint32_t write(std::uint16_t, std::uint8_t, std::uint32_t, std::uint8_t s) override {
      size = s;
      return 0;
    }
    const char* read_string(std::uint16_t, std::uint8_t) override { return nullptr; }
    bool is_domain(std::uint16_t, std::uint8_t) override { return false; }
    std::uint32_t write_domain(std::uint16_t, std::uint8_t, const std::uint8_t*, std::size_t) override { return 0; }
  } od;
  std::uint8_t buf[16];
  SdoServer srv(buf, sizeof buf, 1);
  CanFrame resp;
  ASSERT_TRUE(srv.handle(sdo::encode_sdo(0x601, 0x2B, 0x1017, 0, 7), 0, od, resp));  // 2 bytes indicated
  EXPECT_EQ(od.size, 2u);
  ASSERT_TRUE(srv.handle(sdo::encode_sdo(0x601, 0x22, 0x1017, 0, 7), 0, od, resp));  // e, no s
  EXPECT_EQ(od.size, 0u);
  ASSERT_TRUE(srv.handle(sdo::encode_sdo(0x601, 0x40, 0x1017, 0, 0), 0, od, resp));
  EXPECT_EQ(resp.data[0], 0x4B);  // expedited, 2 bytes
  EXPECT_EQ(get_u16(&resp.data[4]), 0xBEEF);
  ASSERT_TRUE(srv.handle(sdo::encode_sdo(0x601, 0x20, 0x1017, 0, 0), 0, od, resp));  // segmented into a value
  EXPECT_EQ(get_u32(&resp.data[4]), ab::kLength);
  ASSERT_TRUE(srv.handle(sdo::encode_sdo(0x601, 0xE0, 0, 0, 0), 0, od, resp));  // no such command
  EXPECT_EQ(get_u32(&resp.data[4]), ab::kUnknownCommand);
}
