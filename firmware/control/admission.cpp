#include "firmware/control/admission.hpp"

#include <algorithm>
#include <cstdio>

namespace exo::control {

PrimitiveLoad primitive_load(const Primitive& p) {
  PrimitiveLoad l{};
  switch (p.kind) {
    case PrimitiveKind::kWall:
      l.k_npm = p.wall.k_npm;
      l.b_nspm = p.wall.b_nspm;
      break;
    case PrimitiveKind::kClay:
      l.k_npm = p.clay.k_npm;
      l.b_nspm = p.clay.b_nspm;
      break;
    case PrimitiveKind::kYoyo:
      l.k_npm = p.yoyo.k_npm;
      l.b_nspm = p.yoyo.b_nspm;
      break;
    case PrimitiveKind::kButton: {
      const double ramp = p.button.x2_m > 0.0 ? (p.button.f_detent_n - p.button.f_init_n) / p.button.x2_m : 0.0;
      l.k_npm = std::max(p.button.k_stiff_npm, ramp);
      l.k_field = p.button.k_stiff_npm >= ramp ? "k_stiff_npm" : "f_detent_n";
      l.b_nspm = p.button.b_nspm;
      break;
    }
    case PrimitiveKind::kMass:
    case PrimitiveKind::kCount:
      l.coil = false;
      break;
  }
  return l;
}

void AdmissionTable::build(const AdmissionConfig& cfg) {
  cfg_ = cfg;
  for (std::size_t i = 0; i < kPoints; ++i) {
    const double u = static_cast<double>(i) / static_cast<double>(kPoints - 1);
    b_[i] = SceneLimits::kMaxDampingNspm * u * u;
    // From the previous point's limit (a neighbour on the grid): the same bisection's tolerance
    // in about a third of the spectral radii, the image's start-up cost.
    k_[i] = i > 0 && k_[i - 1] > 0.0 ? k_max_near(cfg.user, cfg.loop, b_[i], k_[i - 1], 1e-4)
                                     : stability_limits(cfg.user, cfg.loop, b_[i], 1e6, 1e-4).k_max_npm;
  }
  built_ = true;
}

double AdmissionTable::k_max(double b) const {
  if (!built_ || !(b >= 0.0)) return 0.0;
  if (b >= b_[kPoints - 1]) return k_[kPoints - 1];
  std::size_t i = 0;
  while (i + 1 < kPoints && b_[i + 1] <= b) ++i;
  // K_max(B) is nearly concave where it is positive: the chord lies under it but for the grid
  // points' bisection tolerance and a slight bend near the tail, which kTableDerate covers (the
  // test sweeps B). Next to B's where no K is stable (a limit of 0): the smaller neighbour.
  const double k0 = k_[i], k1 = k_[i + 1];
  if (!(k0 > 0.0 && k1 > 0.0)) return std::min(k0, k1);
  return (1.0 - kAdmissionTableDerate) * (k0 + (k1 - k0) * (b - b_[i]) / (b_[i + 1] - b_[i]));
}

PumaModeLimit puma_mode_limit(const MassParams& m, const PumaArmModel& arm, double margin) {
  PumaModeLimit l{};
  const double mu = arm.user_mass_kg / margin;
  switch (m.mode) {
    case MassMode::kVelocity:
      l = {arm.kv_per_s / m.rate_b_nspm, "rate_b_nspm", m.rate_b_nspm, arm.kv_per_s * mu};
      break;
    case MassMode::kPosition:
    case MassMode::kDualLoop:
      l = {arm.kp_per_s2 / m.k_npm, "k_npm", m.k_npm, arm.kp_per_s2 * mu};
      break;
    case MassMode::kAcceleration:
    case MassMode::kCount:
      l = {1.0 / m.mass_kg, "mass_kg", m.mass_kg, mu};
      break;
  }
  return l;
}

namespace {

template <class LimitFn>
SceneError admit_with(const Scene& s, double margin, const PumaArmModel& arm, LimitFn limit,
                      std::array<PrimitiveVerdict, kMaxPrimitives>* out) {
  SceneError e = validate(s);
  if (!e.ok()) return e;
  for (std::uint8_t i = 0; i < s.count; ++i) {
    const Primitive& p = s.prims[i];
    PrimitiveVerdict v{};
    if (p.kind == PrimitiveKind::kMass) {
      const PumaModeLimit l = puma_mode_limit(p.mass, arm, margin);
      v.ok = l.value >= l.min_value;
      if (!v.ok && e.ok()) {
        char why[192];  // set_error keeps what fits
        std::snprintf(why, sizeof why, "%s mode: loop gain %.2f over %.0f%% (user arm %.3g kg)", to_string(p.mass.mode),
                      l.gain_per_kg * arm.user_mass_kg, margin * 100.0, arm.user_mass_kg);
        set_error(e, Status::kOutOfRange, i, p.name.data(), l.field, l.value, l.min_value, why);
      }
    } else {
      const PrimitiveLoad l = primitive_load(p);
      v.checked = true;
      v.k_npm = l.k_npm;
      v.b_nspm = l.b_nspm;
      limit(l.b_nspm, v);
      v.k_allowed_npm = margin * v.k_max_npm;
      v.ok = l.k_npm <= v.k_allowed_npm;
      if (!v.ok && e.ok()) {
        char why[64];
        std::snprintf(why, sizeof why, "stiffness over %.0f%% of K_max %.0f N/m at B %.3g", margin * 100.0,
                      v.k_max_npm, l.b_nspm);
        set_error(e, Status::kOutOfRange, i, p.name.data(), l.k_field, l.k_npm, v.k_allowed_npm, why);
      }
    }
    if (out) (*out)[i] = v;
  }
  return e;
}

}  // namespace

SceneError admit_exact(const Scene& s, const AdmissionConfig& cfg, std::array<PrimitiveVerdict, kMaxPrimitives>* out) {
  return admit_with(
      s, cfg.margin, cfg.arm,
      [&](double b, PrimitiveVerdict& v) {
        const StabilityResult r = stability_limits(cfg.user, cfg.loop, b);
        v.k_max_npm = r.k_max_npm;
        v.eq434_npm = r.eq434_npm;
        v.colgate_brown_npm = r.colgate_brown_npm;
      },
      out);
}

SceneError admit(const Scene& s, const AdmissionTable& t, std::array<PrimitiveVerdict, kMaxPrimitives>* out) {
  if (!t.built()) {
    SceneError e{};
    set_error(e, Status::kNotReady, 0xFF, "", "admission", 0.0, 0.0, "admission table not built");
    return e;
  }
  const AdmissionConfig& cfg = t.config();
  return admit_with(
      s, cfg.margin, cfg.arm,
      [&](double b, PrimitiveVerdict& v) {
        v.k_max_npm = t.k_max(b);
        v.eq434_npm = eq434_limit(cfg.user, cfg.loop, b);
        v.colgate_brown_npm = colgate_brown_limit(cfg.user, cfg.loop, b);
      },
      out);
}

const AdmissionTable& image_admission_table() {
  static const AdmissionTable t = [] {
    AdmissionTable b;
    b.build(AdmissionConfig{});
    return b;
  }();
  return t;
}

}  // namespace exo::control
