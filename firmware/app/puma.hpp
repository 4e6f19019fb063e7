// The app's PUMA glue: the control_puma task (every 3 ticks) runs the admittance mode and
// computed torque from sensors.puma_q_rad and sensors.ft and writes actuators.puma_torque_nm;
// in READY and SAFE_STOP it holds the arm where it is (gravity + PD on the abbreviated model).
// Torque and joint speed limits and the joint-limit check are the rig's (rig.hpp).
// Faults: an overspeed or a joint outside its limits latch kPumaLimit; three refused F/T readings
// in a row latch kFtSensor. A kinematic fault (singularity, reach, joint limit of the target) is
// counted and the arm holds its last reachable reference.
#pragma once
#include <cstdint>

#include "firmware/app/signals.hpp"
#include "firmware/app/supervisor.hpp"
#include "firmware/control/puma_loop.hpp"
#include "firmware/core/fault.hpp"

namespace exo::app {

struct PumaApp {
  control::puma::PumaLoop loop{};
  std::uint64_t last_ns = 0;
  bool have_last = false;
  bool configured = false;    // the rig's torque and speed limits applied
  bool holding = false;       // the last output was the hold
  bool was_active = false;
  std::uint8_t ft_bad_streak = 0;
  control::puma::PumaLoopOutput last{};
  control::puma::Vec3 tool_pos_m = control::puma::Vec3::Zero();  // frame 6 origin, base frame
  control::puma::Vec3 tool_start_m = control::puma::Vec3::Zero();  // ... at the first valid reading
  bool have_start = false;
  // The tool's motion since start along base z: the PUMA term of eq. 5.1 (App::puma_axis_m).
  double axis_motion_m() const { return have_start ? tool_pos_m.z() - tool_start_m.z() : 0.0; }
  Counter kin_faults{}, ft_faults{}, overspeed_faults{}, limit_faults{}, saturations{};

  // New admittance parameters take effect at the next engage (the next ACTIVE).
  void configure(const control::puma::AdmittanceConfig& cfg) { loop.admittance().config() = cfg; }
};

// control_puma's body. now_ns: the tick's deadline (dt from the previous call).
void puma_control(PumaApp& p, const SensorFrame& s, Supervisor& sup, ActuatorFrame& a, std::uint64_t now_ns);
// Called by supervise after it replaced the outputs with the safe ones: puts the PUMA's hold
// torque back (a zero torque would let the arm fall).
void puma_safe_stop(PumaApp& p, const SensorFrame& s, ActuatorFrame& a);

}  // namespace exo::app
