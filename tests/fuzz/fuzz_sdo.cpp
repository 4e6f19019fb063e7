// libFuzzer: the SDO server's segment handling, fed arbitrary request frames (8 bytes each,
// the first input byte choosing the DLC of each), over a stand-in dictionary and over the real
// object table (od_access: every index, sub, size and value the input names). Invariants: never
// more bytes accepted than the buffer holds; the table lets through only values in range.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "firmware/link/od_access.hpp"
#include "firmware/link/sdo_server.hpp"

using namespace exo::link;

namespace {
struct Od final : ObjectDictionary {
  std::uint32_t read(std::uint16_t i, std::uint8_t, std::uint32_t& v, std::uint8_t& s) override {
    v = i;
    s = 4;
    return i == 0x1000 ? 0 : sdo::abort_code::kNoObject;
  }
  std::uint32_t write(std::uint16_t i, std::uint8_t, std::uint32_t, std::uint8_t) override {
    return i == 0x2100 ? 0 : sdo::abort_code::kNoObject;
  }
  const char* read_string(std::uint16_t i, std::uint8_t) override { return i == 0x1008 ? "exohaptics fuzz" : nullptr; }
  bool is_domain(std::uint16_t i, std::uint8_t s) override { return i == 0x2200 && s == 1; }
  std::uint32_t write_domain(std::uint16_t, std::uint8_t, const std::uint8_t*, std::size_t n) override {
    if (n > 64) std::abort();
    return 0;
  }
};
// The values behind the real table: a write that reaches here passed the table's checks.
struct Store final : VarStore {
  std::uint32_t get(od::Var, std::uint8_t arg) override { return arg; }
  std::uint32_t set(od::Var v, std::uint8_t, std::uint32_t value) override {
    if (v == od::Var::kHeartbeatMs && value != 0 && (value < 10 || value > 10000)) std::abort();
    if (v == od::Var::kErrorCount && value != 0) std::abort();
    return 0;
  }
  const char* get_string(od::Var) override { return "exohaptics fuzz"; }
  std::uint32_t write_domain(od::Var, const std::uint8_t*, std::size_t n) override {
    if (n > 64) std::abort();
    return 0;
  }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static std::uint8_t buf[64];
  SdoServer s(buf, sizeof buf, 1);
  Od stand_in;
  Store store;
  TableDictionary table(store);
  // The first byte picks the dictionary: the stand-in or the real object table.
  ObjectDictionary& od = size > 0 && (data[0] & 1) ? static_cast<ObjectDictionary&>(table) : stand_in;
  std::uint64_t t = 0;
  for (std::size_t off = 0; off + 9 <= size; off += 9) {
    CanFrame f = make_frame(0x601, static_cast<std::uint8_t>(data[off] % 9));
    for (int i = 0; i < 8; ++i) f.data[i] = data[off + 1 + i];
    CanFrame r;
    t += (data[off] & 0xF0) ? 1'000'000 : 2'000'000'000;  // sometimes past the timeout
    (void)s.poll(t, r);
    (void)s.handle(f, t, od, r);
    if (s.received() > sizeof buf) std::abort();
  }
  return 0;
}
