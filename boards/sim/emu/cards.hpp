// Register-level emulators of the rig's five ISA cards, served through one PortIo at the
// rig.hpp base addresses. Register maps: firmware/drivers/<card>/<card>_regs.hpp (the same
// headers the drivers use). Time inside a tick is ISA bus time: every port access costs
// kAccessNs of emulated time, so a conversion that takes 10 us completes after about ten
// status polls, exactly as on the rig; nothing depends on the host's speed.
//
// What the cards are wired to (the plant on the sim board, settable values in the tests) is
// behind CardSignals. Faults the scenario injects are flags on the emulators.
#pragma once
#include <array>
#include <cstdint>

#include "firmware/drivers/adac5532_ft/adac5532_ft_regs.hpp"
#include "firmware/drivers/at_ao10/at_ao10_regs.hpp"
#include "firmware/drivers/at_mio16/at_mio16_regs.hpp"
#include "firmware/drivers/tech80_5312b/tech80_5312b_regs.hpp"
#include "firmware/ports/port_io.hpp"

namespace exo::sim {

class CardSignals {
 public:
  virtual ~CardSignals() = default;
  // Inputs the cards sample.
  virtual double mio_volts(unsigned ch) = 0;             // AT-MIO-16 input (before the gain)
  virtual std::int64_t enc_edges(unsigned ch) = 0;       // 5312B input: x4 edges since power-up
  virtual std::int64_t puma_counts(unsigned joint) = 0;  // TRC004: counts since power-up
  // All six at once (the TRC004 samples its six counters together: TrcEmu::sync says when): a
  // signal source that computes them together overrides it.
  virtual void puma_counts_all(std::array<std::int64_t, 6>& counts) {
    for (unsigned j = 0; j < 6; ++j) counts[j] = puma_counts(j);
  }
  virtual double trc_adc_volts(unsigned ch) = 0;
  virtual bool arm_power_switch() = 0;                   // the arm's own power switch
  virtual void ft_sample(std::array<std::int16_t, 6>& counts, std::uint16_t& saturation) = 0;
  virtual bool ft_fault() = 0;
  // Outputs the cards drive.
  virtual void on_ao(unsigned ch, double volts) = 0;
  virtual void on_puma_dac(unsigned joint, std::uint16_t code) = 0;
  virtual void on_arm_power_enable(bool on) = 0;
};

// Emulated bus time [ns]: advanced by every access and set forward at each tick.
struct BusClock {
  static constexpr std::uint64_t kAccessNs = 1000;  // one ISA cycle ~1 us (hardware-facts.md)
  std::uint64_t now_ns = 0;
};

// ---------------------------------------------------------------- NI AT-MIO-16
class MioEmu {
 public:
  static constexpr std::uint64_t kConvertNs = 10'000;  // [A] 10 us per conversion
  static constexpr unsigned kFifoDepth = 16;           // [A]
  bool stuck = false;           // fault: conversions never complete
  // Test hook: the status shows A/D overflow while set.
  void set_force_overflow(bool on) {
    force_overflow_ = on;
    refresh_status();
  }

  // (Here: the status polls, ten or so a conversion, read the flags kept as the register's bits;
  // the read that finds the conversion done goes out of line, so a poll needs no stack frame.)
  std::uint16_t read(std::uint16_t off, const BusClock& clk) {
    if (clk.now_ns >= settle_at_ns_) [[unlikely]] return read_settled(off);  // the pending conversion is done
    return read_now(off);
  }
  // (The mux/gain write before every conversion inline, and the start with none pending (nothing
  // to settle, no overrun) straight to the conversion; the other writes, and one that finds a
  // conversion done, out of line.)
  void write(std::uint16_t off, std::uint16_t v, const BusClock& clk, CardSignals& sig) {
    if (off == static_cast<std::uint16_t>(drivers::at_mio16::Reg::kMuxGain) && clk.now_ns < settle_at_ns_) {
      mux_ = v;
      return;
    }
    if (off == static_cast<std::uint16_t>(drivers::at_mio16::Reg::kStartConvert) && !pending_) return start(clk, sig);
    write_settled(off, v, clk, sig);
  }
  std::uint32_t conversions() const { return conversions_; }

 private:
  std::uint16_t read_now(std::uint16_t off) {
    namespace mio = drivers::at_mio16;
    if (off == static_cast<std::uint16_t>(mio::Reg::kStatus)) return status_;
    return off == static_cast<std::uint16_t>(mio::Reg::kAdFifo) ? pop() : 0;
  }
  std::uint16_t read_settled(std::uint16_t off);  // settle(), then read_now(off)
  void write_settled(std::uint16_t off, std::uint16_t v, const BusClock& clk, CardSignals& sig);  // settles if due, writes
  void start(const BusClock& clk, CardSignals& sig);  // a conversion of the mux's channel starts
  // The FIFO's oldest result (an empty FIFO reads stale data; 0 here).
  std::uint16_t pop() {
    if (count_ == 0) return 0;
    const std::uint16_t v = fifo_[head_];
    head_ = (head_ + 1) % kFifoDepth;
    // (Of the status bits, only the result's can change: clear it with the last result.)
    if (--count_ == 0) status_ = static_cast<std::uint16_t>(status_ & ~static_cast<unsigned>(drivers::at_mio16::StatusBit::kConvAvail));
    return v;
  }
  void settle();  // the pending conversion completes (the clock reached settle_at_ns_)
  // status_ from the FIFO count, the error flags and the overflow test hook (after every change
  // of them: settle() and pop() rely on it).
  void refresh_status() {
    namespace mio = drivers::at_mio16;
    status_ = static_cast<std::uint16_t>((count_ > 0 ? static_cast<std::uint16_t>(mio::StatusBit::kConvAvail) : 0u) |
                                         (overflow_ || force_overflow_ ? static_cast<std::uint16_t>(mio::StatusBit::kAdOverflow) : 0u) |
                                         (overrun_ ? static_cast<std::uint16_t>(mio::StatusBit::kAdOverrun) : 0u));
  }
  std::uint16_t cmd1_ = 0, mux_ = 0;
  std::array<std::uint16_t, kFifoDepth> fifo_{};
  unsigned head_ = 0, count_ = 0;
  bool overflow_ = false, overrun_ = false;
  bool pending_ = false;
  bool force_overflow_ = false;
  std::uint16_t status_ = 0;               // the status register's bits
  std::uint64_t settle_at_ns_ = UINT64_MAX;   // when the pending conversion completes (never: none, or stuck)
  std::uint16_t pending_code_ = 0;
  std::uint32_t conversions_ = 0;
};

// ---------------------------------------------------------------- NI AT-AO-10
class AoEmu {
 public:
  drivers::at_ao10::Coding coding = drivers::at_ao10::Coding::kBipolarTwosComplement;  // jumpers
  std::uint32_t ignored_mask = 0;  // fault: writes to these channels are dropped

  std::uint16_t read(std::uint16_t off);
  // (CFG1, written around every DAC0 write, inline; the DACs out of line.)
  void write(std::uint16_t off, std::uint16_t v, CardSignals& sig) {
    if (off == static_cast<std::uint16_t>(drivers::at_ao10::Reg::kCfg1)) {
      cfg1_ = v;
      return;
    }
    write_dac(off, v, sig);
  }
  void write8(std::uint16_t off, std::uint8_t v);
  double volts(unsigned ch) const;
  std::uint32_t fifo_writes() const { return fifo_count_; }
  std::uint32_t dropped_writes() const { return dropped_; }

 private:
  void write_dac(std::uint16_t off, std::uint16_t v, CardSignals& sig);  // write() but CFG1
  std::uint16_t cfg1_ = 0;
  std::array<std::uint16_t, 10> word_{};
  std::uint32_t fifo_count_ = 0, dropped_ = 0;
  std::array<std::uint8_t, 4> timer_{};
};

// ---------------------------------------------------------------- Tech-80 5312B (LS7166 per channel)
class EncEmu {
 public:
  static constexpr unsigned kChannels = 2;
  // (A data register's read, three a counter read, inline: the latch's bytes in turn; the
  // control registers out of line.)
  std::uint8_t read8(std::uint16_t off, CardSignals& sig) {
    const unsigned ch = off / drivers::tech80_5312b::kChannelStride;
    if (ch < kChannels && off == drivers::tech80_5312b::data_offset(ch)) [[likely]] {
      Chan& c = ch_[ch];
      const std::uint8_t byte = c.latch[c.ptr];
      c.ptr = c.ptr == 2 ? 0 : c.ptr + 1;
      return byte;
    }
    return read_control(off, sig);
  }
  void write8(std::uint16_t off, std::uint8_t v, CardSignals& sig);

 private:
  struct Chan {
    std::int64_t last_edges = 0;  // input position at the last sync
    std::int64_t acc = 0;         // edges accumulated while counting was enabled (x4)
    std::int64_t base = 0;        // counter value at acc_at_base
    std::int64_t acc_at_base = 0;
    std::int64_t last_value = 0;  // unwrapped counter at the last sync (carry/borrow)
    std::array<std::uint8_t, 3> latch{};  // the output latch's bytes, the least significant first
    std::uint32_t preset = 0;
    unsigned ptr = 0;
    std::uint8_t icr = 0, occr = 0, qr = 0;
    bool carry = false, borrow = false, up = true;
    bool synced = false;
  };
  std::uint8_t read_control(std::uint16_t off, CardSignals& sig);  // read8 but a data register
  void sync(unsigned ch, CardSignals& sig);
  void moved(Chan& c, std::int64_t now);  // sync's update when the input moved (or the first)
  std::int64_t value(const Chan& c) const;
  static void latch_value(Chan& c, std::int64_t v);  // the counter's 24 bits to the output latch
  std::array<Chan, kChannels> ch_{};
};

// ---------------------------------------------------------------- Trident TRC004 via TRC006
class TrcEmu {
 public:
  static constexpr std::uint64_t kAdcNs = 2'000;        // AD7891 ~1.6 us
  static constexpr std::int64_t kCountsPerMotorRev = 1000;  // 250-line encoders x4: the index period
  bool calibrated_at_power_up = true;  // the arm was calibrated before this process [A]
  bool adc_stuck = false;
  std::uint32_t ignored_mask = 0;  // fault: DAC writes to these joints are dropped

  std::uint16_t read(std::uint16_t off, const BusClock& clk, CardSignals& sig);
  void write(std::uint16_t off, std::uint16_t v, const BusClock& clk, CardSignals& sig);
  double dac_volts(unsigned j) const;
  std::uint16_t dac_code(unsigned j) const { return dac_[j]; }
  std::uint16_t discrete() const { return discrete_; }
  void power_up();

 private:
  void sync(CardSignals& sig);
  void sync_moved(CardSignals& sig);  // sync's sample with an index latch armed (or the first)
  void moved(const std::array<std::int64_t, 6>& counts);  // sync's update with an index latch armed
  void requiet();  // quiet_ from the state
  void wake_for_read(bool counter_read, CardSignals& sig);  // read's power-up and sync when not quiet
  void write_synced(std::uint16_t off, std::uint16_t v, const BusClock& clk, CardSignals& sig);  // write, every case
  void start_adc(std::uint16_t v, const BusClock& clk, CardSignals& sig);  // an ADC mux write
  // The two writes both paths make, once synced as they need: DAC j's word, and the discrete word
  // (seen_after: the index pulses it keeps, kept_seen(v)).
  void put_dac(unsigned j, std::uint16_t v, CardSignals& sig);
  std::uint16_t kept_seen(std::uint16_t v) const;  // a disarmed latch forgets its pulse
  void put_discrete(std::uint16_t v, std::uint16_t seen_after, CardSignals& sig);
  std::uint16_t counter(unsigned j) const;
  std::array<std::int64_t, 6> pos_{}, ref_{};
  std::array<std::uint16_t, 6> preset_{}, index_latch_{};
  std::array<std::uint16_t, 6> dac_{0x800, 0x800, 0x800, 0x800, 0x800, 0x800};
  std::uint16_t discrete_ = 0, index_seen_ = 0, adc_word_ = 0;
  bool calibrated_ = false, synced_ = false, powered_ = false;
  bool quiet_ = false;  // powered up, synced, no index latch waiting: an access needs no sync of all six
  std::uint64_t adc_done_at_ns_ = 0;  // the conversion is busy before this bus time
};

// ---------------------------------------------------------------- ADAC 5532 + ATI F/T controller
class FtEmu {
 public:
  static constexpr std::uint64_t kLatchNs = 3'000;  // [A] the controller answers within a few us
  bool never_ready = false;  // fault / test hook: the controller never raises ready

  // (The latched axes and the sample status, seven of a read's ten, inline; the status register,
  // which asks the controller, out of line.)
  std::uint16_t read(std::uint16_t off, const BusClock& clk, CardSignals& sig) {
    namespace ft = drivers::adac5532_ft;
    if (off == static_cast<std::uint16_t>(ft::Reg::kStatus)) return read_status(clk, sig);
    if (off >= ft::axis_offset(0) && off < ft::axis_offset(ft::kAxes) && (off & 1u) == 0)
      return static_cast<std::uint16_t>(latched_[(off - ft::axis_offset(0)) / 2u]);
    if (off == static_cast<std::uint16_t>(ft::Reg::kSampleStatus)) return sat_;
    return 0;
  }
  void write(std::uint16_t off, std::uint16_t v, const BusClock& clk, CardSignals& sig);

 private:
  std::uint16_t read_status(const BusClock& clk, CardSignals& sig);
  std::array<std::int16_t, 6> latched_{};
  std::uint16_t sat_ = 0;
  bool requested_ = false, latched_ok_ = false;
  std::uint64_t ready_at_ns_ = 0;
};

// ---------------------------------------------------------------- the bus
// The cards by the names a scenario and --remove-card use (the driver folders), in the order of
// rig::kRegions: bit i of CardBus::removed is card i.
inline constexpr std::array<const char*, 5> kCardIds{"at_mio16", "at_ao10", "tech80_5312b", "trc004", "adac5532_ft"};
// The bit of the card named `id`, 0 for an unknown name.
std::uint32_t card_bit(const char* id);

class CardBus final : public ports::PortIo {
 public:
  explicit CardBus(CardSignals& sig) : sig_(&sig) {}
  void rebind(CardSignals& sig) { sig_ = &sig; }

  std::uint8_t in8(ports::Port port) override;
  std::uint16_t in16(ports::Port port) override;
  void out8(ports::Port port, std::uint8_t value) override;
  void out16(ports::Port port, std::uint16_t value) override;

  BusClock clock{};
  // Cards taken out of their slots (bits as kCardIds): their region decodes nothing, reads
  // float high (0xFF / 0xFFFF) and writes are lost, as on an empty ISA slot.
  std::uint32_t removed = 0;
  MioEmu mio{};
  AoEmu ao{};
  EncEmu enc{};
  TrcEmu trc{};
  FtEmu ft{};
  std::uint32_t unmapped() const { return unmapped_; }

 private:
  // The card with index `card` in rig::kRegions is in its slot and decodes p (its offset in `off`).
  template <int card>
  bool decodes(ports::Port p, std::uint16_t& off) const;
  // in16 but the AT-MIO-16's status polls and FIFO, the TRC004 and the F/T card (out of line: the
  // polls need no stack frame).
  std::uint16_t in16_decoded(ports::Port p);
  CardSignals* sig_;
  std::uint32_t unmapped_ = 0;
};

}  // namespace exo::sim
