// The link task: the glue between the transports and protocol pieces (firmware/link) and the
// application. Per tick it decodes at most kMaxFramesPerTick received frames, answers NMT
// (link/nmt_slave), SDO (link/sdo_server over the object table, link/od_access), the surface
// stream (link/surface_stream), watches the host heartbeat and the stream's age, sends EMCY
// (link/emcy_reporter), the 1-byte heartbeat, the status TPDO on change and telemetry at its
// divider. It never blocks: every poll is one non-blocking system call at most, and a flood
// only fills the budget, in frames (kMaxFramesPerTick) and in time (kRxBudgetNs), both counted;
// the answers to bad input are rate-limited (BEL on SLCAN, SDO aborts: a burst, then one per
// tick; the EMCYs of link events one per kind per 100 ms), so a flood of any kind of input
// cannot turn into a flood of work or of answers.
//
// Clocks: the divider counts ticks; the host-facing timers (heartbeats, staleness, SDO
// timeout) run on now_ns, the wall clock (CLOCK_MONOTONIC), because the host lives in wall
// time. In real time both clocks agree; in lockstep the ticks run faster than the wall, so a
// lockstep image still keeps the host's timing (see docs/link.md, "Clocks").
//
// Scenes: a complete upload goes to link/scene_upload (CRC, decode, validate, the haptics
// glue's offer_scene: admission and install at the next tick boundary); the SDO answer carries
// the verdict. Until then the old scene keeps running.
#pragma once
#include <cstdint>
#include <cstdio>

#include "firmware/app/supervisor.hpp"
#include "firmware/app/telemetry.hpp"
#include "firmware/control/scene.hpp"
#include "firmware/exec/executive.hpp"
#include "firmware/link/emcy_reporter.hpp"
#include "firmware/link/link_spec.hpp"
#include "firmware/link/nmt_slave.hpp"
#include "firmware/link/od_access.hpp"
#include "firmware/link/protocol.hpp"
#include "firmware/link/scene_codec.hpp"
#include "firmware/link/scene_upload.hpp"
#include "firmware/link/sdo_server.hpp"
#include "firmware/link/slcan_stream.hpp"
#include "firmware/link/socketcan.hpp"
#include "firmware/link/surface_stream.hpp"

namespace exo::app {

// What the link hands to the haptics glue (firmware/app/haptics.*), bound in init().
// Unbound entries fall back to: scenes admitted after validate() only, surface kept here.
struct HapticsLinkPort {
  void* ctx = nullptr;
  // Admission of a validated scene; installs it at the next tick boundary when admitted.
  // Returns the refusal (status != kOk) naming primitive and field, or an ok SceneError.
  control::SceneError (*offer_scene)(void* ctx, const control::Scene& s) = nullptr;
  // A streamed surface sample (tick_ns: the scheduling clock of the tick it arrived in).
  void (*set_surface)(void* ctx, double pos_m, double vel_mps, std::uint16_t seq, std::uint64_t tick_ns) = nullptr;
  // The stream went stale (no sample within the staleness bound).
  void (*surface_stale)(void* ctx) = nullptr;
};

class LinkTask final : public link::VarStore {
 public:
  static constexpr std::size_t kMaxFramesPerTick = 16;
  static constexpr std::uint64_t kEventEmcyMinGapNs = link::EmcyReporter::kEventMinGapNs;
  // Receiving stops when this much time went by in the tick's receive loop (measured on the
  // task's clock): 40 us of the link task's 50 us budget (tasks.cpp), the rest for the timers,
  // heartbeat, status and telemetry frames. A handled frame costs about 1-3 us.
  static constexpr std::uint64_t kRxBudgetNs = 40'000;
  static constexpr unsigned kSdoAbortBurst = 64;  // then one abort per tick
  using Clock = std::uint64_t (*)();
  void set_clock(Clock c) { clock_ = c; }  // tests: the receive loop's time budget

  // Before init(): the --link argument (nullptr: no link). false with a message on a bad spec.
  bool configure(const char* spec, std::FILE* err);
  // Opens the transport (prints the pty path to out). false: the link cannot be used.
  bool open(std::FILE* out, std::FILE* err);
  // Tests: run over a transport made elsewhere.
  void attach(link::Transport& t, const link::LinkSpec& spec);
  bool enabled() const { return t_ != nullptr; }
  void bind(const HapticsLinkPort& p) { port_ = p; }
  // The application's counters for object 0x2003 (firmware/app/app_counters.hpp), bound in
  // init(); unbound: the object reads as zeros.
  using AppCountersFn = void (*)(const void* ctx, std::uint32_t* out);  // out: AppCounter::kCount values
  void bind_app_counters(AppCountersFn fn, const void* ctx) {
    app_counters_ = fn;
    app_ctx_ = ctx;
  }

  // The task body. carrier_up: the board's view of the line (Platform::link_up(); the sim board
  // drops it for an injected link silence). While it is down nothing gets through either way:
  // received frames are discarded and nothing is sent (both counted), and the watchdogs (host
  // heartbeat, stream staleness) run on, so a silent line is noticed as a real one would be.
  // Inline: without a transport (no --link, no scripted host) a tick only counts itself here.
  void run(Supervisor& sup, const TelemetrySample& tel, const exec::TickInfo& tick, std::uint64_t now_ns,
           bool carrier_up = true) {
    carrier_up_ = carrier_up;
    sup_ = &sup;
    tel_ = &tel;
    tick_ = tick;
    now_ns_ = now_ns;
    account_tick(tick);
    if (t_) run_transport(tel, tick, now_ns);
  }
  // --lockstep-host (sim board, virtual clock; docs/link.md "Lockstep with the host"): each
  // telemetry set sent must be acknowledged by the host's sync frame (RPDO2, 4 bytes: the tick it
  // acknowledges) before the next tick starts; the first sync frame is the host's hello, a host
  // goodbye ends the lockstep. Off, RPDO2 is an unknown id as before.
  void enable_host_sync() { sync_on_ = true; }
  bool host_sync_pending() const;
  // Between ticks only (the virtual clock's wait): handles what arrives until the host has
  // acknowledged; false with a message on err after timeout_ns of wall time without it.
  bool await_host_sync(std::uint64_t timeout_ns, std::FILE* err);

  // A last heartbeat ("stopped") and the transport closed.
  void close();
  static std::uint64_t wall_now_ns();

  std::uint32_t counter(link::LinkCounter c) const { return counters_[static_cast<unsigned>(c)]; }
  std::uint32_t link_errors() const;
  link::NmtState nmt_state() const { return nmt_.state(); }
  std::uint8_t node() const { return spec_.node; }
  std::uint16_t telemetry_divider() const { return tdiv_; }
  std::uint32_t scene_generation() const { return scene_.generation(); }
  std::uint32_t last_verdict() const { return scene_.verdict(); }
  const char* last_refusal() const { return scene_.refusal(); }
  bool host_watch_armed() const { return nmt_.host_watch_armed(); }
  bool stream_stale() const { return stream_.stale(); }
  const control::Scene& last_scene() const { return scene_.scene(); }  // the last admitted scene
  const link::SdoServer& sdo() const { return sdo_; }
  std::uint8_t error_register() const;  // 0x1001
  // The surface kept when no haptics glue is bound (tests, a board without haptics).
  double surface_pos_m() const { return surface_pos_m_; }
  std::uint16_t surface_seq() const { return surface_seq_; }

  // VarStore (link_od.cpp): where the object dictionary's values live.
  std::uint32_t get(link::od::Var v, std::uint8_t arg) override;
  std::uint32_t set(link::od::Var v, std::uint8_t arg, std::uint32_t value) override;
  const char* get_string(link::od::Var v) override;
  std::uint32_t write_domain(link::od::Var v, const std::uint8_t* data, std::size_t n) override;

 private:
  using CanFrame = link::CanFrame;
  void count(link::LinkCounter c) { counters_[static_cast<unsigned>(c)].inc(); }
  void send(const CanFrame& f);
  void send_event(link::LinkEvent e, std::uint32_t detail);
  // link_frames.cpp: one handler per kind of received frame.
  void handle_frame(const CanFrame& f);
  void handle_nmt(const CanFrame& f);
  void apply_nmt(link::NmtCommand c);
  void handle_host_heartbeat(const CanFrame& f);
  void handle_host_sync(const CanFrame& f);
  void handle_rpdo(const CanFrame& f);
  void handle_sdo(const CanFrame& f);
  void handle_rx_event(link::LinkEvent e);
  // link_task.cpp: the tick's steps.
  void account_tick(const exec::TickInfo& tick) {
    if (ticks_seen_ > 0 && tick.slot > last_slot_ + 1) missed_ += tick.slot - last_slot_ - 1;
    last_slot_ = tick.slot;
    ++ticks_seen_;
    const std::uint64_t lat = tick.wake_ns > tick.deadline_ns ? tick.wake_ns - tick.deadline_ns : 0;
    wake_sum_ns_ += lat;
    if (lat > wake_max_ns_) wake_max_ns_ = lat;
  }
  void run_transport(const TelemetrySample& tel, const exec::TickInfo& tick, std::uint64_t now_ns);  // run's rest
  void receive_frames();
  bool receive_one();  // one item received and handled; false: nothing waiting (or a read error)
  void refill_answer_budgets();
  void mirror_transport_counters();
  void run_timers();
  void enter_boot();
  void check_ready();
  void report_faults();
  void send_status();
  void send_telemetry();
  void restore_app_params();
  void apply_spec();  // the node id and power-on parameters from spec_
  std::uint32_t get_app(link::od::Var v, std::uint8_t arg);

  link::LinkSpec spec_{};
  bool configured_ = false;
  link::SlcanStreamTransport slcan_{link::SlcanStreamTransport::Role::kDevice};
  link::SocketCanTransport can_{};
  link::Transport* t_ = nullptr;
  bool was_ready_ = false;
  bool booted_ = false;

  std::uint8_t upload_[link::kSceneMaxBytes] = {};
  static_assert(sizeof(upload_) >= link::kSceneMaxBytes, "the upload buffer holds the largest scene");
  link::SdoServer sdo_{upload_, sizeof upload_, link::kDefaultNodeId};
  link::TableDictionary od_{*this};
  link::NmtSlave nmt_{};
  link::EmcyReporter emcy_{};
  link::SurfaceStream stream_{};
  link::StatusPdo status_{};
  link::SceneUpload scene_{};
  HapticsLinkPort port_{};
  AppCountersFn app_counters_ = nullptr;
  const void* app_ctx_ = nullptr;

  // Per-run context (valid inside run() only: the object dictionary reads it).
  Supervisor* sup_ = nullptr;
  const TelemetrySample* tel_ = nullptr;
  exec::TickInfo tick_{};
  std::uint64_t now_ns_ = 0;
  bool carrier_up_ = true;

  std::uint16_t tdiv_ = link::kDefaultTelemetryDividerSerial;
  std::uint16_t stale_ms_ = link::kDefaultStaleMs;
  double surface_pos_m_ = 0.0;
  std::uint16_t surface_seq_ = 0;
  char device_name_[40] = "";
  bool sync_on_ = false, sync_hello_ = false, sync_sent_ = false;
  std::uint32_t sync_tick_ = 0, sync_acked_ = 0;

  // Timing seen from the link (0x2002).
  std::uint64_t ticks_seen_ = 0, last_slot_ = 0, missed_ = 0;
  std::uint64_t wake_max_ns_ = 0, wake_sum_ns_ = 0;
  std::uint32_t max_frames_in_tick_ = 0;
  Clock clock_ = &LinkTask::wall_now_ns;
  unsigned sdo_abort_tokens_ = kSdoAbortBurst;
  Counter sdo_aborts_suppressed_{};

  Counter counters_[static_cast<unsigned>(link::LinkCounter::kCount)] = {};
};

}  // namespace exo::app
