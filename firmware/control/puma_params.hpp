// PUMA 560 parameters: the dissertation's Maple appendix (Armstrong, Khatib & Burdick 1986, with
// the dissertation's heavier link 6), Craig's modified Denavit-Hartenberg convention. These are the
// one source for the full recursive Newton-Euler, the kinematics and (mirrored, checked by a test)
// the symbolic generator in host_tools/dyngen.
#pragma once
#include <array>

namespace exo::control::puma {

inline constexpr int kDof = 6;
inline constexpr double kPi = 3.14159265358979323846;

// Modified DH row i: frame i-1 -> i is Rx(alpha) Tx(a) Rz(theta) Tz(d).
struct DhRow {
  double alpha_rad;
  double a_m;
  double d_m;
};
inline constexpr std::array<DhRow, kDof> kDh{{
    {0.0, 0.0, 0.0},
    {-kPi / 2, 0.0, 0.2435},
    {0.0, 0.4318, -0.0934},
    {kPi / 2, -0.0203, 0.4331},
    {-kPi / 2, 0.0, 0.0},
    {kPi / 2, 0.0, 0.0},
}};

inline constexpr std::array<double, kDof> kMass_kg{0.0, 17.4, 4.8, 0.82, 0.35, 0.63};
// Principal inertias about each link's centre of mass, link frame (the appendix prints I1zz "035").
inline constexpr std::array<std::array<double, 3>, kDof> kInertia_kgm2{{
    {0.0, 0.0, 0.35},
    {0.13, 0.524, 0.539},
    {0.066, 0.0125, 0.086},
    {0.0018, 0.0018, 0.0013},
    {0.0003, 0.0003, 0.0004},
    {0.00015, 0.00015, 0.00004},
}};
inline constexpr std::array<std::array<double, 3>, kDof> kCom_m{{
    {0.0, 0.0, 0.0},
    {0.068, 0.006, -0.016},
    {0.0, -0.07, 0.014},
    {0.0, 0.0, -0.019},
    {0.0, 0.0, 0.0},
    {0.0, 0.0, 0.06},
}};
// The payload: the exoskeleton the PUMA carries on its flange, 1.3 kg (section 2.2: "The whole
// Exoskeleton system is relatively small in size (1.3Kg)"). The dissertation gives no centre of
// mass or inertia: [A] centre of mass on the flange axis z6, 80 mm beyond the wrist centre (the
// flange is 56 mm out, the exoskeleton's base plate just beyond it); inertia of a 1.3 kg box of
// 120 x 120 x 80 mm about its centre, axes along frame 6. On z6 with axes along frame 6, it keeps
// link 6's inertia diagonal when merged (arm_inertials). Its kinematic mounting (where the
// knuckle and the finger's flexion plane are) is the rig's: firmware/rig/rig.hpp.
struct LinkInertial {
  double mass_kg;
  std::array<double, 3> com_m;         // link frame
  std::array<double, 3> inertia_kgm2;  // principal, about the centre of mass, link-frame axes
};
inline constexpr LinkInertial kExoPayload{1.3, {0.0, 0.0, 0.08}, {0.0023, 0.0023, 0.0031}};

// Every link's inertial parameters, link 6 with the payload merged into it or bare.
struct ArmInertials {
  std::array<double, kDof> mass_kg;
  std::array<std::array<double, 3>, kDof> com_m;
  std::array<std::array<double, 3>, kDof> inertia_kgm2;
};
constexpr ArmInertials arm_inertials(bool payload) {
  ArmInertials a{kMass_kg, kCom_m, kInertia_kgm2};
  if (!payload) return a;
  const LinkInertial& p = kExoPayload;
  const double m6 = kMass_kg[5], m = m6 + p.mass_kg;
  const auto& c6 = kCom_m[5];
  std::array<double, 3> c{};
  for (unsigned k = 0; k < 3; ++k) c[k] = (m6 * c6[k] + p.mass_kg * p.com_m[k]) / m;
  // Parallel axis about the merged centre; both centres on z6, so only x and y gain a term.
  const double d6 = c6[2] - c[2], dp = p.com_m[2] - c[2];
  const double shift = m6 * d6 * d6 + p.mass_kg * dp * dp;
  a.mass_kg[5] = m;
  a.com_m[5] = c;
  a.inertia_kgm2[5] = {kInertia_kgm2[5][0] + p.inertia_kgm2[0] + shift, kInertia_kgm2[5][1] + p.inertia_kgm2[1] + shift,
                       kInertia_kgm2[5][2] + p.inertia_kgm2[2]};
  return a;
}
static_assert(kCom_m[5][0] == 0.0 && kCom_m[5][1] == 0.0 && kExoPayload.com_m[0] == 0.0 && kExoPayload.com_m[1] == 0.0,
              "arm_inertials merges centres on z6 only");
inline constexpr ArmInertials kBareArm = arm_inertials(false);
inline constexpr ArmInertials kLoadedArm = arm_inertials(true);  // the rig: the arm with the exoskeleton

// Craig's trick: gravity as an upward base acceleration (base z up).
inline constexpr double kGravity_mps2 = 9.81;

// Rotor inertia (motor side) and gear ratio, as in Armstrong's model / mdl_puma560akb. The
// dissertation replaced motor 2's inertia by an unpublished value; we keep Armstrong's.
inline constexpr std::array<double, kDof> kMotorInertia_kgm2{291e-6, 409e-6, 299e-6, 35e-6, 35e-6, 35e-6};
inline constexpr std::array<double, kDof> kGearRatio{-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686};

// Reflected rotor inertia at the joint, Jm G^2 [kg m^2] (about 1.14, 4.75, 0.86, 0.20, 0.18, 0.21).
constexpr double reflected_inertia(int i) {
  return kMotorInertia_kgm2[static_cast<unsigned>(i)] * kGearRatio[static_cast<unsigned>(i)] *
         kGearRatio[static_cast<unsigned>(i)];
}

// Friction, motor side (standard-DH toolbox model): viscous [N m s/rad], Coulomb (+, -) [N m].
// Reflected to the joint: B G^2 and Tc |G|. Used by the sim plant, not by the model.
inline constexpr std::array<double, kDof> kMotorViscous{1.48e-3, 0.817e-3, 1.38e-3, 71.2e-6, 82.6e-6, 36.7e-6};
inline constexpr std::array<double, kDof> kMotorCoulombPos{0.395, 0.126, 0.132, 11.2e-3, 9.26e-3, 3.96e-3};
inline constexpr std::array<double, kDof> kMotorCoulombNeg{-0.435, -0.071, -0.105, -16.9e-3, -14.5e-3, -10.5e-3};

// Model defaults, NOT the rig's figures: the tests, the benchmarks and the host tools use them;
// the app replaces every one of them by the board's (firmware/rig/rig.hpp, the one place
// for hardware figures) before the first control step (firmware/app/puma.cpp, tested by
// test_puma_app's RunsWithTheRigsLimits). docs/dynamics.md compares the two sets.
//
// Joint limits [rad]: the ranges commonly quoted for the PUMA 560 (+-160, +-110, +-135, +-266,
// +-100, +-266 deg), narrower than the rig's mechanical stops on joints 2 to 4; the tests sample
// random poses in them.
inline constexpr std::array<double, kDof> kJointMin_rad{-160 * kPi / 180, -110 * kPi / 180, -135 * kPi / 180,
                                                        -266 * kPi / 180, -100 * kPi / 180, -266 * kPi / 180};
inline constexpr std::array<double, kDof> kJointMax_rad{160 * kPi / 180, 110 * kPi / 180, 135 * kPi / 180,
                                                        266 * kPi / 180, 100 * kPi / 180, 266 * kPi / 180};
// Peak joint torques [N m] as commonly quoted for the PUMA 560 (the TRC004 DACs' full scale
// through the rig's scale factors is the same to 5 %), and joint speed limits [rad/s] that pass
// the Fig. 2-14 circle (its joint speeds reach 1.4, 1.6, 2.2, 1.8, 0.6, 0.5 rad/s) with margin
// (assumptions, not in the dissertation).
inline constexpr std::array<double, kDof> kTorqueMax_nm{97.6, 186.4, 89.4, 24.2, 20.1, 21.3};
inline constexpr std::array<double, kDof> kVelocityMax_radps{2.0, 2.0, 3.0, 4.0, 4.0, 4.0};

// The joint range the inverse kinematics and the limit checks use.
struct JointLimits {
  std::array<double, kDof> min_rad = kJointMin_rad;
  std::array<double, kDof> max_rad = kJointMax_rad;
};

}  // namespace exo::control::puma
