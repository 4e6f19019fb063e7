// hapticctl status, nmt, log and stream.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "host_tools/hapticctl/cli_globals.hpp"
#include "host_tools/hapticctl/link_client.hpp"
#include "host_tools/hapticctl/scene_check.hpp"
#include "host_tools/hapticctl/sources.hpp"

namespace hapticctl {

using namespace exo::link;

namespace {

double parse_positive(const char* s, const char* what) {
  char* end = nullptr;
  const double v = s ? std::strtod(s, &end) : 0.0;
  if (!s || *end != '\0' || !(v > 0)) throw std::runtime_error(std::string(what) + " needs a positive number");
  return v;
}

// Waits for the firmware's heartbeat; false on timeout.
bool wait_heartbeat(LinkClient& link, Heartbeat& hb, double timeout_s, int want_state = -1) {
  const double end = LinkClient::now_s() + timeout_s;
  CanFrame f;
  while (LinkClient::now_s() < end) {
    if (!link.recv(f, end - LinkClient::now_s())) break;
    if (f.id == cob_id(Function::kHeartbeat, link.node()) && decode(f, hb)) {
      if (want_state < 0 || static_cast<int>(hb.nmt) == want_state) return true;
    }
  }
  return false;
}

}  // namespace

int cmd_status(int argc, char**) {
  if (argc != 1) {
    std::fprintf(stderr, "usage: hapticctl status\n");
    return 2;
  }
  LinkClient link(require_link());
  Heartbeat hb;
  if (!wait_heartbeat(link, hb, 1.5)) {
    std::fprintf(stderr, "hapticctl: no heartbeat from node %u within 1.5 s\n", link.node());
    return 1;
  }
  auto rd = [&](std::uint16_t i, std::uint8_t s) {
    const SdoResult r = link.sdo_read(i, s);
    if (!r.ok()) throw std::runtime_error("reading 0x" + std::to_string(i) + ": " + describe_abort(r.abort));
    return r.value;
  };
  // The current states (0x2000:1 and :5), not the heartbeat's, which may be a period old.
  const std::uint32_t faults = rd(od::kSupervisor, 2), first = rd(od::kSupervisor, 3), latches = rd(od::kSupervisor, 4);
  const auto nmt = static_cast<NmtState>(rd(od::kSupervisor, 5));
  const auto sup = static_cast<std::uint8_t>(rd(od::kSupervisor, 1));
  const std::uint32_t ticks = rd(od::kTiming, 1), missed = rd(od::kTiming, 2), wmax = rd(od::kTiming, 3),
                      wmean = rd(od::kTiming, 4), fmax = rd(od::kTiming, 5);
  const std::uint32_t gen = rd(od::kSceneStatus, 3), crc = rd(od::kSceneStatus, 2), refused = rd(od::kSceneStatus, 4),
                      verdict = rd(od::kSceneStatus, 1);
  const std::uint32_t tdiv = rd(od::kTelemetryDivider, 0);
  std::string name;
  link.sdo_upload_string(od::kDeviceName, 0, name);
  const unsigned nc = static_cast<unsigned>(LinkCounter::kCount);
  std::uint32_t cnt[static_cast<unsigned>(LinkCounter::kCount)];
  for (unsigned i = 0; i < nc; ++i) cnt[i] = rd(od::kLinkCounters, static_cast<std::uint8_t>(i + 1));
  // The application's counters: as many as the firmware has (sub 0), names as far as we know them.
  std::vector<std::uint32_t> app;
  const std::uint32_t na = rd(od::kAppCounters, 0);
  for (std::uint32_t i = 0; i < na && i < 250; ++i) app.push_back(rd(od::kAppCounters, static_cast<std::uint8_t>(i + 1)));
  const auto app_name = [](unsigned i) -> std::string {
    return i < static_cast<unsigned>(AppCounter::kCount) ? to_string(static_cast<AppCounter>(i)) : "app_" + std::to_string(i + 1);
  };
  if (globals().json) {
    std::printf("{\"device\": \"%s\", \"node\": %u, \"nmt\": \"%s\", \"state\": \"%s\", \"faults\": %u, \"first_cause\": %u, "
                "\"latches\": %u, \"scene_generation\": %u, \"scene_crc\": %u, \"scenes_refused\": %u, \"last_verdict\": %u, "
                "\"telemetry_divider\": %u, \"timing\": {\"ticks\": %u, \"missed\": %u, \"wake_max_us\": %u, "
                "\"wake_mean_us\": %u, \"link_max_frames_per_tick\": %u}, \"counters\": {",
                json_escape(name).c_str(), link.node(), to_string(nmt), supervisor_state_name(sup),
                faults, first, latches, gen, crc, refused, verdict, tdiv, ticks, missed, wmax, wmean, fmax);
    for (unsigned i = 0; i < nc; ++i)
      std::printf("%s\"%s\": %u", i ? ", " : "", to_string(static_cast<LinkCounter>(i)), cnt[i]);
    std::printf("}, \"app_counters\": {");
    for (unsigned i = 0; i < app.size(); ++i) std::printf("%s\"%s\": %u", i ? ", " : "", app_name(i).c_str(), app[i]);
    std::printf("}}\n");
    return 0;
  }
  std::printf("%s, node %u: NMT %s, supervisor %s\n", name.c_str(), link.node(), to_string(nmt),
              supervisor_state_name(sup));
  std::printf("faults 0x%08x (latched %u times)", faults, latches);
  for (unsigned i = 0; i < static_cast<unsigned>(exo::Fault::kCount); ++i)
    if ((faults >> i) & 1u) std::printf(" [%s]", exo::to_string(static_cast<exo::Fault>(i)));
  if (first != 0xFF) std::printf(", first cause: %s", exo::to_string(static_cast<exo::Fault>(first)));
  std::printf("\nscene: generation %u, CRC-32 0x%08X, %u refused%s%s\n", gen, crc, refused,
              verdict ? ", last upload: " : "", verdict ? describe_abort(verdict).c_str() : "");
  std::printf("timing: %u ticks, %u missed, wake latency mean %u us, max %u us; link max %u frames in a tick\n", ticks,
              missed, wmean, wmax, fmax);
  std::printf("telemetry divider %u ticks\nlink counters:", tdiv);
  for (unsigned i = 0; i < nc; ++i) std::printf("%s %s=%u", i % 6 == 0 ? "\n " : "", to_string(static_cast<LinkCounter>(i)), cnt[i]);
  std::printf("\napp counters:");
  for (unsigned i = 0; i < app.size(); ++i) std::printf("%s %s=%u", i % 5 == 0 ? "\n " : "", app_name(i).c_str(), app[i]);
  std::printf("\n");
  return 0;
}

int cmd_nmt(int argc, char** argv) {
  struct Cmd {
    const char* name;
    NmtCommand c;
    NmtState expect;
  };
  static const Cmd kCmds[] = {{"start", NmtCommand::kStart, NmtState::kOperational},
                              {"stop", NmtCommand::kStop, NmtState::kStopped},
                              {"preop", NmtCommand::kPreOperational, NmtState::kPreOperational},
                              {"reset", NmtCommand::kResetNode, NmtState::kBootUp},
                              {"reset-comm", NmtCommand::kResetCommunication, NmtState::kBootUp}};
  const Cmd* c = nullptr;
  for (const Cmd& k : kCmds)
    if (argc == 2 && !std::strcmp(argv[1], k.name)) c = &k;
  if (!c) {
    std::fprintf(stderr, "usage: hapticctl nmt start|stop|preop|reset|reset-comm\n");
    return 2;
  }
  LinkClient link(require_link());
  link.nmt(c->c);
  // The answer: the next heartbeat in the new state (boot-up after a reset), or an EMCY refusal.
  const double end = LinkClient::now_s() + 1.5;
  CanFrame f;
  while (LinkClient::now_s() < end) {
    if (!link.recv(f, end - LinkClient::now_s())) break;
    Emcy e;
    if (f.id == cob_id(Function::kEmcy, link.node()) && decode(f, e)) {
      std::fprintf(stderr, "%s\n", describe_emcy(e).c_str());
      if (e.kind == kEmcyKindLinkBase + static_cast<std::uint8_t>(LinkEvent::kNmtRefused)) {
        if (globals().json) std::printf("{\"nmt\": \"%s\", \"ok\": false, \"reason\": \"refused by the supervisor\"}\n", c->name);
        else std::printf("nmt %s: REFUSED (supervisor %s; clear with `nmt reset`)\n", c->name, supervisor_state_name(e.supervisor_state));
        return 1;
      }
    }
    Heartbeat hb;
    if (f.id == cob_id(Function::kHeartbeat, link.node()) && decode(f, hb) && hb.nmt == c->expect) {
      const SdoResult r = link.sdo_read(od::kSupervisor, 1);  // the heartbeat carries only the NMT state
      const char* sup = r.ok() ? supervisor_state_name(static_cast<std::uint8_t>(r.value)) : "?";
      if (globals().json) std::printf("{\"nmt\": \"%s\", \"ok\": true, \"state\": \"%s\", \"supervisor\": \"%s\"}\n", c->name,
                                      to_string(hb.nmt), sup);
      else std::printf("nmt %s: node %u %s, supervisor %s\n", c->name, link.node(), to_string(hb.nmt), sup);
      return 0;
    }
  }
  std::fprintf(stderr, "hapticctl: nmt %s: no confirming heartbeat within 1.5 s\n", c->name);
  return 1;
}

namespace {

// Telemetry to CSV or live lines; shared by log and stream.
struct TelemetrySink {
  std::uint8_t node;
  TelemetryDecoder dec;
  std::ofstream csv;
  bool live = false;
  std::uint64_t rows = 0, emcys = 0;
  double first_t = -1, last_t = -1;
  TelemetryFrames last{};

  TelemetrySink(std::uint8_t n, const char* csv_path, bool live_lines) : node(n), dec(n), live(live_lines) {
    if (csv_path) {
      csv.open(csv_path);
      if (!csv) throw std::runtime_error(std::string("cannot write ") + csv_path);
      csv << TelemetryDecoder::csv_header() << "\n";
    } else if (live && !globals().json) {
      std::printf("%s\n", TelemetryDecoder::csv_header().c_str());
    }
  }
  void feed(const CanFrame& f) {
    Emcy e;
    if (f.id == cob_id(Function::kEmcy, node) && decode(f, e)) {
      ++emcys;
      std::fprintf(stderr, "%s\n", describe_emcy(e).c_str());
      return;
    }
    if (!dec.feed(f)) return;
    last = dec.sample();
    ++rows;
    if (first_t < 0) first_t = last.tick * 1e-3;
    last_t = last.tick * 1e-3;
    if (csv.is_open()) csv << TelemetryDecoder::csv_row(last) << "\n";
    else if (live) std::printf("%s\n", globals().json ? TelemetryDecoder::json(last).c_str() : TelemetryDecoder::csv_row(last).c_str());
  }
};

}  // namespace

int cmd_log(int argc, char** argv) {
  const char* csv = nullptr;
  double duration = 0;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--csv") && i + 1 < argc) csv = argv[++i];
    else if (!std::strcmp(argv[i], "--duration") && i + 1 < argc) duration = parse_positive(argv[++i], "--duration");
    else {
      std::fprintf(stderr, "usage: hapticctl log [--csv FILE] [--duration S]\n");
      return 2;
    }
  }
  LinkClient link(require_link());
  TelemetrySink sink(link.node(), csv, true);
  link.set_frame_hook([&](const CanFrame& f) { sink.feed(f); });
  const double end = duration > 0 ? LinkClient::now_s() + duration : 1e300;
  while (!LinkClient::interrupted() && LinkClient::now_s() < end) link.pump(std::min(0.1, end - LinkClient::now_s()));
  std::fprintf(stderr, "log: %llu telemetry samples, %llu EMCY, firmware t %.3f..%.3f s\n",
               static_cast<unsigned long long>(sink.rows), static_cast<unsigned long long>(sink.emcys), sink.first_t, sink.last_t);
  if (sink.rows == 0) {
    std::fprintf(stderr, "hapticctl: no telemetry received (is the node operational? `nmt start`)\n");
    return 1;
  }
  return 0;
}

namespace {

// `stream --lockstep`: the image runs with --lockstep-host on the sim board and waits after each
// telemetry set for our sync frame, so time is the telemetry's tick. Each surface sample is
// computed from the telemetry of the tick it falls due at (k / rate in virtual time) and sent
// before that tick's acknowledgement, so the image renders it from the next tick: the same
// inputs give the same run. It starts the node (NMT start) with its hello. Ends after `duration` virtual seconds (goodbye: the image runs on
// alone) or when the image goes away.
struct LockstepStream {
  SurfaceSource& source;
  LinkClient& link;
  TelemetrySink& sink;
  double period_s, duration_s;
  std::uint16_t seq = 0;
  std::uint64_t sent = 0, seen_rows = 0;
  double pos = 0, vel = 0, pmin = 1e9, pmax = -1e9;
  bool done = false;

  void on_frame(const CanFrame& f) {
    sink.feed(f);
    if (done || sink.rows == seen_rows) return;  // not a completed telemetry set
    seen_rows = sink.rows;
    const double t = sink.last.tick * 1e-3;
    if (duration_s > 0 && t >= duration_s) {
      done = true;  // not acknowledged: our goodbye releases the image
      return;
    }
    FingerFeedback fb;
    fb.t_s = t;
    fb.finger_pos_m = sink.last.finger_pos_m;
    fb.finger_vel_mps = sink.last.finger_vel_mps;
    fb.force_n = sink.last.force_act_n;
    fb.valid = true;
    if (t >= static_cast<double>(sent) * period_s - 1e-9) {
      if (!source.next(static_cast<double>(sent) * period_s, fb, pos, vel)) {
        done = true;
        return;
      }
      link.send(encode(SurfaceSample{pos, vel, seq++}, link.node()));
      ++sent;
      pmin = std::min(pmin, pos);
      pmax = std::max(pmax, pos);
    }
    link.send(exo::link::encode_host_sync(sink.last.tick, link.node()));
  }
};

}  // namespace

static int stream_lockstep(SurfaceSource& source, LinkClient& link, TelemetrySink& sink, const char* src_spec, double period_s,
                           double duration_s) {
  LockstepStream ls{source, link, sink, period_s, duration_s};
  link.set_frame_hook([&](const CanFrame& f) { ls.on_frame(f); });
  // The host is the lockstep's NMT master: start, then the hello, in this order on the line, so
  // the image (waiting before its second tick) handles both before that tick.
  link.nmt(NmtCommand::kStart);
  link.send(exo::link::encode_host_sync(0, link.node()));  // the hello: the image starts its ticks
  double last_row_s = LinkClient::now_s();
  std::uint64_t rows = 0;
  bool gone = false;
  try {
    while (!LinkClient::interrupted() && !ls.done) {
      link.pump(0.05);
      if (sink.rows != rows) rows = sink.rows, last_row_s = LinkClient::now_s();
      else if (LinkClient::now_s() - last_row_s > 10.0) gone = true, ls.done = true;  // the image ended
    }
  } catch (const std::runtime_error&) {
    gone = true;  // the image closed its side
  }
  std::printf("stream %s (lockstep): %llu samples at %.1f Hz of virtual time, surface %.4f..%.4f m; %llu telemetry "
              "samples, firmware t %.3f..%.3f s, %llu EMCY%s\n",
              src_spec, static_cast<unsigned long long>(ls.sent), 1.0 / period_s, ls.pmin, ls.pmax,
              static_cast<unsigned long long>(sink.rows), sink.first_t, sink.last_t, static_cast<unsigned long long>(sink.emcys),
              gone ? " (the image ended)" : "");
  return ls.sent > 0 ? 0 : 1;
}

int cmd_stream(int argc, char** argv) {
  const char* src_spec = nullptr;
  const char* csv = nullptr;
  double rate = 100, duration = 0;
  bool lockstep = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--csv") && i + 1 < argc) csv = argv[++i];
    else if (!std::strcmp(argv[i], "--rate") && i + 1 < argc) rate = parse_positive(argv[++i], "--rate");
    else if (!std::strcmp(argv[i], "--duration") && i + 1 < argc) duration = parse_positive(argv[++i], "--duration");
    else if (!std::strcmp(argv[i], "--lockstep")) lockstep = true;
    else if (!src_spec && argv[i][0] != '-') src_spec = argv[i];
    else src_spec = nullptr, i = argc;
  }
  if (!src_spec || rate > 1000) {
    std::fprintf(stderr,
                 "usage: hapticctl stream SOURCE [--rate HZ (<= 1000, default 100)] [--duration S] [--csv FILE] [--lockstep]\n"
                 "  SOURCE: csv:FILE | sine:AMP_M:FREQ_HZ[:OFFSET_M] | ramp:FROM_M:TO_M:DURATION_S | clay[:FILE]\n"
                 "  --lockstep: with the sim image's --lockstep-host: time is the telemetry's tick (docs/link.md)\n");
    return 2;
  }
  auto source = make_surface_source(src_spec);
  LinkClient link(require_link());
  TelemetrySink sink(link.node(), csv, csv != nullptr);
  if (lockstep) return stream_lockstep(*source, link, sink, src_spec, 1.0 / rate, duration);
  FingerFeedback fb;
  link.set_frame_hook([&](const CanFrame& f) {
    sink.feed(f);
    if (sink.rows > 0) {
      fb.t_s = sink.last.tick * 1e-3;
      fb.finger_pos_m = sink.last.finger_pos_m;
      fb.finger_vel_mps = sink.last.finger_vel_mps;
      fb.force_n = sink.last.force_act_n;
      fb.valid = true;
    }
  });
  const double period = 1.0 / rate;
  const double t0 = LinkClient::now_s();
  std::uint16_t seq = 0;
  std::uint64_t sent = 0;
  double next = t0;
  double pos = 0, vel = 0, pmin = 1e9, pmax = -1e9;
  while (!LinkClient::interrupted()) {
    const double now = LinkClient::now_s();
    const double t = now - t0;
    if (duration > 0 && t >= duration) break;
    if (now >= next) {
      // Sample k stands for the surface at k / rate: a late send (loaded host) delays it, it
      // does not change its value.
      if (!source->next(static_cast<double>(sent) * period, fb, pos, vel)) break;
      link.send(encode(SurfaceSample{pos, vel, seq++}, link.node()));
      ++sent;
      pmin = std::min(pmin, pos);
      pmax = std::max(pmax, pos);
      next += period;
      if (next < now) next = now + period;  // fell behind: do not burst
    }
    link.pump(std::max(0.0, std::min(next - LinkClient::now_s(), 0.01)));
  }
  const double wall = LinkClient::now_s() - t0;
  if (globals().json) {
    std::printf("{\"sent\": %llu, \"rate_hz\": %.1f, \"wall_s\": %.3f, \"pos_min_m\": %.6f, \"pos_max_m\": %.6f, "
                "\"telemetry_rows\": %llu, \"emcy\": %llu}\n",
                static_cast<unsigned long long>(sent), sent / wall, wall, pmin, pmax,
                static_cast<unsigned long long>(sink.rows), static_cast<unsigned long long>(sink.emcys));
  } else {
    std::printf("stream %s: %llu samples in %.2f s (%.1f Hz), surface %.4f..%.4f m; %llu telemetry samples, %llu EMCY\n",
                src_spec, static_cast<unsigned long long>(sent), wall, sent / wall, pmin, pmax,
                static_cast<unsigned long long>(sink.rows), static_cast<unsigned long long>(sink.emcys));
  }
  return sent > 0 ? 0 : 1;
}

}  // namespace hapticctl
