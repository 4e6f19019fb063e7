#include "firmware/link/emcy_reporter.hpp"

namespace exo::link {

std::uint8_t EmcyReporter::error_register(std::uint32_t bits) {
  std::uint8_t r = 0;
  for (unsigned i = 0; i < static_cast<unsigned>(Fault::kCount); ++i)
    if ((bits >> i) & 1u) r |= emcy_class_for_fault(static_cast<std::uint8_t>(i)).error_register;
  return r;
}

CanFrame EmcyReporter::emit(const Emcy& m, std::uint8_t node) {
  if (m.kind != kEmcyKindReset) {  // CiA 301: the error field lists the errors signalled by EMCY
    hist_[hist_head_] = static_cast<std::uint32_t>(m.code) | (static_cast<std::uint32_t>(m.error_register) << 16) |
                        (static_cast<std::uint32_t>(m.kind) << 24);
    hist_head_ = static_cast<std::uint8_t>((hist_head_ + 1) % od::kErrorHistoryLen);
    if (hist_n_ < od::kErrorHistoryLen) ++hist_n_;
  }
  return encode(m, node);
}

unsigned EmcyReporter::on_faults(std::uint32_t bits, std::uint8_t first, std::uint8_t state, std::uint8_t node,
                                 CanFrame* out, unsigned cap) {
  unsigned n = 0;
  const std::uint32_t fresh = bits & ~reported_;
  for (unsigned i = 0; i < static_cast<unsigned>(Fault::kCount) && n < cap; ++i) {
    if (!((fresh >> i) & 1u)) continue;
    Emcy m;
    m.code = emcy_class_for_fault(static_cast<std::uint8_t>(i)).code;
    m.error_register = error_register(bits);
    m.kind = static_cast<std::uint8_t>(i);
    m.supervisor_state = state;
    m.detail = {static_cast<std::uint8_t>(bits & 0xFF), static_cast<std::uint8_t>((bits >> 8) & 0xFF), first};
    out[n++] = emit(m, node);
    reported_ |= 1u << i;
  }
  if (bits == 0 && reported_ != 0 && n < cap) {  // cleared: CiA 301 "error reset"
    Emcy m;
    m.code = emcy_code::kNoError;
    m.kind = kEmcyKindReset;
    m.supervisor_state = state;
    out[n++] = emit(m, node);
  }
  if (n < cap) reported_ = bits;  // all sent: what is latched now is what was reported
  return n;
}

bool EmcyReporter::on_event(LinkEvent e, std::uint32_t detail, std::uint32_t fault_bits, std::uint8_t state,
                            std::uint64_t now_ns, std::uint8_t node, CanFrame& out) {
  const unsigned k = static_cast<unsigned>(e);
  if (k >= static_cast<unsigned>(LinkEvent::kCount)) return false;
  if (event_sent_[k] && now_ns - last_event_ns_[k] < kEventMinGapNs) return false;
  event_sent_[k] = true;
  last_event_ns_[k] = now_ns;
  Emcy m;
  m.code = emcy_class_for_link_event(e).code;
  m.error_register = error_register(fault_bits);
  m.kind = static_cast<std::uint8_t>(kEmcyKindLinkBase + k);
  m.supervisor_state = state;
  m.detail = {static_cast<std::uint8_t>(detail & 0xFF), static_cast<std::uint8_t>((detail >> 8) & 0xFF),
              static_cast<std::uint8_t>((detail >> 16) & 0xFF)};
  out = emit(m, node);
  return true;
}

}  // namespace exo::link
