// The link's codecs: SLCAN lines, the LAWICEL command replies python-can expects, payload
// scaling, EMCY classes, CRC-32 and the --link spec.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "firmware/core/fault.hpp"
#include "firmware/link/crc32.hpp"
#include "firmware/link/link_spec.hpp"
#include "firmware/link/protocol.hpp"
#include "firmware/link/scene_codec.hpp"
#include "firmware/link/slcan.hpp"

using namespace exo::link;

namespace {

std::string fmt(const CanFrame& f, int ts = -1) {
  char buf[40];
  const std::size_t n = slcan::format_frame(f, buf, sizeof buf, ts);
  return std::string(buf, n);
}

bool parse(const std::string& s, CanFrame& f) { return slcan::parse_frame(s.data(), s.size(), f); }

}  // namespace

TEST(Slcan, FormatsStandardExtendedAndRemoteFrames) {
  CanFrame f = make_frame(0x701, 1);
  f.data[0] = 0x05;
  EXPECT_EQ(fmt(f), "t701105\r");  // the CiA 301 heartbeat "operational" of node 1
  CanFrame e = make_frame(0x1ABCDEF0, 2);
  e.extended = true;
  e.data[0] = 0xDE;
  e.data[1] = 0xAD;
  EXPECT_EQ(fmt(e), "T1ABCDEF02DEAD\r");
  CanFrame r = make_frame(0x123, 4);
  r.remote = true;
  EXPECT_EQ(fmt(r), "r1234\r");
  EXPECT_EQ(fmt(f, 0x1234), "t7011051234\r");
  CanFrame bad = make_frame(0x800, 1);  // 12 bits in an 11-bit id
  char buf[40];
  EXPECT_EQ(slcan::format_frame(bad, buf, sizeof buf), 0u);
  EXPECT_EQ(slcan::line_bytes(8), 22u);  // link-facts.md: 22 characters per 8-byte frame
}

TEST(Slcan, ParsesBothCasesAndRejectsDeviations) {
  CanFrame f;
  ASSERT_TRUE(parse("t6012aBcD", f));
  EXPECT_EQ(f.id, 0x601u);
  EXPECT_EQ(f.len, 2);
  EXPECT_EQ(f.data[0], 0xAB);
  EXPECT_EQ(f.data[1], 0xCD);
  ASSERT_TRUE(parse("t60120000FFFF", f));  // with a timestamp
  EXPECT_EQ(f.len, 2);
  ASSERT_TRUE(parse("R1FFFFFFF8", f));
  EXPECT_TRUE(f.extended && f.remote);
  EXPECT_EQ(f.len, 8);
  for (const char* bad : {"t601", "t6019", "t60120", "t601200", "t60120000F", "tG0120000", "t80000", "T200000000",
                          "x6012abcd", "t601zabcd", "t6012abcg"})
    EXPECT_FALSE(parse(bad, f)) << bad;
}

TEST(Slcan, RoundTripsRandomFrames) {
  std::mt19937 rng(7);
  for (int i = 0; i < 2000; ++i) {
    CanFrame f;
    f.extended = rng() & 1;
    f.remote = (rng() % 8) == 0;
    f.id = rng() & (f.extended ? kMaxExtId : kMaxStdId);
    f.len = static_cast<std::uint8_t>(rng() % 9);
    if (!f.remote)
      for (int k = 0; k < f.len; ++k) f.data[k] = static_cast<std::uint8_t>(rng());
    const std::string s = fmt(f);
    CanFrame g;
    ASSERT_TRUE(parse(s.substr(0, s.size() - 1), g)) << s;
    EXPECT_EQ(g.id, f.id);
    EXPECT_EQ(g.len, f.len);
    EXPECT_EQ(g.extended, f.extended);
    EXPECT_EQ(g.remote, f.remote);
    EXPECT_EQ(g.data, f.data);
  }
}

TEST(Slcan, LineAssemblerIsLenientAndBoundsLines) {
  slcan::LineAssembler a;
  using E = slcan::LineAssembler::Event;
  EXPECT_EQ(a.push('\r'), E::kNone);  // empty lines are skipped
  EXPECT_EQ(a.push('\n'), E::kNone);
  for (char c : std::string("O")) EXPECT_EQ(a.push(c), E::kNone);
  EXPECT_EQ(a.push('\n'), E::kLine);  // LF terminates as well
  EXPECT_EQ(std::string(a.line(), a.size()), "O");
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.push('x'), E::kNone);
  EXPECT_EQ(a.push('\r'), E::kOverlong);  // reported once, at its end
  for (char c : std::string("C")) a.push(c);
  EXPECT_EQ(a.push('\r'), E::kLine);
  EXPECT_EQ(std::string(a.line(), a.size()), "C");
}

TEST(Slcan, DeviceAnswersLikeSlcanpty) {
  slcan::Device d;
  auto reply = [&](const std::string& s) { return std::string(d.handle_line(s.data(), s.size()).reply); };
  EXPECT_EQ(reply("t70110"), "\a");  // closed: no frames accepted
  EXPECT_FALSE(d.is_open());
  EXPECT_EQ(reply("S0"), "\r");
  EXPECT_EQ(reply("S9"), "\r");  // python-can's 83.3k
  EXPECT_EQ(d.bitrate_index(), 9);
  EXPECT_EQ(reply("Sa"), "\a");
  EXPECT_EQ(reply("s031C"), "\r");
  EXPECT_EQ(reply("V"), "V1013\r");
  EXPECT_EQ(reply("v"), "v1013\r");
  const std::string n = reply("N");
  ASSERT_EQ(n.size(), 6u);  // python-can: string[0] == 'N' and len == 6
  EXPECT_EQ(n[0], 'N');
  EXPECT_EQ(reply("F"), "F00\r");
  EXPECT_EQ(reply("Z1"), "\r");
  EXPECT_TRUE(d.timestamps());
  EXPECT_EQ(reply("M00000000"), "\r");
  EXPECT_EQ(reply("Q"), "\a");
  EXPECT_EQ(reply("O"), "\r");
  EXPECT_TRUE(d.is_open());
  EXPECT_EQ(reply("O"), "\r");  // python-can opens twice
  const auto o = d.handle_line("t6018AABBCCDD11223344", 21);
  EXPECT_TRUE(o.frame);
  EXPECT_EQ(std::string(o.reply), "z\r");
  EXPECT_EQ(o.f.id, 0x601u);
  EXPECT_EQ(reply("t6019AABB"), "\a");  // DLC 9
  EXPECT_EQ(reply("C"), "\r");
  EXPECT_FALSE(d.is_open());
  EXPECT_EQ(reply("L"), "\r");
  EXPECT_EQ(reply("t70110"), "\a");  // listen-only: the host may not send
}

TEST(Protocol, ScalingRoundsAndSaturates) {
  EXPECT_EQ(to_scaled<std::int32_t>(0.0123456, kPosLsbM), 12346);
  EXPECT_EQ(to_scaled<std::int32_t>(-0.0123456, kPosLsbM), -12346);
  EXPECT_EQ(to_scaled<std::int16_t>(5.0, kVelLsbMps), INT16_MAX);
  EXPECT_EQ(to_scaled<std::int16_t>(-5.0, kVelLsbMps), INT16_MIN);
  EXPECT_EQ(to_scaled<std::int16_t>(std::nan(""), kForceLsbN), 0);
  SurfaceSample s{0.031, -0.25, 65535};
  SurfaceSample t;
  ASSERT_TRUE(decode(encode(s, 3), t));
  EXPECT_NEAR(t.pos_m, 0.031, kPosLsbM / 2);
  EXPECT_NEAR(t.vel_mps, -0.25, kVelLsbMps / 2);
  EXPECT_EQ(t.seq, 65535);
  EXPECT_EQ(encode(s, 3).id, 0x203u);
  CanFrame shortf = encode(s, 3);
  shortf.len = 6;
  EXPECT_FALSE(decode(shortf, t));
}

TEST(Protocol, TelemetryFramesRoundTrip) {
  TelemetryFrames a;
  a.tick = 123456;
  a.finger_pos_m = 0.0421;
  a.surface_pos_m = 0.04;
  a.finger_vel_mps = 0.12;
  a.force_cmd_n = 2.5;
  a.force_act_n = 2.47;
  a.coil_current_act_a = 1.2;
  a.coil_current_cmd_a = 1.25;
  a.passivity_energy_j = 0.001;
  a.passivity_damping_nspm = 3.5;
  a.surface_seq = 77;
  a.supervisor_state = 2;
  a.nmt_state = 5;
  a.fault_bits = 0x20;
  CanFrame fr[kTelemetryFrameCount];
  encode(a, 1, fr);
  EXPECT_EQ(fr[0].id, 0x181u);
  EXPECT_EQ(fr[1].id, 0x281u);
  EXPECT_EQ(fr[2].id, 0x481u);
  EXPECT_EQ(fr[3].id, 0x381u);  // TPDO3 closes the sample
  TelemetryFrames b;
  for (const auto& f : fr) EXPECT_GT(decode_telemetry(f, 1, b), 0);
  EXPECT_EQ(b.tick, a.tick);
  EXPECT_NEAR(b.finger_pos_m, a.finger_pos_m, 1e-6);
  EXPECT_NEAR(b.force_act_n, a.force_act_n, 1e-3);
  EXPECT_NEAR(b.passivity_damping_nspm, a.passivity_damping_nspm, 1e-2);
  EXPECT_EQ(b.surface_seq, 77);
  EXPECT_EQ(b.fault_bits, 0x20);
  EXPECT_EQ(decode_telemetry(fr[0], 2, b), 0);  // another node's
  fr[1].len = 7;
  EXPECT_EQ(decode_telemetry(fr[1], 1, b), -1);
}

TEST(Protocol, EmcyCarriesCanopenCodeAndOurFaultNumber) {
  // Heartbeat lost (Fault 5) is CiA 301's 0x8130 with the communication bit.
  const EmcyClass c = emcy_class_for_fault(5);
  EXPECT_EQ(c.code, 0x8130);
  EXPECT_EQ(c.error_register & error_register::kCommunication, error_register::kCommunication);
  EXPECT_EQ(emcy_class_for_fault(3).code, 0x2310);
  Emcy e{c.code, c.error_register, 5, 3, {1, 2, 3}};
  const CanFrame f = encode(e, 0x10);
  EXPECT_EQ(f.id, 0x090u);
  EXPECT_EQ(f.data[0], 0x30);
  EXPECT_EQ(f.data[1], 0x81);
  Emcy g;
  ASSERT_TRUE(decode(f, g));
  EXPECT_EQ(g.kind, 5);
  EXPECT_EQ(g.detail[2], 3);
  for (unsigned i = 0; i < static_cast<unsigned>(exo::Fault::kCount); ++i)
    EXPECT_NE(emcy_class_for_fault(static_cast<std::uint8_t>(i)).code, 0) << i;
}

TEST(Protocol, Crc32CheckValue) {
  const std::uint8_t s[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc32(s, sizeof s), 0xCBF43926u);
  // Incremental use gives the same answer.
  EXPECT_EQ(crc32(s + 4, 5, crc32(s, 4)), 0xCBF43926u);
}

TEST(LinkSpec, ParsesEveryForm) {
  LinkSpec s;
  char err[128];
  ASSERT_TRUE(parse_link_spec("pty", s, err, sizeof err));
  EXPECT_EQ(s.kind, LinkSpec::Kind::kPty);
  EXPECT_EQ(telemetry_divider_for(s), kDefaultTelemetryDividerSerial);
  ASSERT_TRUE(parse_link_spec("can:vcan0,node=5,tdiv=1", s, err, sizeof err));
  EXPECT_EQ(s.kind, LinkSpec::Kind::kCan);
  EXPECT_STREQ(s.path, "vcan0");
  EXPECT_EQ(s.node, 5);
  EXPECT_EQ(telemetry_divider_for(s), 1);
  ASSERT_TRUE(parse_link_spec("serial:/dev/ttyUSB0@1000000,host=100", s, err, sizeof err));
  EXPECT_STREQ(s.path, "/dev/ttyUSB0");
  EXPECT_EQ(s.baud, 1000000u);
  EXPECT_EQ(s.host, 100);
  ASSERT_TRUE(parse_link_spec("serial:/dev/ttyS1@31250", s, err, sizeof err));  // non-standard: termios2
  EXPECT_EQ(s.baud, 31250u);
  for (const char* bad : {"", "tty", "can:", "serial:", "serial:/dev/x@", "serial:/dev/x@fast", "pty,node=0",
                          "pty,node=128", "pty,speed=3", "pty,node", "pty,node=7,host=7", "can:averyveryverylongname"})
    EXPECT_FALSE(parse_link_spec(bad, s, err, sizeof err)) << bad;
}

// docs/link.md, "Bandwidth": the default dividers keep each configuration under 50 % load.
TEST(Bandwidth, DefaultDividersStayUnderHalfLoad) {
  const double tick_hz = 1000.0, hb_hz = 1000.0 / kDefaultHeartbeatMs, stream_hz = 100.0;
  // Serial 115200 8N1: 10 bits per character, each direction on its own wire.
  const double chars_per_s = 115200.0 / 10.0;
  const double tel_hz = tick_hz / kDefaultTelemetryDividerSerial;
  const double dev_to_host = tel_hz * kTelemetryFrameCount * slcan::line_bytes(8) + hb_hz * slcan::line_bytes(8) +
                             (stream_hz + hb_hz) * 2.0;  // "z\r" for every host frame
  const double host_to_dev = stream_hz * slcan::line_bytes(8) + hb_hz * slcan::line_bytes(1);
  EXPECT_LT(dev_to_host / chars_per_s, 0.5) << dev_to_host;
  EXPECT_LT(host_to_dev / chars_per_s, 0.5) << host_to_dev;
  EXPECT_NEAR(chars_per_s / slcan::line_bytes(8), 523.6, 0.1);  // link-facts.md: ~520 frames/s
  // CAN 1 Mbit/s, one shared bus; worst-case stuffed 8-byte frame 135 bits, 1-byte 65.
  const double can_tel_hz = tick_hz / kDefaultTelemetryDividerCan;
  const double bits = can_tel_hz * kTelemetryFrameCount * 135 + hb_hz * 135 + hb_hz * 65 + 1000.0 * 135;  // 1 kHz stream
  EXPECT_LT(bits / 1e6, 0.5) << bits;
}

// The mass's mode and its parameters travel (scene version 5); a mode byte out of MassMode is a
// field error naming the primitive and the field; eight masses fit the largest blob.
TEST(SceneCodec, MassModeTravelsAndABadModeIsAFieldError) {
  using exo::control::MassMode;
  exo::control::Scene s{};
  exo::control::set_name(s.name, "modes");
  s.count = 8;
  for (unsigned i = 0; i < 8; ++i) {
    exo::control::Primitive& p = s.prims[i];
    p.kind = exo::control::PrimitiveKind::kMass;
    exo::control::set_name(p.name, ("m" + std::to_string(i)).c_str());
    p.mass.mode = static_cast<MassMode>(i % 4);
    p.mass.k_npm = 5e4 + i;
    p.mass.rate_b_nspm = 300.0 + i;
    p.mass.force_divider = 3.0;
  }
  std::uint8_t blob[kSceneMaxBytes];
  const std::size_t n = serialize_scene(s, blob, sizeof blob);
  ASSERT_GT(n, 0u);
  exo::control::Scene back{};
  SceneCodecError err;
  ASSERT_TRUE(deserialize_scene(blob, n, back, err));
  for (unsigned i = 0; i < 8; ++i) {
    EXPECT_EQ(back.prims[i].mass.mode, s.prims[i].mass.mode);
    EXPECT_EQ(back.prims[i].mass.k_npm, s.prims[i].mass.k_npm);
    EXPECT_EQ(back.prims[i].mass.rate_b_nspm, s.prims[i].mass.rate_b_nspm);
    EXPECT_EQ(back.prims[i].mass.force_divider, 3.0);
  }
  s.count = 1;
  s.prims[0].mass.mode = static_cast<MassMode>(7);
  const std::size_t m = serialize_scene(s, blob, sizeof blob);
  ASSERT_GT(m, 0u);
  EXPECT_FALSE(deserialize_scene(blob, m, back, err));
  EXPECT_EQ(err.kind, SceneCodecError::Kind::kField);
  EXPECT_EQ(err.prim, 0u);
  EXPECT_EQ(err.field, field_number(exo::control::PrimitiveKind::kMass, "mode"));
}
