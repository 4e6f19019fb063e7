#include "host_tools/hapticctl/link_client.hpp"

#include <poll.h>
#include <signal.h>
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "firmware/link/slcan_stream.hpp"
#include "firmware/link/socketcan.hpp"
#include "host_tools/hapticctl/cli_globals.hpp"

namespace hapticctl {

using namespace exo::link;

Globals& globals() {
  static Globals g;
  return g;
}

const std::string& require_link() {
  if (globals().link.empty())
    throw std::runtime_error("no link: give --link serial:PATH[@BAUD] | can:IFACE (or set HAPTICCTL_LINK)");
  return globals().link;
}

namespace {
volatile sig_atomic_t g_interrupted = 0;
void on_signal(int) { g_interrupted = 1; }

// No SA_RESTART: a signal ends the poll() a wait is in, so the goodbye goes out at once.
void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}
}  // namespace

bool LinkClient::interrupted() { return g_interrupted != 0; }

double LinkClient::now_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

LinkClient::LinkClient(const std::string& spec, bool heartbeat) : heartbeat_(heartbeat) {
  install_signal_handlers();
  char why[128];
  if (!parse_link_spec(spec.c_str(), spec_, why, sizeof why)) throw std::runtime_error("--link " + spec + ": " + why);
  if (spec_.kind == LinkSpec::Kind::kPty)
    throw std::runtime_error("--link pty is the image's side; connect with serial:PATH (the path the image printed)");
  if (spec_.kind == LinkSpec::Kind::kSerial) {
    auto s = std::make_unique<SlcanStreamTransport>(SlcanStreamTransport::Role::kHost);
    const exo::Status st = s->open_serial(spec_.path, spec_.baud);
    if (st != exo::Status::kOk) throw std::runtime_error(std::string("cannot open ") + spec_.path + ": " + to_string(st));
    // As python-can does: close, 1 Mbit/s, open. The device acknowledges with CR (ignored).
    for (const char* cmd : {"C", "S8", "O"})
      if (s->send_command(cmd) != exo::Status::kOk)
        throw std::runtime_error(std::string("cannot queue the SLCAN command ") + cmd + " for " + spec_.path);
    slcan_ = s.get();
    t_ = std::move(s);
  } else {
    auto c = std::make_unique<SocketCanTransport>();
    const CanFilter all{0, 0};
    const exo::Status st = c->open(spec_.path, &all, 1);
    if (st != exo::Status::kOk)
      throw std::runtime_error(std::string("cannot open CAN interface ") + spec_.path + ": " + to_string(st) +
                               (st == exo::Status::kUnsupported ? " (no SocketCAN in this kernel)" : ""));
    t_ = std::move(c);
  }
  flush();
  next_hb_s_ = 0.0;
  service();
}

LinkClient::~LinkClient() {
  if (!t_) return;
  if (heartbeat_) {
    CanFrame f = make_frame(cob_id(Function::kHeartbeat, spec_.host), 1);
    f.data[0] = static_cast<std::uint8_t>(NmtState::kStopped);  // goodbye: the firmware stops watching
    (void)t_->send(f);  // best effort in a destructor; a full queue is counted by the transport
  }
  flush();
  t_->close();
}

std::uint32_t LinkClient::bell_replies() const { return t_->counters().bell_replies; }

void LinkClient::service() {
  const double now = now_s();
  if (heartbeat_ && now >= next_hb_s_) {
    CanFrame f = make_frame(cob_id(Function::kHeartbeat, spec_.host), 1);
    f.data[0] = static_cast<std::uint8_t>(NmtState::kOperational);
    // A dropped heartbeat is counted by the transport (tx_dropped); the next one follows a period later.
    (void)t_->send(f);
    next_hb_s_ = now + kDefaultHeartbeatMs * 1e-3;
  }
  t_->flush();
}

void LinkClient::send(const CanFrame& f) {
  if (t_->send(f) != exo::Status::kOk) {
    flush();
    if (t_->send(f) != exo::Status::kOk) throw std::runtime_error("link: transmit queue full (the device is not reading)");
  }
  t_->flush();
}

void LinkClient::flush(double timeout_s) {
  const double end = now_s() + timeout_s;
  t_->flush();
  auto* s = slcan_;
  while (s && s->tx_pending() > 0 && now_s() < end) {
    pollfd p{t_->fd(), POLLOUT, 0};
    ::poll(&p, 1, 10);
    t_->flush();
  }
}

bool LinkClient::recv(CanFrame& f, double timeout_s) {
  const double end = now_s() + timeout_s;
  for (;;) {
    if (interrupted()) throw Interrupted();
    service();
    const Rx r = t_->receive();
    if (r.kind == Rx::Kind::kFrame) {
      f = r.frame;
      return true;
    }
    if (r.kind == Rx::Kind::kError) throw std::runtime_error("link: read failed (device gone?)");
    if (r.kind == Rx::Kind::kEvent || r.kind == Rx::Kind::kSkipped) continue;
    const double left = end - now_s();
    if (left <= 0) return false;
    pollfd p{t_->fd(), POLLIN, 0};
    const double wait = std::min(left, 0.02);
    ::poll(&p, 1, static_cast<int>(wait * 1000) + 1);
  }
}

void LinkClient::pump(double timeout_s) {
  const double end = now_s() + timeout_s;
  CanFrame f;
  try {
    while (now_s() < end) {
      if (recv(f, end - now_s()) && hook_) hook_(f);
    }
  } catch (const Interrupted&) {
    // The caller's loop checks interrupted() and ends as it would at its duration.
  }
}

CanFrame LinkClient::request(const CanFrame& req, double timeout_s) {
  send(req);
  const double end = now_s() + timeout_s;
  const std::uint32_t want = cob_id(Function::kSdoTx, spec_.node);
  CanFrame f;
  while (now_s() < end) {
    if (!recv(f, end - now_s())) break;
    if (f.id == want && !f.extended && f.len == 8) return f;
    if (hook_) hook_(f);
  }
  throw std::runtime_error("SDO: no answer from node " + std::to_string(spec_.node) + " within " +
                           std::to_string(timeout_s) + " s (is the image running and the link open?)");
}

SdoResult LinkClient::sdo_read(std::uint16_t index, std::uint8_t sub) {
  const CanFrame r = request(sdo::encode_sdo(cob_id(Function::kSdoRx, spec_.node), sdo::kCcsInitiateUpload, index, sub, 0));
  SdoResult out;
  if (r.data[0] == sdo::kCsAbort) {
    out.abort = get_u32(&r.data[4]);
    return out;
  }
  if ((r.data[0] & 0xE0) != sdo::kScsInitiateUpload || !(r.data[0] & sdo::kExpedited))
    throw std::runtime_error("SDO: unexpected answer to an expedited upload");
  out.value = get_u32(&r.data[4]);
  if (r.data[0] & sdo::kSizeSet) {
    const unsigned n = 4u - ((r.data[0] >> 2) & 3u);
    if (n < 4) out.value &= (1u << (8 * n)) - 1u;
  }
  return out;
}

SdoResult LinkClient::sdo_write(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size) {
  const std::uint8_t cmd = static_cast<std::uint8_t>(sdo::kCcsInitiateDownload | ((4u - size) << 2) | sdo::kExpedited | sdo::kSizeSet);
  const CanFrame r = request(sdo::encode_sdo(cob_id(Function::kSdoRx, spec_.node), cmd, index, sub, value));
  SdoResult out;
  if (r.data[0] == sdo::kCsAbort) out.abort = get_u32(&r.data[4]);
  else if (r.data[0] != sdo::kScsInitiateDownload) throw std::runtime_error("SDO: unexpected answer to a download");
  return out;
}

SdoResult LinkClient::sdo_download(std::uint16_t index, std::uint8_t sub, const std::vector<std::uint8_t>& data,
                                   const std::function<void(std::size_t, std::size_t)>& progress) {
  const std::uint32_t rx = cob_id(Function::kSdoRx, spec_.node);
  SdoResult out;
  CanFrame r = request(sdo::encode_sdo(rx, sdo::kCcsInitiateDownload | sdo::kSizeSet, index, sub,
                                       static_cast<std::uint32_t>(data.size())));
  if (r.data[0] == sdo::kCsAbort) {
    out.abort = get_u32(&r.data[4]);
    return out;
  }
  std::uint8_t toggle = 0;
  for (std::size_t off = 0; off < data.size() || data.empty();) {
    const std::size_t n = std::min<std::size_t>(7, data.size() - off);
    const bool last = off + n == data.size();
    const std::uint8_t cmd = static_cast<std::uint8_t>(sdo::kCcsDownloadSegment | toggle | ((7u - n) << 1) | (last ? sdo::kLast : 0u));
    // The last answer waits for the firmware's decode and admission: allow it more time.
    r = request(sdo::encode_segment(rx, cmd, data.data() + off, n), last ? 3.0 : 1.0);
    if (r.data[0] == sdo::kCsAbort) {
      out.abort = get_u32(&r.data[4]);
      return out;
    }
    if (r.data[0] != (sdo::kScsDownloadSegment | toggle)) throw std::runtime_error("SDO: segment answer with a wrong toggle");
    off += n;
    toggle ^= sdo::kToggle;
    if (progress) progress(off, data.size());
    if (last) break;
  }
  return out;
}

SdoResult LinkClient::sdo_upload_string(std::uint16_t index, std::uint8_t sub, std::string& s) {
  const std::uint32_t rx = cob_id(Function::kSdoRx, spec_.node);
  SdoResult out;
  CanFrame r = request(sdo::encode_sdo(rx, sdo::kCcsInitiateUpload, index, sub, 0));
  if (r.data[0] == sdo::kCsAbort) {
    out.abort = get_u32(&r.data[4]);
    return out;
  }
  s.clear();
  if (r.data[0] & sdo::kExpedited) {  // a short value
    const unsigned n = (r.data[0] & sdo::kSizeSet) ? 4u - ((r.data[0] >> 2) & 3u) : 4u;
    for (unsigned i = 0; i < n; ++i) s.push_back(static_cast<char>(r.data[4 + i]));
    return out;
  }
  std::uint8_t toggle = 0;
  for (int guard = 0; guard < 10000; ++guard) {
    r = request(sdo::encode_sdo(rx, static_cast<std::uint8_t>(sdo::kCcsUploadSegment | toggle), 0, 0, 0));
    if (r.data[0] == sdo::kCsAbort) {
      out.abort = get_u32(&r.data[4]);
      return out;
    }
    const unsigned n = 7u - ((r.data[0] >> 1) & 7u);
    for (unsigned i = 0; i < n; ++i) s.push_back(static_cast<char>(r.data[1 + i]));
    if (r.data[0] & sdo::kLast) return out;
    toggle ^= sdo::kToggle;
  }
  throw std::runtime_error("SDO: upload did not end");
}

void LinkClient::nmt(NmtCommand c) {
  CanFrame f = make_frame(0, 2);
  f.data[0] = static_cast<std::uint8_t>(c);
  f.data[1] = spec_.node;
  send(f);
}

bool TelemetryDecoder::feed(const CanFrame& f) {
  const int k = decode_telemetry(f, node_, cur_);
  if (k < 0) ++bad_;
  return k == 3;
}

std::string TelemetryDecoder::csv_header() {
  return "t_s,tick,finger_pos_m,finger_vel_mps,surface_pos_m,force_cmd_n,force_act_n,coil_current_cmd_a,"
         "coil_current_act_a,passivity_energy_j,passivity_damping_nspm,surface_seq,supervisor_state,nmt_state,fault_bits";
}

std::string TelemetryDecoder::csv_row(const TelemetryFrames& t) {
  char b[512];
  std::snprintf(b, sizeof b, "%.3f,%u,%.6f,%.4f,%.6f,%.3f,%.3f,%.3f,%.3f,%.5f,%.2f,%u,%s,%s,0x%04x", t.tick * 1e-3, t.tick,
                t.finger_pos_m, t.finger_vel_mps, t.surface_pos_m, t.force_cmd_n, t.force_act_n, t.coil_current_cmd_a,
                t.coil_current_act_a, t.passivity_energy_j, t.passivity_damping_nspm, t.surface_seq,
                supervisor_state_name(t.supervisor_state), to_string(static_cast<NmtState>(t.nmt_state)), t.fault_bits);
  return b;
}

std::string TelemetryDecoder::json(const TelemetryFrames& t) {
  char b[512];
  std::snprintf(b, sizeof b,
                "{\"t_s\": %.3f, \"tick\": %u, \"finger_pos_m\": %.6f, \"finger_vel_mps\": %.4f, \"surface_pos_m\": %.6f, "
                "\"force_cmd_n\": %.3f, \"force_act_n\": %.3f, \"surface_seq\": %u, \"supervisor_state\": \"%s\", "
                "\"fault_bits\": %u}",
                t.tick * 1e-3, t.tick, t.finger_pos_m, t.finger_vel_mps, t.surface_pos_m, t.force_cmd_n, t.force_act_n,
                t.surface_seq, supervisor_state_name(t.supervisor_state), t.fault_bits);
  return b;
}

const char* supervisor_state_name(std::uint8_t s) {
  switch (s) {
    case 0: return "INIT";
    case 1: return "READY";
    case 2: return "ACTIVE";
    case 3: return "SAFE_STOP";
    default: return "?";
  }
}

std::string describe_abort(std::uint32_t code) {
  char b[256];
  std::snprintf(b, sizeof b, "SDO abort 0x%08X: %s", code, sdo::abort_text(code));
  return b;
}

std::string describe_emcy(const Emcy& e) {
  char b[256];
  if (e.kind == kEmcyKindReset) {
    std::snprintf(b, sizeof b, "EMCY 0x%04X error reset (state %s)", e.code, supervisor_state_name(e.supervisor_state));
  } else if (e.kind >= kEmcyKindLinkBase) {
    std::snprintf(b, sizeof b, "EMCY 0x%04X link: %s (detail %02x %02x %02x)", e.code,
                  to_string(static_cast<LinkEvent>(e.kind - kEmcyKindLinkBase)), e.detail[0], e.detail[1], e.detail[2]);
  } else {
    std::snprintf(b, sizeof b, "EMCY 0x%04X fault %u: %s (state %s, faults 0x%02x%02x)", e.code, e.kind,
                  exo::to_string(static_cast<exo::Fault>(e.kind)), supervisor_state_name(e.supervisor_state), e.detail[1],
                  e.detail[0]);
  }
  return b;
}

}  // namespace hapticctl
