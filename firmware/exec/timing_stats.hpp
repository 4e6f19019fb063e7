// Execution-time and latency statistics with a fixed 1 us histogram. No heap, O(1) update.
#pragma once
#include <array>
#include <cstdint>

namespace exo::exec {

inline constexpr std::uint32_t kHistBins = 1000;  // 0..999 us in 1 us bins, then one overflow bin

struct TimingStats {
  std::uint64_t count = 0;
  std::uint64_t sum_ns = 0;
  std::uint64_t min_ns = UINT64_MAX;
  std::uint64_t max_ns = 0;
  std::array<std::uint32_t, kHistBins + 1> hist_us{};  // last bin: >= kHistBins us

  constexpr void add(std::uint64_t ns) {
    ++count;
    sum_ns += ns;
    if (ns < min_ns) min_ns = ns;
    if (ns > max_ns) max_ns = ns;
    // The bin: ns / 1000 below the overflow bin's edge (a 32-bit quotient there), else the last.
    const std::uint32_t us = ns < std::uint64_t{kHistBins} * 1000u ? static_cast<std::uint32_t>(ns) / 1000u : kHistBins;
    auto& bin = hist_us[us];
    if (bin != UINT32_MAX) ++bin;
  }
  constexpr double mean_ns() const { return count ? static_cast<double>(sum_ns) / static_cast<double>(count) : 0.0; }
  constexpr std::uint64_t min_or_zero() const { return count ? min_ns : 0; }
  // Smallest bin edge (us) below which at least q of the samples lie (q in 0..1).
  constexpr std::uint32_t quantile_us(double q) const {
    if (count == 0) return 0;
    const double want = q * static_cast<double>(count);
    std::uint64_t acc = 0;
    for (std::uint32_t i = 0; i <= kHistBins; ++i) {
      acc += hist_us[i];
      if (static_cast<double>(acc) >= want) return i + 1;
    }
    return kHistBins + 1;
  }
};

}  // namespace exo::exec
