// The task table and the task bodies. One tick runs, in this order: read, estimate, render,
// control, supervise, write, link; slower tasks at fixed phases (see docs/architecture.md).

#include <cstdint>

#include "firmware/app/app.hpp"
#include "firmware/app/app_counters.hpp"
#include "firmware/control/all_finite.hpp"
#include "firmware/control/exo.hpp"
#include "firmware/control/puma_kinematics.hpp"
#include "firmware/core/alloc_guard.hpp"
#include "firmware/rig/exo_geometry.hpp"
#include "firmware/rig/rig.hpp"

namespace exo::app {
namespace {
const control::ExoModel<double> kExoModel(rig::kExoGeometry);  // eq. 2.2-2.5 of the rig's linkage
}  // namespace
namespace tasks {

void read_exo(App& app) {
  app.sensors.read_errors = 0;  // first read of the tick
  // The encoders' sample time (the board says: the rig's counters are live and read right after
  // the wake; the sim's show the plant's last step, up to one plant step before the wake).
  app.sensors.read_ns = app.platform.exo_sample_ns(app.tick.wake_ns);
  app.rig.read_exo(app.sensors);
  app.sensors.exo_read_errors = app.sensors.read_errors;  // the every-tick reads (SensorFrame)
}
void read_puma(App& app) {
  app.rig.read_puma(app.sensors);
  // The joints' sample time, the clock read right at the encoder read (the board says what that
  // is: the sim's encoders show the arm's last step), not the tick's wake: the RT clock's jitter
  // between the wake and the read would be a velocity change (fault 15) and a torque residual.
  app.sensors.puma_read_ns = app.platform.puma_sample_ns(app.clock ? app.clock->now_ns() : app.tick.wake_ns);
  app.rig.read_ft(app.sensors);
  app.puma_fresh = true;
}
bool haptics_on(const App& app) { return app.supervisor.state() == SupervisorState::kActive; }
// Eq. 5.1 takes the flange pose of a PUMA reading the tick it arrives (forward kinematics of the
// measured joints); the other ticks run on the PUMA term's prediction. The exoskeleton's gravity
// (eq. 2.4-2.5) at its measured joints, once for control_haptics and supervise; its cos and sin
// of theta1 are eq. 5.1's arc's too.
void estimate(App& app) {
  (void)app.exo_gravity.at(kExoModel, app.sensors.exo_theta_rad);
  const FlangePose* flange = nullptr;
  if (app.puma_fresh) {
    app.puma_fresh = false;
    const control::puma::Vec6 q = Eigen::Map<const control::puma::Vec6>(app.sensors.puma_q_rad.data());
    if (control::all_finite(q)) {
      const control::puma::Pose& pose = app.puma.loop.pose_of(q);
      // Unrolled (GCC kept both loops: some 80 instructions for twelve copies).
#pragma GCC unroll 3
      for (int i = 0; i < 3; ++i) {
        app.flange.p_m[static_cast<unsigned>(i)] = pose.p[i];
#pragma GCC unroll 3
        for (int j = 0; j < 3; ++j) app.flange.rot[static_cast<unsigned>(3 * i + j)] = pose.R(i, j);
      }
      flange = &app.flange;
    }
  }
  app.haptics.estimate(app.sensors, flange, app.exo_gravity.theta1_trig());
}
void render(App& app) { app.haptics.render(haptics_on(app)); }
// The exoskeleton tracks the finger in READY too; only ACTIVE renders forces.
bool tracking_on(const App& app) {
  return app.supervisor.state() == SupervisorState::kActive || app.supervisor.state() == SupervisorState::kReady;
}
void control_haptics(App& app) {
  app.haptics.control(app.sensors, app.actuators, haptics_on(app), tracking_on(app), app.exo_gravity.nm());
}
void control_puma(App& app) {
  puma_follow_scene(app.puma, app.haptics.has_scene() ? &app.haptics.active_scene() : nullptr,
                    app.haptics.scene_generation());  // the scene's mass is the PUMA's admittance
  puma_control(app.puma, app.sensors, app.supervisor, app.actuators, app.tick.deadline_ns);
}

// SAFE_STOP's outputs: coil and exoskeleton off, the PUMA held at its last pose with its hold
// torque (or braked where the cause says so), never let go under gravity.
void set_safe_outputs(App& app) {
  app.actuators = ActuatorFrame::safe();
  puma_safe_stop(app.puma, app.sensors, app.supervisor, app.actuators);
}

void supervise(App& app) {
  if (alloc_guard::after_arm_count() > 0) app.supervisor.report(Fault::kAllocAfterStart);
  app.safety.check(app.sensors, app.actuators, tracking_on(app), app.supervisor, app.exo_gravity.nm());
  // A refused upload is answered (SDO abort) and counted; the running scene keeps running. Only
  // a refusal that leaves ACTIVE without any scene to render is a fault.
  if (app.haptics.take_refusal() && haptics_on(app) && !app.haptics.has_scene())
    app.supervisor.report(Fault::kSceneRefused);
  if (app.haptics.passivity_tripped()) app.supervisor.report(Fault::kPassivityGuard);
  if (app.supervisor.safe_stop()) set_safe_outputs(app);
  app.safety.note_written(app.actuators);
}

void write_exo(App& app) { app.rig.write_exo(app.actuators); }
void write_puma(App& app) { app.rig.write_puma(app.actuators); }
void write_safe_now(App& app) {
  set_safe_outputs(app);
  app.safety.note_written(app.actuators);
  write_exo(app);
  write_puma(app);
}
// The link's time: the tick's wake with a scripted host, the wall clock with a transport; without
// one LinkTask::run only counts the tick (no clock read for it).
void link(App& app) {
  const std::uint64_t now_ns = app.scripted_host.active() ? app.tick.wake_ns
                               : app.link.enabled()      ? LinkTask::wall_now_ns()
                                                         : 0;
  run_link(app, now_ns);
}
void telemetry(App& app) {
  TelemetrySample& t = app.telemetry;
  t.tick = app.tick.slot;
  t.time_s = app.time_s;
  app.haptics.fill_telemetry(t);
  // The measured side: what the sensors said and what was written this tick. The actual coil
  // force is the board's force constant times the monitored current (the command where the
  // board has no current monitor).
  const SensorFrame& s = app.sensors;
  t.coil_current_act_a = rig::kHasCoilMonitor ? s.coil_current_a : app.actuators.coil_current_a;
  t.force_act_n = rig::kCoilNPerA * t.coil_current_act_a;
  t.psd_err_m = s.psd_err_m;
  t.exo_theta_rad = s.exo_theta_rad;
  t.puma_q_rad = s.puma_q_rad;
  t.puma_torque_nm = app.actuators.puma_torque_nm;
  t.ft = s.ft;
  t.supervisor_state = static_cast<std::uint8_t>(app.supervisor.state());
  t.fault_bits = app.supervisor.faults().bits;
  app.log.push(t);
}
void housekeeping(App& app) { (void)app; }

}  // namespace tasks

// name, function, period [ticks], phase [ticks], budget [us]
[[gnu::section(".exo_tasks"), gnu::used]] constexpr exec::Task<App> kTaskTable[kTaskCount] = {
    {"read_exo", &tasks::read_exo, 1, 0, 60},
    {"read_puma", &tasks::read_puma, 3, 0, 40},
    {"estimate", &tasks::estimate, 1, 0, 20},
    {"render", &tasks::render, 1, 0, 30},
    {"control_haptics", &tasks::control_haptics, 1, 0, 20},
    {"control_puma", &tasks::control_puma, 3, 0, 60},
    {"supervise", &tasks::supervise, 1, 0, 10},
    {"write_exo", &tasks::write_exo, 1, 0, 20},
    {"write_puma", &tasks::write_puma, 3, 0, 20},
    {"link", &tasks::link, 1, 0, 50},
    {"telemetry", &tasks::telemetry, 10, 5, 30},
    {"housekeeping", &tasks::housekeeping, 100, 7, 50},
};
static_assert(exec::table_is_valid(kTaskTable), "task table: a period is zero or a phase is outside its period");

bool init(App& app, std::FILE* err) {
  if (app.rig.init(app.platform.io(), err) != Status::kOk) return false;
  if (!app.link.open(stdout, err)) return false;
  if (!app.link.enabled() && app.platform.scripted_host_ms() > 0) {
    link::LinkSpec spec;  // node 1, host 127: the defaults of --link
    app.scripted_host.start(app.platform.scripted_host_ms(), spec.host);
    app.link.attach(app.scripted_host, spec);
  }
  HapticsConfig hc{};
  hc.coil.n_per_a = rig::kCoilNPerA;
  hc.coil.max_current_a = rig::kCoilMaxCurrentA;
  hc.coil.max_force_n = rig::kCoilMaxForceN;
  hc.exo.torque_limit_nm = rig::kExoTorqueLimitNm;
  hc.coil_radius_m = rig::kExoCoilRadiusM;
  hc.exo_home_rad = rig::kExoHomeRad[0];
  hc.knuckle_in_6_m = rig::kExoKnuckleInFrame6M;
  hc.mount_rot_6e = rig::kExoMountRot6E;
  // Only the simulated rig may render a scene that asks to skip admission (test scenarios).
  hc.allow_admission_override = board::kSimulatedPlant;
  control::puma::CtConfig ct = app.puma.loop.controller().config();
  apply_gains(app.gains, hc.exo, ct, err);
  app.puma.loop.controller() = control::puma::ComputedTorque(ct);
  app.haptics.init(hc);
  if (const char* scene = app.platform.default_scene(); scene && !app.haptics.load_scene_file(scene, err)) return false;
  SafetyLimits sl{};
  sl.has_current_monitor = rig::kHasCoilMonitor;
  sl.overrun_streak = app.overrun_streak_limit;
  sl.stall_ns = app.stall_ns;
  sl.coil_limit_a = kCoilCurrentLimitA;
  app.safety.configure(sl);
  app.link.bind(HapticsLinkPort{
      &app.haptics,
      [](void* h, const control::Scene& s) { return static_cast<Haptics*>(h)->offer(s); },
      [](void* h, double pos, double vel, std::uint16_t seq, std::uint64_t ns) {
        static_cast<Haptics*>(h)->set_surface(pos, vel, seq, ns);
      },
      [](void* h) { static_cast<Haptics*>(h)->surface_stale(); }});
  app.link.bind_app_counters(
      [](const void* a, std::uint32_t* out) {
        AppCounterValues v{};
        collect_app_counters(*static_cast<const App*>(a), v);
        for (unsigned i = 0; i < static_cast<unsigned>(link::AppCounter::kCount); ++i) out[i] = v[i];
      },
      &app);
  app.supervisor.init_done();
  return true;
}

void force_safe_outputs(App& app) {
  app.actuators = ActuatorFrame::safe();
  tasks::write_exo(app);
  tasks::write_puma(app);
  app.rig.write_safe();  // every DAC, including the unused ones, and arm power off
}

void on_tick_start(App& app, const exec::TickInfo& info) {
  if (!app.started) {
    app.started = true;
    app.start_ns = info.deadline_ns;
    app.last_wake_ns = info.wake_ns;
  }
  // The sensors are read right after the wake: wake to wake is the interval between samples
  // (divided, not multiplied by 1e-9: 1 ms is then exactly the period's 1e-3).
  const std::uint64_t dt_ns = info.wake_ns > app.last_wake_ns ? info.wake_ns - app.last_wake_ns : 0;
  if (dt_ns != app.tick_dt.ns) app.tick_dt = {dt_ns, static_cast<double>(dt_ns) / 1e9};  // 0 ns: 0.0 s, as at the start
  app.haptics.set_tick_dt(app.tick_dt.s);
  app.last_wake_ns = info.wake_ns;
  app.tick = info;
  app.haptics.tick_boundary();  // a staged scene takes effect here, never inside a tick
  app.time_s = static_cast<double>(info.deadline_ns - app.start_ns) * 1e-9;
  app.platform.on_tick(info.wake_ns);
  // A sim scenario's scripted operator start (the rig has none: only the host starts it).
  // Refused (false) outside READY, as an NMT start would be: a faulted run stays stopped.
  if (app.platform.operator_start_due(app.time_s)) (void)app.supervisor.activate();
}

void on_idle(App& app, std::uint64_t ns_left) {
  app.log.drain(ns_left);
  app.platform.idle(ns_left);
}

void on_overrun(App& app, const exec::OverrunReport& r) {
  const std::uint32_t latched = app.supervisor.latch_count();
  app.safety.on_overrun(r.streak, r.late_ns, app.supervisor);
  if (app.supervisor.latch_count() == latched) return;
  tasks::write_safe_now(app);  // now, between ticks
}

void run_link(App& app, std::uint64_t now_ns) {
  const std::uint32_t latched = app.supervisor.latch_count();
  app.scripted_host.set_now(now_ns);
  app.link.run(app.supervisor, app.telemetry, app.tick, now_ns, app.platform.link_up());
  if (app.supervisor.latch_count() != latched) tasks::write_safe_now(app);  // after this tick's write tasks
}

}  // namespace exo::app
