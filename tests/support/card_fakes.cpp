#include "tests/support/card_fakes.hpp"

#include <cmath>

#include "firmware/rig/rig.hpp"

namespace exo::test {
namespace {
bool in_region(ports::Port p, const ports::Region& r) { return p >= r.base && p < r.base + r.extent; }
std::int32_t clamp_i(std::int32_t v, std::int32_t lo, std::int32_t hi) { return v < lo ? lo : (v > hi ? hi : v); }
}  // namespace

CardFakes::CardFakes() { trc_dac_.fill(0x800); }

double CardFakes::dac_volts(unsigned ch) const {
  const auto c = ao_code_.at(ch);
  return ao_coding_ == drivers::at_ao10::Coding::kBipolarTwosComplement ? c * 20.0 / 4096.0 : c * 10.0 / 4096.0;
}
double CardFakes::puma_dac_volts(unsigned j) const { return (static_cast<double>(trc_dac_.at(j)) - 2048.0) / -204.8; }
void CardFakes::set_ft_saturated(unsigned axis, bool s) {
  const auto bit = static_cast<std::uint16_t>(1u << axis);
  ft_sat_ = static_cast<std::uint16_t>(s ? (ft_sat_ | bit) : (ft_sat_ & ~bit));
}

bool CardFakes::removed(ports::Port p) const {
  for (const ports::Region& r : removed_)
    if (in_region(p, r)) return true;
  return false;
}

std::uint8_t CardFakes::in8(ports::Port p) {
  if (in_region(p, rig::kEncRegion) && !removed(p)) {
    const unsigned off = p - rig::kEncRegion.base, ch = off / 2;
    if (off % 2 == 0) {
      const unsigned b = enc_byte_[ch] % 3;
      ++enc_byte_[ch];
      return static_cast<std::uint8_t>(enc_latch_[ch] >> (8 * b));
    }
    return 0;  // OSR: not modelled
  }
  ++unmapped_;
  return 0xFF;
}

std::uint16_t CardFakes::in16(ports::Port p) {
  if (removed(p)) return ++unmapped_, std::uint16_t{0xFFFF};
  if (in_region(p, rig::kMioRegion)) {
    switch (p - rig::kMioRegion.base) {
      case 0x00: {
        std::uint16_t st = 0;
        if (mio_overflow_) st |= 0x0200;
        if (!mio_fifo_.empty()) st |= 0x2000;
        return st;
      }
      case 0x16: {
        if (mio_fifo_.empty()) return 0;
        const auto v = mio_fifo_.front();
        mio_fifo_.erase(mio_fifo_.begin());
        return v;
      }
      default: return 0;
    }
  }
  if (in_region(p, rig::kAoRegion)) {
    if (p - rig::kAoRegion.base == 0x0C) ao_fifo_writes_ = 0;  // read clears the FIFO
    return 0;
  }
  if (in_region(p, rig::kTrcRegion)) {
    const unsigned off = p - rig::kTrcRegion.base;
    if (off == 0x0C) {
      std::uint16_t st = 0;
      if (trc_calibrated_) st |= 0x0040;
      if (trc_adc_busy_) st |= 0x4000;
      if (arm_power_enabled() && trc_switch_) st |= 0x8000;
      return st;
    }
    if (off >= 0x10 && off < 0x1C) {
      const unsigned j = (off - 0x10) / 2;
      return static_cast<std::uint16_t>(static_cast<std::uint16_t>(trc_preset_[j]) +
                                        static_cast<std::uint16_t>(trc_pos_[j] - trc_ref_[j]));
    }
    if (off == 0x1C) return trc_adc_word_;
    return 0;
  }
  if (in_region(p, rig::kFtRegion)) {
    const unsigned off = p - rig::kFtRegion.base;
    if (off == 0x00) return static_cast<std::uint16_t>((ft_ready_ ? 0x0001 : 0) | (ft_fault_ ? 0x0080 : 0));
    if (off >= 0x02 && off < 0x0E) return static_cast<std::uint16_t>(ft_latched_[(off - 2) / 2]);
    if (off == 0x0E) return ft_sat_;
    return 0;
  }
  ++unmapped_;
  return 0xFFFF;
}

void CardFakes::out8(ports::Port p, std::uint8_t v) {
  if (removed(p)) return void(++unmapped_);
  if (in_region(p, rig::kEncRegion)) {
    const unsigned off = p - rig::kEncRegion.base, ch = off / 2;
    if (off % 2 == 1) {
      if ((v & 0xC0) == 0x00) {  // MCR
        if (v & 0x20) enc_zero_[ch] = enc_pos_[ch];
        if (v & 0x04) enc_zero_[ch] = enc_pos_[ch];
        if (v & 0x01) enc_byte_[ch] = 0;
        if (v & 0x08) enc_zero_[ch] = enc_pos_[ch] - static_cast<std::int64_t>(enc_preset_[ch]);  // preset to counter
        if (v & 0x02) enc_latch_[ch] = static_cast<std::uint32_t>(enc_pos_[ch] - enc_zero_[ch]) & 0xFFFFFFu;
      }
    } else {  // the preset register, byte by byte through the same pointer as the latch
      const unsigned b = enc_byte_[ch] % 3;
      ++enc_byte_[ch];
      enc_preset_[ch] = (enc_preset_[ch] & ~(0xFFu << (8 * b))) | (static_cast<std::uint32_t>(v) << (8 * b));
    }
    return;
  }
  if (in_region(p, rig::kAoRegion)) return;  // 82C53 timer: accepted, not modelled
  ++unmapped_;
}

void CardFakes::out16(ports::Port p, std::uint16_t v) {
  if (removed(p)) return void(++unmapped_);
  if (in_region(p, rig::kMioRegion)) {
    switch (p - rig::kMioRegion.base) {
      case 0x00: mio_cmd1_ = v; break;
      case 0x06: mio_mux_ = v; break;
      case 0x0C: mio_fifo_.clear(); break;
      case 0x08: {
        if (mio_stuck_) break;
        const unsigned ch = mio_mux_ & 0x0F, gi = (mio_mux_ >> 6) & 0x03;
        static constexpr double kGain[4] = {1, 10, 100, 500};
        const double counts = std::floor(mio_volts_[ch] * kGain[gi] / (20.0 / 4096.0) + 0.5);
        const auto c = clamp_i(static_cast<std::int32_t>(counts), -2048, 2047);
        const bool bit = (mio_cmd1_ & 0x0001) != 0;
        const bool straight = bit == rig::kMioCodingBitSetForStraight;
        mio_fifo_.push_back(static_cast<std::uint16_t>(straight ? c + 2048 : (c & 0x0FFF)));
        break;
      }
      default: break;
    }
    return;
  }
  if (in_region(p, rig::kAoRegion)) {
    const unsigned off = p - rig::kAoRegion.base;
    if (off == 0x0A) {
      ao_cfg1_ = v;
    } else if (off >= 0x0C && off < 0x20) {
      const unsigned ch = (off - 0x0C) / 2;
      if (ch == 0 && (ao_cfg1_ & 0x0080) == 0) {
        ++ao_fifo_writes_;  // group 1: the FIFO, not DAC0
      } else {
        ao_code_[ch] = ao_coding_ == drivers::at_ao10::Coding::kBipolarTwosComplement
                           ? static_cast<std::int32_t>(static_cast<std::int16_t>(static_cast<std::uint16_t>(v << 4)) >> 4)
                           : static_cast<std::int32_t>(v & 0x0FFF);
      }
    }
    return;
  }
  if (in_region(p, rig::kTrcRegion)) {
    const unsigned off = p - rig::kTrcRegion.base;
    if (off >= 0x20 && off < 0x2C) {
      const unsigned j = (off - 0x20) / 2;
      trc_preset_[j] = v;
      trc_ref_[j] = trc_pos_[j];
    } else if (off >= 0x30 && off < 0x3C) {
      trc_dac_[(off - 0x30) / 2] = static_cast<std::uint16_t>(v & 0x0FFF);
    } else if (off == 0x2E) {
      trc_discrete_ = v;
    } else if (off == 0x2C) {
      if (trc_adc_stuck_) {
        trc_adc_busy_ = true;
      } else {
        trc_adc_busy_ = false;
        const unsigned ch = (v >> 7) & 0x07;
        const double raw = std::floor(trc_adc_volts_[ch] / 0.0003052 + 0.5);
        trc_adc_word_ = static_cast<std::uint16_t>(clamp_i(static_cast<std::int32_t>(raw), 0, 0xFFFF) & 0xFFF0);
      }
    }
    return;
  }
  if (in_region(p, rig::kFtRegion)) {
    if (p - rig::kFtRegion.base == 0x00) {
      if ((v & 0x0001) != 0 && !ft_stuck_ && !ft_fault_) {
        ft_latched_ = ft_counts_;
        ft_ready_ = true;
      } else if ((v & 0x0001) == 0) {
        ft_ready_ = false;
      }
    }
    return;
  }
  ++unmapped_;
}

}  // namespace exo::test
