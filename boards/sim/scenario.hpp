// Scenario files (TOML): what one sim run does. Format: docs/sim.md. Parsed once at open()
// (the TOML library allocates; nothing here runs inside a tick). Every error names the file,
// the line and column, and the field.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>

#include "boards/sim/plant/plant.hpp"

namespace exo::sim {

// Column groups of the plant log.
enum class LogGroup : std::uint8_t { kFinger = 0, kCoil, kPsd, kExo, kPuma, kFt, kFaults, kCount };
inline constexpr std::uint32_t kAllLogGroups = (1u << static_cast<unsigned>(LogGroup::kCount)) - 1u;

// [expect]: what a run of the scenario must show (docs/sim.md; enforced on the image by
// tests/integration/scenarios_expect.py). Parsed and checked here so that a wrong expectation is
// refused with file:line:field like every other field; the image itself does not act on it.
enum class ExpectStat : std::uint8_t {
  kFinal = 0, kMax, kMin, kAbsMax, kMean, kRms, kStd, kP2p, kFirstTime, kContacts, kTMax, kTMin, kCount
};
enum class ExpectLog : std::uint8_t { kTelemetry = 0, kPlant = 1 };

struct ExpectFigure {
  ExpectLog log = ExpectLog::kTelemetry;
  std::array<char, 40> column{};
  ExpectStat stat = ExpectStat::kFinal;
  double from_s = 0.0, to_s = 1e9;      // the window [from_s, to_s]
  double threshold = 0.0;               // first_time, contacts: |x| > threshold
  double min_s = 0.0;                   // contacts: the shortest that counts
  double scale = 1.0;                   // x = scale * the column ...
  std::uint8_t derivative = 0;          // ... differentiated this many times in time (0..2)
  double smooth_s = 0.0;                // ... then its centred moving mean over this span (0: none)
  double at_least = -1e300, at_most = 1e300;  // value +- tol is stored as these bounds
  double dissertation = 0.0;            // the dissertation's figure for it (0: none given)
  bool has_dissertation = false;
};

struct Expect {
  static constexpr std::size_t kMaxFigures = 16;
  bool present = false;
  std::uint8_t state = 0;        // the supervisor's end state: 0 INIT, 1 READY, 2 ACTIVE, 3 SAFE_STOP
  std::uint32_t fault_bits = 0;  // the latched faults at the end, exactly (firmware/core/fault.hpp)
  std::uint8_t figure_count = 0;
  std::array<ExpectFigure, kMaxFigures> figures{};
};

struct Scenario {
  std::array<char, 64> name{};
  std::array<char, 256> scene{};  // scene file path ("" = none)
  double duration_s = 0.0;        // 0 = the image's --duration
  // The scripted operator's start (what `hapticctl nmt start` does): READY -> ACTIVE at this
  // time, for runs without a host. < 0 (absent): the image waits for the host, as on the rig.
  double start_s = -1.0;
  std::uint64_t seed = 1;
  // Cards taken out of their slots before power-up (bits of sim::kCardIds): the image's init
  // must name the missing card and exit with its init-failure code.
  std::uint32_t removed_cards = 0;
  // [host]: a host the sim emulates on the link when the image has no --link: its CiA 301
  // heartbeat (node 127, operational) every host_heartbeat_ms of the run's clock, from the start.
  // 0 (no [host]): no host, the link idle.
  std::uint32_t host_heartbeat_ms = 0;
  bool puma_calibrated = true;    // TRC004 reports a calibrated arm at power-up
  bool puma_arm_switch = true;    // the arm's own power switch
  double log_rate_hz = 100.0;     // plant log rows per second
  std::uint32_t log_groups = kAllLogGroups;
  Expect expect{};
};

struct ScenarioError {
  std::array<char, 320> message{};  // "<file>:<line>:<col>: <field>: <what>"
};

// Parses the scenario text into `sc` and applies its overrides, intents and faults to `plant`
// (which should hold the defaults). Returns false with `err` filled on the first error.
bool parse_scenario(const char* text, std::size_t len, const char* source_name, Plant& plant, Scenario& sc,
                    ScenarioError& err);
// Reads and parses a file. A relative scene path in it is taken from the file's folder (stored
// as that folder joined with the path), so a scenario runs from any working directory.
bool load_scenario(const char* path, Plant& plant, Scenario& sc, ScenarioError& err);

}  // namespace exo::sim
