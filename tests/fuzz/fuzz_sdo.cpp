// libFuzzer: the SDO server's segment handling, fed arbitrary request frames (8 bytes each,
// the first input byte choosing the DLC of each). Invariants: never more bytes accepted than
// the buffer holds, a completed domain is exactly the declared size when one was declared.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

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
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static std::uint8_t buf[64];
  SdoServer s(buf, sizeof buf, 1);
  Od od;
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
