#include "firmware/app/haptics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "firmware/control/scene_toml.hpp"
#include "firmware/core/text_file.hpp"

namespace exo::app {

using control::PrimitiveKind;

void Haptics::init(const HapticsConfig& cfg) {
  cfg_ = cfg;
  home_ = control::ExoModel<double>::cos_sin(cfg.exo_home_rad);
  // The admission models the loop exactly as configured here.
  cfg_.admission.loop.dt_s = cfg.dt_s;
  cfg_.admission.loop.filter_hz = cfg.finger_filter_hz;
  cfg_.coil.dt_s = cfg.dt_s;
  cfg_.exo.dt_s = cfg.dt_s;
  cfg_.passivity.dt_s = cfg.dt_s;
  table_.build(cfg_.admission);
  dt_ = control::SampleInterval::of(cfg.dt_s);
  finger_vel_.configure(cfg.finger_filter_hz, cfg.dt_s);
  coil_.configure(cfg_.coil);
  coil_.reset();
  tracker_.configure(cfg_.exo);
  guard_.configure(cfg_.passivity);
}

void Haptics::instantiate(SceneSlot& slot) const {
  for (std::size_t i = 0; i < slot.scene.count; ++i) {
    const control::Primitive& p = slot.scene.prims[i];
    RenderPrimitive& r = slot.prims[i];
    r = RenderPrimitive{};
    r.kind = p.kind;
    switch (p.kind) {
      case PrimitiveKind::kWall:
        r.wall = control::Wall<double>(p.wall);
        if (p.wall.streamed) {
          control::ClayParams c{};
          c.pos_m = p.wall.pos_m;
          c.side = p.wall.side;
          c.k_npm = p.wall.k_npm;
          c.b_nspm = p.wall.b_nspm;
          c.yield_force_n = std::numeric_limits<double>::infinity();
          r.clay = control::Clay<double>(c);
          r.streamed = true;
        }
        break;
      case PrimitiveKind::kButton: r.button = control::Button<double>(p.button); break;
      case PrimitiveKind::kYoyo: r.yoyo = control::Yoyo<double>(p.yoyo, cfg_.dt_s); break;
      case PrimitiveKind::kMass: r.mass = control::VirtualMass<double>(p.mass, cfg_.dt_s); break;
      case PrimitiveKind::kClay:
        r.clay = control::Clay<double>(p.clay);
        r.streamed = true;
        break;
      case PrimitiveKind::kCount: break;
    }
  }
  slot.valid = true;
}

void Haptics::reset_dynamics(SceneSlot& slot) const {
  for (std::size_t i = 0; i < slot.scene.count; ++i) {
    RenderPrimitive& r = slot.prims[i];
    if (r.kind == PrimitiveKind::kYoyo) r.yoyo.reset(finger_pos_m_);
    if (r.kind == PrimitiveKind::kMass) r.mass.reset({0.0, 0.0, 0.0});
  }
}

control::SceneError Haptics::offer(const control::Scene& s, SceneSource source) {
  control::SceneError e = control::validate(s);
  if (e.ok()) {
    e = control::admit(s, table_);
    if (!e.ok() && s.admission_override) {
      if (source == SceneSource::kHost) {
        control::set_error(e, Status::kNoPermission, 0xFF, s.name.data(), "admission_override", 1.0, 0.0,
                           control::kOverrideOverLinkRefusal);
      } else if (cfg_.allow_admission_override) {
        counters_.overrides_used.inc();
        e = control::SceneError{};
      } else {
        control::set_error(e, Status::kNoPermission, e.index, e.primitive.data(), e.field.data(), e.value, e.limit,
                           "admission override not enabled in this image");
      }
    }
  }
  if (!e.ok()) {
    counters_.scenes_refused.inc();
    refusal_pending_ = true;
    return e;  // neither slot touched
  }
  SceneSlot& idle = slots_[1 - active_];
  idle.scene = s;
  instantiate(idle);
  pending_ = true;
  return e;
}

bool Haptics::load_scene_file(const char* path, std::FILE* err) {
  std::string text;
  char why[320];
  if (!read_text_file(path, text, why, sizeof why)) {
    std::fprintf(err, "exohaptics: scene file %s\n", why);
    return false;
  }
  control::Scene s;
  control::SceneParseError pe;
  if (!control::parse_scene_toml(text, path, s, pe)) {
    std::fprintf(err, "exohaptics: %s\n", pe.message.data());
    return false;
  }
  const control::SceneError e = offer(s, SceneSource::kScenarioFile);
  if (!e.ok()) {
    refusal_pending_ = false;  // reported here, not a runtime refusal
    std::fprintf(err, "exohaptics: scene %s refused: %s.%s = %g: %s (limit %g)\n", path, e.primitive.data(),
                 e.field.data(), e.value, e.reason.data(), e.limit);
    return false;
  }
  tick_boundary();
  return true;
}

void Haptics::install_pending() {
  pending_ = false;
  active_ = 1 - active_;
  reset_dynamics(slots_[active_]);
  guard_.reset();
  ++generation_;
  counters_.scenes_installed.inc();
}

void Haptics::set_surface(double pos_m, double vel_mps, std::uint16_t seq, std::uint64_t tick_ns) {
  (void)vel_mps;
  (void)tick_ns;
  stream_seq_ = seq;
  counters_.surface_updates.inc();
  SceneSlot& slot = slots_[active_];
  for (std::size_t i = 0; i < slot.scene.count; ++i) {
    if (slot.prims[i].streamed) slot.prims[i].clay.set_surface(pos_m);
  }
}

void Haptics::surface_stale() { counters_.surface_stale.inc(); }

namespace {
using V3 = std::array<double, 3>;
// Inline: the estimate's products then stay in registers (out of line, each of the two or three
// a tick returned its vector through memory and took its arguments from there).
[[gnu::always_inline]] inline V3 rot(const std::array<double, 9>& R, const V3& v) {
  return {R[0] * v[0] + R[1] * v[1] + R[2] * v[2], R[3] * v[0] + R[4] * v[1] + R[5] * v[2],
          R[6] * v[0] + R[7] * v[1] + R[8] * v[2]};
}
double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
}  // namespace

// The yoke's home point in frame 6 (knuckle + R_6E r x_E) and the home tangent (R_6E y_E).
void Haptics::set_frame(const FlangePose& f) {
  const std::array<double, 9>& E = cfg_.mount_rot_6e;
  const V3 t_home = rot(f.rot, V3{E[1], E[4], E[7]});
  const double n = std::sqrt(dot(t_home, t_home));
  axis_ = n > 0.0 ? V3{t_home[0] / n, t_home[1] / n, t_home[2] / n} : V3{0.0, 0.0, 1.0};
  const double r = cfg_.coil_radius_m;
  const V3 c6{cfg_.knuckle_in_6_m[0] + r * E[0], cfg_.knuckle_in_6_m[1] + r * E[3], cfg_.knuckle_in_6_m[2] + r * E[6]};
  const V3 c = rot(f.rot, c6);
  y0_m_ = dot(axis_, V3{f.p_m[0] + c[0], f.p_m[1] + c[1], f.p_m[2] + c[2]});
  have_frame_ = true;
}

void Haptics::estimate(const SensorFrame& s, const FlangePose* flange, const control::CosSin<double>& theta1_trig) {
  const std::array<double, 9>& E = cfg_.mount_rot_6e;
  const double r = cfg_.coil_radius_m;
  const bool fresh = flange && std::isfinite(flange->p_m[0] + flange->p_m[1] + flange->p_m[2]);
  if (fresh && !have_frame_) set_frame(*flange);
  puma_since_read_s_ += dt_.s;
  // This tick's flange: a fresh reading's, read where the caller wrote it (element by element);
  // it is kept as the last reading's at the end (a struct copy right after those stores would
  // read them back in pairs: a store-forwarding stall).
  const FlangePose& fl = fresh ? *flange : flange_;
  if (fresh) {
    // The flange's contribution: the yoke's home point carried along the axis.
    const V3 c6{cfg_.knuckle_in_6_m[0] + r * E[0], cfg_.knuckle_in_6_m[1] + r * E[3], cfg_.knuckle_in_6_m[2] + r * E[6]};
    const V3 c = rot(fl.rot, c6);
    const double meas =
        dot(axis_, V3{fl.p_m[0] + c[0], fl.p_m[1] + c[1], fl.p_m[2] + c[2]}) - y0_m_ - puma_offset_m_;
    const double dt_read = puma_since_read_s_;
    const double predicted = puma_hat_m_ + puma_rate_mps_ * dt_.s;
    if (!estimate_primed_) {
      puma_hat_m_ = meas;
      puma_rate_mps_ = 0.0;
    } else if (std::fabs(meas - predicted) > kPumaJumpM) {
      // A step no arm makes between two readings (a glitch): the reference moves with it instead
      // of rendering a phantom penetration; counted.
      counters_.puma_rereferenced.inc();
      puma_offset_m_ += meas - predicted;
      puma_hat_m_ = predicted;
    } else {
      const double res = meas - predicted;
      puma_hat_m_ = predicted + cfg_.puma_track_alpha * res;
      puma_rate_mps_ += cfg_.puma_track_beta * res / dt_read;
    }
    puma_since_read_s_ = 0.0;
  } else {
    puma_hat_m_ += puma_rate_mps_ * dt_.s;
  }
  // The linkage and the PSD through the flange's orientation (the last reading's).
  const double a = s.exo_theta_rad[0] - cfg_.exo_home_rad;
  if (have_frame_) {
    // cos a and sin a from theta1's by the difference identity (no sin/cos of a of its own).
    const control::CosSin<double> arc = control::angle_difference(theta1_trig, home_);
    const double ca = arc.c, sa = arc.s;
    // R_6E r ((cos a, sin a, 0) - (1, 0, 0)) and R_6E (-sin a, cos a, 0)
    const V3 d6{r * ((ca - 1.0) * E[0] + sa * E[1]), r * ((ca - 1.0) * E[3] + sa * E[4]),
                r * ((ca - 1.0) * E[6] + sa * E[7])};
    const V3 t6{-sa * E[0] + ca * E[1], -sa * E[3] + ca * E[4], -sa * E[6] + ca * E[7]};
    y_puma_m_ = puma_hat_m_;
    y_exo_m_ = dot(axis_, rot(fl.rot, d6));
    e_psd_m_ = dot(axis_, rot(fl.rot, t6)) * s.psd_err_m[0];
  } else {
    // No PUMA reading yet: the arc alone (the finger's coordinate relative to the hand).
    y_puma_m_ = 0.0;
    y_exo_m_ = r * a;
    e_psd_m_ = s.psd_err_m[0];
  }
  finger_pos_m_ = control::finger_position(y_puma_m_, y_exo_m_, e_psd_m_);
  if (!estimate_primed_) {
    finger_vel_.reset(finger_pos_m_);
    estimate_primed_ = true;
  }
  finger_vel_mps_ = finger_vel_.update(finger_pos_m_, dt_);
  in_field_ = !s.psd_saturated[0];
  if (fresh) flange_ = *flange;
}

void Haptics::render(bool active) {
  SceneSlot& slot = slots_[active_];
  double f = 0.0;
  surface_pos_m_ = 0.0;
  bool surface_set = false;
  if (active && force_test_.on()) {
    if (!was_active_) force_test_t_s_ = 0.0;
    f = force_test_.at(force_test_t_s_);
    force_test_t_s_ += dt_.s;
  } else if (active && slot.valid) {
    if (!was_active_) reset_dynamics(slot);
    const double x = finger_pos_m_, v = finger_vel_mps_;
    for (std::size_t i = 0; i < slot.scene.count; ++i) {
      RenderPrimitive& r = slot.prims[i];
      double fi = 0.0, surf = 0.0;
      bool has_surf = true;
      switch (r.kind) {
        case PrimitiveKind::kWall:
          if (r.streamed) {
            fi = r.clay.force(x, v, dt_.s);
            surf = r.clay.surface();
          } else {
            fi = r.wall.force(x, v);
            surf = r.wall.surface();
          }
          break;
        case PrimitiveKind::kButton: fi = r.button.force(x, v); surf = r.button.surface(); break;
        case PrimitiveKind::kYoyo: fi = r.yoyo.step(x, v); surf = r.yoyo.position(); break;
        case PrimitiveKind::kClay: fi = r.clay.force(x, v, dt_.s); surf = r.clay.surface(); break;
        case PrimitiveKind::kMass:  // rendered by the PUMA (admittance): puma_follow_scene
        case PrimitiveKind::kCount: has_surf = false; break;
      }
      f += fi;
      if (has_surf && !surface_set) {
        surface_pos_m_ = surf;
        surface_set = true;
      }
    }
    f = guard_.update(f, x, dt_.s);
    if (guard_.damping_nspm() > 0.0) counters_.passivity_active_ticks.inc();
  } else {
    guard_.reset();
    // Not rendering, but the telemetry still shows where the scene's surface is.
    for (std::size_t i = 0; slot.valid && i < slot.scene.count && !surface_set; ++i) {
      const RenderPrimitive& r = slot.prims[i];
      surface_set = true;
      switch (r.kind) {
        case PrimitiveKind::kWall: surface_pos_m_ = r.streamed ? r.clay.surface() : r.wall.surface(); break;
        case PrimitiveKind::kButton: surface_pos_m_ = r.button.surface(); break;
        case PrimitiveKind::kYoyo: surface_pos_m_ = r.yoyo.position(); break;
        case PrimitiveKind::kClay: surface_pos_m_ = r.clay.surface(); break;
        case PrimitiveKind::kMass:
        case PrimitiveKind::kCount: surface_set = false; break;
      }
    }
  }
  was_active_ = active;
  force_n_ = f;
  rendered_seq_ = stream_seq_;
}

void Haptics::control(const SensorFrame& s, ActuatorFrame& a, bool active, bool track,
                      const std::array<double, 2>& exo_gravity_nm) {
  // A PSD at its rail says nothing about where the coil is: the tracker keeps the last in-range
  // error instead of chasing the rail (that drove the joint at over 12 rad/s, a step the
  // exoskeleton-response watch latches); "PSD out of range" latches if the rail stays.
  std::array<double, 2> psd = s.psd_err_m;
  for (unsigned i = 0; i < 2; ++i) {
    if (s.psd_saturated[i]) {
      psd[i] = last_psd_m_[i];
    } else {
      last_psd_m_[i] = psd[i];
    }
  }
  auto track_exo = [&](const std::array<double, 2>& feedforward_nm) {
    return tracker_.update_given_gravity(exo_gravity_nm, psd, s.exo_theta_rad, feedforward_nm, dt_);
  };
  if (!active) {
    // No rendering: no coil current. The exoskeleton still follows the finger while tracking
    // (READY): a yoke left to gravity falls off the coil within ~50 ms, and the first ACTIVE
    // tick would then find the coil out of the field.
    coil_.reset();
    a.coil_current_a = 0.0;
    if (track) {
      a.exo_torque_nm = track_exo({0.0, 0.0});
    } else {
      tracker_.reset(psd, s.exo_theta_rad);
      a.exo_torque_nm = {0.0, 0.0};
    }
    return;
  }
  if (!in_field_) counters_.out_of_field_ticks.inc();
  a.coil_current_a = coil_.update(force_n_, in_field_);
  if (coil_.clamped()) counters_.force_clamped.inc();
  // The coil's reaction on the yoke, -F at the coil radius, is cancelled by the proximal motor.
  a.exo_torque_nm = track_exo({coil_.force() * cfg_.coil_radius_m, 0.0});
}

unsigned Haptics::button_clicks() const {
  unsigned n = 0;
  const SceneSlot& slot = slots_[active_];
  for (std::size_t i = 0; i < slot.scene.count; ++i)
    if (slot.prims[i].kind == PrimitiveKind::kButton) n += slot.prims[i].button.clicks();
  return n;
}

void Haptics::fill_telemetry(TelemetrySample& t) const {
  t.finger_pos_m = finger_pos_m_;
  t.y_puma_m = y_puma_m_;
  t.y_exo_m = y_exo_m_;
  t.e_psd_m = e_psd_m_;
  t.finger_vel_mps = finger_vel_mps_;
  t.surface_pos_m = surface_pos_m_;
  t.surface_seq = rendered_seq_;
  t.force_cmd_n = force_n_;
  t.coil_current_cmd_a = coil_.current();
  t.passivity_energy_j = guard_.energy_j();
  t.passivity_damping_nspm = guard_.damping_nspm();
}

}  // namespace exo::app
