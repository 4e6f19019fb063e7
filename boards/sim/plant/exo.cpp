#include "boards/sim/plant/exo.hpp"

#include <cmath>

namespace exo::sim {

Vec2 exo_p1(const ExoGeometry& g, double th1) {
  return {(g.b - g.c) * std::cos(th1) + g.e * std::cos(th1 - g.phi1_rad),
          g.a - g.d + (g.b - g.c) * std::sin(th1) + g.e * std::sin(th1 - g.phi1_rad)};
}

Vec2 exo_p2(const ExoGeometry& g, double th1, double th2) {
  const double t3 = 1.5 * th2;
  const double x = g.b * std::cos(th1) + (g.f - g.g) * std::cos(th1 + th2) + g.h * std::sin(th1 - g.phi1_rad) +
                   g.j * std::cos(th1 + th2 + g.phi2_rad) + (g.k - g.l) * std::cos(th1 + t3) +
                   g.m * std::sin(th1 + th2 - g.phi1_rad) + g.l * std::cos(g.phi1_rad) * std::cos(th1 + t3 - g.phi1_rad);
  const double y = g.a - g.d + g.b * std::sin(th1) + (g.f - g.g) * std::sin(th1 + th2) - g.h * std::cos(th1 - g.phi1_rad) +
                   g.j * std::sin(th1 + th2 + g.phi2_rad) + (g.k - g.l) * std::sin(th1 + t3) -
                   g.m * std::cos(th1 + th2 - g.phi1_rad) + g.l * std::cos(g.phi1_rad) * std::sin(th1 + t3 - g.phi1_rad);
  return {x, y};
}

std::array<double, 2> exo_gravity_nm(const ExoGeometry& g, double m1_kg, double m2_kg, double th1, double th2,
                                     double g_mps2) {
  const Vec2 p1 = exo_p1(g, th1);
  const Vec2 p2 = exo_p2(g, th1, th2);
  const double d1 = std::sqrt(p1.x * p1.x + p1.y * p1.y);
  // Eq. 2.3 as printed repeats the x difference; the distance P1-P2 is meant.
  const double d2 = std::sqrt((p2.x - p1.x) * (p2.x - p1.x) + (p2.y - p1.y) * (p2.y - p1.y));
  const double g2 = d2 * m2_kg * std::cos(th1 + th2) * g_mps2;
  const double g1 = d1 * (m1_kg + m2_kg) * std::cos(th1) * g_mps2 + g2;
  return {g1, g2};
}

void Exo::step(double dt, const std::array<double, 2>& dac_v, const std::array<double, 2>& ext_torque_nm) {
  const auto grav = exo_gravity_nm(p.geom, p.link_mass_kg[0], p.link_mass_kg[1], s.theta_rad[0], s.theta_rad[1],
                                   p.gravity_mps2);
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
