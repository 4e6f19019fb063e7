// The ISU exoskeleton's link geometry and masses for the section 2.2.3 model (Fig. 2-6, 2-9).
// The dissertation names the lengths a..m and the fixed angles phi1, phi2 but gives no values:
// every number here is an assumption [A], sized for an index finger and a hand-worn linkage of a
// few hundred grams (the same values as the sim plant's exoskeleton, boards/sim/plant/exo.hpp,
// so that the firmware's gravity compensation matches the simulated statics).
#pragma once
#include <numbers>

#include "firmware/control/exo.hpp"

namespace exo::rig {

inline constexpr double kExoDeg = std::numbers::pi / 180.0;

inline constexpr control::ExoGeometry kExoGeometry{
    .a_m = 0.030,  // [A] base height of the drive axis above the knuckle
    .b_m = 0.055,  // [A] proximal driver link
    .c_m = 0.010,  // [A] P1 set back from the end of b
    .d_m = 0.012,  // [A] base offset
    .e_m = 0.020,  // [A] P1 offset along theta1 - phi1
    .f_m = 0.045,  // [A] medial link
    .g_m = 0.008,  // [A]
    .h_m = 0.010,  // [A]
    .j_m = 0.015,  // [A]
    .k_m = 0.030,  // [A] distal link (to the distal yoke centre)
    .l_m = 0.010,  // [A]
    .m_m = 0.006,  // [A]
    .phi1_rad = 30.0 * kExoDeg,  // [A]
    .phi2_rad = 20.0 * kExoDeg,  // [A]
    // [A] link masses; with eq. 2.4's fractions (30 % at P1, 60 % at P2) they put 0.30 kg at P1
    // and 0.20 kg at P2, the sim plant's point masses.
    .link1_mass_kg = 1.0,
    .link2_mass_kg = 0.2 / 0.6,
};

// Knuckle (virtual pivot) to the coil centre: the radius of the rendered axis' arc (haptics.hpp).
inline constexpr double kExoCoilRadiusM = 0.05;  // [A] (the sim plant's coil_radius_m)

}  // namespace exo::rig
