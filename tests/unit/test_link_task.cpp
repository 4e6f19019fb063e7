// The link task over a socketpair(AF_UNIX, SOCK_SEQPACKET) carrying struct can_frame (the
// SocketCAN stand-in) and over a stream socketpair carrying SLCAN: NMT, heartbeat loss,
// the surface stream (gaps, duplicates, staleness), bad lengths, unknown ids, SDO scene upload
// (success, CRC mismatch, repeated segment, range refusal with its reason), the per-tick budget,
// error frames and bus-off. Time is given to run() explicitly: no sleeping, no timing asserts.
#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "firmware/app/link_task.hpp"
#include "firmware/link/scene_codec.hpp"
#include "tests/support/link_rig.hpp"

using namespace exo;
using namespace exo::link;
using exo::app::LinkTask;
using exo::app::Supervisor;
using exo::app::SupervisorState;

using namespace exo::test;

TEST(LinkTask, BootsAndObeysNmt) {
  CanRig r;
  EXPECT_EQ(r.link.nmt_state(), NmtState::kPreOperational);
  r.nmt(NmtCommand::kStart);
  EXPECT_EQ(r.sup.state(), SupervisorState::kActive);
  EXPECT_EQ(r.link.nmt_state(), NmtState::kOperational);
  for (int i = 0; i < 100; ++i) r.step();
  const auto out = r.drain();
  const CanFrame* hb = CanRig::find(out, 0x701);
  ASSERT_NE(hb, nullptr);
  EXPECT_EQ(hb->len, 1u);        // CiA 301: the heartbeat is the state byte alone
  EXPECT_EQ(hb->data[0], 0x05);  // operational
  const CanFrame* st = CanRig::find(out, 0x681);  // the status TPDO carries the rest
  ASSERT_NE(st, nullptr);
  EXPECT_EQ(st->data[0], static_cast<std::uint8_t>(SupervisorState::kActive));
  EXPECT_EQ(st->data[1], 0x05);
  EXPECT_NE(CanRig::find(out, 0x381), nullptr);  // telemetry flows in operational
  r.nmt(NmtCommand::kStop);
  EXPECT_EQ(r.sup.state(), SupervisorState::kReady);
  EXPECT_EQ(r.link.nmt_state(), NmtState::kStopped);
  // A command for another node is not ours.
  CanFrame other = make_frame(0, 2);
  other.data[0] = 0x01;
  other.data[1] = 9;
  r.exchange(other);
  EXPECT_EQ(r.sup.state(), SupervisorState::kReady);
}

TEST(LinkTask, NmtStartRefusedInSafeStopIsCountedAndAnswered) {
  CanRig r;
  r.sup.report(Fault::kCoilI2t);
  r.step();
  auto out = r.drain();
  EXPECT_TRUE(CanRig::has_emcy(out, 0x4200));  // the latched fault, CiA 301 temperature class
  CanFrame start = make_frame(0, 2);
  start.data[0] = 0x01;
  start.data[1] = 1;
  out = r.exchange(start);
  EXPECT_EQ(r.sup.state(), SupervisorState::kSafeStop);
  EXPECT_EQ(r.count(LinkCounter::kNmtRefused), 1u);
  EXPECT_TRUE(CanRig::has_emcy(out, emcy_code::kDeviceSpecific));
  // Reset node clears the latch (and the EMCY "error reset" says so).
  r.nmt(NmtCommand::kResetNode);
  out = r.drain();
  EXPECT_EQ(r.sup.state(), SupervisorState::kReady);
  EXPECT_TRUE(CanRig::has_emcy(out, 0x0000));
  const CanFrame* boot = CanRig::find(out, 0x701);
  ASSERT_NE(boot, nullptr);
  EXPECT_EQ(boot->data[0], 0x00);  // boot-up
}

TEST(LinkTask, HostHeartbeatLossLatchesSafeStop) {
  CanRig r;
  r.start_with_host_heartbeat();
  EXPECT_TRUE(r.link.host_watch_armed());
  for (int i = 0; i < 400; ++i) r.step();  // 400 ms: within the 500 ms timeout
  EXPECT_EQ(r.sup.state(), SupervisorState::kActive);
  for (int i = 0; i < 200; ++i) r.step();
  EXPECT_EQ(r.sup.state(), SupervisorState::kSafeStop);
  EXPECT_TRUE(r.sup.faults().has(Fault::kHeartbeatLost));
  EXPECT_EQ(r.count(LinkCounter::kHeartbeatLost), 1u);
  EXPECT_TRUE(CanRig::has_emcy(r.drain(), 0x8130));
}

// The board reports the line down (the sim board's injected link silence): nothing gets through
// either way, each lost frame is counted, and the host-heartbeat watchdog notices the silence.
TEST(LinkTask, ALineTheBoardReportsDownIsSilentAndTheWatchdogNotices) {
  CanRig r;
  CanFrame hb = r.start_with_host_heartbeat();
  ASSERT_TRUE(r.link.host_watch_armed());
  r.drain();
  r.carrier = false;
  const std::uint32_t rx_before = r.count(LinkCounter::kRxFrames);
  for (int i = 0; i < 400; ++i) {
    if (i % 100 == 0) r.put(hb);  // the host keeps sending: lost on the line
    r.step();
  }
  EXPECT_EQ(r.count(LinkCounter::kRxFrames), rx_before);
  EXPECT_TRUE(r.drain().empty());  // no heartbeat, no telemetry out
  EXPECT_GE(r.count(LinkCounter::kCarrierLostFrames), 4u + 4u);  // 4 host heartbeats in, >= 4 of ours out
  EXPECT_EQ(r.sup.state(), SupervisorState::kActive);  // 400 ms: within the 500 ms timeout
  for (int i = 0; i < 200; ++i) r.step();
  EXPECT_EQ(r.sup.state(), SupervisorState::kSafeStop);
  EXPECT_TRUE(r.sup.faults().has(Fault::kHeartbeatLost));
  // The line comes back: the EMCY of the latched fault and the heartbeat go out again.
  r.carrier = true;
  for (int i = 0; i < 200; ++i) r.step();
  const auto out = r.drain();
  EXPECT_TRUE(CanRig::has_emcy(out, 0x8130));
  EXPECT_NE(CanRig::find(out, 0x701), nullptr);
}

TEST(LinkTask, HostGoodbyeDisarmsTheWatchdog) {
  CanRig r;
  CanFrame hb = r.start_with_host_heartbeat();
  hb.data[0] = 0x04;  // stopped: the host leaves cleanly
  r.exchange(hb);
  for (int i = 0; i < 1000; ++i) r.step();
  EXPECT_EQ(r.sup.state(), SupervisorState::kActive);
  EXPECT_EQ(r.count(LinkCounter::kHeartbeatLost), 0u);
}

// --lockstep-host (docs/link.md, "Lockstep with the host"): the wait between ticks lasts until the
// host's sync frame acknowledges the telemetry just sent, and handles what came before it in order.
TEST(LinkTask, LockstepHostSyncHoldsTheNextTickUntilTheTelemetryIsAcknowledged) {
  constexpr std::uint64_t kWaitNs = 2'000'000'000ull;  // bounds a broken test, asserts no timing
  CanRig r;
  r.link.enable_host_sync();
  r.start_with_host_heartbeat();
  r.drain();
  EXPECT_TRUE(r.link.host_sync_pending());  // no hello yet
  r.put(encode_host_sync(0, 1));
  ASSERT_TRUE(r.link.await_host_sync(kWaitNs, stderr));
  EXPECT_FALSE(r.link.host_sync_pending());
  // Up to a telemetry tick (divider 10 on CAN), then that tick: its set goes out.
  while (r.tick.slot % 10 != 0) {
    r.tel.tick = r.tick.slot;
    r.step();
  }
  EXPECT_FALSE(r.link.host_sync_pending());  // ticks without telemetry do not wait
  const std::uint32_t t = static_cast<std::uint32_t>(r.tick.slot);
  r.tel.tick = t;
  r.step();
  EXPECT_NE(CanRig::find(r.drain(), 0x381), nullptr);
  EXPECT_TRUE(r.link.host_sync_pending());
  // The surface computed from that set, then its acknowledgement: the wait takes both, so the
  // surface is there before the next tick.
  r.put(encode(SurfaceSample{0.0123, 0, 1}, 1));
  r.put(encode_host_sync(t - 10, 1));  // an older tick does not release
  r.put(encode_host_sync(t, 1));
  ASSERT_TRUE(r.link.await_host_sync(kWaitNs, stderr));
  EXPECT_FALSE(r.link.host_sync_pending());
  EXPECT_NEAR(r.link.surface_pos_m(), 0.0123, 1e-6);
  // The next set unacknowledged: the wait gives up after its bound and says which tick.
  for (int i = 0; i < 10; ++i) {
    r.tel.tick = r.tick.slot;
    r.step();
  }
  EXPECT_TRUE(r.link.host_sync_pending());
  EXPECT_FALSE(r.link.await_host_sync(20'000'000, stderr));
  // A sync frame of a wrong length is a bad length, answered; the host's goodbye ends the lockstep.
  const std::uint32_t bad0 = r.count(LinkCounter::kBadLengths);
  r.put_raw(0x301, 2, {1, 2});
  CanFrame bye = make_frame(0x77F, 1);
  bye.data[0] = 0x04;
  r.put(bye);
  ASSERT_TRUE(r.link.await_host_sync(kWaitNs, stderr));
  EXPECT_EQ(r.count(LinkCounter::kBadLengths), bad0 + 1);
  EXPECT_FALSE(r.link.host_sync_pending());
}

TEST(LinkTask, Rpdo2IsAnUnknownIdWithoutLockstepHost) {
  CanRig r;
  r.nmt(NmtCommand::kStart);
  const std::uint32_t unknown0 = r.count(LinkCounter::kUnknownIds);
  r.exchange(encode_host_sync(0, 1));
  EXPECT_EQ(r.count(LinkCounter::kUnknownIds), unknown0 + 1);
  EXPECT_TRUE(r.link.await_host_sync(0, stderr));  // nothing to wait for
}

TEST(LinkTask, SurfaceStreamGapsDuplicatesAndStaleness) {
  CanRig r;
  // Outside operational a surface sample is ignored (and counted).
  r.exchange(encode(SurfaceSample{0.01, 0, 0}, 1));
  EXPECT_EQ(r.count(LinkCounter::kPdoNotOperational), 1u);
  r.nmt(NmtCommand::kStart);
  r.exchange(encode(SurfaceSample{0.010, 0, 1}, 1));
  r.exchange(encode(SurfaceSample{0.011, 0, 2}, 1));
  EXPECT_NEAR(r.link.surface_pos_m(), 0.011, 1e-6);
  EXPECT_EQ(r.count(LinkCounter::kSequenceGaps), 0u);
  auto out = r.exchange(encode(SurfaceSample{0.015, 0, 6}, 1));  // 3 lost: a gap, but newer data
  EXPECT_EQ(r.count(LinkCounter::kSequenceGaps), 1u);
  EXPECT_NEAR(r.link.surface_pos_m(), 0.015, 1e-6);
  r.exchange(encode(SurfaceSample{0.099, 0, 6}, 1));  // duplicate: counted, not applied
  r.exchange(encode(SurfaceSample{0.099, 0, 4}, 1));  // older: counted, not applied
  EXPECT_EQ(r.count(LinkCounter::kSequenceGaps), 3u);
  EXPECT_NEAR(r.link.surface_pos_m(), 0.015, 1e-6);
  r.drain();
  for (int i = 0; i < 60; ++i) r.step();  // > 50 ms without a sample
  EXPECT_TRUE(r.link.stream_stale());
  EXPECT_EQ(r.count(LinkCounter::kStaleStreams), 1u);
  EXPECT_TRUE(CanRig::has_emcy(r.drain(), 0x8250));
  // A new stream after staleness starts afresh: no gap for its first sequence number.
  r.exchange(encode(SurfaceSample{0.02, 0, 0}, 1));
  EXPECT_FALSE(r.link.stream_stale());
  EXPECT_EQ(r.count(LinkCounter::kSequenceGaps), 3u);
}

TEST(LinkTask, WrongDlcAndUnknownIdsAreCountedAndAnswered) {
  CanRig r;
  r.nmt(NmtCommand::kStart);
  CanFrame s = encode(SurfaceSample{0.01, 0, 1}, 1);
  s.len = 5;
  auto out = r.exchange(s);
  EXPECT_EQ(r.count(LinkCounter::kBadLengths), 1u);
  EXPECT_TRUE(CanRig::has_emcy(out, 0x8210));
  CanFrame n = make_frame(0, 1);  // NMT with one byte
  r.exchange(n);
  EXPECT_EQ(r.count(LinkCounter::kBadLengths), 2u);
  out = r.exchange(make_frame(0x301, 8));  // RPDO2: not used by this node
  EXPECT_EQ(r.count(LinkCounter::kUnknownIds), 1u);
  EXPECT_TRUE(CanRig::has_emcy(out, emcy_code::kDeviceSpecific));
  r.put_raw(0x123, 9);  // DLC 9 on the wire: refused by the transport
  r.step();
  EXPECT_EQ(r.count(LinkCounter::kBadLengths), 3u);
  // SDO with a short frame: counted and answered with an abort.
  CanFrame q = sdo::encode_sdo(0x601, 0x40, 0x1000, 0, 0);
  q.len = 4;
  out = r.exchange(q);
  const CanFrame* a = CanRig::find(out, 0x581);
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->data[0], 0x80);
  EXPECT_EQ(r.count(LinkCounter::kBadLengths), 4u);
}

TEST(LinkTask, ScenesUploadCheckedAndRefusedWithReasons) {
  CanRig r;
  EXPECT_EQ(r.download(blob_of(wall_scene(2333))), 0u);
  EXPECT_EQ(r.link.scene_generation(), 1u);
  EXPECT_NEAR(r.link.last_scene().prims[0].wall.k_npm, 2333, 1e-9);

  // One flipped bit anywhere: CRC mismatch, nothing applied.
  auto bad = blob_of(wall_scene(3000));
  bad[20] ^= 0x04;
  EXPECT_EQ(r.download(bad), sdo::abort_code::kCrc);
  EXPECT_EQ(r.count(LinkCounter::kCrcErrors), 1u);
  EXPECT_EQ(r.link.scene_generation(), 1u);
  EXPECT_NEAR(r.link.last_scene().prims[0].wall.k_npm, 2333, 1e-9);

  // A repeated segment: the toggle bit did not alternate.
  EXPECT_EQ(r.download(blob_of(wall_scene(3000)), 3), sdo::abort_code::kToggle);
  EXPECT_EQ(r.link.scene_generation(), 1u);

  // Out of range (K above SceneLimits::kMaxStiffnessNpm): refused naming primitive 0, field k_npm.
  const std::uint32_t code = r.download(blob_of(wall_scene(50000)));
  EXPECT_EQ(code & 0xFFFF0000u, sdo::abort_code::kSceneField);
  EXPECT_EQ((code >> 8) & 0xFFu, 0u);
  EXPECT_STREQ(field_name(control::PrimitiveKind::kWall, static_cast<std::uint8_t>(code & 0xFF)), "k_npm");
  const std::string why = r.upload_string(od::kSceneStatus, 5);
  EXPECT_NE(why.find("floor.k_npm"), std::string::npos) << why;
  EXPECT_EQ(r.link.scene_generation(), 1u);
  EXPECT_EQ(r.sdo(0x40, od::kSceneStatus, 4, 0).data[4], 2u);  // CRC and range (the toggle abort is the SDO's)
  EXPECT_EQ(r.upload_string(od::kDeviceName, 0), "exohaptics sim");
}

TEST(LinkTask, AdmissionVerdictFromTheHapticsPortIsTheAnswer) {
  CanRig r;
  app::HapticsLinkPort port;
  port.offer_scene = [](void*, const control::Scene& s) {
    control::SceneError e{};
    if (s.prims[0].wall.k_npm > 4000)
      control::set_error(e, Status::kOutOfRange, 0, "floor", "k_npm", s.prims[0].wall.k_npm, 4000, "above K_max");
    return e;
  };
  r.link.bind(port);
  EXPECT_EQ(r.download(blob_of(wall_scene(3000))), 0u);
  const std::uint32_t code = r.download(blob_of(wall_scene(5000)));
  EXPECT_EQ(code, sdo::abort_code::kSceneAdmission | scene_field_detail(0, 2));
  EXPECT_EQ(r.link.scene_generation(), 1u);
  EXPECT_NEAR(r.link.last_scene().prims[0].wall.k_npm, 3000, 1e-9);  // the old scene stays
}

// Object 0x2003: the application's counters through the bound collector; sub 0 is their number.
TEST(LinkTask, AppCountersAreReadableAndReadOnly) {
  CanRig r;
  constexpr unsigned n = static_cast<unsigned>(AppCounter::kCount);
  EXPECT_EQ(r.sdo(0x40, od::kAppCounters, 0, 0).data[4], n);
  EXPECT_EQ(get_u32(&r.sdo(0x40, od::kAppCounters, 1, 0).data[4]), 0u);  // unbound: zeros
  r.link.bind_app_counters(
      [](const void*, std::uint32_t* out) {
        for (unsigned i = 0; i < n; ++i) out[i] = 100 + i;
      },
      nullptr);
  for (unsigned i : {0u, 7u, n - 1}) {
    const CanFrame f = r.sdo(0x40, od::kAppCounters, static_cast<std::uint8_t>(i + 1), 0);
    EXPECT_EQ(f.data[0] & 0xE0, 0x40) << i;  // an upload answer, not an abort
    EXPECT_EQ(get_u32(&f.data[4]), 100 + i) << i;
  }
  CanFrame f = r.sdo(0x40, od::kAppCounters, static_cast<std::uint8_t>(n + 1), 0);
  EXPECT_EQ(f.data[0], 0x80);
  EXPECT_EQ(get_u32(&f.data[4]), sdo::abort_code::kNoSubIndex);
  f = r.sdo(0x23, od::kAppCounters, 1, 5);
  EXPECT_EQ(f.data[0], 0x80);
  EXPECT_EQ(get_u32(&f.data[4]), sdo::abort_code::kReadOnly);
  EXPECT_STREQ(to_string(AppCounter::kDriverTimeouts), "driver_timeouts");
  EXPECT_STREQ(to_string(AppCounter::kPumaSaturations), "puma_saturations");
}

TEST(LinkTask, SdoTransferTimesOut) {
  CanRig r;
  r.sdo(0x21, od::kSceneData, 1, 100);
  for (int i = 0; i < 1100; ++i) r.step();
  const auto out = r.drain();
  const CanFrame* a = CanRig::find(out, 0x581);
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(get_u32(&a->data[4]), sdo::abort_code::kTimeout);
  EXPECT_EQ(r.count(LinkCounter::kSdoTimeouts), 1u);
}

TEST(LinkTask, AFloodIsBoundedPerTick) {
  CanRig r;
  for (int i = 0; i < 100; ++i) r.put(make_frame(0x7FF, 0));  // not ours: filtered in user space
  for (int i = 0; i < 40; ++i) r.put(make_frame(0x77F, 1));
  r.step();
  EXPECT_EQ(r.count(LinkCounter::kBudgetExhausted), 1u);
  EXPECT_LE(r.count(LinkCounter::kRxFrames), LinkTask::kMaxFramesPerTick);
  for (int i = 0; i < 10; ++i) r.step();
  EXPECT_EQ(r.count(LinkCounter::kRxFrames), 40u);  // the rest over the next ticks
}

// The receive loop stops at its time budget as well as its frame budget: with a clock that
// advances 15 us per reading, three frames fit the 40 us.
TEST(LinkTask, ReceivingStopsAtTheTimeBudget) {
  CanRig r;
  static std::uint64_t fake_ns = 0;
  r.link.set_clock([] { return fake_ns += 15'000; });
  for (int i = 0; i < 10; ++i) r.put(make_frame(0x77F, 1));
  const std::uint32_t before = r.count(LinkCounter::kRxFrames);
  r.step();
  EXPECT_EQ(r.count(LinkCounter::kRxFrames) - before, 3u);
  EXPECT_EQ(r.count(LinkCounter::kTimeBudgetExhausted), 1u);
  EXPECT_EQ(r.count(LinkCounter::kBudgetExhausted), 0u);
  for (int i = 0; i < 5; ++i) r.step();
  EXPECT_EQ(r.count(LinkCounter::kRxFrames) - before, 10u);  // the rest on the next ticks
}

// A flood of bad SDO requests: every one counted, the aborts answering them a burst of 64 and
// then one per tick, the rest counted as suppressed.
TEST(LinkTask, AbortsToAFloodOfBadSdoRequestsAreRateLimited) {
  CanRig r;
  CanFrame q = sdo::encode_sdo(0x601, 0x40, 0x1234, 0, 0);  // no such object
  unsigned answered = 0;
  for (int t = 0; t < 20; ++t) {
    for (int i = 0; i < 16; ++i) r.put(q);
    r.step();
    for (const CanFrame& f : r.drain()) answered += f.id == 0x581;
  }
  EXPECT_EQ(r.count(LinkCounter::kSdoAborts), 320u);
  EXPECT_EQ(answered, LinkTask::kSdoAbortBurst + 19u);  // the burst, then one per later tick
  EXPECT_EQ(r.count(LinkCounter::kAnswersSuppressed), 320u - answered);
  for (int i = 0; i < 100; ++i) r.step();  // the budget refills: a real client is answered again
  EXPECT_EQ(get_u32(&r.sdo(0x40, 0x1234, 0, 0).data[4]), sdo::abort_code::kNoObject);
}

TEST(LinkTask, ErrorFramesAndBusOff) {
  CanRig r;
  r.put_raw(CAN_ERR_FLAG | CAN_ERR_CRTL, 8, {0, CAN_ERR_CRTL_RX_PASSIVE});
  r.step();
  EXPECT_EQ(r.count(LinkCounter::kErrorPassive), 1u);
  EXPECT_TRUE(CanRig::has_emcy(r.drain(), 0x8120));
  r.put_raw(CAN_ERR_FLAG | CAN_ERR_BUSOFF, 8);
  r.step();
  EXPECT_TRUE(r.can.bus_off());
  EXPECT_EQ(r.can.send(make_frame(0x181, 0)), Status::kNotReady);
  for (int i = 0; i < 200; ++i) r.step();
  EXPECT_TRUE(r.drain().empty());  // nothing is sent while bus-off
  r.put_raw(CAN_ERR_FLAG | CAN_ERR_RESTARTED, 8);
  r.step();
  EXPECT_FALSE(r.can.bus_off());
  EXPECT_EQ(r.count(LinkCounter::kBusOff), 1u);
  EXPECT_TRUE(CanRig::has_emcy(r.drain(), 0x8140));
}

TEST(LinkTask, KernelSocketCanWhenAvailable) {
  SocketCanTransport t;
  const CanFilter f{0, 0};
  const Status st = t.open("vcan0", &f, 1);
  if (st == Status::kUnsupported) GTEST_SKIP() << "this kernel has no SocketCAN (EAFNOSUPPORT): kernel CAN test skipped";
  if (st != Status::kOk) GTEST_SKIP() << "no vcan0 interface (ip link add vcan0 type vcan): kernel CAN test skipped";
  EXPECT_EQ(t.send(make_frame(0x701, 1)), Status::kOk);
  t.flush();
  EXPECT_EQ(t.counters().tx_frames, 1u);
}

// SLCAN over a stream socketpair: the LAWICEL side of the same link task.
TEST(LinkTaskSlcan, BadBytesAreAnsweredWithBelAndCounted) {
  int sv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0);
  auto t = std::make_unique<SlcanStreamTransport>(SlcanStreamTransport::Role::kDevice);
  ASSERT_EQ(t->adopt(sv[0]), Status::kOk);
  auto link = std::make_unique<LinkTask>();
  LinkSpec spec;
  spec.kind = LinkSpec::Kind::kPty;
  link->attach(*t, spec);
  link->set_clock([] { return std::uint64_t{0}; });  // frame counts independent of the load
  Supervisor sup;
  sup.init_done();
  app::TelemetrySample tel;
  exec::TickInfo tick{0, 0, 0};
  std::uint64_t now = kMs;
  auto run = [&](int n) {
    for (int i = 0; i < n; ++i) {
      link->run(sup, tel, tick, now);
      ++tick.slot;
      now += kMs;
    }
  };
  auto read_all = [&]() {
    std::string s;
    char b[4096];
    ssize_t k;
    while ((k = ::recv(sv[1], b, sizeof b, MSG_DONTWAIT)) > 0) s.append(b, static_cast<std::size_t>(k));
    return s;
  };
  run(200);
  EXPECT_EQ(read_all(), "");  // no frame before O
  const std::string open = "\rC\rS8\rO\r";
  ASSERT_EQ(::write(sv[1], open.data(), open.size()), static_cast<ssize_t>(open.size()));
  run(2);
  std::string got = read_all();
  EXPECT_EQ(got.substr(0, 4), "\r\r\rt");  // empty line ignored; C, S8, O acknowledged
  EXPECT_EQ(got.substr(3, 7), "t701100");  // then the boot-up heartbeat: 1 byte, 0x00
  std::mt19937 rng(1);
  std::string junk;
  for (int i = 0; i < 3000; ++i) {
    char c = static_cast<char>(rng() & 0x7F);
    if (c == '\r' || c == '\n' || c == '\a') c = 'x';
    junk.push_back(c);
    if (i % 20 == 19) junk.push_back('\r');
  }
  junk += std::string(200, 'A') + "\r";  // one over-long line
  ASSERT_EQ(::write(sv[1], junk.data(), junk.size()), static_cast<ssize_t>(junk.size()));
  run(300);
  got = read_all();
  const auto bels = static_cast<std::uint32_t>(std::count(got.begin(), got.end(), '\a'));
  EXPECT_GE(link->counter(LinkCounter::kMalformedLines), 140u);  // ~151 lines, a few may be valid commands
  EXPECT_EQ(bels, link->counter(LinkCounter::kMalformedLines));  // each one answered BEL
  EXPECT_EQ(t->counters().overlong_lines, 1u);
  // A flood of bad lines: the BELs stop after their burst (then one per tick), each line counted.
  std::string flood;
  for (int i = 0; i < 2000; ++i) flood += "xyz\r";
  const std::uint32_t bad0 = link->counter(LinkCounter::kMalformedLines);
  for (std::size_t off = 0; off < flood.size(); off += 2000) {
    ASSERT_EQ(::write(sv[1], flood.data() + off, 2000), 2000);
    run(1);
  }
  run(200);
  got = read_all();
  const auto bels2 = static_cast<std::uint32_t>(std::count(got.begin(), got.end(), '\a'));
  EXPECT_EQ(link->counter(LinkCounter::kMalformedLines) - bad0, 2000u);
  EXPECT_LT(bels2, 2000u);
  EXPECT_LE(bels2, SlcanStreamTransport::kBelBurst + 204u);  // burst + one per tick
  EXPECT_EQ(link->counter(LinkCounter::kAnswersSuppressed), 2000u - bels2);
  // Still working: NMT start over SLCAN.
  const std::string start = "t00020101\r";
  ASSERT_EQ(::write(sv[1], start.data(), start.size()), static_cast<ssize_t>(start.size()));
  run(2);
  EXPECT_EQ(sup.state(), SupervisorState::kActive);
  link->close();
  ::close(sv[1]);
}

// A frame the transport cannot carry (here 9 data bytes) is refused and counted as dropped, in
// both transports: no status from a send goes uncounted.
TEST(Transports, AnInvalidFrameIsRefusedAndCountedAsDropped) {
  CanFrame bad = make_frame(0x181, 8);
  bad.len = 9;
  int sv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0);
  SlcanStreamTransport slcan(SlcanStreamTransport::Role::kHost);
  ASSERT_EQ(slcan.adopt(sv[0]), Status::kOk);
  EXPECT_EQ(slcan.send(bad), Status::kBadArgument);
  EXPECT_EQ(slcan.counters().tx_dropped.n, 1u);
  EXPECT_EQ(slcan.send(make_frame(0x181, 8)), Status::kOk);
  EXPECT_EQ(slcan.counters().tx_dropped.n, 1u);
  slcan.close();
  ::close(sv[1]);
  int cv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, cv), 0);
  SocketCanTransport can;
  const CanFilter all{0, 0};
  ASSERT_EQ(can.adopt(cv[0], &all, 1), Status::kOk);
  EXPECT_EQ(can.send(bad), Status::kBadArgument);
  EXPECT_EQ(can.counters().tx_dropped.n, 1u);
  can.close();
  ::close(cv[1]);
}

// The byte counters take a whole read()/write() at once (Counter::add), still saturating.
TEST(Transports, SlcanCountsEveryByteReadAndWritten) {
  Counter c;
  c.add(5);
  EXPECT_EQ(c.n, 5u);
  c.n = UINT32_MAX - 2;
  c.add(7);
  EXPECT_EQ(c.n, UINT32_MAX);
  int sv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0);
  SlcanStreamTransport slcan(SlcanStreamTransport::Role::kHost);
  ASSERT_EQ(slcan.adopt(sv[0]), Status::kOk);
  const char junk[] = "no frame here\rt1810\r";  // 19 bytes: a malformed line, then an empty frame
  ASSERT_EQ(::write(sv[1], junk, sizeof junk - 1), static_cast<ssize_t>(sizeof junk - 1));
  for (int i = 0; i < 4; ++i) (void)slcan.receive();
  EXPECT_EQ(slcan.counters().rx_bytes.n, sizeof junk - 1);
  ASSERT_EQ(slcan.send(make_frame(0x181, 2)), Status::kOk);  // "t18120000\r": 10 bytes
  slcan.flush();
  EXPECT_EQ(slcan.counters().tx_bytes.n, 10u);
  slcan.close();
  ::close(sv[1]);
}
