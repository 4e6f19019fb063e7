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
    k_[i] = stability_limits(cfg.user, cfg.loop, b_[i], 1e6, 1e-4).k_max_npm;
  }
  built_ = true;
}

double AdmissionTable::k_max(double b) const {
  if (!built_ || !(b >= 0.0)) return 0.0;
  if (b >= b_[kPoints - 1]) return k_[kPoints - 1];
  std::size_t i = 0;
  while (i + 1 < kPoints && b_[i + 1] <= b) ++i;
  return std::min(k_[i], k_[std::min(i + 1, kPoints - 1)]);
}

namespace {

template <class LimitFn>
SceneError admit_with(const Scene& s, double margin, double min_mass, LimitFn limit,
                      std::array<PrimitiveVerdict, kMaxPrimitives>* out) {
  SceneError e = validate(s);
  if (!e.ok()) return e;
  for (std::uint8_t i = 0; i < s.count; ++i) {
    const Primitive& p = s.prims[i];
    PrimitiveVerdict v{};
    if (p.kind == PrimitiveKind::kMass) {
      v.ok = p.mass.mass_kg >= min_mass;
      if (!v.ok && e.ok())
        set_error(e, Status::kOutOfRange, i, p.name.data(), "mass_kg", p.mass.mass_kg, min_mass,
                  "admittance mass below the PUMA's minimum");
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
      s, cfg.margin, cfg.min_mass_kg,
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
      s, cfg.margin, cfg.min_mass_kg,
      [&](double b, PrimitiveVerdict& v) {
        v.k_max_npm = t.k_max(b);
        v.eq434_npm = eq434_limit(cfg.user, cfg.loop, b);
        v.colgate_brown_npm = colgate_brown_limit(cfg.user, cfg.loop, b);
      },
      out);
}

}  // namespace exo::control
