#include "boards/sim/plant/exo.hpp"

#include <cmath>

namespace exo::sim {

std::array<double, 2> Exo::gravity_nm() const {
  return control::exo_gravity<double>(p.geom, s.theta_rad[0], s.theta_rad[1]);
}

void Exo::step(double dt, const std::array<double, 2>& dac_v, const std::array<double, 2>& ext_torque_nm,
               const std::array<double, 2>& grav) {
  for (unsigned i = 0; i < 2; ++i) {
    // Voltage-driven winding (its inductance is far faster than the mechanics): the back-EMF
    // is what makes the unpowered motor a damper.
    const double motor_w = s.omega_radps[i] * p.gear_ratio[i];
    double cur = (p.amp_gain_v_per_v[i] * dac_v[i] - p.torque_const_nm_per_a[i] * motor_w) / p.winding_ohm[i];
    if (cur > p.current_limit_a[i]) cur = p.current_limit_a[i];
    if (cur < -p.current_limit_a[i]) cur = -p.current_limit_a[i];
    s.motor_current_a[i] = cur;
    const double tau = p.gear_ratio[i] * p.torque_const_nm_per_a[i] * cur - p.viscous_nms[i] * s.omega_radps[i] -
                       grav[i] + ext_torque_nm[i];
    s.omega_radps[i] += dt * tau / joint_inertia(i);
    s.theta_rad[i] += dt * s.omega_radps[i];
    if (s.theta_rad[i] > p.theta_max_rad[i]) {
      s.theta_rad[i] = p.theta_max_rad[i];
      if (s.omega_radps[i] > 0) s.omega_radps[i] = 0;
    } else if (s.theta_rad[i] < p.theta_min_rad[i]) {
      s.theta_rad[i] = p.theta_min_rad[i];
      if (s.omega_radps[i] < 0) s.omega_radps[i] = 0;
    }
  }
}

}  // namespace exo::sim
