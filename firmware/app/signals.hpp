// The data that flows through one tick, in SI units. The read tasks fill SensorFrame from the
// drivers (the board's scale factors turn counts and volts into these units), the control
// tasks fill ActuatorFrame, and the write tasks turn it back into DAC codes.
#pragma once
#include <array>
#include <cstdint>

#include "firmware/core/fault.hpp"

namespace exo::app {

struct SensorFrame {
  // Exoskeleton (two motors through gears; theta3 = 1.5 theta2 is derived, not measured).
  std::array<double, 2> exo_theta_rad{};     // proximal, distal joint angles
  std::array<double, 2> psd_err_m{};         // coil-to-yoke misalignment per PSD
  std::array<bool, 2> psd_saturated{};       // the coil is out of the sensor's range
  // PUMA 560
  std::array<double, 6> puma_q_rad{};
  bool arm_power_on = false;
  // One joint's potentiometer per PUMA read, round-robin (RigIo::read_puma): which joint
  // (kNoPot: none this read, or its conversion failed) and the average of its conversions [V].
  static constexpr std::uint8_t kNoPot = 0xFF;
  std::uint8_t puma_pot_joint = kNoPot;
  double puma_pot_v = 0.0;
  bool puma_pot_failed = false;  // this read's conversion failed (timeout, not ready): counted
  // Wrist force/torque sensor, sensor frame: Fx, Fy, Fz [N], Tx, Ty, Tz [N m]
  std::array<double, 6> ft{};
  bool ft_valid = false;
  // Coil current measured by the amplifier monitor, if the board has one
  double coil_current_a = 0.0;
  // Read errors this tick (driver status codes counted by the rig I/O layer), and of them those of
  // the exoskeleton's reads (read_exo, every tick: the supervisor's driver-error streak; the PUMA's
  // reads every third tick, the F/T and the pots, have their own watches in the PUMA glue)
  std::uint32_t read_errors = 0;
  std::uint32_t exo_read_errors = 0;
  // When the exoskeleton's encoders were sampled (board::Platform::exo_sample_ns: the measured
  // wake on the rig) and the PUMA's joints (the clock at the encoder read), on the scheduling
  // clock [ns]; 0: unknown.
  // The response detectors take the time between two readings from these, not from the
  // deadlines: a late tick's joints moved for longer.
  std::uint64_t read_ns = 0;
  std::uint64_t puma_read_ns = 0;  // the PUMA joints' sample time (board::Platform::puma_sample_ns)
};

struct ActuatorFrame {
  double coil_current_a = 0.0;                 // commanded coil current (sign = force direction)
  std::array<double, 2> exo_torque_nm{};       // exoskeleton joint torques
  std::array<double, 6> puma_torque_nm{};      // PUMA joint torques
  bool arm_power_enable = false;

  // What SAFE_STOP writes: no coil current, exoskeleton motors off. The PUMA is held by
  // its own controller (brakes/hold torque), which the supervisor arranges separately.
  static constexpr ActuatorFrame safe() { return ActuatorFrame{}; }
};

}  // namespace exo::app
