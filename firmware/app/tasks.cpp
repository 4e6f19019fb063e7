// The task table and the task bodies. One tick runs, in this order: read, estimate, render,
// control, supervise, write, link; slower tasks at fixed phases (see docs/architecture.md).
#include "firmware/app/app.hpp"
#include "firmware/core/alloc_guard.hpp"

namespace exo::app {
namespace tasks {

void read_exo(App& app) { (void)app; }
void read_puma(App& app) { (void)app; }
void estimate(App& app) { (void)app; }
void render(App& app) { (void)app; }
void control_haptics(App& app) { (void)app; }
void control_puma(App& app) { puma_control(app.puma, app.sensors, app.supervisor, app.actuators, app.tick.deadline_ns); }

void supervise(App& app) {
  if (alloc_guard::after_arm_count() > 0 && !app.supervisor.faults().has(Fault::kAllocAfterStart)) {
    app.supervisor.latch(Fault::kAllocAfterStart);
  }
  if (app.supervisor.safe_stop()) {
    app.actuators = ActuatorFrame::safe();
    puma_safe_stop(app.puma, app.sensors, app.actuators);  // the PUMA holds, it is not dropped
  }
}

void write_exo(App& app) { (void)app; }
void write_puma(App& app) { (void)app; }
void link(App& app) { app.link.run(app.supervisor, app.telemetry, app.tick, LinkTask::wall_now_ns()); }
void telemetry(App& app) {
  TelemetrySample& t = app.telemetry;
  t.tick = app.tick.slot;
  t.time_s = app.time_s;
  t.supervisor_state = static_cast<std::uint8_t>(app.supervisor.state());
  t.fault_bits = app.supervisor.faults().bits;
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
  if (!app.link.open(stdout, err)) return false;
  app.supervisor.init_done();
  return true;
}

void force_safe_outputs(App& app) {
  app.actuators = ActuatorFrame::safe();
  tasks::write_exo(app);
  tasks::write_puma(app);
}

void on_tick_start(App& app, const exec::TickInfo& info) {
  if (!app.started) {
    app.started = true;
    app.start_ns = info.deadline_ns;
  }
  app.tick = info;
  app.time_s = static_cast<double>(info.deadline_ns - app.start_ns) * 1e-9;
  app.platform.on_tick(info.wake_ns);
}

void on_overrun_fault(App& app) {
  app.supervisor.latch(Fault::kOverrunStreak);
  force_safe_outputs(app);
}

}  // namespace exo::app
