#include "boards/sim/plant/puma.hpp"

#include <bit>
#include <cmath>
#include <utility>

#include "boards/sim/plant/sincos.hpp"

namespace exo::sim {
namespace {

namespace cp = control::puma;

[[gnu::always_inline]] inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
[[gnu::always_inline]] inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
[[gnu::always_inline]] inline V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
[[gnu::always_inline]] inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
[[gnu::always_inline]] inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
[[gnu::always_inline]] inline V3 v3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
[[gnu::always_inline]] inline V3 diag_mul(V3 I, V3 w) { return {I.x * w.x, I.y * w.y, I.z * w.z}; }

// The PUMA's twists are exactly 0, -90 and +90 degrees (puma_params.hpp), so the joint rotation
// R_{i-1,i} = Rx(alpha_i) Rz(q_i) is a planar rotation by q_i followed by a signed permutation of
// the axes: 4 multiplications per vector instead of 9, and no products with cos(90 deg), which in
// double is 6e-17, not 0. Everything below is written per joint with the joint index a template
// argument, so each joint's rotation and offset are compiled for its own twist and DH lengths.
enum class Twist { kZero, kMinus90, kPlus90 };
constexpr Twist twist_of(double alpha) {
  return alpha == 0.0 ? Twist::kZero : (alpha == -cp::kPi / 2 ? Twist::kMinus90 : Twist::kPlus90);
}
constexpr bool exact_twists() {
  for (const auto& r : cp::kDh)
    if (r.alpha_rad != 0.0 && r.alpha_rad != cp::kPi / 2 && r.alpha_rad != -cp::kPi / 2) return false;
  return true;
}
static_assert(exact_twists(), "the PUMA's arm dynamics are written for twists of 0 and +-90 degrees");
template <int I>
inline constexpr Twist kTwist = twist_of(cp::kDh[I].alpha_rad);
// Origin of frame i in frame i-1: (a, -sin(alpha) d, cos(alpha) d).
template <int I>
inline constexpr V3 kP = kTwist<I> == Twist::kZero      ? V3{cp::kDh[I].a_m, 0.0, cp::kDh[I].d_m}
                         : kTwist<I> == Twist::kMinus90 ? V3{cp::kDh[I].a_m, cp::kDh[I].d_m, 0.0}
                                                        : V3{cp::kDh[I].a_m, -cp::kDh[I].d_m, 0.0};

// f(integral_constant<0>) ... f(integral_constant<N-1>), or from N-1 down to 0: the joint loops,
// unrolled with the joint index known at compile time.
template <int N, class F>
[[gnu::always_inline]] inline void up_to(F&& f) {
  [&]<int... K>(std::integer_sequence<int, K...>) __attribute__((always_inline)) { (f(std::integral_constant<int, K>{}), ...); }(std::make_integer_sequence<int, N>{});
}
template <int N, class F>
[[gnu::always_inline]] inline void down_from(F&& f) {
  [&]<int... K>(std::integer_sequence<int, K...>) __attribute__((always_inline)) { (f(std::integral_constant<int, N - 1 - K>{}), ...); }(std::make_integer_sequence<int, N>{});
}

using Chain = PumaChain;

// R_I v.
template <int I>
[[gnu::always_inline]] inline V3 rot(const Chain& ch, V3 v) {
  const double c = ch.c[I], s = ch.s[I];
  const double x = c * v.x - s * v.y, y = s * v.x + c * v.y;
  if constexpr (kTwist<I> == Twist::kZero) return {x, y, v.z};
  else if constexpr (kTwist<I> == Twist::kMinus90) return {x, v.z, -y};
  else return {x, -v.z, y};
}
// R_I^T v.
template <int I>
[[gnu::always_inline]] inline V3 rot_t(const Chain& ch, V3 v) {
  const double c = ch.c[I], s = ch.s[I];
  V3 u = v;  // Rx(alpha)^T v
  if constexpr (kTwist<I> == Twist::kMinus90) u = V3{v.x, -v.z, v.y};
  else if constexpr (kTwist<I> == Twist::kPlus90) u = V3{v.x, v.z, -v.y};
  return {c * u.x + s * u.y, c * u.y - s * u.x, u.z};
}
// A u - B v for constants A, B, without the products with a zero constant.
template <double A, double B>
[[gnu::always_inline]] inline double lin(double u, double v) {
  if constexpr (A == 0.0 && B == 0.0) return 0.0;
  else if constexpr (B == 0.0) return A * u;
  else if constexpr (A == 0.0) return -(B * v);
  else return A * u - B * v;
}
// a x P_I and P_I x b.
template <int I>
[[gnu::always_inline]] inline V3 cross_p(V3 a) {
  constexpr V3 P = kP<I>;
  return {lin<P.z, P.y>(a.y, a.z), lin<P.x, P.z>(a.z, a.x), lin<P.y, P.x>(a.x, a.y)};
}
template <int I>
[[gnu::always_inline]] inline V3 p_cross(V3 b) {
  constexpr V3 P = kP<I>;
  return {lin<P.y, P.z>(b.z, b.y), lin<P.z, P.x>(b.x, b.z), lin<P.x, P.y>(b.y, b.x)};
}
// Whether frame I's origin is frame I-1's (the wrist's joints): then the terms with P_I are zero
// and left out.
template <int I>
inline constexpr bool kAtOrigin = kP<I>.x == 0.0 && kP<I>.y == 0.0 && kP<I>.z == 0.0;
// v + P_I.
template <int I>
[[gnu::always_inline]] inline V3 plus_p(V3 v) {
  constexpr V3 P = kP<I>;
  if constexpr (P.x != 0.0) v.x += P.x;
  if constexpr (P.y != 0.0) v.y += P.y;
  if constexpr (P.z != 0.0) v.z += P.z;
  return v;
}

// A symmetric 3x3 (an inertia).
struct Sym3 {
  double xx = 0, yy = 0, zz = 0, xy = 0, xz = 0, yz = 0;
};
// R_I S R_I^T: the planar rotation of the xy block and of the (xz, yz) pair, then the twist's
// signed permutation.
template <int I>
[[gnu::always_inline]] inline Sym3 rot_sym(const Chain& ch, const Sym3& S) {
  const double c = ch.c[I], s = ch.s[I];
  const double a0 = c * S.xx - s * S.xy, b0 = c * S.xy - s * S.yy;  // row 0 of Rz S
  const double a1 = s * S.xx + c * S.xy, b1 = s * S.xy + c * S.yy;  // row 1
  const Sym3 T{c * a0 - s * b0, s * a1 + c * b1, S.zz, s * a0 + c * b0, c * S.xz - s * S.yz, s * S.xz + c * S.yz};
  if constexpr (kTwist<I> == Twist::kZero) return T;
  else if constexpr (kTwist<I> == Twist::kMinus90) return Sym3{T.xx, T.zz, T.yy, T.xz, -T.xy, -T.yz};
  else return Sym3{T.xx, T.zz, T.yy, -T.xz, T.xy, -T.yz};
}
// acc += K a (+ K2 b) for constants K, K2, the terms with a zero constant left out.
template <double K>
[[gnu::always_inline]] inline void acc1(double& acc, double a) {
  if constexpr (K != 0.0) acc += K * a;
}
template <double K, double K2>
[[gnu::always_inline]] inline void acc2(double& acc, double a, double b) {
  if constexpr (K != 0.0 && K2 != 0.0) acc += K * a + K2 * b;
  else if constexpr (K != 0.0) acc += K * a;
  else if constexpr (K2 != 0.0) acc += K2 * b;
}
// A body of mass m whose inertia about the origin of frame I is S and whose first moment m c is
// g (both already rotated into frame I-1): S becomes its inertia about the origin of frame I-1,
// S + m (|P|^2 E - P P^T) + 2 (P.g) E - P g^T - g P^T, and the first moment g + m P.
template <int I>
[[gnu::always_inline]] inline void translate(Sym3& S, V3& g, double m) {
  constexpr V3 P = kP<I>;
  constexpr double pp = P.x * P.x + P.y * P.y + P.z * P.z;
  acc1<pp - P.x * P.x>(S.xx, m);
  acc1<pp - P.y * P.y>(S.yy, m);
  acc1<pp - P.z * P.z>(S.zz, m);
  acc1<-P.x * P.y>(S.xy, m);
  acc1<-P.x * P.z>(S.xz, m);
  acc1<-P.y * P.z>(S.yz, m);
  acc2<2 * P.y, 2 * P.z>(S.xx, g.y, g.z);
  acc2<2 * P.x, 2 * P.z>(S.yy, g.x, g.z);
  acc2<2 * P.x, 2 * P.y>(S.zz, g.x, g.y);
  acc2<-P.x, -P.y>(S.xy, g.y, g.x);
  acc2<-P.x, -P.z>(S.xz, g.z, g.x);
  acc2<-P.y, -P.z>(S.yz, g.z, g.y);
  acc1<P.x>(g.x, m);
  acc1<P.y>(g.y, m);
  acc1<P.z>(g.z, m);
}

void build_chain(const Vec6& q, Chain& ch) {
#pragma GCC unroll 3
  for (unsigned i = 0; i < 6; i += 2) {  // two joints per vector (sin_cos2: the same bits as sin_cos)
    D2 s, c;
    sin_cos2(q[i], q[i + 1], s, c);
    // Stored as pairs: the frames' loads of pairs are forwarded from them.
    store_pair(&ch.c[i], c);
    store_pair(&ch.s[i], s);
  }
}

// Craig's recursive Newton-Euler over the joint transforms, qdd = 0 (rotors excluded). Link 0
// turns about the base's z axis, which is along gravity (twist 0, origin at the base's): from
// rest w = qd0 z, wd = 0 and vd = g z there, and its own inertial forces have no moment about z
// (its inertia is principal in its frame) and reach no other joint, so the recursion starts at
// link 1.
static_assert(kTwist<0> == Twist::kZero && kP<0>.x == 0.0 && kP<0>.y == 0.0 && kP<0>.z == 0.0);
Vec6 rne(const PumaParams& p, const Chain& ch, const Vec6& qd, double g) {
  V3 w{0, 0, qd[0]}, wd{}, vd{0, 0, g};
  V3 F[6], N[6];
  up_to<5>([&](auto K) {
    constexpr int i = K + 1;
    const V3 w_prev = rot_t<i>(ch, w);
    const double qdi = qd[i];
    const V3 wi{w_prev.x, w_prev.y, w_prev.z + qdi};
    const V3 wdi = rot_t<i>(ch, wd) + V3{w_prev.y * qdi, -(w_prev.x * qdi), 0.0};  // + w_prev x qd z
    V3 vdi;
    if constexpr (kAtOrigin<i>) vdi = rot_t<i>(ch, vd);
    else vdi = rot_t<i>(ch, cross_p<i>(wd) + cross(w, cross_p<i>(w)) + vd);
    const V3 pc = v3(p.com_m[i]);
    const V3 I = v3(p.inertia_kgm2[i]);
    const V3 vc = cross(wdi, pc) + cross(wi, cross(wi, pc)) + vdi;
    F[i] = p.mass_kg[i] * vc;
    N[i] = diag_mul(I, wdi) + cross(wi, diag_mul(I, wi));
    w = wi;
    wd = wdi;
    vd = vdi;
  });
  Vec6 tau{};
  V3 f{}, n{};
  down_from<6>([&](auto J) {
    constexpr int i = J;
    if constexpr (i == 5) {
      f = F[i];
      n = N[i] + cross(v3(p.com_m[i]), F[i]);
    } else if constexpr (i > 0) {
      const V3 Rf = rot<i + 1>(ch, f);
      n = N[i] + rot<i + 1>(ch, n) + cross(v3(p.com_m[i]), F[i]);
      if constexpr (!kAtOrigin<i + 1>) n = n + p_cross<i + 1>(Rf);
      f = Rf + F[i];
    } else {
      n = rot<1>(ch, n) + p_cross<1>(rot<1>(ch, f));
    }
    tau[i] = n.z;
  });
  return tau;
}

// In-place lower Cholesky factor of the symmetric positive-definite A (false if it is not) with
// the reciprocals of its diagonal, and the two triangular solves with the factor (unrolled: GCC
// -O2 kept the triangles as loops with their index arithmetic; the solves inlined, so that the
// step's x stays in registers instead of being stored in pieces and reloaded in pairs, a
// store-forwarding stall). The solves multiply by the
// reciprocals and subtract the newest unknown last: each unknown then waits on one multiply-add
// and one multiply of the one before it, not on a division and the whole sum.
bool cholesky_factor(double A[36], double inv_diag[6]) {
#pragma GCC unroll 6
  for (int j = 0; j < 6; ++j) {
    double s = A[j * 6 + j];
#pragma GCC unroll 6
    for (int k = 0; k < j; ++k) s -= A[j * 6 + k] * A[j * 6 + k];
    if (!(s > 0)) return false;
    const double djj = std::sqrt(s);
    A[j * 6 + j] = djj;
    inv_diag[j] = 1.0 / djj;
#pragma GCC unroll 6
    for (int i = j + 1; i < 6; ++i) {
      double t = A[i * 6 + j];
#pragma GCC unroll 6
      for (int k = 0; k < j; ++k) t -= A[i * 6 + k] * A[j * 6 + k];
      A[i * 6 + j] = t / djj;
    }
  }
  return true;
}
[[gnu::always_inline]] inline void cholesky_subst(const double L[36], const double inv_diag[6], const Vec6& b, Vec6& x) {
  double y[6];
#pragma GCC unroll 6
  for (int i = 0; i < 6; ++i) {
    double t = b[static_cast<unsigned>(i)];
#pragma GCC unroll 6
    for (int k = 0; k < i; ++k) t -= L[i * 6 + k] * y[k];
    y[i] = t * inv_diag[i];
  }
#pragma GCC unroll 6
  for (int i = 5; i >= 0; --i) {
    double t = y[i];
#pragma GCC unroll 6
    for (int k = 5; k > i; --k) t -= L[k * 6 + i] * x[static_cast<unsigned>(k)];
    x[static_cast<unsigned>(i)] = t * inv_diag[i];
  }
}
bool cholesky_solve(double A[36], const Vec6& b, Vec6& x) {
  double inv_diag[6];
  if (!cholesky_factor(A, inv_diag)) return false;
  cholesky_subst(A, inv_diag, b, x);
  return true;
}

// Composite-rigid-body algorithm: column j of M is the joint torque needed to give links j..6,
// rigid together, unit angular acceleration about z_j from rest (no gravity). Same numbers as
// six unit-acceleration RNE passes (a test checks it) at a fraction of the cost. The composite is
// kept as its mass, first moment and inertia about the origin of frame j (no centre of mass to
// divide out, no shifts to and from it).
void mass_matrix_of(const PumaParams& p, const Chain& ch, double M[36]) {
  double m = 0;  // composite of links j..6 in frame j: mass, first moment, inertia about origin j
  V3 h{};
  Sym3 S{};
  down_from<6>([&](auto J) {
    constexpr int j = J;
    if constexpr (j < 5) {  // bring the composite of j+1.. into frame j
      h = rot<j + 1>(ch, h);
      S = rot_sym<j + 1>(ch, S);
      translate<j + 1>(S, h, m);
    }
    // Link j: its principal inertia about its centre of mass, moved to origin j.
    const double ml = p.mass_kg[j];
    const V3 cl = v3(p.com_m[j]);
    const double dd = dot(cl, cl);
    m += ml;
    h = h + ml * cl;
    S.xx += p.inertia_kgm2[j][0] + ml * (dd - cl.x * cl.x);
    S.yy += p.inertia_kgm2[j][1] + ml * (dd - cl.y * cl.y);
    S.zz += p.inertia_kgm2[j][2] + ml * (dd - cl.z * cl.z);
    S.xy -= ml * (cl.x * cl.y);
    S.xz -= ml * (cl.x * cl.z);
    S.yz -= ml * (cl.y * cl.z);
    // Column j: force and moment at origin j for unit angular acceleration about z_j.
    V3 f{-h.y, h.x, 0};
    V3 n{S.xz, S.yz, S.zz};
    M[j * 6 + j] = n.z;
    down_from<j>([&](auto K) {
      constexpr int i = K;
      const V3 fr = rot<i + 1>(ch, f);
      n = rot<i + 1>(ch, n);
      if constexpr (!kAtOrigin<i + 1>) n = n + p_cross<i + 1>(fr);
      f = fr;
      M[i * 6 + j] = n.z;
      M[j * 6 + i] = n.z;
    });
  });
  if (p.motor_inertia)
#pragma GCC unroll 6
    for (unsigned i = 0; i < 6; ++i) M[i * 6 + i] += p.rotor_inertia_kgm2[i] * p.gear_ratio[i] * p.gear_ratio[i];
}

// The frames of the chain in the base frame: frame i's axes (the columns of R_0i) and origin.
struct BaseFrames {
  V3 x[6], y[6], z[6], o[6];
};
// Inlined (the lambda too) where it is used: the caller's reads of the frames then come from
// registers, not from 8-byte stores reloaded in pairs (a store-forwarding stall).
[[gnu::always_inline]] inline void base_frames(const Chain& ch, BaseFrames& b) {
  V3 cx{1, 0, 0}, cy{0, 1, 0}, cz{0, 0, 1}, o{};
  up_to<6>([&](auto J) __attribute__((always_inline)) {
    constexpr int i = J;
    constexpr V3 P = kP<i>;  // o += R_0,i-1 P_i
    if constexpr (P.x != 0.0) o = o + P.x * cx;
    if constexpr (P.y != 0.0) o = o + P.y * cy;
    if constexpr (P.z != 0.0) o = o + P.z * cz;
    // R_0,i-1 Rx(alpha): the twist's signed permutation of the columns; then Rz(q).
    V3 ax = cx, ay = cy, az = cz;
    if constexpr (kTwist<i> == Twist::kMinus90) {
      ay = V3{-cz.x, -cz.y, -cz.z};
      az = cy;
    } else if constexpr (kTwist<i> == Twist::kPlus90) {
      ay = cz;
      az = V3{-cy.x, -cy.y, -cy.z};
    }
    const double c = ch.c[i], s = ch.s[i];
    cx = c * ax + s * ay;
    cy = c * ay - s * ax;
    cz = az;
    b.x[i] = cx;
    b.y[i] = cy;
    b.z[i] = cz;
    b.o[i] = o;
  });
}

}  // namespace

const PumaChain& Puma::chain_for(const Vec6& q) const {
  if (!chain_valid_ || !all_lanes(eq_lanes(q, chain_q_))) {
    build_chain(q, chain_);
    chain_q_ = q;
    chain_valid_ = true;
  }
  return chain_;
}

Vec6 Puma::bias_nm(const Vec6& q, const Vec6& qd) const { return rne(p, chain_for(q), qd, p.gravity_mps2); }

void Puma::mass_matrix(const Vec6& q, double M[36]) const { mass_matrix_of(p, chain_for(q), M); }

namespace {
// Two joints per SSE2 vector (GCC's vector extension), each lane the scalar form's operations in
// its order: the same bits as one joint at a time, with half the instructions and no branches.
[[gnu::always_inline]] inline D2 pick(Lanes2 m, D2 a, D2 b) {  // m ? a : b per lane
  return reinterpret_cast<D2>((m & reinterpret_cast<Lanes2>(a)) | (~m & reinterpret_cast<Lanes2>(b)));
}
[[gnu::always_inline]] inline D2 splat(double x) { return D2{x, x}; }
// a < b ? a : b and a > b ? a : b per lane: SSE2's minpd and maxpd are exactly these (with a NaN,
// b), so GCC emits one instruction for each.
[[gnu::always_inline]] inline D2 min_lanes(D2 a, D2 b) { return a < b ? a : b; }
[[gnu::always_inline]] inline D2 max_lanes(D2 a, D2 b) { return a > b ? a : b; }

// The joint friction and, when slope is given, its derivative dF/dqd (per joint), in one pass.
[[gnu::always_inline]] inline void friction_of(const PumaParams& p, const Vec6& qd, Vec6& f, Vec6* slope) {
  if (!p.friction) return;
  const Lanes2 sign = reinterpret_cast<Lanes2>(splat(-0.0));
  const D2 smooth = splat(p.coulomb_smoothing_radps), one = splat(1.0), minus_one = splat(-1.0), zero = splat(0.0);
#pragma GCC unroll 3
  for (unsigned i = 0; i < 6; i += 2) {
    const D2 G = load_pair(&p.gear_ratio[i]), visc = load_pair(&p.viscous_motor_nms[i]);
    const D2 motor_w = G * load_pair(&qd[i]);
    const D2 coul = pick(motor_w >= zero, load_pair(&p.coulomb_pos_motor_nm[i]), -load_pair(&p.coulomb_neg_motor_nm[i]));
    // Motor-side friction torque, reflected to the joint through the gear (tau_j = G tau_m).
    // sign(qd) replaced by a linear ramp within +-coulomb_smoothing_radps of rest (cheap, and
    // no chattering at the 10 kHz step).
    const D2 abs_g = reinterpret_cast<D2>(reinterpret_cast<Lanes2>(G) & ~sign);
    const D2 w = smooth * abs_g;
    D2 ramp = motor_w / w;
    ramp = max_lanes(minus_one, min_lanes(one, ramp));  // ramp > 1 ? 1 : (ramp < -1 ? -1 : ramp)
    const D2 tm = visc * motor_w + coul * ramp;
    store_pair(&f[i], G * tm);
    if (slope) {
      const D2 viscous = G * G * visc;
      const D2 abs_w = reinterpret_cast<D2>(reinterpret_cast<Lanes2>(motor_w) & ~sign);
      store_pair(&(*slope)[i], pick(abs_w < w, viscous + abs_g * coul / smooth, viscous));
    }
  }
}
}  // namespace

Vec6 Puma::friction_nm(const Vec6& qd) const {
  Vec6 f{};
  friction_of(p, qd, f, nullptr);
  return f;
}

Vec6 Puma::friction_slope(const Vec6& qd) const {
  Vec6 f{}, c{};
  friction_of(p, qd, f, &c);
  return c;
}

Vec6 Puma::forward_dynamics(const Vec6& q, const Vec6& qd, const Vec6& tau, double implicit_dt) const {
  const Chain& c = chain_for(q);
  double M[36];
  mass_matrix_of(p, c, M);
  Vec6 fr{}, slope{};
  friction_of(p, qd, fr, implicit_dt > 0 ? &slope : nullptr);
  if (implicit_dt > 0)
#pragma GCC unroll 6
    for (unsigned i = 0; i < 6; ++i) M[i * 6 + i] += implicit_dt * slope[i];
  const Vec6 h = rne(p, c, qd, p.gravity_mps2);
  Vec6 rhs{};
#pragma GCC unroll 6
  for (unsigned i = 0; i < 6; ++i) rhs[i] = tau[i] - h[i] - fr[i];
  Vec6 qdd{};
  if (!cholesky_solve(M, rhs, qdd)) return Vec6{};
  return qdd;
}

// Inlined into step (its only caller): the accelerations stay in registers for the update.
[[gnu::always_inline]] inline Vec6 Puma::step_accel(const Vec6& q, const Vec6& qd, const Vec6& tau, double dt) {
  Vec6 fr{}, slope{};
  friction_of(p, qd, fr, &slope);
  // M + dt dF/dqd factored again when a joint's friction slope changed (it enters or leaves the
  // Coulomb ramp), the step changed, or a joint moved more than mass_hold_rad since the factor.
  bool refactor = !held_.valid || held_.dt != dt || !all_lanes(eq_lanes(held_.slope, slope));
  if (!refactor) {
    // The largest |q - q_held| (d > moved ? d : moved over the joints: a NaN never taken, so the
    // order does not matter), two joints per vector.
    const Lanes2 abs_mask = ~reinterpret_cast<Lanes2>(splat(-0.0));
    D2 moved2 = splat(0.0);
#pragma GCC unroll 3
    for (unsigned i = 0; i < 6; i += 2)
      moved2 = max_lanes(reinterpret_cast<D2>(reinterpret_cast<Lanes2>(load_pair(&q[i]) - load_pair(&held_.q[i])) & abs_mask), moved2);
    const double moved = moved2[1] > moved2[0] ? moved2[1] : moved2[0];
    refactor = !(p.mass_hold_rad > 0 && moved <= p.mass_hold_rad);
  }
  if (refactor) {
    mass_matrix_of(p, chain_for(q), held_.L);
#pragma GCC unroll 6
    for (unsigned i = 0; i < 6; ++i) held_.L[i * 6 + i] += dt * slope[i];
    held_.valid = cholesky_factor(held_.L, held_.inv_diag);
    held_.q = q;
    held_.slope = slope;
    held_.dt = dt;
    if (!held_.valid) return Vec6{};
  }
  // The bias by RNE every bias_every steps, in between extrapolated along the line through its
  // last two evaluations; only while the state is the one the previous step left (not after the
  // brakes, a stop or someone setting it).
  Vec6 h{};
  const unsigned every = p.bias_every > 0 ? p.bias_every : 1u;
  const bool continues = bias_.valid && bias_.dt == dt && all_lanes(eq_lanes(q, bias_.q_next) & eq_lanes(qd, bias_.qd_next));
  if (continues && bias_.span > 0 && bias_.age + 1 < every) {
    ++bias_.age;
    const double k = static_cast<double>(bias_.age) / static_cast<double>(bias_.span);
    const D2 k2 = splat(k);
#pragma GCC unroll 3
    for (unsigned i = 0; i < 6; i += 2) store_pair(&h[i], load_pair(&bias_.h[i]) + k2 * (load_pair(&bias_.h[i]) - load_pair(&bias_.h_prev[i])));
  } else {
    h = rne(p, chain_for(q), qd, p.gravity_mps2);
    bias_.span = continues ? bias_.age + 1 : 0u;
    bias_.h_prev = bias_.h;
    bias_.h = h;
    bias_.age = 0;
    bias_.dt = dt;
    bias_.valid = true;
  }
  Vec6 rhs{};
#pragma GCC unroll 6
  for (unsigned i = 0; i < 6; ++i) rhs[i] = tau[i] - h[i] - fr[i];
  Vec6 qdd{};
  cholesky_subst(held_.L, held_.inv_diag, rhs, qdd);
  return qdd;
}

void Puma::wrist(const Vec6& q, V3& pos, double R[9], double Jv[18], double* Jw) const {
  BaseFrames b;
  base_frames(chain_for(q), b);
  const V3 o = b.o[5];
  pos = o;
  // R (row-major, its columns b.x[5], b.y[5], b.z[5]) stored in pairs: the flange's frames right
  // after load it in pairs, which from element stores would be store-forwarding stalls.
  const V3 rx = b.x[5], ry = b.y[5], rz = b.z[5];
  store_pair(R, D2{rx.x, ry.x});
  store_pair(R + 2, D2{rz.x, rx.y});
  store_pair(R + 4, D2{ry.y, rz.y});
  store_pair(R + 6, D2{rx.z, ry.z});
  R[8] = rz.z;
#pragma GCC unroll 6
  for (int i = 0; i < 6; ++i) {
    const V3 col = cross(b.z[i], o - b.o[i]);
    Jv[0 * 6 + i] = col.x;
    Jv[1 * 6 + i] = col.y;
    Jv[2 * 6 + i] = col.z;
    if (Jw) {
      Jw[0 * 6 + i] = b.z[i].x;
      Jw[1 * 6 + i] = b.z[i].y;
      Jw[2 * 6 + i] = b.z[i].z;
    }
  }
}

double Puma::energy_j(const Vec6& q, const Vec6& qd) const {
  Chain c{};
  build_chain(q, c);
  double M[36];
  mass_matrix_of(p, c, M);
  double ke = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) ke += 0.5 * qd[static_cast<unsigned>(i)] * M[i * 6 + j] * qd[static_cast<unsigned>(j)];
  BaseFrames b;
  base_frames(c, b);
  double pe = 0;
  for (unsigned i = 0; i < 6; ++i) {
    const V3 com = v3(p.com_m[i]);
    const double z = b.o[i].z + b.x[i].z * com.x + b.y[i].z * com.y + b.z[i].z * com.z;
    pe += p.mass_kg[i] * p.gravity_mps2 * z;
  }
  return ke + pe;
}

Vec6 Puma::applied_torque_nm(const Vec6& tau_cmd_nm) const {
  Vec6 t{};
#pragma GCC unroll 3
  for (unsigned i = 0; i < 6; i += 2) {  // t > lim ? lim : (t < -lim ? -lim : t), two joints at a time
    const D2 lim = load_pair(&p.torque_limit_nm[i]), tau = load_pair(&tau_cmd_nm[i]);
    store_pair(&t[i], pick(tau > lim, lim, max_lanes(-lim, tau)));
  }
  return t;
}

// The mechanical stops on the new state q, qd (a joint past a stop is put on it and its speed
// into the stop zeroed), then the state stored, two joints per vector (the chain's and the
// compares' loads of it are of pairs: each is forwarded from one store).
[[gnu::always_inline]] inline void Puma::stop_and_store(const Vec6& q, const Vec6& qd) {
#pragma GCC unroll 3
  for (unsigned i = 0; i < 6; i += 2) {
    double qs[2] = {q[i], q[i + 1]}, qds[2] = {qd[i], qd[i + 1]};
#pragma GCC unroll 2
    for (unsigned k = 0; k < 2; ++k) {
      if (qs[k] > p.q_max_rad[i + k]) {
        qs[k] = p.q_max_rad[i + k];
        if (qds[k] > 0) qds[k] = 0;
      } else if (qs[k] < p.q_min_rad[i + k]) {
        qs[k] = p.q_min_rad[i + k];
        if (qds[k] < 0) qds[k] = 0;
      }
    }
    const D2 qn{qs[0], qs[1]}, qdn{qds[0], qds[1]};
    store_pair(&s.q_rad[i], qn);
    store_pair(&s.qd_radps[i], qdn);
    store_pair(&bias_.q_next[i], qn);
    store_pair(&bias_.qd_next[i], qdn);
  }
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
#pragma GCC unroll 6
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
    Vec6 q, qd;
    for (unsigned i = 0; i < 6; ++i) {
      q[i] = q0[i] + dt / 6.0 * (v0[i] + 2 * v2[i] + 2 * v3[i] + v4[i]);
      qd[i] = v0[i] + dt / 6.0 * (a1[i] + 2 * a2[i] + 2 * a3[i] + a4[i]);
    }
    stop_and_store(q, qd);
  } else {
    const bool options = p.mass_hold_rad > 0 || p.bias_every > 1;
    const Vec6 acc = options ? step_accel(s.q_rad, s.qd_radps, tau, dt) : forward_dynamics(s.q_rad, s.qd_radps, tau, dt);
    Vec6 q, qd;
#pragma GCC unroll 6
    for (unsigned i = 0; i < 6; ++i) {
      qd[i] = s.qd_radps[i] + dt * acc[i];
      q[i] = s.q_rad[i] + dt * qd[i];
    }
    stop_and_store(q, qd);
  }
}


}  // namespace exo::sim
