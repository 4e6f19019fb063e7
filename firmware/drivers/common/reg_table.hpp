// Register-write tables shared by every card driver. An init sequence is data (a constexpr
// array of RegOp), so a test can compare it with the scripted-mock transcript and the driver
// can replay or re-check it at run time. Everything here speaks port offsets and raw words.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware/core/status.hpp"
#include "firmware/ports/port_io.hpp"

namespace exo::drivers {

enum class Width : std::uint8_t { k8, k16 };
enum class Dir : std::uint8_t { kOut, kIn };  // kIn: a read whose side effect matters (e.g. clear)

// One register access relative to a card's base address.
struct RegOp {
  Dir dir;
  Width width;
  std::uint16_t offset;
  std::uint16_t value;  // written value (kOut); ignored for kIn

  static constexpr RegOp out16(std::uint16_t off, std::uint16_t v) { return {Dir::kOut, Width::k16, off, v}; }
  static constexpr RegOp out8(std::uint16_t off, std::uint8_t v) { return {Dir::kOut, Width::k8, off, v}; }
  static constexpr RegOp in16(std::uint16_t off) { return {Dir::kIn, Width::k16, off, 0}; }
  static constexpr RegOp in8(std::uint16_t off) { return {Dir::kIn, Width::k8, off, 0}; }
  friend constexpr bool operator==(const RegOp&, const RegOp&) = default;
};

// Executes a table against the card at `base`. Port I/O cannot fail at this level (the backend
// has already claimed the region), so this always returns kOk; it exists so that every init is
// the same loop.
inline Status run_table(ports::PortIo& io, ports::Port base, std::span<const RegOp> table) {
  for (const RegOp& op : table) {
    const auto port = static_cast<ports::Port>(base + op.offset);
    if (op.dir == Dir::kOut) {
      if (op.width == Width::k16) io.out16(port, op.value);
      else io.out8(port, static_cast<std::uint8_t>(op.value));
    } else {
      if (op.width == Width::k16) (void)io.in16(port);
      else (void)io.in8(port);
    }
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
