#include "board.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "firmware/rig/rig.hpp"

namespace exo::board {

namespace {
// The sensor's range in whole counts per axis: floor(range / resolution) (positive, so the
// truncation is the floor).
constexpr std::array<double, 6> kFtRangeCounts = [] {
  std::array<double, 6> lim{};
  for (unsigned k = 0; k < 6; ++k) lim[k] = static_cast<double>(static_cast<std::int64_t>(rig::kFtRange[k] / rig::kFtResolution[k]));
  return lim;
}();
constexpr std::array<std::int64_t, 6> kFtRangeWhole = [] {
  std::array<std::int64_t, 6> lim{};
  for (unsigned k = 0; k < 6; ++k) lim[k] = static_cast<std::int64_t>(kFtRangeCounts[k]);
  return lim;
}();
}  // namespace

void PlantSignals::ft_sample(std::array<std::int16_t, 6>& counts, std::uint16_t& saturation) {
  // The controller resolves the gauges into one resolution step per count (rig.hpp's diagonal
  // calibration), saturating at the sensor's range.
  const auto r = plant_.ft_reading();
  saturation = 0;
  for (unsigned k = 0; k < 6; ++k) {
    const double x = r[k] / rig::kFtResolution[k] + 0.5;
    const double lim = kFtRangeCounts[k];
    if (std::fabs(x) < 0x1p31) [[likely]] {
      // floor(x) and its clamp in integers (the same values: the range is whole counts).
      const auto t = static_cast<std::int64_t>(x);
      const std::int64_t c = t - static_cast<std::int64_t>(x < static_cast<double>(t));
      const std::int64_t whole = kFtRangeWhole[k];
      if (c > whole || c < -whole) {
        counts[k] = static_cast<std::int16_t>(c > 0 ? whole : -whole);
        saturation = static_cast<std::uint16_t>(saturation | (1u << k));
      } else {
        counts[k] = static_cast<std::int16_t>(c);
      }
      continue;
    }
    double c = std::floor(x);
    if (c > lim || c < -lim) {
      c = c > 0 ? lim : -lim;
      saturation = static_cast<std::uint16_t>(saturation | (1u << k));
    }
    counts[k] = static_cast<std::int16_t>(c);
  }
}

int Platform::parse_option(int argc, char** argv, int i, std::FILE* err) {
  const char* a = argv[i];
  const char* next = i + 1 < argc ? argv[i + 1] : nullptr;
  if (std::strcmp(a, "--scenario") == 0 || std::strcmp(a, "--plant-log") == 0) {
    if (!next) {
      std::fprintf(err, "sim: %s needs a file name\n", a);
      return -1;
    }
    (a[2] == 's' ? scenario_path_ : plant_log_path_) = next;
    return 2;
  }
  if (std::strcmp(a, "--remove-card") == 0) {
    const std::uint32_t bit = next ? sim::card_bit(next) : 0;
    if (bit == 0) {
      std::fprintf(err, "sim: --remove-card needs a card: at_mio16, at_ao10, tech80_5312b, trc004 or adac5532_ft\n");
      return -1;
    }
    removed_cards_ |= bit;
    return 2;
  }
  if (std::strcmp(a, "--seed") == 0) {
    char* end = nullptr;
    errno = 0;
    const unsigned long long v = next ? std::strtoull(next, &end, 10) : 0;
    if (!next || errno != 0 || *end != '\0' || next[0] == '-') {
      std::fprintf(err, "sim: --seed needs a non-negative integer\n");
      return -1;
    }
    seed_ = v;
    seed_given_ = true;
    return 2;
  }
  return 0;
}

void Platform::print_usage(std::FILE* out) {
  std::fprintf(out,
               "sim board options:\n"
               "  --scenario FILE     scenario (TOML, docs/sim.md): scene, duration, plant, intents, faults\n"
               "  --seed N            noise seed (overrides the scenario's)\n"
               "  --remove-card NAME  take a card out of its slot (repeatable; adds to the scenario's removed_cards)\n"
               "  --plant-log FILE    write the plant's truth as CSV (rate and columns: the scenario)\n");
}

Status Platform::open(std::FILE* err) {
  if (scenario_path_) {
    sim::ScenarioError e;
    if (!sim::load_scenario(scenario_path_, plant_, sc_, e)) {
      std::fprintf(err, "sim: scenario refused: %s\n", e.message.data());
      return Status::kBadArgument;
    }
  }
  if (seed_given_) sc_.seed = seed_;
  plant_.reset(sc_.seed);
  bus_.removed = sc_.removed_cards | removed_cards_;
  bus_.trc.calibrated_at_power_up = sc_.puma_calibrated;
  bus_.trc.power_up();
  signals_.arm_switch = sc_.puma_arm_switch;
  step_ns_ = static_cast<std::uint64_t>(std::llround(plant_.p.step_s * 1e9));
  const double per_row = 1.0 / (sc_.log_rate_hz * plant_.p.step_s);
  log_every_ = per_row < 1.0 ? 1 : static_cast<std::uint64_t>(std::llround(per_row));
  to_log_ = log_every_;
  max_catch_up_ = 100'000'000 / step_ns_;
  if (plant_log_path_ && !log_.open(plant_log_path_, sc_.log_groups, err)) return Status::kIoError;
  started_ = false;
  steps_ = skips_ = 0;
  apply_faults_to_cards();
  return Status::kOk;
}

void Platform::apply_faults_to_cards() {
  const sim::ActiveFaults& a = plant_.active;
  bus_.mio.stuck = a.has(sim::InjectedFault::kAdcNoConvert);
  bus_.ao.ignored_mask = a.ao_ignored_mask;
  bus_.trc.ignored_mask = a.trc_ignored_mask;
  bus_.ft.never_ready = a.has(sim::InjectedFault::kFtStuck) && a.ft_no_ready;
  const bool arm_switch = sc_.puma_arm_switch && !a.has(sim::InjectedFault::kArmPowerLoss);
  if (arm_switch != signals_.arm_switch) signals_.set_arm_switch(arm_switch);
}

void Platform::on_tick(std::uint64_t now_ns) {
  if (!started_) {
    started_ = true;
    t0_ns_ = now_ns;
    plant_ns_ = 0;
    if (log_.is_open()) log_.push(plant_);  // the start state
  }
  const std::uint64_t target = now_ns - t0_ns_;
  if (plant_ns_ + step_ns_ <= target) {
    // The whole steps due, counted once. Real-time runs may arrive late: catch up at most
    // 100 ms, then jump (counted).
    std::uint64_t due = (target - plant_ns_) / step_ns_;
    const bool jump = due > max_catch_up_;
    if (jump) due = max_catch_up_;
    // In runs of steps up to the next log row (every log_every_-th step since open()).
    for (std::uint64_t left = due; left > 0;) {
      const std::uint64_t run = left < to_log_ ? left : to_log_;
      plant_.steps(run);
      left -= run;
      if ((to_log_ -= run) == 0) {
        to_log_ = log_every_;
        log_.push(plant_);
      }
    }
    steps_ += due;
    plant_ns_ += due * step_ns_;
    if (jump) {
      plant_ns_ = target;
      ++skips_;
    }
  }
  apply_faults_to_cards();
  if (bus_.clock.now_ns < now_ns) bus_.clock.now_ns = now_ns;
}

void Platform::idle(std::uint64_t ns_left) {
  (void)ns_left;  // a row costs a few us; the ring is drained in bounded chunks
  log_.drain(64);
}

void Platform::close() {
  log_.close();
}

}  // namespace exo::board
