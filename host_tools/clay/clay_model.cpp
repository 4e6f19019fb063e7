#include "host_tools/clay/clay_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace clay {

namespace {

// A bound on the trace so a stream left running for hours cannot exhaust memory (100 Hz: ~3 h).
constexpr size_t kMaxTrace = 1'000'000;

void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw std::invalid_argument(std::string("clay.") + field + ": " + why);
}

}  // namespace

void ClayParams::validate() const {
  for (size_t d = 0; d < 3; ++d) {
    require(degree[d] >= 1 && degree[d] <= kMaxDegree, "degree", "each between 1 and " + std::to_string(kMaxDegree));
    require(n_ctrl[d] >= degree[d] + 1 && n_ctrl[d] <= 64, "control_points", "each between degree + 1 and 64");
    require(std::isfinite(origin_m[static_cast<Eigen::Index>(d)]), "origin_m", "must be finite");
    require(size_m[static_cast<Eigen::Index>(d)] > 0.0 && size_m[static_cast<Eigen::Index>(d)] < 10.0, "size_m",
            "each between 0 and 10 m");
  }
  require(finger_x_m > origin_m.x() && finger_x_m < origin_m.x() + size_m.x(), "finger_xz_m", "x must lie over the block");
  require(finger_z_m > origin_m.z() && finger_z_m < origin_m.z() + size_m.z(), "finger_xz_m", "z must lie over the block");
  require(stiffness_n_per_m > 0.0 && stiffness_n_per_m <= 1e5, "stiffness_n_per_m", "between 0 and 1e5 N/m");
  require(yield_force_n > 0.0 && yield_force_n <= 100.0, "yield_force_n", "between 0 and 100 N");
  require(max_flow_mps > 0.0 && max_flow_mps <= 10.0, "max_flow_mps", "between 0 and 10 m/s");
  require(rate_hz >= 30.0 && rate_hz <= 100.0, "rate_hz", "between 30 and 100 Hz");
  require(lead_periods >= 0.0 && lead_periods <= 2.0, "lead_periods", "between 0 and 2");
  require(start_fraction > 0.5 && start_fraction <= 1.0, "start_fraction", "between 0.5 and 1");
  require(hold_fraction > 0.0 && hold_fraction <= start_fraction, "hold_fraction", "between 0 and start_fraction");
  require(nodes >= 2 && nodes <= 257, "nodes", "between 2 and 257");
  require(newton_steps >= 0 && newton_steps <= 50, "newton_steps", "between 0 and 50");
  require(axis_sign == 1.0 || axis_sign == -1.0, "axis_sign", "1 or -1");
  require(force_sign == 1.0 || force_sign == -1.0, "force_sign", "1 or -1");
  require(png_every >= 1, "png_every", "at least 1");
  require(duration_s >= 0.0 && std::isfinite(duration_s), "duration_s", "0 (unlimited) or positive");
}

ClayModel::ClayModel(const ClayParams& p)
    : p_((p.validate(), p)),
      vol_(make_box_volume(p.degree, p.n_ctrl, p.origin_m, p.size_m)),
      contact_(vol_, FaceSpec{}, p.nodes) {
  const ContactResult c = contact_.find(vol_, p_.finger_x_m, p_.finger_z_m, p_.newton_steps);
  if (!c.found) throw std::invalid_argument("clay: the finger's lateral position is not over the block");
  rest_surface_m_ = c.point.y();
  last_.surface_m = rest_surface_m_;
  last_.where = c;
}

ClayModel::Step ClayModel::step(double t_s, double finger_m, double finger_vel_mps, double force_n, bool valid) {
  const double dt = t_prev_ ? std::max(t_s - *t_prev_, 0.0) : 1.0 / p_.rate_hz;
  t_prev_ = t_s;
  const double before = last_.surface_m;
  Step s;
  s.where = contact_.find(vol_, p_.finger_x_m, p_.finger_z_m, p_.newton_steps);
  s.surface_m = s.where.found ? s.where.point.y() : before;
  s.contact = valid && s.where.found && force_n > 0.0 && finger_m <= s.surface_m;
  const double gate = (last_.plastic ? p_.hold_fraction : p_.start_fraction) * p_.yield_force_n;
  if (valid && s.where.found && force_n >= gate) {
    // Plastic flow: the spring of the firmware's wall is to carry the yield force.
    const double lead_m = p_.lead_periods / p_.rate_hz * std::min(finger_vel_mps, 0.0);
    const double target = finger_m + lead_m + p_.yield_force_n / p_.stiffness_n_per_m;
    if (target < s.surface_m) {
      const double goal = std::max(target, s.surface_m - p_.max_flow_mps * dt);
      const PointConstraint c{s.where.uvw, s.where.point + Eigen::Vector3d(0.0, goal - s.surface_m, 0.0)};
      ffd_.deform(vol_, std::span<const PointConstraint>(&c, 1));
      contact_.refresh(vol_);
      s.where = contact_.find(vol_, p_.finger_x_m, p_.finger_z_m, p_.newton_steps);
      s.surface_m = s.where.found ? s.where.point.y() : goal;
      s.plastic = true;
      ++n_plastic_;
    }
  }
  s.surface_vel_mps = dt > 0.0 ? (s.surface_m - before) / dt : 0.0;
  last_ = s;
  ++n_updates_;
  // Without telemetry there is no finger to record.
  if (valid && trace_.size() < kMaxTrace) trace_.push_back({t_s, finger_m, s.surface_m, force_n, s.contact, s.plastic});
  return s;
}

}  // namespace clay
