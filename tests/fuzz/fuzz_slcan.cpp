// libFuzzer: the SLCAN line assembler, the device command interpreter and the frame-line parser.
// Invariants: a parsed frame is valid and formats back to the same line (upper-case hex).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "firmware/link/slcan.hpp"

using namespace exo::link;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  slcan::LineAssembler a;
  slcan::Device d;
  for (std::size_t i = 0; i < size; ++i) {
    if (a.push(static_cast<char>(data[i])) != slcan::LineAssembler::Event::kLine) continue;
    if (a.size() > slcan::kMaxLine) std::abort();
    const auto o = d.handle_line(a.line(), a.size());
    if (o.reply == nullptr) std::abort();
    CanFrame f;
    if (slcan::parse_frame(a.line(), a.size(), f)) {
      if (!f.valid()) std::abort();
      char buf[slcan::kMaxLine + 1];
      const std::size_t n = slcan::format_frame(f, buf, sizeof buf);
      CanFrame g;
      if (n == 0 || !slcan::parse_frame(buf, n - 1, g) || g.id != f.id || g.len != f.len || g.data != f.data) std::abort();
    }
  }
  return 0;
}
