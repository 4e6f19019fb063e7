// sim board: the same rig, every card emulated at register level over a physics plant.
// The app sees exactly the interface of boards/isu_haptic/board.hpp (plus the generic
// accessors both boards have: default_scene, default_duration_s, link_up, scripted_host_ms, idle).
#pragma once
#include <cstdint>
#include <cstdio>

#include "boards/sim/emu/cards.hpp"
#include "boards/sim/plant/plant.hpp"
#include "boards/sim/plant_log.hpp"
#include "boards/sim/scenario.hpp"
#include "firmware/core/status.hpp"
#include "firmware/ports/port_io.hpp"

namespace exo::board {

inline constexpr const char* kName = "sim";
// Board traits the app decides on (never the name): the cards drive a simulated plant, nobody
// wears the exoskeleton.
inline constexpr bool kSimulatedPlant = true;

// The cards' connectors wired to the plant, through the rig's scale factors.
class PlantSignals final : public sim::CardSignals {
 public:
  explicit PlantSignals(sim::Plant* p) : plant_(*p) {}
  bool arm_switch = true;

  double mio_volts(unsigned ch) override { return plant_.mio_volts(ch); }
  std::int64_t enc_edges(unsigned ch) override { return plant_.exo_encoder_edges(ch); }
  std::int64_t puma_counts(unsigned j) override { return plant_.puma_encoder_counts(j); }
  void puma_counts_all(std::array<std::int64_t, 6>& counts) override { plant_.puma_encoder_counts_all(counts); }
  // Channels 0-5: the joints' pots (rig.hpp); 6, 7 wired to nothing [A].
  double trc_adc_volts(unsigned ch) override { return ch < 6 ? plant_.puma_pot_volts(ch) : 0.0; }
  bool arm_power_switch() override { return arm_switch; }
  void ft_sample(std::array<std::int16_t, 6>& counts, std::uint16_t& saturation) override;
  bool ft_fault() override { return false; }
  void on_ao(unsigned ch, double volts) override { plant_.set_ao_volts(ch, volts); }
  void on_puma_dac(unsigned j, std::uint16_t code) override { plant_.set_puma_dac(j, code); }
  void on_arm_power_enable(bool on) override { enable_ = on; plant_.set_arm_power(on && arm_switch); }
  // The arm's own switch (the scenario's puma.arm_switch, an injected arm_power_loss): off
  // drops the power whatever the enable says, on restores it if the enable is still set.
  void set_arm_switch(bool on) {
    arm_switch = on;
    plant_.set_arm_power(enable_ && arm_switch);
  }

 private:
  sim::Plant& plant_;
  bool enable_ = false;
};

class Platform {
 public:
  Platform() : signals_(&plant_), bus_(signals_) {}
  Platform(const Platform&) = delete;
  Platform& operator=(const Platform&) = delete;

  // --scenario FILE, --seed N, --plant-log FILE, --remove-card NAME.
  int parse_option(int argc, char** argv, int i, std::FILE* err);
  static void print_usage(std::FILE* out);
  // Loads the scenario (refused with file, line and field), resets the plant, opens the log.
  Status open(std::FILE* err);
  ports::PortIo& io() { return bus_; }
  // Advances the plant to now_ns in steps of plant.p.step_s with the DAC outputs held
  // (zero-order hold); the first call sets the time origin.
  void on_tick(std::uint64_t now_ns);
  // The time the PUMA's joints were sampled, on the scheduling clock, for a read at read_now_ns:
  // the emulated TRC004 shows the arm's state of its last step (every arm_step_s), so that
  // step's time (the wake time itself in lockstep, deterministic), not the time of the read.
  std::uint64_t puma_sample_ns(std::uint64_t read_now_ns) const {
    (void)read_now_ns;
    return t0_ns_ + plant_ns_ - static_cast<std::uint64_t>(plant_.steps_since_arm_step()) * step_ns_;
  }
  // The time the exoskeleton's encoders were sampled, for a read at read_now_ns: the plant shows
  // the state of its last step (on_tick steps whole steps up to the wake and keeps the rest), so
  // that step's time (the wake itself in lockstep; on the RT clock up to one plant step earlier).
  std::uint64_t exo_sample_ns(std::uint64_t read_now_ns) const {
    (void)read_now_ns;
    return t0_ns_ + plant_ns_;
  }
  void close();

  // Generic accessors (isu_haptic: nullptr, 0, true, no-op).
  const char* default_scene() const { return sc_.scene[0] ? sc_.scene.data() : nullptr; }
  double default_duration_s() const { return sc_.duration_s; }
  bool link_up() const { return !plant_.active.has(sim::InjectedFault::kLinkSilence); }
  // The scenario's emulated host ([host]): its heartbeat period, 0 for none.
  std::uint32_t scripted_host_ms() const { return sc_.host_heartbeat_ms; }
  // The scenario's scripted operator: true once, at the first tick at or after its start_s.
  bool operator_start_due(double t_s) {
    if (start_done_ || sc_.start_s < 0 || t_s < sc_.start_s) return false;
    start_done_ = true;
    return true;
  }
  // Background work after the tick's tasks: writes the plant log.
  void idle(std::uint64_t ns_left);

  // For the sim's own tests and benchmarks.
  sim::Plant& plant() { return plant_; }
  sim::CardBus& bus() { return bus_; }
  const sim::Scenario& scenario() const { return sc_; }
  std::uint64_t plant_steps() const { return steps_; }
  std::uint64_t catch_up_skips() const { return skips_; }
  void set_scenario_path(const char* p) { scenario_path_ = p; }
  void set_plant_log_path(const char* p) { plant_log_path_ = p; }

 private:
  void apply_faults_to_cards();

  sim::Plant plant_{};
  PlantSignals signals_;
  sim::CardBus bus_;
  sim::Scenario sc_{};
  sim::PlantLog log_{};
  const char* scenario_path_ = nullptr;
  const char* plant_log_path_ = nullptr;
  std::uint32_t removed_cards_ = 0;  // --remove-card
  bool seed_given_ = false;
  std::uint64_t seed_ = 1;
  bool started_ = false;
  bool start_done_ = false;  // the scripted operator start was given
  std::uint64_t t0_ns_ = 0, plant_ns_ = 0, step_ns_ = 100'000;
  std::uint64_t steps_ = 0, skips_ = 0;
  std::uint64_t log_every_ = 100;
  std::uint64_t to_log_ = 100;          // plant steps to the next log row
  std::uint64_t max_catch_up_ = 1'000;  // plant steps in 100 ms
  std::uint32_t injected_reported_ = 0;
};

}  // namespace exo::board
