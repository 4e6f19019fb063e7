// The telemetry CSV log (--log FILE, any board): the telemetry task copies each sample into a
// static ring (never blocks, a full ring drops and counts); the executive's idle hook writes
// rows after the tick's tasks, a bounded number per tick. Header row: every column with its unit.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "firmware/app/telemetry.hpp"

namespace exo::app {

class TelemetryLog {
 public:
  static constexpr std::size_t kCapacity = 1024;
  static constexpr std::uint64_t kRowCostNs = 10'000;  // budget per row when time is short [A]
  static constexpr std::size_t kMaxRowsPerIdle = 64;

  // Opens the file with a static stdio buffer (so writing never allocates) and writes the header.
  bool open(const char* path, std::FILE* err);
  bool is_open() const { return f_ != nullptr; }
  void push(const TelemetrySample& s);
  // Writes as many rows as ns_left allows (at most kMaxRowsPerIdle).
  void drain(std::uint64_t ns_left);
  // Writes what is left and closes.
  void close();

  std::uint64_t written() const { return written_; }
  std::uint64_t dropped() const { return dropped_; }
  std::size_t pending() const { return count_; }

  static void write_header(std::FILE* f);
  static void write_row(std::FILE* f, const TelemetrySample& s);

 private:
  std::FILE* f_ = nullptr;
  std::array<TelemetrySample, kCapacity> ring_{};
  std::size_t head_ = 0, count_ = 0;
  std::uint64_t written_ = 0, dropped_ = 0;
  std::array<char, 1 << 16> buf_{};
};

}  // namespace exo::app
