// hapticctl's side of the link: opens the transport named by --link (serial:PATH[@BAUD] for a
// serial line or the image's pty, can:IFACE), produces the host heartbeat while it waits, and
// speaks SDO as a client (expedited, segmented download with progress, segmented upload).
// Frames that arrive while an SDO answer is awaited go to the frame hook (telemetry, EMCY).
// Failures throw std::runtime_error with a message for the user.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "firmware/link/frame.hpp"
#include "firmware/link/link_spec.hpp"
#include "firmware/link/protocol.hpp"
#include "firmware/link/slcan_stream.hpp"
#include "firmware/link/transport.hpp"

namespace hapticctl {

using exo::link::CanFrame;

// Thrown out of a link wait when SIGINT or SIGTERM arrived: the LinkClient's destructor then
// says goodbye (host heartbeat "stopped"), so the firmware stops watching and the rig stays
// in the state it was in. main() exits 130.
struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

struct SdoResult {
  std::uint32_t abort = 0;  // 0: success
  std::uint32_t value = 0;
  bool ok() const { return abort == 0; }
};

class LinkClient {
 public:
  // Installs the SIGINT/SIGTERM handler (every command that produces the host heartbeat
  // must leave with a goodbye).
  explicit LinkClient(const std::string& spec, bool heartbeat = true);
  ~LinkClient();  // a goodbye heartbeat (state stopped), then the transport is closed
  LinkClient(const LinkClient&) = delete;
  LinkClient& operator=(const LinkClient&) = delete;

  std::uint8_t node() const { return spec_.node; }
  const exo::link::LinkSpec& spec() const { return spec_; }
  void send(const CanFrame& f);
  // Waits up to timeout_s for the next frame (heartbeat production continues meanwhile).
  // Throws Interrupted after a SIGINT or SIGTERM.
  bool recv(CanFrame& f, double timeout_s);
  // Receives until timeout_s (or a signal: it returns early), handing every frame to the hook.
  void pump(double timeout_s);
  // A SIGINT or SIGTERM arrived since a LinkClient was made.
  static bool interrupted();
  void set_frame_hook(std::function<void(const CanFrame&)> h) { hook_ = std::move(h); }
  void flush(double timeout_s = 1.0);

  SdoResult sdo_read(std::uint16_t index, std::uint8_t sub);
  SdoResult sdo_write(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size);
  // Segmented download; progress(done, total) after every acknowledged segment.
  SdoResult sdo_download(std::uint16_t index, std::uint8_t sub, const std::vector<std::uint8_t>& data,
                         const std::function<void(std::size_t, std::size_t)>& progress = {});
  SdoResult sdo_upload_string(std::uint16_t index, std::uint8_t sub, std::string& out);

  void nmt(exo::link::NmtCommand c);
  static double now_s();
  std::uint32_t bell_replies() const;

 private:
  CanFrame request(const CanFrame& req, double timeout_s = 1.0);  // the SDO answer
  void service();

  exo::link::LinkSpec spec_{};
  std::unique_ptr<exo::link::Transport> t_;
  exo::link::SlcanStreamTransport* slcan_ = nullptr;  // t_ when it is SLCAN (no RTTI in the link code)
  std::function<void(const CanFrame&)> hook_;
  bool heartbeat_ = true;
  double next_hb_s_ = 0.0;
};

// One decoded telemetry sample per TPDO3 (it closes a sample: protocol.hpp).
class TelemetryDecoder {
 public:
  explicit TelemetryDecoder(std::uint8_t node) : node_(node) {}
  // Returns true when f completed a sample (available in sample()).
  bool feed(const CanFrame& f);
  const exo::link::TelemetryFrames& sample() const { return cur_; }
  std::uint32_t bad_lengths() const { return bad_; }
  static std::string csv_header();
  static std::string csv_row(const exo::link::TelemetryFrames& t);
  static std::string json(const exo::link::TelemetryFrames& t);

 private:
  std::uint8_t node_;
  exo::link::TelemetryFrames cur_{};
  std::uint32_t bad_ = 0;
};

std::string describe_abort(std::uint32_t code);
std::string describe_emcy(const exo::link::Emcy& e);
const char* supervisor_state_name(std::uint8_t s);

}  // namespace hapticctl
