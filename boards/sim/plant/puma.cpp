#include "boards/sim/plant/puma.hpp"

#include <cmath>


namespace exo::sim {
namespace {

using M3 = PumaMat3;
[[gnu::always_inline]] inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
[[gnu::always_inline]] inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
[[gnu::always_inline]] inline V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
[[gnu::always_inline]] inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
[[gnu::always_inline]] inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
[[gnu::always_inline]] inline V3 mul(const M3& R, V3 v) {
  return {R.m[0] * v.x + R.m[1] * v.y + R.m[2] * v.z, R.m[3] * v.x + R.m[4] * v.y + R.m[5] * v.z,
          R.m[6] * v.x + R.m[7] * v.y + R.m[8] * v.z};
}
// Written out element by element (the compiler kept the loops): C_rc = A_r0 B_0c + A_r1 B_1c + A_r2 B_2c.
[[gnu::always_inline]] inline M3 mul(const M3& A, const M3& B) {
  const double* a = A.m;
  const double* b = B.m;
  return M3{{a[0] * b[0] + a[1] * b[3] + a[2] * b[6], a[0] * b[1] + a[1] * b[4] + a[2] * b[7],
             a[0] * b[2] + a[1] * b[5] + a[2] * b[8], a[3] * b[0] + a[4] * b[3] + a[5] * b[6],
             a[3] * b[1] + a[4] * b[4] + a[5] * b[7], a[3] * b[2] + a[4] * b[5] + a[5] * b[8],
             a[6] * b[0] + a[7] * b[3] + a[8] * b[6], a[6] * b[1] + a[7] * b[4] + a[8] * b[7],
             a[6] * b[2] + a[7] * b[5] + a[8] * b[8]}};
}

using Chain = PumaChain;

// The loops over the six joints (and the Cholesky's triangles) carry `#pragma GCC unroll 6`: GCC at
// -O2 kept them as loops with their index arithmetic. Unrolled, the same operations in the same
// order (the same numbers), without the loop overhead.
void build_chain(const PumaParams& p, const Vec6& q, Chain& c) {
  #pragma GCC unroll 6
  for (int i = 0; i < 6; ++i) {
    const unsigned u = static_cast<unsigned>(i);
    const double ca = p.cos_alpha[u], sa = p.sin_alpha[u];
    const double ct = std::cos(q[u]), st = std::sin(q[u]);
    c.R[i] = M3{{ct, -st, 0, st * ca, ct * ca, -sa, st * sa, ct * sa, ca}};
    c.P[i] = V3{p.a_m[u], -sa * p.d_m[u], ca * p.d_m[u]};
  }
}

Chain make_chain(const PumaParams& p, const Vec6& q) {
  Chain c{};
  build_chain(p, q, c);
  return c;
}

[[gnu::always_inline]] inline V3 v3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
[[gnu::always_inline]] inline V3 diag_mul(V3 I, V3 w) { return {I.x * w.x, I.y * w.y, I.z * w.z}; }
[[gnu::always_inline]] inline V3 mul_t(const M3& R, V3 v) {
  return {R.m[0] * v.x + R.m[3] * v.y + R.m[6] * v.z, R.m[1] * v.x + R.m[4] * v.y + R.m[7] * v.z,
          R.m[2] * v.x + R.m[5] * v.y + R.m[8] * v.z};
}



// Craig's recursive Newton-Euler over precomputed joint transforms (rotors excluded).
Vec6 rne(const PumaParams& p, const Chain& c, const Vec6& qd, const Vec6& qdd, double g) {
  V3 w{}, wd{}, vd{0, 0, g};
  V3 F[6], N[6];
  const V3 z{0, 0, 1};
  #pragma GCC unroll 6
  for (int i = 0; i < 6; ++i) {
    const unsigned u = static_cast<unsigned>(i);
    const V3 w_prev = mul_t(c.R[i], w);
    const V3 wi = w_prev + qd[u] * z;
    const V3 wdi = mul_t(c.R[i], wd) + cross(w_prev, qd[u] * z) + qdd[u] * z;
    const V3 vdi = mul_t(c.R[i], cross(wd, c.P[i]) + cross(w, cross(w, c.P[i])) + vd);
    const V3 pc = v3(p.com_m[u]);
    const V3 I = v3(p.inertia_kgm2[u]);
    const V3 vc = cross(wdi, pc) + cross(wi, cross(wi, pc)) + vdi;
    F[i] = p.mass_kg[u] * vc;
    N[i] = diag_mul(I, wdi) + cross(wi, diag_mul(I, wi));
    w = wi;
    wd = wdi;
    vd = vdi;
  }
  Vec6 tau{};
  V3 f{}, n{};
  #pragma GCC unroll 6
  for (int i = 5; i >= 0; --i) {
    V3 Rf{}, Rn{}, Pn{};
    if (i < 5) {
      Rf = mul(c.R[i + 1], f);
      Rn = mul(c.R[i + 1], n);
      Pn = c.P[i + 1];
    }
    const V3 fi = Rf + F[i];
    const V3 ni = N[i] + Rn + cross(v3(p.com_m[static_cast<unsigned>(i)]), F[i]) + cross(Pn, Rf);
    f = fi;
    n = ni;
    tau[static_cast<unsigned>(i)] = ni.z;
  }
  return tau;
}

bool cholesky_solve(double A[36], const Vec6& b, Vec6& x) {
  // In-place lower Cholesky factor of the symmetric positive-definite A.
  #pragma GCC unroll 6
  for (int j = 0; j < 6; ++j) {
    double s = A[j * 6 + j];
    #pragma GCC unroll 6
    for (int k = 0; k < j; ++k) s -= A[j * 6 + k] * A[j * 6 + k];
    if (!(s > 0)) return false;
    const double djj = std::sqrt(s);
    A[j * 6 + j] = djj;
    #pragma GCC unroll 6
    for (int i = j + 1; i < 6; ++i) {
      double t = A[i * 6 + j];
      #pragma GCC unroll 6
      for (int k = 0; k < j; ++k) t -= A[i * 6 + k] * A[j * 6 + k];
      A[i * 6 + j] = t / djj;
    }
  }
  double y[6];
  #pragma GCC unroll 6
  for (int i = 0; i < 6; ++i) {
    double t = b[static_cast<unsigned>(i)];
    #pragma GCC unroll 6
    for (int k = 0; k < i; ++k) t -= A[i * 6 + k] * y[k];
    y[i] = t / A[i * 6 + i];
  }
  #pragma GCC unroll 6
  for (int i = 5; i >= 0; --i) {
    double t = y[i];
    #pragma GCC unroll 6
    for (int k = i + 1; k < 6; ++k) t -= A[k * 6 + i] * x[static_cast<unsigned>(k)];
    x[static_cast<unsigned>(i)] = t / A[i * 6 + i];
  }
  return true;
}

// Composite-rigid-body algorithm: column j of M is the joint torque needed to give links j..6,
// rigid together, unit angular acceleration about z_j from rest (no gravity). Same numbers as
// six unit-acceleration RNE passes (a test checks it) at a fraction of the cost.
void mass_matrix_of(const PumaParams& p, const Chain& c, double M[36]) {
  double mc = 0;  // composite of links j..6 in frame j: mass, centre of mass, inertia about it
  V3 cc{};
  M3 Ic{};
  #pragma GCC unroll 6
  for (int j = 5; j >= 0; --j) {
    if (j < 5) {  // bring the composite of j+1.. into frame j
      const M3& R = c.R[j + 1];
      cc = mul(R, cc) + c.P[j + 1];
      // R Ic R^T, using the symmetry of the result (half the multiplications).
      const M3 T = mul(R, Ic);
      const double* t = T.m;
      const double* q = R.m;
      const double s00 = t[0] * q[0] + t[1] * q[1] + t[2] * q[2], s01 = t[0] * q[3] + t[1] * q[4] + t[2] * q[5];
      const double s02 = t[0] * q[6] + t[1] * q[7] + t[2] * q[8], s11 = t[3] * q[3] + t[4] * q[4] + t[5] * q[5];
      const double s12 = t[3] * q[6] + t[4] * q[7] + t[5] * q[8], s22 = t[6] * q[6] + t[7] * q[7] + t[8] * q[8];
      Ic = M3{{s00, s01, s02, s01, s11, s12, s02, s12, s22}};
    }
    const unsigned u = static_cast<unsigned>(j);
    const double ml = p.mass_kg[u];
    const V3 cl = v3(p.com_m[u]);
    const double m = mc + ml;
    const V3 cn = m > 0 ? (1.0 / m) * (mc * cc + ml * cl) : V3{};
    auto shift = [](M3& I, double mass, V3 d) {  // parallel axis: add mass (|d|^2 E - d d^T)
      const double dd = dot(d, d);
      // Element by element; an off-diagonal term as 0 - d_r d_k, the sign of a zero kept.
      const double oxy = mass * (0.0 - d.x * d.y), oxz = mass * (0.0 - d.x * d.z), oyz = mass * (0.0 - d.y * d.z);
      I.m[0] += mass * (dd - d.x * d.x);
      I.m[1] += oxy;
      I.m[2] += oxz;
      I.m[3] += oxy;
      I.m[4] += mass * (dd - d.y * d.y);
      I.m[5] += oyz;
      I.m[6] += oxz;
      I.m[7] += oyz;
      I.m[8] += mass * (dd - d.z * d.z);
    };
    M3 In = Ic;
    shift(In, mc, cc - cn);
    In.m[0] += p.inertia_kgm2[u][0];
    In.m[4] += p.inertia_kgm2[u][1];
    In.m[8] += p.inertia_kgm2[u][2];
    shift(In, ml, cl - cn);
    mc = m;
    cc = cn;
    Ic = In;
    // Column j: force and moment at origin j for unit angular acceleration about z_j.
    M3 Io = Ic;
    shift(Io, mc, cc);
    V3 f{-mc * cc.y, mc * cc.x, 0};
    V3 n{Io.m[2], Io.m[5], Io.m[8]};
    M[j * 6 + j] = n.z;
    #pragma GCC unroll 6
    for (int i = j - 1; i >= 0; --i) {
      const V3 fr = mul(c.R[i + 1], f);
      n = mul(c.R[i + 1], n) + cross(c.P[i + 1], fr);
      f = fr;
      M[i * 6 + j] = n.z;
      M[j * 6 + i] = n.z;
    }
  }
  if (p.motor_inertia)
    #pragma GCC unroll 6
    for (unsigned i = 0; i < 6; ++i) M[i * 6 + i] += p.rotor_inertia_kgm2[i] * p.gear_ratio[i] * p.gear_ratio[i];
}

}  // namespace

const PumaChain& Puma::chain_for(const Vec6& q) const {
  if (!chain_valid_ || q != chain_q_) {
    build_chain(p, q, chain_);
    chain_q_ = q;
    chain_valid_ = true;
  }
  return chain_;
}

Vec6 Puma::bias_nm(const Vec6& q, const Vec6& qd) const { return rne(p, chain_for(q), qd, Vec6{}, p.gravity_mps2); }

void Puma::mass_matrix(const Vec6& q, double M[36]) const { mass_matrix_of(p, chain_for(q), M); }

Vec6 Puma::friction_nm(const Vec6& qd) const {
  Vec6 f{};
  if (!p.friction) return f;
  for (unsigned i = 0; i < 6; ++i) {
    const double G = p.gear_ratio[i];
    const double motor_w = G * qd[i];
    const double coul = motor_w >= 0 ? p.coulomb_pos_motor_nm[i] : -p.coulomb_neg_motor_nm[i];
    // Motor-side friction torque, reflected to the joint through the gear (tau_j = G tau_m).
    // sign(qd) replaced by a linear ramp within +-coulomb_smoothing_radps of rest (cheap, and
    // no chattering at the 10 kHz step).
    double ramp = motor_w / (p.coulomb_smoothing_radps * std::fabs(G));
    ramp = ramp > 1.0 ? 1.0 : (ramp < -1.0 ? -1.0 : ramp);
    const double tm = p.viscous_motor_nms[i] * motor_w + coul * ramp;
    f[i] = G * tm;
  }
  return f;
}

Vec6 Puma::friction_slope(const Vec6& qd) const {
  Vec6 c{};
  if (!p.friction) return c;
  for (unsigned i = 0; i < 6; ++i) {
    const double G = p.gear_ratio[i];
    const double motor_w = G * qd[i];
    c[i] = G * G * p.viscous_motor_nms[i];
    const double w = p.coulomb_smoothing_radps * std::fabs(G);
    if (std::fabs(motor_w) < w) c[i] += std::fabs(G) * (motor_w >= 0 ? p.coulomb_pos_motor_nm[i] : -p.coulomb_neg_motor_nm[i]) / p.coulomb_smoothing_radps;
  }
  return c;
}

Vec6 Puma::forward_dynamics(const Vec6& q, const Vec6& qd, const Vec6& tau, double implicit_dt) const {
  const Chain& c = chain_for(q);
  double M[36];
  mass_matrix_of(p, c, M);
  if (implicit_dt > 0) {
    const Vec6 slope = friction_slope(qd);
    for (unsigned i = 0; i < 6; ++i) M[i * 6 + i] += implicit_dt * slope[i];
  }
  const Vec6 h = rne(p, c, qd, Vec6{}, p.gravity_mps2);
  const Vec6 fr = friction_nm(qd);
  Vec6 rhs{};
  for (unsigned i = 0; i < 6; ++i) rhs[i] = tau[i] - h[i] - fr[i];
  Vec6 qdd{};
  if (!cholesky_solve(M, rhs, qdd)) return Vec6{};
  return qdd;
}

void Puma::wrist(const Vec6& q, V3& pos, double R[9], double Jv[18], double* Jw) const {
  const Chain& c = chain_for(q);
  M3 Rc{{1, 0, 0, 0, 1, 0, 0, 0, 1}};
  V3 o{};
  V3 origins[6], axes[6];
  #pragma GCC unroll 6
  for (int i = 0; i < 6; ++i) {
    o = o + mul(Rc, c.P[i]);
    Rc = mul(Rc, c.R[i]);
    origins[i] = o;
    axes[i] = V3{Rc.m[2], Rc.m[5], Rc.m[8]};
  }
  pos = o;
  #pragma GCC unroll 6
  for (int k = 0; k < 9; ++k) R[k] = Rc.m[k];
  #pragma GCC unroll 6
  for (int i = 0; i < 6; ++i) {
    const V3 col = cross(axes[i], o - origins[i]);
    Jv[0 * 6 + i] = col.x;
    Jv[1 * 6 + i] = col.y;
    Jv[2 * 6 + i] = col.z;
    if (Jw) {
      Jw[0 * 6 + i] = axes[i].x;
      Jw[1 * 6 + i] = axes[i].y;
      Jw[2 * 6 + i] = axes[i].z;
    }
  }
}

double Puma::energy_j(const Vec6& q, const Vec6& qd) const {
  const Chain c = make_chain(p, q);
  double M[36];
  mass_matrix_of(p, c, M);
  double ke = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) ke += 0.5 * qd[static_cast<unsigned>(i)] * M[i * 6 + j] * qd[static_cast<unsigned>(j)];
  M3 Rc{{1, 0, 0, 0, 1, 0, 0, 0, 1}};
  V3 o{};
  double pe = 0;
  for (int i = 0; i < 6; ++i) {
    o = o + mul(Rc, c.P[i]);
    Rc = mul(Rc, c.R[i]);
    const V3 pc = o + mul(Rc, v3(p.com_m[static_cast<unsigned>(i)]));
    pe += p.mass_kg[static_cast<unsigned>(i)] * p.gravity_mps2 * pc.z;
  }
  return ke + pe;
}

Vec6 Puma::applied_torque_nm(const Vec6& tau_cmd_nm) const {
  Vec6 t{};
  for (unsigned i = 0; i < 6; ++i) {
    const double lim = p.torque_limit_nm[i];
    t[i] = tau_cmd_nm[i] > lim ? lim : (tau_cmd_nm[i] < -lim ? -lim : tau_cmd_nm[i]);
  }
  return t;
}

void Puma::step(double dt, const Vec6& tau_cmd_nm, const V3& wrist_force_n, bool brakes) {
  if (brakes) {
    s.qd_radps = Vec6{};
    return;
  }
  Vec6 tau = applied_torque_nm(tau_cmd_nm);
  if (wrist_force_n.x != 0 || wrist_force_n.y != 0 || wrist_force_n.z != 0) {
    V3 pos;
    double R[9], Jv[18];
    wrist(s.q_rad, pos, R, Jv);
    for (unsigned i = 0; i < 6; ++i)
      tau[i] += Jv[i] * wrist_force_n.x + Jv[6 + i] * wrist_force_n.y + Jv[12 + i] * wrist_force_n.z;
  }
  if (integrator == PumaIntegrator::kRk4) {
    const Vec6 q0 = s.q_rad, v0 = s.qd_radps;
    auto axpy = [](const Vec6& x, double a, const Vec6& y) {
      Vec6 r{};
      for (unsigned i = 0; i < 6; ++i) r[i] = x[i] + a * y[i];
      return r;
    };
    const Vec6 a1 = forward_dynamics(q0, v0, tau);
    const Vec6 q2 = axpy(q0, 0.5 * dt, v0), v2 = axpy(v0, 0.5 * dt, a1);
    const Vec6 a2 = forward_dynamics(q2, v2, tau);
    const Vec6 q3 = axpy(q0, 0.5 * dt, v2), v3 = axpy(v0, 0.5 * dt, a2);
    const Vec6 a3 = forward_dynamics(q3, v3, tau);
    const Vec6 q4 = axpy(q0, dt, v3), v4 = axpy(v0, dt, a3);
    const Vec6 a4 = forward_dynamics(q4, v4, tau);
    for (unsigned i = 0; i < 6; ++i) {
      s.q_rad[i] = q0[i] + dt / 6.0 * (v0[i] + 2 * v2[i] + 2 * v3[i] + v4[i]);
      s.qd_radps[i] = v0[i] + dt / 6.0 * (a1[i] + 2 * a2[i] + 2 * a3[i] + a4[i]);
    }
  } else {
    const Vec6 acc = forward_dynamics(s.q_rad, s.qd_radps, tau, dt);
    for (unsigned i = 0; i < 6; ++i) {
      s.qd_radps[i] += dt * acc[i];
      s.q_rad[i] += dt * s.qd_radps[i];
    }
  }
  for (unsigned i = 0; i < 6; ++i) {
    if (s.q_rad[i] > p.q_max_rad[i]) {
      s.q_rad[i] = p.q_max_rad[i];
      if (s.qd_radps[i] > 0) s.qd_radps[i] = 0;
    } else if (s.q_rad[i] < p.q_min_rad[i]) {
      s.q_rad[i] = p.q_min_rad[i];
      if (s.qd_radps[i] < 0) s.qd_radps[i] = 0;
    }
  }
}

}  // namespace exo::sim
