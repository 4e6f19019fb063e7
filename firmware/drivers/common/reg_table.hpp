// Register-write tables shared by every card driver. An init sequence is data (a constexpr
// array of RegOp), so a test can compare it with the scripted-mock transcript and the driver
// can replay or re-check it at run time. Everything here speaks port offsets and raw words.
// A table may hold checks (a read compared with what a present, reset card must show): that is
// how each driver probes for its card, and how run_table fails.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware/core/status.hpp"
#include "firmware/ports/port_io.hpp"

namespace exo::drivers {

enum class Width : std::uint8_t { k8, k16 };
// kIn: a read whose side effect matters (e.g. clear). kCheck: a read whose bits under `mask`
// must equal `value`'s.
enum class Dir : std::uint8_t { kOut, kIn, kCheck };

// One register access relative to a card's base address.
struct RegOp {
  Dir dir;
  Width width;
  std::uint16_t offset;
  std::uint16_t value;  // written value (kOut), expected bits (kCheck); ignored for kIn
  std::uint16_t mask = 0;  // kCheck: the bits compared

  static constexpr RegOp out16(std::uint16_t off, std::uint16_t v) { return {Dir::kOut, Width::k16, off, v}; }
  static constexpr RegOp out8(std::uint16_t off, std::uint8_t v) { return {Dir::kOut, Width::k8, off, v}; }
  static constexpr RegOp in16(std::uint16_t off) { return {Dir::kIn, Width::k16, off, 0}; }
  static constexpr RegOp in8(std::uint16_t off) { return {Dir::kIn, Width::k8, off, 0}; }
  static constexpr RegOp check16(std::uint16_t off, std::uint16_t mask, std::uint16_t expect) {
    return {Dir::kCheck, Width::k16, off, static_cast<std::uint16_t>(expect & mask), mask};
  }
  static constexpr RegOp check8(std::uint16_t off, std::uint8_t mask, std::uint8_t expect) {
    return {Dir::kCheck, Width::k8, off, static_cast<std::uint16_t>(expect & mask), mask};
  }
  friend constexpr bool operator==(const RegOp&, const RegOp&) = default;
};

// What a failed check read, for the message that names the card.
struct CheckFailure {
  bool failed = false;
  Width width = Width::k16;
  std::uint16_t offset = 0, read = 0, mask = 0, expected = 0;
};

// An empty ISA slot decodes nothing and the bus floats high: every read returns all ones
// (0xFF, 0xFFFF on a 16-bit read), as the x86 backend and the sim return for unclaimed ports.
constexpr bool floating_bus(Width w, std::uint16_t v) { return v == (w == Width::k16 ? 0xFFFFu : 0xFFu); }

// Executes a table against the card at `base`, stopping at the first failed check: kNotPresent
// when it read the floating bus, kVerifyFailed when a card answered with other bits. Port I/O
// itself cannot fail here (the backend has claimed the region). `why` (optional) gets the check.
inline Status run_table(ports::PortIo& io, ports::Port base, std::span<const RegOp> table, CheckFailure* why = nullptr) {
  for (const RegOp& op : table) {
    const auto port = static_cast<ports::Port>(base + op.offset);
    if (op.dir == Dir::kOut) {
      if (op.width == Width::k16) io.out16(port, op.value);
      else io.out8(port, static_cast<std::uint8_t>(op.value));
      continue;
    }
    const std::uint16_t v = op.width == Width::k16 ? io.in16(port) : static_cast<std::uint16_t>(io.in8(port));
    if (op.dir != Dir::kCheck || (v & op.mask) == op.value) continue;
    if (why != nullptr) *why = {true, op.width, op.offset, v, op.mask, op.value};
    return floating_bus(op.width, v) ? Status::kNotPresent : Status::kVerifyFailed;
  }
  return Status::kOk;
}

// Offsets must fit inside the card's declared I/O extent: checked at compile time per table.
constexpr bool table_fits(std::span<const RegOp> table, std::uint16_t extent) {
  for (const RegOp& op : table) {
    const unsigned bytes = op.width == Width::k16 ? 2u : 1u;
    if (op.offset + bytes > extent) return false;
  }
  return true;
}

template <class E>
constexpr std::uint16_t u16(E e) {
  return static_cast<std::uint16_t>(e);
}
template <class E>
constexpr std::uint8_t u8(E e) {
  return static_cast<std::uint8_t>(e);
}

// A driver's error counters: one per failure kind, saturating.
struct DriverCounters {
  std::uint32_t timeouts = 0;
  std::uint32_t overflows = 0;
  std::uint32_t out_of_range = 0;
  std::uint32_t not_ready = 0;
  std::uint32_t bad_argument = 0;
  std::uint32_t verify_failed = 0;

  // Counts `s` in its bucket and returns it, so a driver can `return counters.note(s);`.
  constexpr Status note(Status s) {
    std::uint32_t* c = nullptr;
    switch (s) {
      case Status::kTimeout: c = &timeouts; break;
      case Status::kOverflow: c = &overflows; break;
      case Status::kOutOfRange: c = &out_of_range; break;
      case Status::kNotReady: c = &not_ready; break;
      case Status::kBadArgument: c = &bad_argument; break;
      case Status::kVerifyFailed: c = &verify_failed; break;
      // A card that does not answer is the extreme of not ready; the image stops at init for it,
      // so it needs no counter of its own on the link (link::AppCounter).
      case Status::kNotPresent: c = &not_ready; break;
      default: break;
    }
    if (c != nullptr && *c != UINT32_MAX) ++*c;
    return s;
  }
  constexpr std::uint32_t total() const {
    return timeouts + overflows + out_of_range + not_ready + bad_argument + verify_failed;
  }
};

}  // namespace exo::drivers
