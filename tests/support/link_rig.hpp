// The link task's test rig: the task over a socketpair(AF_UNIX, SOCK_SEQPACKET) carrying
// struct can_frame (the SocketCAN stand-in, filters emulated), time given to run() explicitly,
// and SDO client helpers. Shared by the link tests (tests/unit/test_link_*.cpp).
#pragma once
#include <gtest/gtest.h>
#include <linux/can.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <string>
#include <vector>

#include "firmware/app/link_task.hpp"
#include "firmware/link/scene_codec.hpp"

namespace exo::test {

using namespace exo::link;
using exo::app::LinkTask;
using exo::app::Supervisor;

constexpr std::uint64_t kMs = 1'000'000;

struct CanRig {
  int peer = -1;
  SocketCanTransport can;
  LinkTask link;
  Supervisor sup;
  app::TelemetrySample tel;
  exec::TickInfo tick{0, 0, 0};
  std::uint64_t now = 1'000 * kMs;
  LinkSpec spec;

  CanRig() {
    int sv[2];
    EXPECT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0);
    peer = sv[1];
    const CanFilter f[3] = {{0x000, 0x7FF}, {1, 0x07F}, {0x77F, 0x7FF}};
    EXPECT_EQ(can.adopt(sv[0], f, 3), Status::kOk);
    spec.kind = LinkSpec::Kind::kCan;
    link.attach(can, spec);
    // A frozen clock for the receive loop's time budget: the frame counts the tests assert do
    // not depend on how loaded the machine is (LinkTask.ReceivingStopsAtTheTimeBudget sets its own).
    link.set_clock([] { return std::uint64_t{0}; });
    sup.init_done();
    step();  // boot-up
    drain();
  }
  ~CanRig() {
    link.close();
    ::close(peer);
  }
  bool carrier = true;  // the board's Platform::link_up()
  void step(std::uint64_t dt_ns = kMs) {
    link.run(sup, tel, tick, now, carrier);
    tick.slot += 1;
    tick.deadline_ns += kMs;
    tick.wake_ns = tick.deadline_ns;
    now += dt_ns;
  }
  void put(const CanFrame& f) {
    can_frame k{};
    k.can_id = f.id;
    k.can_dlc = f.len;
    std::memcpy(k.data, f.data.data(), 8);
    ASSERT_EQ(::write(peer, &k, sizeof k), static_cast<ssize_t>(sizeof k));
  }
  void put_raw(canid_t id, std::uint8_t dlc, std::initializer_list<std::uint8_t> d = {}) {
    can_frame k{};
    k.can_id = id;
    k.can_dlc = dlc;
    std::size_t i = 0;
    for (auto b : d) k.data[i++] = b;
    ASSERT_EQ(::write(peer, &k, sizeof k), static_cast<ssize_t>(sizeof k));
  }
  std::vector<CanFrame> drain() {
    std::vector<CanFrame> out;
    can_frame k{};
    while (::recv(peer, &k, sizeof k, MSG_DONTWAIT) == static_cast<ssize_t>(sizeof k)) {
      CanFrame f = make_frame(k.can_id & CAN_SFF_MASK, k.can_dlc);
      std::memcpy(f.data.data(), k.data, 8);
      out.push_back(f);
    }
    return out;
  }
  // The frames the firmware answers with after one more tick.
  std::vector<CanFrame> exchange(const CanFrame& f) {
    put(f);
    step();
    return drain();
  }
  static const CanFrame* find(const std::vector<CanFrame>& v, std::uint32_t id) {
    for (const auto& f : v)
      if (f.id == id) return &f;
    return nullptr;
  }
  static bool has_emcy(const std::vector<CanFrame>& v, std::uint16_t code) {
    for (const auto& f : v)
      if (f.id == 0x081 && get_u16(f.data.data()) == code) return true;
    return false;
  }
  void nmt(NmtCommand c) {
    CanFrame f = make_frame(0, 2);
    f.data[0] = static_cast<std::uint8_t>(c);
    f.data[1] = 1;
    put(f);
    step();
  }
  std::uint32_t count(LinkCounter c) const { return link.counter(c); }
  // NMT start, then one host heartbeat (operational) arms the watchdog; returns that heartbeat.
  CanFrame start_with_host_heartbeat() {
    nmt(NmtCommand::kStart);
    CanFrame hb = make_frame(0x77F, 1);
    hb.data[0] = 0x05;
    exchange(hb);
    return hb;
  }

  // SDO client helpers.
  CanFrame sdo(std::uint8_t cmd, std::uint16_t idx, std::uint8_t sub, std::uint32_t v) {
    const auto out = exchange(sdo::encode_sdo(0x601, cmd, idx, sub, v));
    const CanFrame* r = find(out, 0x581);
    EXPECT_NE(r, nullptr);
    return r ? *r : CanFrame{};
  }
  // Returns the abort code of the last answer (0 if accepted).
  std::uint32_t download(const std::vector<std::uint8_t>& blob, int repeat_segment = -1) {
    CanFrame r = sdo(0x21, od::kSceneData, 1, static_cast<std::uint32_t>(blob.size()));
    if (r.data[0] == 0x80) return get_u32(&r.data[4]);
    std::uint8_t t = 0;
    int seg = 0;
    for (std::size_t off = 0; off < blob.size(); ++seg) {
      const std::size_t n = std::min<std::size_t>(7, blob.size() - off);
      const bool last = off + n == blob.size();
      const std::uint8_t cmd = static_cast<std::uint8_t>(t | ((7 - n) << 1) | (last ? 1 : 0));
      auto out = exchange(sdo::encode_segment(0x601, cmd, blob.data() + off, n));
      if (seg == repeat_segment) out = exchange(sdo::encode_segment(0x601, cmd, blob.data() + off, n));
      const CanFrame* a = find(out, 0x581);
      if (!a) return 0xFFFFFFFF;
      if (a->data[0] == 0x80) return get_u32(&a->data[4]);
      off += n;
      t ^= 0x10;
    }
    return 0;
  }
  // An expedited upload: true with the value and its size, false with the abort code in v.
  bool read(std::uint16_t idx, std::uint8_t sub, std::uint32_t& v, unsigned* size = nullptr) {
    const CanFrame r = sdo(0x40, idx, sub, 0);
    v = get_u32(&r.data[4]);
    if (r.data[0] == 0x80) return false;
    const unsigned n = (r.data[0] & 1) ? 4u - ((r.data[0] >> 2) & 3u) : 4u;
    if (size) *size = n;
    if (n < 4) v &= (1u << (8 * n)) - 1u;
    return true;
  }
  // An expedited download of size bytes (0: size not indicated); returns the abort code or 0.
  std::uint32_t write(std::uint16_t idx, std::uint8_t sub, std::uint32_t v, unsigned size) {
    const std::uint8_t cmd = size == 0 ? 0x22 : static_cast<std::uint8_t>(0x23 | ((4 - size) << 2));
    const CanFrame r = sdo(cmd, idx, sub, v);
    return r.data[0] == 0x80 ? get_u32(&r.data[4]) : 0;
  }
  std::string upload_string(std::uint16_t idx, std::uint8_t sub) {
    CanFrame r = sdo(0x40, idx, sub, 0);
    std::string s;
    std::uint8_t t = 0;
    for (int i = 0; i < 100 && r.data[0] != 0x80; ++i) {
      r = sdo(static_cast<std::uint8_t>(0x60 | t), 0, 0, 0);
      const unsigned n = 7u - ((r.data[0] >> 1) & 7u);
      s.append(reinterpret_cast<const char*>(&r.data[1]), n);
      if (r.data[0] & 1) break;
      t ^= 0x10;
    }
    return s;
  }
};

inline control::Scene wall_scene(double k) {
  control::Scene s{};
  control::set_name(s.name, "wall");
  s.count = 1;
  s.prims[0].kind = control::PrimitiveKind::kWall;
  control::set_name(s.prims[0].name, "floor");
  s.prims[0].wall.pos_m = -0.1;
  s.prims[0].wall.k_npm = k;
  s.prims[0].wall.b_nspm = 2.0;
  return s;
}

inline std::vector<std::uint8_t> blob_of(const control::Scene& s) {
  std::vector<std::uint8_t> b(kSceneMaxBytes);
  b.resize(serialize_scene(s, b.data(), b.size()));
  return b;
}

}  // namespace exo::test
