// The composition root's state: one statically allocated object that owns the board platform,
// the drivers, the control laws and the supervisor, and the tick's data. Tasks receive it by
// reference; nothing else reaches it.
#pragma once
#include <cstdint>

#include "board.hpp"
#include "firmware/app/gains.hpp"
#include "firmware/app/haptics.hpp"
#include "firmware/app/link_task.hpp"
#include "firmware/app/puma.hpp"
#include "firmware/app/rig_io.hpp"
#include "firmware/app/scripted_host.hpp"
#include "firmware/app/signals.hpp"
#include "firmware/app/supervisor.hpp"
#include "firmware/app/telemetry.hpp"
#include "firmware/app/telemetry_log.hpp"
#include "firmware/control/exo.hpp"
#include "firmware/exec/executive.hpp"

namespace exo::app {

struct App {
  board::Platform platform;
  RigIo rig;  // the cards of the rig, bound to platform.io() by init()
  Supervisor supervisor;
  SensorFrame sensors;
  ActuatorFrame actuators;
  TelemetrySample telemetry;
  TelemetryLog log;  // --log: the CSV ring, drained by on_idle
  LinkTask link;  // the host link (idle unless --link was given, or the board scripts a host)
  ScriptedHost scripted_host;  // the board's emulated host without --link (Platform::scripted_host_ms)
  Haptics haptics;        // finger estimate, scene rendering, coil and exoskeleton control
  SafetyMonitor safety;   // the supervisor's per-tick monitors
  PumaApp puma;           // PUMA admittance + computed torque (firmware/app/puma.hpp)
  // A PUMA reading arrived this tick (read_puma) and its flange pose, for eq. 5.1 (estimate).
  bool puma_fresh = false;
  FlangePose flange{};
  // Eq. 2.4-2.5 at this tick's measured exoskeleton joints (estimate): evaluated once for the
  // tracker's feedforward (control_haptics) and the supervisor's drive model (supervise), and
  // only when the joints moved (firmware/control/exo.hpp).
  control::ExoGravityMemo exo_gravity{};
  std::uint32_t overrun_streak_limit = 10;  // --overrun-streak, read by init()
  std::uint64_t stall_ns = 5'000'000;        // --stall-ms, read by init()
  GainOverrides gains{};                     // --gain, read by init()

  exec::TickInfo tick{};
  Clock* clock = nullptr;  // the scheduling clock (main), read at the PUMA's encoder read; nullptr: the tick's wake
  double time_s = 0.0;  // scheduling-clock time since start
  std::uint64_t start_ns = 0;
  std::uint64_t last_wake_ns = 0;  // the previous tick's (the haptics laws' measured dt)
  // Wake to wake [ns] and in seconds: the division only when the interval changed (the period's
  // is nearly always the same).
  struct TickDt {
    std::uint64_t ns = 0;
    double s = 0.0;
  } tick_dt{};
  bool started = false;
};

// Brings the drivers up and reaches READY. Returns false (with a message) if the rig is unusable.
bool init(App& app, std::FILE* err);
// Forces safe outputs now (used on exit and when an overrun report latches a fault).
void force_safe_outputs(App& app);

// The link task's body at now_ns (the image: the wall clock, or the tick's wake time with a
// scripted host, whose heartbeats run on the same clock; 0 without a link, which only counts the
// tick): a fault it latches (the host heartbeat
// lost) gets its safe outputs written at once, on the tick it latches, as supervise's do.
void run_link(App& app, std::uint64_t now_ns);

// Executive hooks.
void on_tick_start(App& app, const exec::TickInfo& info);
// Every overrun the executive reports: the supervisor decides (overrun streak, stall).
void on_overrun(App& app, const exec::OverrunReport& r);
// After each tick's tasks: background writing (telemetry log, the board's own logs).
void on_idle(App& app, std::uint64_t ns_left);

// The task table: defined in tasks.cpp, placed in .exo_tasks by the linker script.
inline constexpr std::size_t kTaskCount = 12;
extern const exec::Task<App> kTaskTable[kTaskCount];

}  // namespace exo::app
