// --gain NAME=VALUE: lowers one of the firmware's controller gains for a run. On the rig a first
// bring-up starts soft; on the sim board it is how `make experiments` shows a figure failing when
// a gain moves (tests/integration/experiments.py). Only lowering is allowed (0 < VALUE <= the
// default): the stability admission's arm model (docs/control.md) assumes the PUMA's default
// servo gains, and a softer servo passes less of the hand's force through per period.
#pragma once
#include <array>
#include <cstdio>

namespace exo::control {
struct ExoTrackingParams;
namespace puma {
struct CtConfig;
}
}  // namespace exo::control

namespace exo::app {

enum class Gain : unsigned {
  kExoKp1,  // exoskeleton tracking, proximal joint: torque per metre of PSD error [N m/m]
  kExoKp2,  // the same, distal joint
  kPumaKp,  // computed torque's outer loop (eq. 3.2), every joint [1/s^2]
  kPumaKv,  // the same, velocity gain [1/s]
  kCount
};

struct GainOverrides {
  std::array<double, static_cast<unsigned>(Gain::kCount)> value{};
  std::array<bool, static_cast<unsigned>(Gain::kCount)> set{};
  bool any() const {
    for (bool s : set)
      if (s) return true;
    return false;
  }
};

// "NAME=VALUE" with a known name and 0 < VALUE <= the gain's default; false otherwise.
bool parse_gain(const char* spec, GainOverrides& g);
// The names, units and defaults, one line each (the image's --help).
void print_gains(std::FILE* out);
// Applies the overrides to the controllers' configurations (init) and says so on `log`.
void apply_gains(const GainOverrides& g, control::ExoTrackingParams& exo, control::puma::CtConfig& ct, std::FILE* log);

}  // namespace exo::app
