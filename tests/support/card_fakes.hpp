// Register-model fakes of the rig's five cards behind one PortIo, at the rig.hpp base
// addresses: just enough behaviour for the driver behaviour suites (driver_behaviour.hpp) and
// the board-level tests. The sim board has the full emulators; these stay small on purpose.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "firmware/drivers/at_ao10/at_ao10_regs.hpp"
#include "firmware/ports/port_io.hpp"

namespace exo::test {

class CardFakes final : public ports::PortIo {
 public:
  CardFakes();

  std::uint8_t in8(ports::Port port) override;
  std::uint16_t in16(ports::Port port) override;
  void out8(ports::Port port, std::uint8_t value) override;
  void out16(ports::Port port, std::uint16_t value) override;

  // The Harness interface of driver_behaviour.hpp.
  ports::PortIo& io() { return *this; }
  void set_adc_volts(unsigned ch, double v) { mio_volts_.at(ch) = v; }
  void set_adc_stuck(bool s) { mio_stuck_ = s; }
  void set_adc_overflow(bool o) { mio_overflow_ = o; }
  void set_dac_coding(drivers::at_ao10::Coding c) { ao_coding_ = c; }
  double dac_volts(unsigned ch) const;
  void set_encoder_counts(unsigned ch, std::int64_t n) { enc_pos_.at(ch) = n; }
  void set_calibrated(bool c) { trc_calibrated_ = c; }
  void set_puma_counts(unsigned j, std::int64_t n) { trc_pos_.at(j) = n; }
  double puma_dac_volts(unsigned j) const;
  void set_arm_power_switch(bool on) { trc_switch_ = on; }
  bool arm_power_enabled() const { return (trc_discrete_ & 0x0001) != 0; }
  void set_puma_adc_volts(unsigned ch, double v) { trc_adc_volts_.at(ch) = v; }
  void set_puma_adc_stuck(bool s) { trc_adc_stuck_ = s; }
  void set_ft_counts(const std::array<std::int16_t, 6>& c) { ft_counts_ = c; }
  void set_ft_stuck(bool s) { ft_stuck_ = s; }
  void set_ft_saturated(unsigned axis, bool s);
  void set_ft_fault(bool f) { ft_fault_ = f; }

  // Takes a card out of its slot: its region then reads all ones and ignores writes.
  void remove_card(const ports::Region& r) { removed_.push_back(r); }

  // Extra observation for board-level tests.
  std::uint16_t trc_dac_code(unsigned j) const { return trc_dac_.at(j); }
  std::int32_t ao_code(unsigned ch) const { return ao_code_.at(ch); }
  std::uint32_t ao_fifo_writes() const { return ao_fifo_writes_; }
  std::uint32_t unmapped_accesses() const { return unmapped_; }

 private:
  // AT-MIO-16
  std::array<double, 16> mio_volts_{};
  bool mio_stuck_ = false, mio_overflow_ = false;
  std::uint16_t mio_cmd1_ = 0, mio_mux_ = 0;
  std::vector<std::uint16_t> mio_fifo_;
  // AT-AO-10
  drivers::at_ao10::Coding ao_coding_ = drivers::at_ao10::Coding::kBipolarTwosComplement;
  std::uint16_t ao_cfg1_ = 0;
  std::array<std::int32_t, 10> ao_code_{};
  std::uint32_t ao_fifo_writes_ = 0;
  // 5312B
  std::array<std::int64_t, 2> enc_pos_{}, enc_zero_{};
  std::array<std::uint32_t, 2> enc_latch_{};
  std::array<unsigned, 2> enc_byte_{};
  std::array<std::uint32_t, 2> enc_preset_{};
  // TRC004
  bool trc_calibrated_ = false, trc_switch_ = true, trc_adc_stuck_ = false;
  std::array<std::int64_t, 6> trc_pos_{}, trc_ref_{};
  std::array<std::uint16_t, 6> trc_preset_{};
  std::array<std::uint16_t, 6> trc_dac_{};
  std::array<double, 8> trc_adc_volts_{};
  std::uint16_t trc_discrete_ = 0, trc_adc_word_ = 0;
  bool trc_adc_busy_ = false;
  // ADAC + F/T
  std::array<std::int16_t, 6> ft_counts_{}, ft_latched_{};
  std::uint16_t ft_sat_ = 0;
  bool ft_stuck_ = false, ft_fault_ = false, ft_ready_ = false;

  std::vector<ports::Region> removed_;
  bool removed(ports::Port p) const;
  std::uint32_t unmapped_ = 0;
};

}  // namespace exo::test
