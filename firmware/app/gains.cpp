#include "firmware/app/gains.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>

#include "firmware/control/exo.hpp"
#include "firmware/control/puma_control.hpp"

namespace exo::app {
namespace {

struct GainInfo {
  const char* name;
  const char* unit;
};
constexpr std::array<GainInfo, static_cast<unsigned>(Gain::kCount)> kInfo{{
    {"exo.kp1", "N m/m"},
    {"exo.kp2", "N m/m"},
    {"puma.kp", "1/s^2"},
    {"puma.kv", "1/s"},
}};

// The defaults are the controllers' own (one place for each number).
double default_of(Gain g) {
  const control::ExoTrackingParams exo{};
  const control::puma::CtConfig ct{};
  switch (g) {
    case Gain::kExoKp1: return exo.kp_nm_per_m[0];
    case Gain::kExoKp2: return exo.kp_nm_per_m[1];
    case Gain::kPumaKp: return ct.kp_per_s2[0];
    case Gain::kPumaKv: return ct.kv_per_s[0];
    case Gain::kCount: break;
  }
  return 0.0;
}

}  // namespace

bool parse_gain(const char* spec, GainOverrides& g) {
  if (!spec) return false;
  const char* eq = std::strchr(spec, '=');
  if (!eq) return false;
  for (unsigned i = 0; i < kInfo.size(); ++i) {
    const std::size_t n = std::strlen(kInfo[i].name);
    if (static_cast<std::size_t>(eq - spec) != n || std::strncmp(spec, kInfo[i].name, n) != 0) continue;
    char* end = nullptr;
    const double v = std::strtod(eq + 1, &end);
    if (end == eq + 1 || *end != '\0' || !std::isfinite(v) || !(v > 0.0) || v > default_of(static_cast<Gain>(i)))
      return false;
    g.value[i] = v;
    g.set[i] = true;
    return true;
  }
  return false;
}

void print_gains(std::FILE* out) {
  for (unsigned i = 0; i < kInfo.size(); ++i)
    std::fprintf(out, "                      %-8s default %g %s\n", kInfo[i].name, default_of(static_cast<Gain>(i)),
                 kInfo[i].unit);
}

void apply_gains(const GainOverrides& g, control::ExoTrackingParams& exo, control::puma::CtConfig& ct, std::FILE* log) {
  for (unsigned i = 0; i < kInfo.size(); ++i) {
    if (!g.set[i]) continue;
    const double v = g.value[i];
    switch (static_cast<Gain>(i)) {
      case Gain::kExoKp1: exo.kp_nm_per_m[0] = v; break;
      case Gain::kExoKp2: exo.kp_nm_per_m[1] = v; break;
      case Gain::kPumaKp: ct.kp_per_s2.setConstant(v); break;
      case Gain::kPumaKv: ct.kv_per_s.setConstant(v); break;
      case Gain::kCount: break;
    }
    if (log)
      std::fprintf(log, "exohaptics: --gain %s = %g %s (default %g)\n", kInfo[i].name, v, kInfo[i].unit,
                   default_of(static_cast<Gain>(i)));
  }
}

}  // namespace exo::app
