// ADAC 5532 + ATI Gamma F/T driver over the assumed handshake (see the regs header): request,
// bounded wait for ready, six axis words, the sample status word, release. Bias (tare) is kept
// in counts. Counts -> N and N m (the calibration matrix) is the board's (rig.hpp).
#pragma once
#include <array>
#include <cstdint>

#include "firmware/core/status.hpp"
#include "firmware/drivers/adac5532_ft/adac5532_ft_regs.hpp"
#include "firmware/drivers/common/reg_table.hpp"
#include "firmware/ports/port_io.hpp"

namespace exo::drivers::adac5532_ft {

struct FtSample {
  std::array<std::int32_t, kAxes> counts{};  // raw minus bias
  std::array<std::int16_t, kAxes> raw{};
  std::uint16_t sample_status = 0;
  bool saturated = false;  // a gauge saturated: the reading is not trustworthy
};

// Init: release any pending request, then the probe: released, the controller cannot show
// ready [A: the handshake above]; an empty slot reads 0xFFFF, ready set. Init then reads the
// status for a controller fault. Neither card has a documented ID register.
inline constexpr std::array<RegOp, 2> kInitTable{RegOp::out16(u16(Reg::kControl), 0),
                                                 RegOp::check16(u16(Reg::kStatus), u16(StatusBit::kReady), 0)};

class Adac5532Ft {
 public:
  constexpr explicit Adac5532Ft(ports::Port base) : base_(base) {}

  // Releases the handshake, probes, checks the controller reports no fault. kNotPresent /
  // kVerifyFailed (probe), kNotReady (controller fault): not ready.
  Status init(ports::PortIo& io);
  // One sample. kTimeout: never ready; kNotReady: controller fault; kOverflow: a gauge
  // saturated (sample still returned, flagged); kOutOfRange: a word beyond kMaxValidCounts.
  Result<FtSample> read();
  // Takes one sample and stores its raw counts as the bias (tare).
  Status bias();
  void clear_bias() { bias_.fill(0); }

  const DriverCounters& counters() const { return counters_; }
  const std::array<std::int16_t, kAxes>& bias_counts() const { return bias_; }
  std::uint32_t samples() const { return samples_; }
  bool ready() const { return io_ != nullptr; }
  const CheckFailure& probe() const { return probe_; }

 private:
  ports::Port port(std::uint16_t off) const { return static_cast<ports::Port>(base_ + off); }

  ports::Port base_;
  ports::PortIo* io_ = nullptr;
  CheckFailure probe_{};
  std::array<std::int16_t, kAxes> bias_{};
  DriverCounters counters_{};
  std::uint32_t samples_ = 0;
};

}  // namespace exo::drivers::adac5532_ft
