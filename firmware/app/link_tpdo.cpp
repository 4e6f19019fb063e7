// The link task's TPDOs: the status TPDO (on change, in operational) and telemetry TPDO1-4.
#include "firmware/app/link_task.hpp"

namespace exo::app {

using link::CanFrame;
using link::Function;
using link::NmtState;

void LinkTask::send_status() {
  link::NodeStatus s;
  s.supervisor_state = static_cast<std::uint8_t>(sup_->state());
  s.nmt_state = static_cast<std::uint8_t>(nmt_.state());
  s.fault_bits = static_cast<std::uint16_t>(sup_->faults().bits & 0xFFFFu);
  s.first_cause = sup_->first_cause() == Fault::kCount ? 0xFF : static_cast<std::uint8_t>(sup_->first_cause());
  s.scene_generation = static_cast<std::uint8_t>(scene_.generation() & 0xFFu);
  const std::uint32_t e = link_errors();
  s.link_errors = static_cast<std::uint16_t>(e > 0xFFFFu ? 0xFFFFu : e);
  if (status_.due(s, nmt_.state() == NmtState::kOperational, now_ns_)) send(link::encode(s, spec_.node));
}

void LinkTask::send_telemetry() {
  link::TelemetryFrames t;
  t.tick = static_cast<std::uint32_t>(tel_->tick & 0xFFFFFFFFu);
  t.finger_pos_m = tel_->finger_pos_m;
  t.surface_pos_m = tel_->surface_pos_m;
  t.finger_vel_mps = tel_->finger_vel_mps;
  t.force_cmd_n = tel_->force_cmd_n;
  t.force_act_n = tel_->force_act_n;
  t.coil_current_act_a = tel_->coil_current_act_a;
  t.coil_current_cmd_a = tel_->coil_current_cmd_a;
  t.passivity_energy_j = tel_->passivity_energy_j;
  t.passivity_damping_nspm = tel_->passivity_damping_nspm;
  t.surface_seq = tel_->surface_seq;  // the sample the surface was rendered from, not the newest
  t.supervisor_state = static_cast<std::uint8_t>(sup_->state());
  t.nmt_state = static_cast<std::uint8_t>(nmt_.state());
  t.fault_bits = static_cast<std::uint16_t>(sup_->faults().bits & 0xFFFFu);
  CanFrame fr[link::kTelemetryFrameCount];
  link::encode(t, spec_.node, fr);
  for (const CanFrame& f : fr) send(f);
}

}  // namespace exo::app
