// The ISU haptic rig as constexpr data: which card sits where, which channel is wired to what,
// and every scale factor and limit that turns counts and volts into SI units. This is the one
// place these numbers live (the sim board emulates the same rig and includes this header too,
// so nothing here may depend on a board's runtime code).
//
// Provenance tags on every value:
//   [D x.y]  the dissertation (Chai 1997), section or equation x.y
//   [S ...]  a public source named in docs/hardware/
//   [A]      an assumption: plausible, not published; change it here when the rig says otherwise
#pragma once
#include <array>
#include <cstdint>
#include <numbers>

#include "firmware/drivers/adac5532_ft/adac5532_ft_regs.hpp"
#include "firmware/drivers/at_ao10/at_ao10_regs.hpp"
#include "firmware/drivers/at_mio16/at_mio16_regs.hpp"
#include "firmware/drivers/tech80_5312b/tech80_5312b_regs.hpp"
#include "firmware/drivers/trc004/trc004_regs.hpp"
#include "firmware/ports/port_io.hpp"

namespace exo::rig {

inline constexpr double kDeg = std::numbers::pi / 180.0;

// ------------------------------------------------------------------ cards and I/O regions
// The rig had two PCs (exoskeleton PC: 5312B, AT-MIO-16, AT-AO-10; PUMA PC: TRC006/TRC004,
// ADAC 5532) [D 5.1]; this firmware drives all five cards from one machine [A], so the base
// addresses must not overlap. The base addresses are jumper settings [A].
inline constexpr ports::Region kMioRegion{0x220, drivers::at_mio16::kExtent, "NI AT-MIO-16"};          // [A] base
inline constexpr ports::Region kAoRegion{0x1C0, drivers::at_ao10::kExtent, "NI AT-AO-10"};             // [A] base (comedi default)
inline constexpr ports::Region kEncRegion{0x300, drivers::tech80_5312b::kExtent, "Tech-80 5312B"};     // [A] base
inline constexpr ports::Region kTrcRegion{0x280, drivers::trc004::kExtent, "Trident TRC006/TRC004"};   // [A] base
inline constexpr ports::Region kFtRegion{0x2C0, drivers::adac5532_ft::kExtent, "ADAC 5532 (ATI F/T)"}; // [A] base
inline constexpr std::array<ports::Region, 5> kRegions{kMioRegion, kAoRegion, kEncRegion, kTrcRegion, kFtRegion};

constexpr bool regions_disjoint() {
  for (std::size_t i = 0; i < kRegions.size(); ++i)
    for (std::size_t j = i + 1; j < kRegions.size(); ++j) {
      const unsigned a0 = kRegions[i].base, a1 = a0 + kRegions[i].extent;
      const unsigned b0 = kRegions[j].base, b1 = b0 + kRegions[j].extent;
      if (a0 < b1 && b0 < a1) return false;
    }
  return true;
}
static_assert(regions_disjoint(), "rig: two cards' I/O regions overlap");

// ------------------------------------------------------------------ card settings
// AT-MIO-16: the analog input range is +-10 V bipolar at gain index 0 [A]; the A/D FIFO delivers
// straight (offset) binary, which comedi selects by SETTING command-register-1 bit 0 although the
// bit is named 2SCADC [S comedi ni_atmio16d.c]. Both are settings here, not driver facts.
inline constexpr auto kMioCoding = drivers::at_mio16::Coding::kStraightBinary;  // [A]
inline constexpr bool kMioCodingBitSetForStraight = true;                       // [S comedi]
inline constexpr std::uint8_t kMioGainIndex = 0;                                // [A] gain 1: +-10 V

// AT-AO-10: jumpered bipolar +-10 V, two's complement [A] (comedi's default range).
inline constexpr auto kAoCoding = drivers::at_ao10::Coding::kBipolarTwosComplement;

// ------------------------------------------------------------------ channel maps
// AT-AO-10 outputs (through the 324 + LM12 power stage [D 2.2.4]).
inline constexpr unsigned kAoCoil = 0;          // [A] coil current amplifier (exercises the DAC0 group quirk)
inline constexpr unsigned kAoExoProximal = 1;   // [A] exoskeleton proximal motor amplifier
inline constexpr unsigned kAoExoDistal = 2;     // [A] exoskeleton distal motor amplifier
inline constexpr std::array<unsigned, 2> kAoExoMotor{kAoExoProximal, kAoExoDistal};

// AT-MIO-16 inputs (PSD signals amplified by a 324 quad op-amp [D 2.2.4]).
inline constexpr unsigned kMioPsdProximal = 0;  // [A]
inline constexpr unsigned kMioPsdDistal = 1;    // [A]
inline constexpr std::array<unsigned, 2> kMioPsd{kMioPsdProximal, kMioPsdDistal};
inline constexpr unsigned kMioCoilMonitor = 2;  // [A] the dissertation names no current monitor
inline constexpr bool kHasCoilMonitor = true;   // [A]

// Tech-80 5312B channels: exoskeleton drive motor encoders [D 2.2.4].
inline constexpr unsigned kEncExoProximal = 0;  // [A]
inline constexpr unsigned kEncExoDistal = 1;    // [A]
inline constexpr std::array<unsigned, 2> kEncExo{kEncExoProximal, kEncExoDistal};

// ------------------------------------------------------------------ exoskeleton
// Motor encoders: 500-line encoders in x4 quadrature on the motor armature [A], through a
// 20:1 reduction to the joint [A]. theta3 = 1.5 theta2 is set by gears [D 2.2.3] and derived.
inline constexpr double kExoEncoderCountsPerMotorRev = 2000.0;       // [A] 500 lines x4
inline constexpr std::array<double, 2> kExoGearRatio{20.0, 20.0};    // [A] motor rev per joint rev
inline constexpr std::array<double, 2> kExoRadPerCount{
    2.0 * std::numbers::pi / (kExoEncoderCountsPerMotorRev * kExoGearRatio[0]),
    2.0 * std::numbers::pi / (kExoEncoderCountsPerMotorRev * kExoGearRatio[1])};
inline constexpr std::array<double, 2> kExoEncoderSign{1.0, 1.0};    // [A]
// Encoders are zeroed at the home position theta1 = 60 deg, theta2 = 0 deg [D 2.2.3, Fig. 2-6].
inline constexpr std::array<double, 2> kExoHomeRad{60.0 * kDeg, 0.0};
// Joint ranges: theta1 reaches -30 deg in proximal extension, theta2 -90 deg in distal
// extension [D 2.2.3, Fig. 2-7]; the flexion ends are [A].
inline constexpr std::array<double, 2> kExoJointMinRad{-30.0 * kDeg, -90.0 * kDeg};
inline constexpr std::array<double, 2> kExoJointMaxRad{90.0 * kDeg, 10.0 * kDeg};  // [A]
inline constexpr std::array<double, 2> kExoVelocityLimitRadS{6.0, 6.0};             // [A]

// The exoskeleton on the PUMA (Fig. 2-13): its base is bolted to the tool flange, the palm holds
// the grip on the wrist F/T sensor at the frame-6 origin, the index finger lies in the linkage.
// The exoskeleton frame E has its origin at the virtual pivot (the proximal knuckle); at the home
// pose the coil centre is at kExoCoilRadiusM along x_E and flexes up along y_E (about z_E). The
// mounting transform, frame E in frame 6 [A] (the dissertation gives no drawing): the knuckle
// 80 mm along the finger and 30 mm above the grip, the flexion plane the flange's x6-z6 plane,
// tilted 0.6 rad about y6, so that at the haptics working pose (q2 + q3 + q5 = 0.6 rad, q1 = q4
// = q6 = 0) the finger points along base x and flexes along base z, the dissertation's vertical
// y. The exoskeleton's mass and centre of mass, the PUMA's payload, are in
// firmware/control/puma_params.hpp (kExoPayload).
inline constexpr std::array<double, 3> kExoKnuckleInFrame6M{0.05, 0.0, 0.07};  // [A]
// Row-major R_6E: columns x_E = (cos 0.6, 0, sin 0.6), y_E = (-sin 0.6, 0, cos 0.6), z_E = -y6.
inline constexpr std::array<double, 9> kExoMountRot6E{0.8253356149096783, -0.5646424733950354, 0.0,
                                                      0.0, 0.0, -1.0,
                                                      0.5646424733950354, 0.8253356149096783, 0.0};  // [A]

// Motor drive: DAC volts -> LM12 stage (voltage gain 2 [A]) -> motor (2 ohm, 0.023 N m/A [A])
// -> gear: stall torque per DAC volt at the joint = 2 / 2 * 0.023 * 20 = 0.46 N m/V [A].
inline constexpr std::array<double, 2> kExoNmPerVolt{0.46, 0.46};   // [A]
inline constexpr std::array<double, 2> kExoTorqueLimitNm{2.0, 2.0}; // [A] below the 10 V DAC limit (4.6 N m)

// PSDs: the error voltage is proportional to the light spot's offset from the sensor centre,
// zero at alignment [D 2.2.4]. +-10 V spans +-6 mm after the 324 amplifier [A].
inline constexpr std::array<double, 2> kPsdMetresPerVolt{0.6e-3, 0.6e-3};  // [A]
inline constexpr double kPsdSaturationV = 9.5;  // [A] beyond this the spot is off the sensor

// ------------------------------------------------------------------ coil
// 100 turns of 26 AWG, 0.025 m per turn in each of two fields of 0.3765 T, at most 5 A:
// F = 100 * 0.025 * 5 * 0.3765 * 2 = 9.4 N [D 2.2.1, eq. 2.1].
inline constexpr double kCoilTurns = 100.0;
inline constexpr double kCoilLengthPerTurnM = 0.025;
inline constexpr double kCoilFieldT = 0.3765;
inline constexpr double kCoilFields = 2.0;
inline constexpr double kCoilNPerA = kCoilTurns * kCoilLengthPerTurnM * kCoilFieldT * kCoilFields;  // 1.8825 N/A
inline constexpr double kCoilMaxCurrentA = 5.0;  // [D 2.2.1]
inline constexpr double kCoilMaxForceN = 9.4;    // [D eq. 2.1] (5 A * 1.8825 N/A = 9.41 N)
// Current amplifier: 0.5 A per command volt [A]; the 9.4 N limit (4.993 A) then needs 9.987 V,
// just inside the bipolar DAC's +9.995 V. The monitor output reads 0.5 A per volt [A].
inline constexpr double kCoilAmpAPerVolt = 0.5;       // [A]
inline constexpr double kCoilMonitorAPerVolt = 0.5;   // [A]

// ------------------------------------------------------------------ PUMA 560 via TRC004
// Encoder scale (counts -> rad), offsets, wrist coupling and joint offsets for the PUMA 560
// with TRC004 rev E and later [S Trident ROBOT.C v4.3].
inline constexpr std::array<double, 6> kPumaRadPerCount{0.00010035, -0.000073156, 0.000117,
                                                        -0.000082663, -0.000087376, -0.00016377};
inline constexpr std::array<std::int32_t, 6> kPumaEncoderOffset{0, 0, 0, 8000, 0, 0};
// Joint 5 -= coupling[0] * q4; joint 6 -= coupling[1] * q4 + coupling[2] * q5 (radians).
inline constexpr std::array<double, 3> kPumaWristCoupling{0.0139037, -0.0130401, 0.180556};
inline constexpr std::array<double, 6> kPumaJointOffsetRad{0.0, -std::numbers::pi / 2, std::numbers::pi / 2, 0.0, 0.0, 0.0};
// Joint torque -> DAC counts (counts per N m; sign includes the inverting amplifiers).
inline constexpr std::array<double, 6> kPumaDacCountsPerNm{19.99, -10.97, 22.65, -84.80, -97.68, -95.00};
// Joint limits of the PUMA 560 (Unimation figures as tabulated in Corke's Robotics Toolbox) [A].
inline constexpr std::array<double, 6> kPumaJointMinRad{-160 * kDeg, -225 * kDeg, -45 * kDeg, -110 * kDeg, -100 * kDeg, -266 * kDeg};
inline constexpr std::array<double, 6> kPumaJointMaxRad{160 * kDeg, 45 * kDeg, 225 * kDeg, 170 * kDeg, 100 * kDeg, 266 * kDeg};
// Joint speed limits [A]: the controller clips its reference to them and latches kPumaLimit above
// 1.25x. They must pass the Fig. 2-14 circle, which the dissertation ran on this arm (joint
// speeds up to 1.4, 1.6, 2.2, 1.8, 0.6, 0.5 rad/s) [D 2.3]; the same figures as the control
// law's defaults (firmware/control/puma_params.hpp).
inline constexpr std::array<double, 6> kPumaVelocityLimitRadS{2.0, 2.0, 3.0, 4.0, 4.0, 4.0};
// Tool speed limits for hand tracking near a person [m/s], per base axis: every admittance target
// (a scene's mass included) is capped by them. z 0.5 m/s keeps joint 2 out of saturation
// [D 3.2.1]; x, y [A].
inline constexpr std::array<double, 3> kPumaToolSpeedLimitMps{1.0, 1.0, 0.5};
// The tool's angular speed under the rotational admittance (eq. 3.5) [A]: the wrist joints
// (4 rad/s above) turn the grip about any axis at this rate with margin.
inline constexpr double kPumaToolAngularSpeedLimitRadS = 2.0;
// Arm power (TRC004 status POWER_ON) that came on and is then reported off for this many PUMA
// periods in a row, while commanded on, is a lost arm power (e-stop, amplifier trip) [A]: a
// single bad status read is not.
inline constexpr unsigned kPumaPowerOffReads = 3;
// Torque limits [N m]: the PUMA 560's peak joint torques as commonly quoted (97.6, 186.4, 89.4,
// 24.2, 20.1, 21.3, the control law's defaults) [A], joint 4 capped at what its DAC can command
// (2047 / 84.80 counts per N m = 24.14 N m). The dissertation's Fig. 2-14 circle needs up to
// 101 N m on joint 2 (docs/dynamics.md); half these figures saturated it.
inline constexpr std::array<double, 6> kPumaTorqueLimitNm{97.6, 186.4, 89.4, 24.1, 20.1, 21.3};
// Joint potentiometers (the PUMA 560 has one on every joint) on TRC004 ADC channels 0-5, joint j
// on channel j [S ROBOT.C: its ADC read option is named POT, "Read a single ADC"]. Scale, offset
// and linearity are not public [A]: each pot linear in its joint angle, the joint range spanning
// kPumaPotLowV..kPumaPotHighV (inside the ADC's 0-20 V word, 4.88 mV per 12-bit step), noise
// kPumaPotNoiseV rms per conversion. The glue averages kPumaPotConversions conversions per reading,
// as ROBOT.C does.
inline constexpr double kPumaPotLowV = 1.0;    // [A] at kPumaJointMinRad
inline constexpr double kPumaPotHighV = 9.0;   // [A] at kPumaJointMaxRad
inline constexpr double kPumaPotNoiseV = 0.01;  // [A] ~2 ADC steps rms per conversion
inline constexpr unsigned kPumaPotConversions = 3;  // [S ROBOT.C averages 3]
constexpr std::array<double, 6> pot_volts_per_rad() {
  std::array<double, 6> k{};
  for (std::size_t j = 0; j < 6; ++j) k[j] = (kPumaPotHighV - kPumaPotLowV) / (kPumaJointMaxRad[j] - kPumaJointMinRad[j]);
  return k;
}
inline constexpr std::array<double, 6> kPumaPotVoltsPerRad = pot_volts_per_rad();  // [A]
constexpr double pot_volts(std::size_t j, double q_rad) {
  return kPumaPotLowV + (q_rad - kPumaJointMinRad[j]) * kPumaPotVoltsPerRad[j];
}

// ------------------------------------------------------------------ ATI Gamma F/T
// Ranges and resolutions [D 5.1]: 133 N (x, y), 266 N (z), 11.3 N m; 0.11 N, 0.22 N, 0.0006 N m.
inline constexpr std::array<double, 6> kFtRange{133.0, 133.0, 266.0, 11.3, 11.3, 11.3};
inline constexpr std::array<double, 6> kFtResolution{0.11, 0.11, 0.22, 0.0006, 0.0006, 0.0006};
// Counts -> (N, N m) calibration matrix. A real sensor ships a dense, serial-numbered matrix;
// without it the controller's output is taken as already resolved in one resolution step per
// count, i.e. a diagonal matrix of the resolutions [A].
using Matrix6 = std::array<std::array<double, 6>, 6>;
constexpr Matrix6 diagonal(const std::array<double, 6>& d) {
  Matrix6 m{};
  for (std::size_t i = 0; i < 6; ++i) m[i][i] = d[i];
  return m;
}
inline constexpr Matrix6 kFtCalibration = diagonal(kFtResolution);  // [A]

}  // namespace exo::rig
