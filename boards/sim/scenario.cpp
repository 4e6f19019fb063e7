// The one translation unit of the sim board that includes toml++ (header-only, no exceptions).
#define TOML_HEADER_ONLY 1
#define TOML_EXCEPTIONS 0
#include <toml++/toml.h>

#include "boards/sim/scenario.hpp"

#include "boards/sim/emu/cards.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>

#include "firmware/core/fault.hpp"
#include "firmware/core/text_file.hpp"

namespace exo::sim {
namespace {

// Named plant parameters a scenario may override: a double array of n values, or a bool.
struct Param {
  const char* name;
  double* d;
  unsigned n;
  bool* b;
  bool broadcast = false;  // an array parameter that also takes one number for every element
};

template <std::size_t N>
Param arr(const char* name, std::array<double, N>& a) {
  return {name, a.data(), static_cast<unsigned>(N), nullptr};
}
Param num(const char* name, double& v) { return {name, &v, 1, nullptr}; }
Param flag(const char* name, bool& v) { return {name, nullptr, 0, &v}; }
Param axes(const char* name, std::array<double, 3>& a) { return {name, a.data(), 3, nullptr, true}; }

class Parser {
 public:
  Parser(const char* src, Plant& p, Scenario& s, ScenarioError& e) : src_(src), plant_(p), sc_(s), err_(e) {}

  bool fail(const toml::source_region& where, const std::string& field, const char* what) {
    std::snprintf(err_.message.data(), err_.message.size(), "%s:%u:%u: %s: %s", src_, where.begin.line,
                  where.begin.column, field.c_str(), what);
    return false;
  }

  bool number(const toml::node& n, const std::string& field, double& out) {
    if (auto v = n.value<double>()) {
      out = *v;
      return true;
    }
    return fail(n.source(), field, "expected a number");
  }

  bool numbers(const toml::node& n, const std::string& field, double* out, unsigned count) {
    if (count == 1) return number(n, field, out[0]);
    const toml::array* a = n.as_array();
    if (!a || a->size() != count) {
      char what[64];
      std::snprintf(what, sizeof what, "expected an array of %u numbers", count);
      return fail(n.source(), field, what);
    }
    for (unsigned i = 0; i < count; ++i)
      if (!number(*a->get(i), field + "[" + std::to_string(i) + "]", out[i])) return false;
    return true;
  }

  bool string(const toml::node& n, const std::string& field, std::string& out) {
    if (auto v = n.value<std::string>()) {
      out = *v;
      return true;
    }
    return fail(n.source(), field, "expected a string");
  }

  bool positive(const toml::node& n, const std::string& field, double v) {
    return v > 0 ? true : fail(n.source(), field, "must be > 0");
  }

  bool run(const toml::table& root) {
    for (auto&& [k, v] : root) {
      const std::string key(k.str());
      bool ok = true;
      if (key == "scenario") ok = section_scenario(v);
      else if (key == "plant") ok = section_plant(v);
      else if (key == "intent") ok = section_intent(v);
      else if (key == "fault") ok = section_faults(v);
      else if (key == "telemetry") ok = section_telemetry(v);
      else if (key == "expect") ok = section_expect(v);
      else if (key == "host") ok = section_host(v);
      else ok = fail(v.source(), key, "unknown section (scenario, plant, intent, fault, telemetry, host, expect)");
      if (!ok) return false;
    }
    return true;
  }

 private:
  const toml::table* table(const toml::node& n, const std::string& field) {
    const toml::table* t = n.as_table();
    if (!t) fail(n.source(), field, "expected a table");
    return t;
  }

  bool section_scenario(const toml::node& n) {
    const toml::table* t = table(n, "scenario");
    if (!t) return false;
    for (auto&& [k, v] : *t) {
      const std::string f = "scenario." + std::string(k.str());
      std::string s;
      double d = 0;
      if (k.str() == "name") {
        if (!string(v, f, s)) return false;
        std::snprintf(sc_.name.data(), sc_.name.size(), "%s", s.c_str());
      } else if (k.str() == "scene") {
        if (!string(v, f, s)) return false;
        if (s.size() >= sc_.scene.size()) return fail(v.source(), f, "path too long");
        std::snprintf(sc_.scene.data(), sc_.scene.size(), "%s", s.c_str());
      } else if (k.str() == "duration_s") {
        if (!number(v, f, d) || !positive(v, f, d)) return false;
        if (d > 1e6) return fail(v.source(), f, "must be <= 1e6 s");
        sc_.duration_s = d;
      } else if (k.str() == "start_s") {
        if (!number(v, f, d)) return false;
        if (d < 0 || d > 1e6) return fail(v.source(), f, "must be between 0 and 1e6 s");
        sc_.start_s = d;
      } else if (k.str() == "seed") {
        const auto i = v.value<std::int64_t>();
        if (!i || *i < 0) return fail(v.source(), f, "expected an integer >= 0");
        sc_.seed = static_cast<std::uint64_t>(*i);
      } else if (k.str() == "removed_cards") {
        const toml::array* a = v.as_array();
        if (!a) return fail(v.source(), f, "expected an array of card names");
        for (std::size_t i = 0; i < a->size(); ++i) {
          const std::string fi = f + "[" + std::to_string(i) + "]";
          if (!string(*a->get(i), fi, s)) return false;
          const std::uint32_t bit = card_bit(s.c_str());
          if (bit == 0) return fail(a->get(i)->source(), fi, "unknown card (at_mio16, at_ao10, tech80_5312b, trc004, adac5532_ft)");
          sc_.removed_cards |= bit;
        }
      } else {
        return fail(v.source(), f, "unknown field (name, scene, duration_s, start_s, seed, removed_cards)");
      }
    }
    return true;
  }

  bool section_plant(const toml::node& n) {
    const toml::table* t = table(n, "plant");
    if (!t) return false;
    Plant& p = plant_;
    ExoGeometry& g = p.exo.p.geom;
    double bias_every = static_cast<double>(p.puma.p.bias_every);  // a whole number, checked below
    const Param params[] = {
        num("plant.step_s", p.p.step_s), num("plant.arm_step_s", p.p.arm_step_s),
        num("plant.coil_radius_m", p.p.coil_radius_m),
        num("plant.distal_radius_m", p.p.distal_radius_m), num("plant.ft_noise_counts", p.p.ft_noise_counts),
        num("plant.monitor_noise_v", p.p.monitor_noise_v), num("plant.tremor_force_n", p.p.tremor_force_n),
        num("plant.tremor_hz", p.p.tremor_hz),
        num("finger.mass_kg", p.finger.p.mass_kg), num("finger.damping_nspm", p.finger.p.damping_nspm),
        num("finger.stiffness_npm", p.finger.p.stiffness_npm), num("finger.range_m", p.finger.p.range_m),
        num("distal.mass_kg", p.distal.p.mass_kg), num("distal.damping_nspm", p.distal.p.damping_nspm),
        num("distal.stiffness_npm", p.distal.p.stiffness_npm), num("distal.range_m", p.distal.p.range_m),
        num("coil.turns", p.coil.p.turns), num("coil.length_in_field_m", p.coil.p.length_in_field_m),
        num("coil.field_t", p.coil.p.field_t), num("coil.fields", p.coil.p.fields),
        num("coil.current_limit_a", p.coil.p.current_limit_a), num("coil.resistance_ohm", p.coil.p.resistance_ohm),
        num("coil.inductance_h", p.coil.p.inductance_h), num("coil.field_halfwidth_m", p.coil.p.field_halfwidth_m),
        num("coil.field_falloff_m", p.coil.p.field_falloff_m),
        num("coil.thermal_capacity_j_per_k", p.coil.p.thermal_capacity_j_per_k),
        num("coil.thermal_resistance_k_per_w", p.coil.p.thermal_resistance_k_per_w), num("coil.ambient_c", p.coil.p.ambient_c),
        num("psd.volts_per_m", p.psd[0].p.volts_per_m), num("psd.range_m", p.psd[0].p.range_m),
        num("psd.rail_v", p.psd[0].p.rail_v), num("psd.noise_v_rms", p.psd[0].p.noise_v_rms),
        num("exo.link1_mass_kg", g.link1_mass_kg), num("exo.link2_mass_kg", g.link2_mass_kg),
        arr("exo.link_inertia_kgm2", p.exo.p.link_inertia_kgm2),
        arr("exo.gear_ratio", p.exo.p.gear_ratio), arr("exo.rotor_inertia_kgm2", p.exo.p.rotor_inertia_kgm2),
        arr("exo.torque_const_nm_per_a", p.exo.p.torque_const_nm_per_a), arr("exo.winding_ohm", p.exo.p.winding_ohm),
        arr("exo.amp_gain_v_per_v", p.exo.p.amp_gain_v_per_v), arr("exo.current_limit_a", p.exo.p.current_limit_a),
        arr("exo.viscous_nms", p.exo.p.viscous_nms), num("exo.gravity_mps2", g.gravity_mps2),
        num("exo.a_m", g.a_m), num("exo.b_m", g.b_m), num("exo.c_m", g.c_m), num("exo.d_m", g.d_m), num("exo.e_m", g.e_m),
        num("exo.f_m", g.f_m), num("exo.g_m", g.g_m), num("exo.h_m", g.h_m), num("exo.j_m", g.j_m), num("exo.k_m", g.k_m),
        num("exo.l_m", g.l_m), num("exo.m_m", g.m_m), num("exo.phi1_rad", g.phi1_rad), num("exo.phi2_rad", g.phi2_rad),
        arr("puma.q0_rad", p.puma.s.q_rad), arr("puma.torque_limit_nm", p.puma.p.torque_limit_nm),
        arr("puma.viscous_motor_nms", p.puma.p.viscous_motor_nms), num("puma.gravity_mps2", p.puma.p.gravity_mps2),
        num("puma.coulomb_smoothing_radps", p.puma.p.coulomb_smoothing_radps), flag("puma.friction", p.puma.p.friction),
        flag("puma.motor_inertia", p.puma.p.motor_inertia), num("puma.mass_hold_rad", p.puma.p.mass_hold_rad),
        num("puma.bias_every", bias_every), flag("puma.calibrated", sc_.puma_calibrated),
        flag("puma.arm_switch", sc_.puma_arm_switch),
        axes("hand.stiffness_npm", p.hand.stiffness_npm), axes("hand.damping_nspm", p.hand.damping_nspm),
        axes("hand.mass_kg", p.hand.mass_kg),
    };
    for (auto&& [k, v] : *t) {
      const std::string key(k.str());
      if (const toml::table* sub = v.as_table()) {
        for (auto&& [k2, v2] : *sub)
          if (!assign(params, std::size(params), key + "." + std::string(k2.str()), v2)) return false;
      } else if (!assign(params, std::size(params), "plant." + key, v)) {
        return false;
      }
    }
    p.psd[1].p = p.psd[0].p;
    // Values whose sign or size the physics needs.
    const toml::node& where = n;
    if (!(p.p.step_s >= 1e-6 && p.p.step_s <= 1e-4)) return fail(where.source(), "plant.step_s", "must be 1e-6 .. 1e-4 s (10 kHz or more)");
    {
      const double per_arm = p.p.arm_step_s / p.p.step_s;
      if (!(p.p.arm_step_s <= 1e-3 && per_arm >= 1.0 - 1e-9 && std::fabs(per_arm - std::round(per_arm)) < 1e-6))
        return fail(where.source(), "plant.arm_step_s", "must be a whole number of plant.step_s, at most 1e-3 s");
    }
    if (!(p.puma.p.mass_hold_rad >= 0 && p.puma.p.mass_hold_rad <= 0.01))
      return fail(where.source(), "puma.mass_hold_rad", "must be 0 .. 0.01 rad");
    if (!(bias_every >= 1 && bias_every <= 10 && bias_every == std::round(bias_every)))
      return fail(where.source(), "puma.bias_every", "must be a whole number 1 .. 10");
    p.puma.p.bias_every = static_cast<unsigned>(bias_every);
    if (!(p.finger.p.mass_kg > 0) || !(p.distal.p.mass_kg > 0)) return fail(where.source(), "finger.mass_kg", "must be > 0");
    for (unsigned i = 0; i < 3; ++i)
      if (!(p.hand.mass_kg[i] >= 0 && p.hand.mass_kg[i] <= 10) || !(p.hand.stiffness_npm[i] >= 0) ||
          !(p.hand.damping_nspm[i] >= 0))
        return fail(where.source(), "hand", "mass 0 .. 10 kg, stiffness and damping >= 0");
    if (!(p.coil.p.resistance_ohm > 0) || !(p.coil.p.thermal_capacity_j_per_k > 0)) return fail(where.source(), "coil", "resistance and thermal capacity must be > 0");
    for (unsigned i = 0; i < 2; ++i)
      if (!(p.exo.p.winding_ohm[i] > 0) || !(p.exo.joint_inertia(i) > 0)) return fail(where.source(), "exo", "winding resistance and inertia must be > 0");
    return true;
  }

  bool assign(const Param* params, std::size_t count, const std::string& name, const toml::node& v) {
    for (std::size_t i = 0; i < count; ++i) {
      if (name != params[i].name) continue;
      if (params[i].b) {
        const auto b = v.value<bool>();
        if (!b) return fail(v.source(), name, "expected true or false");
        *params[i].b = *b;
        return true;
      }
      double tmp[6];
      if (params[i].broadcast && !v.is_array()) {
        if (!number(v, name, tmp[0])) return false;
        for (unsigned j = 1; j < params[i].n; ++j) tmp[j] = tmp[0];
      } else if (!numbers(v, name, tmp, params[i].n)) {
        return false;
      }
      for (unsigned j = 0; j < params[i].n; ++j) params[i].d[j] = tmp[j];
      return true;
    }
    return fail(v.source(), name, "unknown plant parameter");
  }

  template <std::size_t Dim>
  bool keys(const toml::node& n, const std::string& f, IntentScript<Dim>& script, bool allow_force) {
    const toml::array* a = n.as_array();
    if (!a) return fail(n.source(), f, "expected [[...]] entries (an array of tables)");
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node& e = *a->get(i);
      const std::string fi = f + "[" + std::to_string(i) + "]";
      const toml::table* t = table(e, fi);
      if (!t) return false;
      IntentKey<Dim> key{};
      bool have_t = false, have_v = false;
      for (auto&& [k, v] : *t) {
        const std::string fk = fi + "." + std::string(k.str());
        if (k.str() == "t_s") {
          if (!number(v, fk, key.t_s)) return false;
          if (key.t_s < 0) return fail(v.source(), fk, "must be >= 0");
          have_t = true;
        } else if (k.str() == "pos_m" || (allow_force && k.str() == "force_n")) {
          if (have_v) return fail(v.source(), fk, "give either pos_m or force_n");
          if (!numbers(v, fk, key.value.data(), Dim)) return false;
          key.force_mode = k.str() == "force_n";
          have_v = true;
        } else {
          return fail(v.source(), fk, allow_force ? "unknown field (t_s, pos_m, force_n)" : "unknown field (t_s, pos_m)");
        }
      }
      if (!have_t) return fail(e.source(), fi + ".t_s", "missing");
      if (!have_v) return fail(e.source(), fi + ".pos_m", "missing");
      if (script.size() == script.kCapacity) return fail(e.source(), fi, "too many keyframes");
      if (!script.add(key)) return fail(e.source(), fi + ".t_s", "keyframe times must not decrease");
    }
    return true;
  }

  template <std::size_t Dim>
  bool sine(const toml::node& n, const std::string& f, IntentScript<Dim>& script) {
    const toml::table* t = table(n, f);
    if (!t) return false;
    std::array<double, Dim> amp{};
    double hz = 0, t0 = 0;
    for (auto&& [k, v] : *t) {
      const std::string fk = f + "." + std::string(k.str());
      if (k.str() == "amp_m") {
        if (!numbers(v, fk, amp.data(), Dim)) return false;
      } else if (k.str() == "freq_hz") {
        if (!number(v, fk, hz) || !positive(v, fk, hz)) return false;
      } else if (k.str() == "t0_s") {
        if (!number(v, fk, t0)) return false;
      } else {
        return fail(v.source(), fk, "unknown field (amp_m, freq_hz, t0_s)");
      }
    }
    script.set_sine(amp, hz, t0);
    return true;
  }

  bool section_intent(const toml::node& n) {
    const toml::table* t = table(n, "intent");
    if (!t) return false;
    for (auto&& [k, v] : *t) {
      const std::string f = "intent." + std::string(k.str());
      bool ok;
      if (k.str() == "finger") ok = keys(v, f, plant_.finger_intent, true);
      else if (k.str() == "distal") ok = keys(v, f, plant_.distal_intent, true);
      else if (k.str() == "hand") ok = keys(v, f, plant_.hand_intent, false);
      else if (k.str() == "finger_sine") ok = sine(v, f, plant_.finger_intent);
      else if (k.str() == "distal_sine") ok = sine(v, f, plant_.distal_intent);
      else if (k.str() == "hand_sine") ok = sine(v, f, plant_.hand_intent);
      else ok = fail(v.source(), f, "unknown intent (finger, distal, hand, finger_sine, distal_sine, hand_sine)");
      if (!ok) return false;
    }
    return true;
  }

  bool section_faults(const toml::node& n) {
    const toml::array* a = n.as_array();
    if (!a) return fail(n.source(), "fault", "expected [[fault]] entries");
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node& e = *a->get(i);
      const std::string fi = "fault[" + std::to_string(i) + "]";
      const toml::table* t = table(e, fi);
      if (!t) return false;
      if (plant_.fault_count == Plant::kMaxFaults) return fail(e.source(), fi, "too many faults");
      FaultSpec f{};
      bool have_kind = false, have_t = false, have_card = false;
      for (auto&& [k, v] : *t) {
        const std::string fk = fi + "." + std::string(k.str());
        std::string s;
        double d = 0;
        if (k.str() == "kind") {
          if (!string(v, fk, s)) return false;
          for (unsigned j = 0; j < static_cast<unsigned>(InjectedFault::kCount); ++j)
            if (s == to_string(static_cast<InjectedFault>(j))) f.kind = static_cast<InjectedFault>(j);
          if (f.kind == InjectedFault::kCount) {
            std::string known = "unknown kind (";  // the names to_string gives, in their order
            for (unsigned j = 0; j < static_cast<unsigned>(InjectedFault::kCount); ++j)
              known += std::string(j ? ", " : "") + to_string(static_cast<InjectedFault>(j));
            return fail(v.source(), fk, (known + ")").c_str());
          }
          have_kind = true;
        } else if (k.str() == "t_s") {
          if (!number(v, fk, f.t_s)) return false;
          if (f.t_s < 0) return fail(v.source(), fk, "must be >= 0");
          have_t = true;
        } else if (k.str() == "duration_s") {
          if (!number(v, fk, f.duration_s)) return false;
          if (f.duration_s < 0) return fail(v.source(), fk, "must be >= 0 (0: until the end)");
        } else if (k.str() == "card") {
          if (!string(v, fk, s)) return false;
          if (s == "exo") f.card = Card::kEnc;
          else if (s == "puma") f.card = Card::kTrc;
          else if (s == "ao") f.card = Card::kAo;
          else return fail(v.source(), fk, "unknown card (exo, puma, ao)");
          have_card = true;
        } else if (k.str() == "channel") {
          const auto c = v.value<std::int64_t>();
          if (!c || *c < 0 || *c > 9) return fail(v.source(), fk, "expected an integer 0..9");
          f.channel = static_cast<unsigned>(*c);
        } else if (k.str() == "counts") {
          const auto c = v.value<std::int64_t>();
          if (!c || *c < -1000000 || *c > 1000000) return fail(v.source(), fk, "expected an integer within +-1e6");
          f.counts = static_cast<std::int32_t>(*c);
        } else if (k.str() == "mode") {
          if (!string(v, fk, s)) return false;
          if (s == "frozen") f.ft_no_ready = false;
          else if (s == "no_ready") f.ft_no_ready = true;
          else return fail(v.source(), fk, "unknown mode (frozen, no_ready)");
        } else {
          (void)d;
          return fail(v.source(), fk, "unknown field (kind, t_s, duration_s, card, channel, counts, mode)");
        }
      }
      if (!have_kind) return fail(e.source(), fi + ".kind", "missing");
      if (!have_t) return fail(e.source(), fi + ".t_s", "missing");
      // Per-kind checks: which card and channel make sense.
      switch (f.kind) {
        case InjectedFault::kEncoderGlitch:
        case InjectedFault::kEncoderFrozen: {
          const bool glitch = f.kind == InjectedFault::kEncoderGlitch;
          if (!have_card || (f.card != Card::kEnc && f.card != Card::kTrc))
            return fail(e.source(), fi + ".card", glitch ? "encoder_glitch needs card = \"exo\" or \"puma\"" : "encoder_frozen needs card = \"exo\" or \"puma\"");
          if (f.channel >= (f.card == Card::kEnc ? 2u : 6u)) return fail(e.source(), fi + ".channel", "no such encoder");
          if (glitch && f.counts == 0) return fail(e.source(), fi + ".counts", "encoder_glitch needs a non-zero counts");
          break;
        }
        case InjectedFault::kAdcStuck:
          if (f.channel > 2) return fail(e.source(), fi + ".channel", "AT-MIO-16 input 0 (proximal PSD), 1 (distal PSD) or 2 (coil current monitor)");
          break;
        case InjectedFault::kPsdSaturation:
          if (f.channel >= 2) return fail(e.source(), fi + ".channel", "PSD 0 (proximal) or 1 (distal)");
          break;
        case InjectedFault::kMotorReversed:
          if (f.channel >= 2) return fail(e.source(), fi + ".channel", "exoskeleton motor 0 (proximal) or 1 (distal)");
          break;
        case InjectedFault::kDacIgnored:
          if (!have_card || (f.card != Card::kAo && f.card != Card::kTrc)) return fail(e.source(), fi + ".card", "dac_ignored needs card = \"ao\" or \"puma\"");
          if (f.channel >= (f.card == Card::kAo ? 10u : 6u)) return fail(e.source(), fi + ".channel", "no such DAC channel");
          break;
        default: break;
      }
      plant_.faults[plant_.fault_count++] = f;
    }
    return true;
  }

  bool section_host(const toml::node& n) {
    const toml::table* t = table(n, "host");
    if (!t) return false;
    bool have = false;
    for (auto&& [k, v] : *t) {
      const std::string f = "host." + std::string(k.str());
      if (k.str() == "heartbeat_ms") {
        const auto c = v.value<std::int64_t>();
        // Under the firmware's 500 ms host timeout, or the emulated host is lost by design.
        if (!c || *c < 1 || *c > 400) return fail(v.source(), f, "expected an integer 1..400 [ms]");
        sc_.host_heartbeat_ms = static_cast<std::uint32_t>(*c);
        have = true;
      } else {
        return fail(v.source(), f, "unknown field (heartbeat_ms)");
      }
    }
    if (!have) return fail(n.source(), "host.heartbeat_ms", "missing");
    return true;
  }

  bool section_telemetry(const toml::node& n) {
    const toml::table* t = table(n, "telemetry");
    if (!t) return false;
    for (auto&& [k, v] : *t) {
      const std::string f = "telemetry." + std::string(k.str());
      if (k.str() == "rate_hz") {
        double d = 0;
        if (!number(v, f, d)) return false;
        if (!(d > 0 && d <= 10000)) return fail(v.source(), f, "must be > 0 and <= 10000 (the plant rate)");
        sc_.log_rate_hz = d;
      } else if (k.str() == "groups") {
        const toml::array* a = v.as_array();
        if (!a) return fail(v.source(), f, "expected an array of group names");
        sc_.log_groups = 0;
        static constexpr const char* kNames[] = {"finger", "coil", "psd", "exo", "puma", "ft", "faults"};
        for (std::size_t i = 0; i < a->size(); ++i) {
          std::string s;
          const std::string fi = f + "[" + std::to_string(i) + "]";
          if (!string(*a->get(i), fi, s)) return false;
          bool found = false;
          for (unsigned g = 0; g < std::size(kNames); ++g)
            if (s == kNames[g]) {
              sc_.log_groups |= 1u << g;
              found = true;
            }
          if (!found) return fail(a->get(i)->source(), fi, "unknown group (finger, coil, psd, exo, puma, ft, faults)");
        }
      } else {
        return fail(v.source(), f, "unknown field (rate_hz, groups)");
      }
    }
    return true;
  }

  bool section_expect(const toml::node& n) {
    const toml::table* t = table(n, "expect");
    if (!t) return false;
    Expect& x = sc_.expect;
    x = Expect{};
    x.present = true;
    bool have_state = false, have_faults = false;
    for (auto&& [k, v] : *t) {
      const std::string f = "expect." + std::string(k.str());
      std::string s;
      if (k.str() == "state") {
        if (!string(v, f, s)) return false;
        static constexpr const char* kStates[] = {"INIT", "READY", "ACTIVE", "SAFE_STOP"};
        unsigned i = 0;
        while (i < std::size(kStates) && s != kStates[i]) ++i;
        if (i == std::size(kStates)) return fail(v.source(), f, "unknown state (INIT, READY, ACTIVE, SAFE_STOP)");
        x.state = static_cast<std::uint8_t>(i);
        have_state = true;
      } else if (k.str() == "faults") {
        const toml::array* a = v.as_array();
        if (!a) return fail(v.source(), f, "expected an array of fault names ([] for none)");
        for (std::size_t i = 0; i < a->size(); ++i) {
          const std::string fi = f + "[" + std::to_string(i) + "]";
          if (!string(*a->get(i), fi, s)) return false;
          unsigned j = 0;
          while (j < static_cast<unsigned>(Fault::kCount) && s != to_string(static_cast<Fault>(j))) ++j;
          if (j == static_cast<unsigned>(Fault::kCount))
            return fail(a->get(i)->source(), fi, "unknown fault (the names of firmware/core/fault.hpp, e.g. \"PSD out of range\")");
          x.fault_bits |= 1u << j;
        }
        have_faults = true;
      } else if (k.str() == "image_args") {
        const toml::array* a = v.as_array();
        if (!a) return fail(v.source(), f, "expected an array of strings");
        for (std::size_t i = 0; i < a->size(); ++i)
          if (!string(*a->get(i), f + "[" + std::to_string(i) + "]", s)) return false;
      } else if (k.str() == "figure") {
        const toml::array* a = v.as_array();
        if (!a) return fail(v.source(), f, "expected [[expect.figure]] entries");
        for (std::size_t i = 0; i < a->size(); ++i)
          if (!figure(*a->get(i), f + "[" + std::to_string(i) + "]")) return false;
      } else {
        return fail(v.source(), f, "unknown field (state, faults, image_args, figure)");
      }
    }
    if (!have_state) return fail(n.source(), "expect.state", "missing");
    if (!have_faults) return fail(n.source(), "expect.faults", "missing (faults = [] when none may latch)");
    return true;
  }

  bool figure(const toml::node& e, const std::string& fi) {
    const toml::table* t = table(e, fi);
    if (!t) return false;
    Expect& x = sc_.expect;
    if (x.figure_count == Expect::kMaxFigures) return fail(e.source(), fi, "too many figures (16)");
    ExpectFigure g{};
    bool have_log = false, have_col = false, have_stat = false, have_value = false, have_tol = false;
    bool have_bound = false;
    double value = 0, tol = 0;
    for (auto&& [k, v] : *t) {
      const std::string fk = fi + "." + std::string(k.str());
      std::string s;
      double d = 0;
      const std::string_view key = k.str();
      if (key == "log") {
        if (!string(v, fk, s)) return false;
        if (s == "telemetry") g.log = ExpectLog::kTelemetry;
        else if (s == "plant") g.log = ExpectLog::kPlant;
        else return fail(v.source(), fk, "unknown log (telemetry, plant)");
        have_log = true;
      } else if (key == "column") {
        if (!string(v, fk, s)) return false;
        if (s.empty() || s.size() >= g.column.size()) return fail(v.source(), fk, "expected a column name of 1..39 characters");
        for (char c : s)
          if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return fail(v.source(), fk, "a column name is [a-z0-9_]");
        std::snprintf(g.column.data(), g.column.size(), "%s", s.c_str());
        have_col = true;
      } else if (key == "stat") {
        if (!string(v, fk, s)) return false;
        static constexpr const char* kStats[] = {"final", "max", "min", "absmax", "mean", "rms", "std",
                                                 "p2p", "first_time", "contacts", "t_max", "t_min"};
        unsigned j = 0;
        while (j < std::size(kStats) && s != kStats[j]) ++j;
        if (j == std::size(kStats)) return fail(v.source(), fk, "unknown stat (final, max, min, absmax, mean, rms, std, p2p, first_time, contacts, t_max, t_min)");
        g.stat = static_cast<ExpectStat>(j);
        have_stat = true;
      } else if (key == "what" || key == "source") {
        if (!string(v, fk, s)) return false;
      } else {
        if (!number(v, fk, d)) return false;
        if (!std::isfinite(d)) return fail(v.source(), fk, "must be finite");
        if (key == "from_s") g.from_s = d;
        else if (key == "to_s") g.to_s = d;
        else if (key == "threshold") {
          if (d < 0) return fail(v.source(), fk, "must be >= 0");
          g.threshold = d;
        } else if (key == "min_s") {
          if (d < 0) return fail(v.source(), fk, "must be >= 0");
          g.min_s = d;
        } else if (key == "smooth_s") {
          if (d < 0) return fail(v.source(), fk, "must be >= 0");
          g.smooth_s = d;
        } else if (key == "value") {
          value = d;
          have_value = true;
        } else if (key == "tol") {
          if (d < 0) return fail(v.source(), fk, "must be >= 0");
          tol = d;
          have_tol = true;
        } else if (key == "at_least" || key == "at_most") {
          (key == "at_least" ? g.at_least : g.at_most) = d;
          have_bound = true;
        } else if (key == "dissertation") {
          g.dissertation = d;
          g.has_dissertation = true;
        } else if (key == "scale") {
          if (d == 0.0) return fail(v.source(), fk, "must not be 0");
          g.scale = d;
        } else if (key == "derivative") {
          if (!(d == 0.0 || d == 1.0 || d == 2.0)) return fail(v.source(), fk, "must be 0, 1 or 2");
          g.derivative = static_cast<std::uint8_t>(d);
        }
        else
          return fail(v.source(), fk,
                      "unknown field (what, log, column, stat, from_s, to_s, threshold, min_s, scale, derivative, smooth_s, value, tol, "
                      "at_least, at_most, dissertation, source)");
      }
    }
    if (!have_log) return fail(e.source(), fi + ".log", "missing");
    if (!have_col) return fail(e.source(), fi + ".column", "missing");
    if (!have_stat) return fail(e.source(), fi + ".stat", "missing");
    if (have_value != have_tol) return fail(e.source(), fi + (have_value ? ".tol" : ".value"), "value and tol go together");
    if (have_value && have_bound) return fail(e.source(), fi + ".value", "give value and tol, or at_least / at_most");
    if (!have_value && !have_bound) return fail(e.source(), fi + ".value", "missing (value and tol, or at_least / at_most)");
    if (have_value) {
      g.at_least = value - tol;
      g.at_most = value + tol;
    }
    if (g.at_least > g.at_most) return fail(e.source(), fi + ".at_least", "must be <= at_most");
    if (!(g.from_s < g.to_s)) return fail(e.source(), fi + ".to_s", "must be > from_s");
    x.figures[x.figure_count++] = g;
    return true;
  }

  const char* src_;
  Plant& plant_;
  Scenario& sc_;
  ScenarioError& err_;
};

}  // namespace

bool parse_scenario(const char* text, std::size_t len, const char* source_name, Plant& plant, Scenario& sc,
                    ScenarioError& err) {
  err.message[0] = '\0';
  toml::parse_result res = toml::parse(std::string_view(text, len), std::string_view(source_name));
  if (!res) {
    const toml::parse_error& e = res.error();
    std::snprintf(err.message.data(), err.message.size(), "%s:%u:%u: syntax: %.*s", source_name, e.source().begin.line,
                  e.source().begin.column, static_cast<int>(e.description().size()), e.description().data());
    return false;
  }
  Parser p(source_name, plant, sc, err);
  return p.run(res.table());
}

bool load_scenario(const char* path, Plant& plant, Scenario& sc, ScenarioError& err) {
  std::string text;
  if (!read_text_file(path, text, err.message.data(), err.message.size())) return false;
  if (!parse_scenario(text.data(), text.size(), path, plant, sc, err)) return false;
  // The scene path is relative to the scenario's folder.
  const char* slash = std::strrchr(path, '/');
  if (sc.scene[0] != '\0' && sc.scene[0] != '/' && slash) {
    const std::string joined = std::string(path, static_cast<std::size_t>(slash - path + 1)) + sc.scene.data();
    if (joined.size() >= sc.scene.size()) {
      std::snprintf(err.message.data(), err.message.size(), "%s: scenario.scene: path too long with the file's folder", path);
      return false;
    }
    std::snprintf(sc.scene.data(), sc.scene.size(), "%s", joined.c_str());
  }
  return true;
}

}  // namespace exo::sim
