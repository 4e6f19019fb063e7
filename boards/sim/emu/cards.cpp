#include "boards/sim/emu/cards.hpp"

#include <cmath>
#include <cstring>

#include "firmware/rig/rig.hpp"

namespace exo::sim {
namespace {

namespace mio = drivers::at_mio16;
namespace ao = drivers::at_ao10;
namespace enc = drivers::tech80_5312b;
namespace trc = drivers::trc004;
namespace ft = drivers::adac5532_ft;

template <class E>
constexpr std::uint16_t b(E e) {
  return static_cast<std::uint16_t>(e);
}
std::int64_t clamp64(std::int64_t v, std::int64_t lo, std::int64_t hi) { return v < lo ? lo : (v > hi ? hi : v); }
std::int64_t floor_div(std::int64_t a, std::int64_t d) {
  std::int64_t q = a / d;
  if ((a % d != 0) && ((a < 0) != (d < 0))) --q;
  return q;
}
constexpr std::int64_t k24 = std::int64_t{1} << 24;
// floor(a / 2^n): C++20's right shift of a negative value is arithmetic, so a shift is the
// floor division (floor_div(a, 2^n) without its division and remainder).
constexpr std::int64_t floor_div_pow2(std::int64_t a, unsigned n) { return a >> n; }
static_assert(floor_div_pow2(-1, 2) == -1 && floor_div_pow2(-4, 2) == -1 && floor_div_pow2(-5, 2) == -2 &&
              floor_div_pow2(7, 2) == 1 && floor_div_pow2(-(k24 + 1), 24) == -2);

}  // namespace

// ================================================================ AT-MIO-16
void MioEmu::settle() {
  if (!pending_) return;  // (settle_at_ns_ is never unless pending: only at the clock's end)
  pending_ = false;
  settle_at_ns_ = UINT64_MAX;
  // (The status bits are refresh_status()'s of the state before; only the flag that changes is
  // set: a result in the FIFO, or the overflow.)
  if (count_ == kFifoDepth) {
    overflow_ = true;  // the FIFO had no room: the result is lost
    status_ = static_cast<std::uint16_t>(status_ | b(mio::StatusBit::kAdOverflow));
  } else {
    fifo_[(head_ + count_) % kFifoDepth] = pending_code_;
    ++count_;
    ++conversions_;
    status_ = static_cast<std::uint16_t>(status_ | b(mio::StatusBit::kConvAvail));
  }
}

__attribute__((noinline)) std::uint16_t MioEmu::read_settled(std::uint16_t off) {
  settle();
  return read_now(off);
}

void MioEmu::write_settled(std::uint16_t off, std::uint16_t v, const BusClock& clk, CardSignals& sig) {
  if (clk.now_ns >= settle_at_ns_) settle();
  switch (off) {
    case b(mio::Reg::kCommand1): cmd1_ = v; break;
    case b(mio::Reg::kMuxGain): mux_ = v; break;
    case b(mio::Reg::kAdClear):
      head_ = count_ = 0;
      overflow_ = overrun_ = pending_ = false;
      settle_at_ns_ = UINT64_MAX;
      refresh_status();
      break;
    case b(mio::Reg::kStartConvert):
      if (pending_) {
        overrun_ = true;  // started before the previous conversion finished
        refresh_status();
      }
      start(clk, sig);
      break;
    default: break;  // command 2, mux counter, DACs, timer: accepted, not modelled
  }
}

__attribute__((noinline)) void MioEmu::start(const BusClock& clk, CardSignals& sig) {
  const unsigned ch = mux_ & b(mio::MuxGain::kChannelMask);
  const unsigned gi = (mux_ & b(mio::MuxGain::kGainMask)) >> mio::kGainShift;
  // Track and hold: the input is sampled when the conversion starts.
  const double volts = sig.mio_volts(ch) * mio::kGain[gi];
  const double lsb = 2.0 * mio::kBipolarFullScaleV / 4096.0;
  const std::int64_t c = clamp64(static_cast<std::int64_t>(std::floor(volts / lsb + 0.5)), -2048, 2047);
  const bool bit = (cmd1_ & b(mio::Command1::k2sCompAdc)) != 0;
  const bool straight = bit == rig::kMioCodingBitSetForStraight;
  pending_code_ = static_cast<std::uint16_t>(straight ? c + 2048 : (c & 0x0FFF));
  pending_ = true;
  settle_at_ns_ = stuck ? UINT64_MAX : clk.now_ns + kConvertNs;  // stuck: never completes
}

// ================================================================ AT-AO-10
double AoEmu::volts(unsigned ch) const {
  if (ch >= word_.size()) return 0.0;
  const std::uint16_t w = word_[ch];
  if (coding == ao::Coding::kBipolarTwosComplement) {
    const auto code = static_cast<std::int16_t>(static_cast<std::uint16_t>(w << 4)) >> 4;  // 12-bit two's complement
    return code * (2.0 * ao::kFullScaleV / 4096.0);
  }
  return (w & 0x0FFF) * (ao::kFullScaleV / 4096.0);
}

std::uint16_t AoEmu::read(std::uint16_t off) {
  if (off == b(ao::Reg::kFifo)) {
    fifo_count_ = 0;  // reading 0x0C clears the FIFO
    return 0;
  }
  if (off == b(ao::Reg::kStatus)) {
    std::uint16_t st = 0;
    if (fifo_count_ == 0) st |= b(ao::StatusBit::kFifoEmpty);
    if (fifo_count_ >= 8) st |= b(ao::StatusBit::kFifoHalf);
    if (fifo_count_ >= 16) st |= b(ao::StatusBit::kFifoFull);
    return st;
  }
  return 0;
}

void AoEmu::write_dac(std::uint16_t off, std::uint16_t v, CardSignals& sig) {
  if (off >= ao::dac_offset(0) && off < ao::dac_offset(ao::kChannels) && (off & 1u) == 0) {
    const unsigned ch = (off - ao::dac_offset(0)) / 2u;
    if (ch == 0 && (cfg1_ & b(ao::Cfg1::kGrp2Wr)) == 0) {
      if (fifo_count_ < 16) ++fifo_count_;  // group 1: 0x0C is the FIFO, not DAC0
      return;
    }
    if ((ignored_mask >> ch) & 1u) {
      ++dropped_;
      return;
    }
    word_[ch] = v;
    sig.on_ao(ch, volts(ch));
  }
  // 0x00..0x04 (digital out / CFG2 / CFG3 or group-2 clears): accepted, not modelled.
}

void AoEmu::write8(std::uint16_t off, std::uint8_t v) {
  if (off >= b(ao::Reg::kTimerCounter1) && off <= b(ao::Reg::kTimerCommand)) timer_[off - b(ao::Reg::kTimerCounter1)] = v;
}

// ================================================================ Tech-80 5312B
std::int64_t EncEmu::value(const Chan& c) const {
  // The counts per four edges by the quadrature mode: x1, x2, x4, and non-quadrature mode taken
  // as x4 [A].
  static constexpr std::array<std::int64_t, 4> kMult = [] {
    std::array<std::int64_t, 4> m{4, 4, 4, 4};
    m[b(enc::Qr::kX1)] = 1;
    m[b(enc::Qr::kX2)] = 2;
    return m;
  }();
  return c.base + floor_div_pow2((c.acc - c.acc_at_base) * kMult[c.qr & 0x03], 2);
}

void EncEmu::latch_value(Chan& c, std::int64_t v) {
  c.latch = {static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(v >> 8), static_cast<std::uint8_t>(v >> 16)};
}

inline void EncEmu::sync(unsigned ch, CardSignals& sig) {
  Chan& c = ch_[ch];
  const std::int64_t now = sig.enc_edges(ch);
  if (c.synced && now == c.last_edges) return;  // no edge since the last access
  moved(c, now);
}

void EncEmu::moved(Chan& c, std::int64_t now) {
  if (!c.synced) {
    c.last_edges = now;
    c.synced = true;
  }
  const std::int64_t delta = now - c.last_edges;
  c.last_edges = now;
  if ((c.icr & b(enc::Icr::kEnableAB)) == 0 || delta == 0) return;
  c.acc += (c.icr & b(enc::Icr::kSwapAB)) ? -delta : delta;
  const std::int64_t v = value(c);
  const std::int64_t wraps = floor_div_pow2(v, 24) - floor_div_pow2(c.last_value, 24);
  if (wraps > 0) c.carry = true;
  if (wraps < 0) c.borrow = true;
  c.up = v >= c.last_value;
  c.last_value = v;
}

// The data register holds the output latch's and the preset's bytes, which the counter does not
// touch: an access to it does not sample the input (a sample there would only move the flags'
// bookkeeping between the control accesses, each of which samples first; the counter sums the
// edges since the last sample either way). The driver's read (latch, then three data bytes)
// samples once (read8, inline, reads the data register; this the rest).
__attribute__((noinline)) std::uint8_t EncEmu::read_control(std::uint16_t off, CardSignals& sig) {
  const unsigned ch = off / enc::kChannelStride;
  if (ch >= kChannels) return 0xFF;
  Chan& c = ch_[ch];
  sync(ch, sig);
  const std::int64_t v = value(c);
  const auto cnt = static_cast<std::uint32_t>(v & (k24 - 1));
  std::uint8_t osr = 0;
  if (c.borrow) osr |= static_cast<std::uint8_t>(enc::Osr::kBorrow);
  if (c.carry) osr |= static_cast<std::uint8_t>(enc::Osr::kCarry);
  if (cnt & 0x800000u) osr |= static_cast<std::uint8_t>(enc::Osr::kSign);
  if (c.up) osr |= static_cast<std::uint8_t>(enc::Osr::kUp);
  return osr;
}

void EncEmu::write8(std::uint16_t off, std::uint8_t v, CardSignals& sig) {
  const unsigned ch = off / enc::kChannelStride;
  if (ch >= kChannels) return;
  Chan& c = ch_[ch];
  if (off == enc::data_offset(ch)) {  // preset register, byte by byte (no sample: read_control's comment)
    const std::uint32_t shift = 8u * c.ptr;
    c.preset = (c.preset & ~(0xFFu << shift)) | (static_cast<std::uint32_t>(v) << shift);
    c.ptr = (c.ptr + 1) % 3;
    return;
  }
  sync(ch, sig);
  if (v == enc::kCmdLatch) [[likely]] {  // the driver's read: the master control's address reset and latch alone
    c.ptr = 0;
    latch_value(c, value(c));
    return;
  }
  const auto sel = static_cast<std::uint8_t>(v & 0xC0);
  auto load = [&](std::int64_t val) {
    c.base = val;
    c.acc_at_base = c.acc;
    c.last_value = val;
  };
  if (sel == b(enc::Select::kMcr)) {
    if (v & b(enc::Mcr::kMasterReset)) {
      load(0);
      c.latch = {};
      c.preset = 0;
      c.ptr = 0;
      c.icr = c.occr = c.qr = 0;
      c.carry = c.borrow = false;
      return;
    }
    if (v & b(enc::Mcr::kResetAddress)) c.ptr = 0;
    if (v & b(enc::Mcr::kResetCounter)) load(0);
    if (v & b(enc::Mcr::kPresetToCounter)) load(c.preset);
    if (v & b(enc::Mcr::kResetBorrowCarry)) c.carry = c.borrow = false;
    if (v & b(enc::Mcr::kLatchCounter)) latch_value(c, value(c));
  } else if (sel == b(enc::Select::kIcr)) {
    c.icr = static_cast<std::uint8_t>(v & 0x3F);
  } else if (sel == b(enc::Select::kOccr)) {
    c.occr = static_cast<std::uint8_t>(v & 0x3F);
  } else {
    c.qr = static_cast<std::uint8_t>(v & 0x03);
  }
}

// ================================================================ TRC004
void TrcEmu::power_up() {
  pos_ = {};
  ref_ = {};
  preset_ = {};
  index_latch_ = {};
  dac_.fill(trc::kDacZero);
  discrete_ = index_seen_ = adc_word_ = 0;
  calibrated_ = calibrated_at_power_up;
  adc_done_at_ns_ = 0;
  synced_ = false;
  powered_ = true;
  requiet();
}

// The index latches armed and waiting for their pulse, as the discrete word's arm bits.
constexpr unsigned waiting_arms(std::uint16_t discrete, std::uint16_t index_seen) {
  return (discrete & b(trc::Discrete::kAllIndexArms)) & ~(static_cast<unsigned>(index_seen) << 8);
}

void TrcEmu::requiet() { quiet_ = powered_ && synced_ && waiting_arms(discrete_, index_seen_) == 0; }

// The counters sampled. Only the counter registers, a load and an index latch see them, so an
// access samples them when it reads or loads a counter, arms an index latch, or while a latch waits
// (then every access, so the latch sees each movement): with none waiting, the samples skipped
// in between would only have set the positions the next sample sets. For the same reason a
// counter read with none waiting samples its own counter only (read()).
inline void TrcEmu::sync(CardSignals& sig) {
  if (synced_ && waiting_arms(discrete_, index_seen_) == 0) [[likely]] {
    sig.puma_counts_all(pos_);  // the counters just follow their inputs
    return;
  }
  sync_moved(sig);
}

// (Out of line: an access that needs no index latch keeps a small stack frame.)
__attribute__((noinline)) void TrcEmu::sync_moved(CardSignals& sig) {
  std::array<std::int64_t, 6> counts;
  sig.puma_counts_all(counts);
  moved(counts);
}

void TrcEmu::moved(const std::array<std::int64_t, 6>& counts) {
  for (unsigned j = 0; j < 6; ++j) {
    const std::int64_t now = counts[j];
    if (synced_ && (discrete_ & (b(trc::Discrete::kIndexArm0) << j)) && !((index_seen_ >> j) & 1u)) {
      // An index pulse once per motor revolution: latch the counter where it passed.
      const std::int64_t before = pos_[j];
      const std::int64_t k0 = floor_div(before, kCountsPerMotorRev), k1 = floor_div(now, kCountsPerMotorRev);
      if (k0 != k1) {
        const std::int64_t at = (k1 > k0 ? k1 : k0) * kCountsPerMotorRev;
        index_latch_[j] = static_cast<std::uint16_t>(static_cast<std::uint16_t>(preset_[j]) +
                                                     static_cast<std::uint16_t>(at - ref_[j]));
        index_seen_ = static_cast<std::uint16_t>(index_seen_ | (1u << j));
      }
    }
    pos_[j] = now;
  }
  synced_ = true;
  requiet();
}

std::uint16_t TrcEmu::counter(unsigned j) const {
  return static_cast<std::uint16_t>(static_cast<std::uint16_t>(preset_[j]) + static_cast<std::uint16_t>(pos_[j] - ref_[j]));
}

double TrcEmu::dac_volts(unsigned j) const {
  return (static_cast<double>(dac_[j]) - static_cast<double>(trc::kDacZero)) / trc::kDacCountsPerVolt;
}

namespace {
constexpr bool trc_counter(std::uint16_t off) {
  return off >= trc::count_offset(0) && off < trc::count_offset(6) && (off & 1u) == 0;
}
constexpr bool trc_dac(std::uint16_t off) { return off >= trc::dac_offset(0) && off < trc::dac_offset(6) && (off & 1u) == 0; }
constexpr bool trc_load(std::uint16_t off) { return off >= trc::load_offset(0) && off < trc::load_offset(6) && (off & 1u) == 0; }
}  // namespace

[[gnu::always_inline]] inline void TrcEmu::put_dac(unsigned j, std::uint16_t v, CardSignals& sig) {
  if ((ignored_mask >> j) & 1u) return;  // the fault: the write is dropped
  dac_[j] = static_cast<std::uint16_t>(v & 0x0FFF);
  sig.on_puma_dac(j, dac_[j]);
}

[[gnu::always_inline]] inline std::uint16_t TrcEmu::kept_seen(std::uint16_t v) const {
  const std::uint16_t disarmed = static_cast<std::uint16_t>(~v & discrete_ & b(trc::Discrete::kAllIndexArms));
  return static_cast<std::uint16_t>(index_seen_ & ~(disarmed >> 8));
}

[[gnu::always_inline]] inline void TrcEmu::put_discrete(std::uint16_t v, std::uint16_t seen_after, CardSignals& sig) {
  index_seen_ = seen_after;
  discrete_ = v;
  requiet();
  if (v & b(trc::Discrete::kCalibrated)) calibrated_ = true;  // the marker survives until power-off
  sig.on_arm_power_enable((v & b(trc::Discrete::kArmPowerEnable)) != 0);
}

// An access that finds the card not quiet: powered up first; then, while a latch waits, every
// access samples all six (sync's comment), and before the first sample a counter read does.
__attribute__((noinline)) void TrcEmu::wake_for_read(bool counter_read, CardSignals& sig) {
  if (!powered_) power_up();
  if (waiting_arms(discrete_, index_seen_) != 0 || (counter_read && !synced_)) sync_moved(sig);
}

// (Quiet, the usual case: a counter read samples its own counter alone; the rest need no sample.
// The conversion is busy until its due time: the bus clock only moves forward.)
__attribute__((noinline)) std::uint16_t TrcEmu::read(std::uint16_t off, const BusClock& clk, CardSignals& sig) {
  const bool counter_read = trc_counter(off);
  if (!quiet_) [[unlikely]] {
    wake_for_read(counter_read, sig);
  } else if (counter_read) {
    pos_[(off - trc::count_offset(0)) / 2u] = sig.puma_counts((off - trc::count_offset(0)) / 2u);
  }
  if (counter_read) return counter((off - trc::count_offset(0)) / 2u);
  if (off == b(trc::Reg::kStatus)) {
    std::uint16_t st = static_cast<std::uint16_t>(index_seen_ << 8);
    if (calibrated_) st |= b(trc::StatusBit::kCalibrated);
    if (clk.now_ns < adc_done_at_ns_) st |= b(trc::StatusBit::kAdcBusy);
    if ((discrete_ & b(trc::Discrete::kArmPowerEnable)) && sig.arm_power_switch()) st |= b(trc::StatusBit::kArmPowerOn);
    return st;
  }
  if (off < 0x0C && (off & 1u) == 0) return index_latch_[off / 2u];
  if (off == b(trc::Reg::kAdcValue)) return adc_word_;
  return 0;
}

// (Quiet: a DAC write and a discrete word that arms no latch need no sample, the conversion's
// start no frame here; a load, an arming and a card not quiet go through write_synced.)
void TrcEmu::write(std::uint16_t off, std::uint16_t v, const BusClock& clk, CardSignals& sig) {
  if (!quiet_) [[unlikely]] return write_synced(off, v, clk, sig);
  if (trc_dac(off)) return put_dac((off - trc::dac_offset(0)) / 2u, v, sig);
  if (off == b(trc::Reg::kDiscrete)) {
    const std::uint16_t seen_after = kept_seen(v);
    if (waiting_arms(v, seen_after) != 0) return write_synced(off, v, clk, sig);  // arms a latch
    return put_discrete(v, seen_after, sig);  // (quiet still: none waits)
  }
  if (off == b(trc::Reg::kAdcMux)) return start_adc(v, clk, sig);
  if (trc_load(off)) return write_synced(off, v, clk, sig);
}

__attribute__((noinline)) void TrcEmu::start_adc(std::uint16_t v, const BusClock& clk, CardSignals& sig) {
  const unsigned ch = (v >> trc::kAdcMuxShift) & 0x07u;
  adc_done_at_ns_ = adc_stuck ? UINT64_MAX : clk.now_ns + kAdcNs;
  const double raw = std::floor(sig.trc_adc_volts(ch) / trc::kAdcVoltsPerLsb16 + 0.5);
  adc_word_ = static_cast<std::uint16_t>(clamp64(static_cast<std::int64_t>(raw), 0, 0xFFFF) & trc::kAdcValueMask);
}

__attribute__((noinline)) void TrcEmu::write_synced(std::uint16_t off, std::uint16_t v, const BusClock& clk,
                                                    CardSignals& sig) {
  if (!powered_) power_up();
  // By register, each with the sync it needs before it acts (sync's comment): a load always, the
  // discrete word when it arms a latch, any access while a latch waits.
  const bool waiting = waiting_arms(discrete_, index_seen_) != 0;
  if (trc_dac(off)) {
    if (waiting) sync(sig);
    return put_dac((off - trc::dac_offset(0)) / 2u, v, sig);
  }
  if (off == b(trc::Reg::kDiscrete)) {
    const std::uint16_t seen_after = kept_seen(v);
    if (waiting || waiting_arms(v, seen_after) != 0) sync(sig);
    return put_discrete(v, seen_after, sig);
  }
  if (trc_load(off)) {
    sync(sig);
    const unsigned j = (off - trc::load_offset(0)) / 2u;
    preset_[j] = v;
    ref_[j] = pos_[j];
    return;
  }
  if (waiting) sync(sig);
  if (off == b(trc::Reg::kAdcMux)) start_adc(v, clk, sig);
}

// ================================================================ ADAC 5532 + F/T
std::uint16_t FtEmu::read_status(const BusClock& clk, CardSignals& sig) {
  std::uint16_t st = 0;
  const bool fault = sig.ft_fault();
  if (requested_ && !latched_ok_ && !never_ready && clk.now_ns >= ready_at_ns_ && !fault) {
    sig.ft_sample(latched_, sat_);  // the controller latches one sample per request
    latched_ok_ = true;
  }
  if (latched_ok_) st |= b(ft::StatusBit::kReady);
  if (fault) st |= b(ft::StatusBit::kFault);
  return st;
}

void FtEmu::write(std::uint16_t off, std::uint16_t v, const BusClock& clk, CardSignals& sig) {
  (void)sig;
  if (off != b(ft::Reg::kControl)) return;
  if (v & b(ft::Control::kRequest)) {
    if (!requested_) {
      requested_ = true;
      latched_ok_ = false;
      ready_at_ns_ = clk.now_ns + kLatchNs;
    }
  } else {
    requested_ = false;  // release: the controller drops ready
    latched_ok_ = false;
  }
}

// ================================================================ the bus
static_assert(kCardIds.size() == rig::kRegions.size());
namespace {
// Indices into rig::kRegions (and bits of CardBus::removed).
enum Card : int { kMio = 0, kAo, kEnc, kTrc, kFt };
static_assert(rig::kRegions[kMio].base == rig::kMioRegion.base && rig::kRegions[kAo].base == rig::kAoRegion.base &&
              rig::kRegions[kEnc].base == rig::kEncRegion.base && rig::kRegions[kTrc].base == rig::kTrcRegion.base &&
              rig::kRegions[kFt].base == rig::kFtRegion.base);
}  // namespace

// Card `card` is in its slot and decodes p (its offset in `off`). The regions do not overlap
// (rig.hpp), so at most one card decodes a port; the accessors ask the cards in the order of
// their share of the accesses.
template <int card>
inline bool CardBus::decodes(ports::Port p, std::uint16_t& off) const {
  constexpr ports::Region r = rig::kRegions[card];
  off = static_cast<std::uint16_t>(p - r.base);
  return off < r.extent && ((removed >> card) & 1u) == 0;
}

std::uint32_t card_bit(const char* id) {
  for (std::size_t i = 0; i < kCardIds.size(); ++i)
    if (std::strcmp(id, kCardIds[i]) == 0) return 1u << i;
  return 0;
}

std::uint8_t CardBus::in8(ports::Port p) {
  clock.now_ns += BusClock::kAccessNs;
  std::uint16_t off = 0;
  if (decodes<kEnc>(p, off)) return enc.read8(off, *sig_);
  if (decodes<kAo>(p, off)) return 0;
  if (decodes<kMio>(p, off)) return static_cast<std::uint8_t>(mio.read(off, clock));
  ++unmapped_;
  return 0xFF;  // nothing decodes the address (or a 16-bit card's): the ISA bus floats high
}

std::uint16_t CardBus::in16(ports::Port p) {
  clock.now_ns += BusClock::kAccessNs;
  // The AT-MIO-16's status register and FIFO first: its polls, ten or so a conversion, are most
  // of the bus's reads, and each conversion ends with a FIFO read.
  constexpr ports::Port kMioStatus = rig::kMioRegion.base + b(mio::Reg::kStatus);
  constexpr ports::Port kMioFifo = rig::kMioRegion.base + b(mio::Reg::kAdFifo);
  if (p == kMioStatus && ((removed >> kMio) & 1u) == 0) [[likely]] return mio.read(b(mio::Reg::kStatus), clock);
  if (p == kMioFifo && ((removed >> kMio) & 1u) == 0) return mio.read(b(mio::Reg::kAdFifo), clock);
  // Then the TRC004's registers (out of line, called in tail position) and the F/T card's (its status
  // register out of line, in tail position).
  std::uint16_t off = 0;
  if (decodes<kTrc>(p, off)) return trc.read(off, clock, *sig_);
  if (decodes<kFt>(p, off)) return ft.read(off, clock, *sig_);
  return in16_decoded(p);
}

__attribute__((noinline)) std::uint16_t CardBus::in16_decoded(ports::Port p) {
  std::uint16_t off = 0;
  if (decodes<kMio>(p, off)) return mio.read(off, clock);
  if (decodes<kAo>(p, off)) return ao.read(off);
  if (decodes<kEnc>(p, off)) return static_cast<std::uint16_t>(0xFF00u | enc.read8(off, *sig_));  // 8-bit card: low byte only
  ++unmapped_;
  return 0xFFFF;
}

void CardBus::out8(ports::Port p, std::uint8_t v) {
  clock.now_ns += BusClock::kAccessNs;
  std::uint16_t off = 0;
  if (decodes<kEnc>(p, off)) return enc.write8(off, v, *sig_);
  if (decodes<kAo>(p, off)) return ao.write8(off, v);
  ++unmapped_;
}

void CardBus::out16(ports::Port p, std::uint16_t v) {
  clock.now_ns += BusClock::kAccessNs;
  std::uint16_t off = 0;
  if (decodes<kMio>(p, off)) return mio.write(off, v, clock, *sig_);
  if (decodes<kAo>(p, off)) return ao.write(off, v, *sig_);
  if (decodes<kTrc>(p, off)) return trc.write(off, v, clock, *sig_);
  if (decodes<kFt>(p, off)) return ft.write(off, v, clock, *sig_);
  ++unmapped_;
}

}  // namespace exo::sim
