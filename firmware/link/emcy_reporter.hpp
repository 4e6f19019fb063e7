// The EMCY producer (CiA 301): one EMCY per newly latched fault, "error reset" when the faults
// are cleared, and the link events (bad input) rate-limited to one EMCY per kind per
// kEventMinGapNs so that a flood of bad frames cannot become a flood of answers (every event
// is still counted by the caller). Keeps the pre-defined error field (0x1003) and computes the
// error register (0x1001): the OR of the latched faults' register bits, which every EMCY
// carries in byte 2, so the EMCY and 0x1001 always agree. Link events latch nothing and leave
// 0x1001 alone. Layout: code u16, error register u8, then 5 manufacturer bytes (protocol.hpp).
#pragma once
#include <cstdint>

#include "firmware/link/od_table.hpp"
#include "firmware/link/protocol.hpp"

namespace exo::link {

class EmcyReporter {
 public:
  static constexpr std::uint64_t kEventMinGapNs = 100'000'000;

  // The error register for a set of latched fault bits (0 exactly when none is latched).
  static std::uint8_t error_register(std::uint32_t fault_bits);

  // The EMCYs for a change of the latched faults since the last call: one per new fault, or
  // "error reset" when all were cleared. Returns the number written to out (at most cap).
  unsigned on_faults(std::uint32_t bits, std::uint8_t first_cause, std::uint8_t sup_state, std::uint8_t node,
                     CanFrame* out, unsigned cap);
  // A link event's EMCY; false if rate-limited (nothing to send).
  bool on_event(LinkEvent e, std::uint32_t detail, std::uint32_t fault_bits, std::uint8_t sup_state,
                std::uint64_t now_ns, std::uint8_t node, CanFrame& out);

  // 0x1003: sub 0 and sub 1..count (1 the newest). Each entry is the EMCY's bytes 0-3.
  std::uint8_t history_count() const { return hist_n_; }
  std::uint32_t history(unsigned i) const { return i < hist_n_ ? hist_[(hist_head_ + od::kErrorHistoryLen - 1 - i) % od::kErrorHistoryLen] : 0; }
  void clear_history() { hist_n_ = 0; }

 private:
  CanFrame emit(const Emcy& m, std::uint8_t node);
  std::uint32_t reported_ = 0;
  std::uint64_t last_event_ns_[static_cast<unsigned>(LinkEvent::kCount)] = {};
  bool event_sent_[static_cast<unsigned>(LinkEvent::kCount)] = {};
  std::uint32_t hist_[od::kErrorHistoryLen] = {};
  std::uint8_t hist_head_ = 0, hist_n_ = 0;
};

}  // namespace exo::link
