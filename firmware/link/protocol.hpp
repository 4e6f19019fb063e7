// The exohaptics link protocol: CANopen-style ids, payload layouts and scale factors.
// Wire-compatible with CiA 301 for the pieces it uses (NMT, heartbeat, EMCY, PDO ids, SDO
// expedited and segmented transfers); it is NOT a conformant CANopen device (no full object
// dictionary, no EDS, no LSS, no SYNC). docs/link.md is the prose version of this file.
// Shared by the firmware and host_tools: change both sides together.
#pragma once
#include <cmath>
#include <cstdint>
#include <limits>

#include "firmware/core/fault.hpp"
#include "firmware/link/frame.hpp"

namespace exo::link {

// ---------------------------------------------------------------------------------------- ids
inline constexpr std::uint8_t kDefaultNodeId = 0x01;
inline constexpr std::uint8_t kDefaultHostNodeId = 0x7F;

enum class Function : std::uint16_t {
  kNmt = 0x000,
  kEmcy = 0x080,
  kTpdo1 = 0x180,
  kRpdo1 = 0x200,
  kTpdo2 = 0x280,
  kRpdo2 = 0x300,
  kTpdo3 = 0x380,
  kRpdo3 = 0x400,
  kTpdo4 = 0x480,
  kRpdo4 = 0x500,
  kSdoTx = 0x580,  // server -> client (firmware answers)
  kSdoRx = 0x600,  // client -> server (host requests)
  kStatusTpdo = 0x680,  // the node status TPDO (not in CiA 301's pre-defined set)
  kHeartbeat = 0x700,
};

constexpr std::uint32_t cob_id(Function f, std::uint8_t node) { return static_cast<std::uint32_t>(f) + node; }
constexpr bool valid_node_id(unsigned n) { return n >= 1 && n <= 127; }
constexpr std::uint8_t node_of(std::uint32_t id) { return static_cast<std::uint8_t>(id & 0x7Fu); }
constexpr std::uint32_t function_of(std::uint32_t id) { return id & 0x780u; }

// ---------------------------------------------------------------------------------------- NMT
enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};

// Heartbeat state byte (CiA 301).
enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};

constexpr const char* to_string(NmtState s) {
  switch (s) {
    case NmtState::kBootUp: return "boot-up";
    case NmtState::kStopped: return "stopped";
    case NmtState::kOperational: return "operational";
    case NmtState::kPreOperational: return "pre-operational";
  }
  return "?";
}

// ------------------------------------------------------------------------------- scale factors
// Every integer on the wire is an SI quantity times 1/LSB, rounded and saturated to its type.
inline constexpr double kPosLsbM = 1e-6;          // i32: +-2147 m, 1 um
inline constexpr double kVelLsbMps = 1e-4;        // i16: +-3.2767 m/s, 0.1 mm/s
inline constexpr double kForceLsbN = 1e-3;        // i16: +-32.767 N, 1 mN
inline constexpr double kCurrentLsbA = 1e-3;      // i16: +-32.767 A, 1 mA
inline constexpr double kEnergyLsbJ = 1e-5;       // i16: +-0.32767 J, 10 uJ
inline constexpr double kDampingLsbNspm = 1e-2;   // i16: +-327.67 N s/m

template <class I>
constexpr I to_scaled(double si, double lsb) {
  const double v = si / lsb;
  if (!(v == v)) return 0;  // NaN carries no information: send zero
  constexpr double lo = static_cast<double>(std::numeric_limits<I>::min());
  constexpr double hi = static_cast<double>(std::numeric_limits<I>::max());
  if (v <= lo) return std::numeric_limits<I>::min();
  if (v >= hi) return std::numeric_limits<I>::max();
  return static_cast<I>(v < 0 ? v - 0.5 : v + 0.5);
}
template <class I>
constexpr double from_scaled(I raw, double lsb) {
  return static_cast<double>(raw) * lsb;
}

// ------------------------------------------------------------------------------- heartbeat
// Heartbeat (0x700+N), 1 byte: the CiA 301 NMT state. Every heartbeat the node sends,
// boot-up included, is 1 byte: CANopenNode's consumer (301/CO_HBconsumer.c) drops any other length.
struct Heartbeat {
  NmtState nmt = NmtState::kBootUp;
};
CanFrame encode(const Heartbeat& h, std::uint8_t node);
// Host heartbeat (0x700+host). false: not 1 byte (CiA 301). kStopped from the host is a clean
// goodbye that disarms the firmware's heartbeat watchdog.
bool decode(const CanFrame& f, Heartbeat& h);

// ----------------------------------------------------------------------------- status TPDO
// What the 8-byte heartbeat used to carry, now a TPDO of its own (0x680+N, outside CiA 301's
// pre-defined set, which has 4 TPDOs; telemetry uses them). Sent in operational when a field
// changes (at most once per kStatusInhibitNs, CiA 301's PDO inhibit time) and on entering
// operational; the same values are in object 0x2000.
// 8 bytes: u8 supervisor state, u8 NMT state, u16 fault bits, u8 first cause (0xFF none),
// u8 scene generation (mod 256), u16 link error sum (saturating).
struct NodeStatus {
  std::uint8_t supervisor_state = 0;  // exo::app::SupervisorState
  std::uint8_t nmt_state = 0;
  std::uint16_t fault_bits = 0;       // exo::FaultSet bits (Fault numbering, fault.hpp)
  std::uint8_t first_cause = 0xFF;
  std::uint8_t scene_generation = 0;
  std::uint16_t link_errors = 0;
  friend constexpr bool operator==(const NodeStatus&, const NodeStatus&) = default;
};
inline constexpr std::uint64_t kStatusInhibitNs = 10'000'000;
CanFrame encode(const NodeStatus& s, std::uint8_t node);
bool decode(const CanFrame& f, NodeStatus& s);  // false: not 8 bytes

// ---------------------------------------------------------------------------------------- EMCY
// 8 bytes: u16 error code, u8 error register (CiA 301), then ours:
// byte 3 kind (exo::Fault number for latched faults, 0x80 + LinkEvent for link events,
// 0xFF for "error reset"), byte 4 supervisor state, bytes 5-7 detail (see docs/link.md).
namespace emcy_code {
inline constexpr std::uint16_t kNoError = 0x0000;
inline constexpr std::uint16_t kGeneric = 0x1000;
inline constexpr std::uint16_t kOutputOverCurrent = 0x2310;
inline constexpr std::uint16_t kVoltage = 0x3000;
inline constexpr std::uint16_t kDeviceTemperature = 0x4200;
inline constexpr std::uint16_t kHardware = 0x5000;
inline constexpr std::uint16_t kSoftware = 0x6100;
inline constexpr std::uint16_t kDataSet = 0x6300;
inline constexpr std::uint16_t kCanOverrun = 0x8110;
inline constexpr std::uint16_t kErrorPassive = 0x8120;
inline constexpr std::uint16_t kHeartbeatLost = 0x8130;
inline constexpr std::uint16_t kBusOffRecovered = 0x8140;
inline constexpr std::uint16_t kPdoLength = 0x8210;
inline constexpr std::uint16_t kRpdoTimeout = 0x8250;
inline constexpr std::uint16_t kDeviceSpecific = 0xFF00;
}  // namespace emcy_code

namespace error_register {
inline constexpr std::uint8_t kGeneric = 0x01;
inline constexpr std::uint8_t kCurrent = 0x02;
inline constexpr std::uint8_t kVoltage = 0x04;
inline constexpr std::uint8_t kTemperature = 0x08;
inline constexpr std::uint8_t kCommunication = 0x10;
inline constexpr std::uint8_t kProfile = 0x20;
inline constexpr std::uint8_t kManufacturer = 0x80;
}  // namespace error_register

// Link events that are answered with an EMCY but latch nothing.
enum class LinkEvent : std::uint8_t {
  kMalformedLine = 0,  // SLCAN line not understood (answered BEL on serial; EMCY on CAN is n/a)
  kUnknownId = 1,      // a frame addressed to this node on an unused id
  kBadLength = 2,      // a PDO or SDO with the wrong DLC
  kSequenceGap = 3,    // surface stream sequence jumped or went back
  kStaleStream = 4,    // no surface stream frame within the staleness bound
  kNmtRefused = 5,     // NMT start refused by the supervisor (SAFE_STOP or INIT)
  kBusOff = 6,         // CAN controller went bus-off (reported after recovery)
  kErrorPassive = 7,
  kRxOverrun = 8,      // controller or transport receive overrun
  kTxDropped = 9,      // transmit queue full: frames were dropped
  kCount = 10,
};

constexpr const char* to_string(LinkEvent e) {
  switch (e) {
    case LinkEvent::kMalformedLine: return "malformed line";
    case LinkEvent::kUnknownId: return "unknown id";
    case LinkEvent::kBadLength: return "bad length";
    case LinkEvent::kSequenceGap: return "sequence gap";
    case LinkEvent::kStaleStream: return "stale stream";
    case LinkEvent::kNmtRefused: return "NMT start refused";
    case LinkEvent::kBusOff: return "bus-off";
    case LinkEvent::kErrorPassive: return "error passive";
    case LinkEvent::kRxOverrun: return "receive overrun";
    case LinkEvent::kTxDropped: return "transmit dropped";
    case LinkEvent::kCount: break;
  }
  return "?";
}

inline constexpr std::uint8_t kEmcyKindLinkBase = 0x80;
inline constexpr std::uint8_t kEmcyKindReset = 0xFF;
// The fault numbers fit the wire: 16 fault bits in the status TPDO and TPDO3, a kind byte below
// the link events' base in the EMCY.
static_assert(static_cast<unsigned>(Fault::kCount) <= 16, "fault bits travel as u16 (status TPDO, TPDO3)");
static_assert(static_cast<unsigned>(Fault::kCount) < kEmcyKindLinkBase, "an EMCY kind byte holds every fault number");

struct Emcy {
  std::uint16_t code = 0;
  std::uint8_t error_register = 0;
  std::uint8_t kind = kEmcyKindReset;  // Fault number, 0x80 + LinkEvent, or 0xFF
  std::uint8_t supervisor_state = 0;
  std::array<std::uint8_t, 3> detail{};
};
CanFrame encode(const Emcy& e, std::uint8_t node);
bool decode(const CanFrame& f, Emcy& e);  // false: not 8 bytes

// CANopen error code and error register for a latched fault (numbering: firmware/core/fault.hpp).
struct EmcyClass {
  std::uint16_t code;
  std::uint8_t error_register;
};
EmcyClass emcy_class_for_fault(std::uint8_t fault_number);
EmcyClass emcy_class_for_link_event(LinkEvent e);

// ------------------------------------------------------------------------------- surface RPDO1
// RPDO1 (0x200+N), 8 bytes: i32 position [kPosLsbM], i16 velocity [kVelLsbMps], u16 sequence.
struct SurfaceSample {
  double pos_m = 0.0;
  double vel_mps = 0.0;
  std::uint16_t seq = 0;
};
CanFrame encode(const SurfaceSample& s, std::uint8_t node);
bool decode(const CanFrame& f, SurfaceSample& s);  // false: not 8 bytes

// ------------------------------------------------------------------ lockstep host sync (RPDO2)
// Only between the sim board's image run with --lockstep-host and a host in lockstep
// (`hapticctl stream --lockstep`; docs/link.md "Lockstep with the host"): the host acknowledges
// the telemetry of a tick, and the image's virtual clock waits for it. RPDO2 (0x300+N), 4 bytes:
// u32 the acknowledged tick (the telemetry's). Elsewhere RPDO2 stays an unknown id.
CanFrame encode_host_sync(std::uint32_t tick, std::uint8_t node);
bool decode_host_sync(const CanFrame& f, std::uint32_t& tick);  // false: not 4 bytes

// Default staleness bound: a streamed surface older than this is stale (counted, EMCY, and the
// haptics glue told so). 100 Hz streams leave 5 frames of slack.
inline constexpr std::uint16_t kDefaultStaleMs = 50;

// ------------------------------------------------------------------------------- telemetry
// TPDO1 (0x180+N): i32 finger position, i32 surface position [kPosLsbM]
// TPDO2 (0x280+N): i16 finger velocity [kVelLsbMps], i16 force command, i16 actual force
//                  [kForceLsbN], i16 actual coil current [kCurrentLsbA]
// TPDO4 (0x480+N): i16 passivity energy [kEnergyLsbJ], i16 passivity damping [kDampingLsbNspm],
//                  i16 coil current command [kCurrentLsbA], u16 surface sequence in use
// TPDO3 (0x380+N): u32 tick (low 32 bits), u8 supervisor state, u8 NMT state, u16 fault bits.
// Sent in the order 1, 2, 4, 3: TPDO3 closes a sample (a host emits its row on TPDO3).
struct TelemetryFrames {
  std::uint32_t tick = 0;
  double finger_pos_m = 0.0;
  double surface_pos_m = 0.0;
  double finger_vel_mps = 0.0;
  double force_cmd_n = 0.0;
  double force_act_n = 0.0;
  double coil_current_act_a = 0.0;
  double coil_current_cmd_a = 0.0;
  double passivity_energy_j = 0.0;
  double passivity_damping_nspm = 0.0;
  std::uint16_t surface_seq = 0;
  std::uint8_t supervisor_state = 0;
  std::uint8_t nmt_state = 0;
  std::uint16_t fault_bits = 0;
};
inline constexpr std::size_t kTelemetryFrameCount = 4;
// Fills out[0..3] in sending order.
void encode(const TelemetryFrames& t, std::uint8_t node, CanFrame (&out)[kTelemetryFrameCount]);
// Merges one TPDO into t. Returns 0 if f is not a telemetry TPDO of node, -1 on a bad length,
// else the TPDO number 1..4.
int decode_telemetry(const CanFrame& f, std::uint8_t node, TelemetryFrames& t);

// Default telemetry dividers (link ticks per telemetry sample): see docs/link.md, "Bandwidth".
inline constexpr std::uint16_t kDefaultTelemetryDividerCan = 10;     // 100 Hz: 400 frames/s
inline constexpr std::uint16_t kDefaultTelemetryDividerSerial = 20;  // 50 Hz: 200 frames/s
inline constexpr std::uint16_t kDefaultHeartbeatMs = 100;
inline constexpr std::uint16_t kDefaultHostHeartbeatTimeoutMs = 500;

// ---------------------------------------------------------------------------------------- SDO
namespace sdo {
// Command bytes (CCS = client command specifier in bits 7..5).
inline constexpr std::uint8_t kCcsDownloadSegment = 0x00;
inline constexpr std::uint8_t kCcsInitiateDownload = 0x20;
inline constexpr std::uint8_t kCcsInitiateUpload = 0x40;
inline constexpr std::uint8_t kCcsUploadSegment = 0x60;
inline constexpr std::uint8_t kCsAbort = 0x80;
// Server command specifiers.
inline constexpr std::uint8_t kScsUploadSegment = 0x00;
inline constexpr std::uint8_t kScsDownloadSegment = 0x20;
inline constexpr std::uint8_t kScsInitiateUpload = 0x40;
inline constexpr std::uint8_t kScsInitiateDownload = 0x60;
inline constexpr std::uint8_t kToggle = 0x10;
inline constexpr std::uint8_t kLast = 0x01;      // segment: no more segments
inline constexpr std::uint8_t kExpedited = 0x02; // initiate: e bit
inline constexpr std::uint8_t kSizeSet = 0x01;   // initiate: s bit

// Abort codes (CiA 301) and ours (0x0A..: not used by CiA 301).
namespace abort_code {
inline constexpr std::uint32_t kToggle = 0x05030000;
inline constexpr std::uint32_t kTimeout = 0x05040000;
inline constexpr std::uint32_t kUnknownCommand = 0x05040001;
inline constexpr std::uint32_t kCrc = 0x05040004;
inline constexpr std::uint32_t kOutOfMemory = 0x05040005;
inline constexpr std::uint32_t kWriteOnly = 0x06010001;
inline constexpr std::uint32_t kReadOnly = 0x06010002;
inline constexpr std::uint32_t kNoObject = 0x06020000;
inline constexpr std::uint32_t kLength = 0x06070010;
inline constexpr std::uint32_t kNoSubIndex = 0x06090011;
inline constexpr std::uint32_t kRange = 0x06090030;  // value range exceeded (neither bound: an invalid value)
inline constexpr std::uint32_t kValueTooHigh = 0x06090031;
inline constexpr std::uint32_t kValueTooLow = 0x06090032;
inline constexpr std::uint32_t kGeneral = 0x08000000;
inline constexpr std::uint32_t kDeviceState = 0x08000022;
// A scene that decoded but failed a field check: low 16 bits = the field id (scene_codec.hpp).
inline constexpr std::uint32_t kSceneField = 0x0A010000;
// A scene the haptics admission refused: low 16 bits = the admission verdict code.
inline constexpr std::uint32_t kSceneAdmission = 0x0A020000;
// A scene blob of an unknown format version or magic.
inline constexpr std::uint32_t kSceneFormat = 0x0A030000;
}  // namespace abort_code

const char* abort_text(std::uint32_t code);  // CiA 301 text; ours by category

struct Request {
  std::uint8_t cmd = 0;
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::array<std::uint8_t, 4> data{};
};
CanFrame encode_sdo(std::uint32_t id, std::uint8_t cmd, std::uint16_t index, std::uint8_t sub, std::uint32_t data);
CanFrame encode_abort(std::uint32_t id, std::uint16_t index, std::uint8_t sub, std::uint32_t code);
// A segment frame: cmd byte then up to 7 bytes, padded with zero (always 8 bytes on the wire).
CanFrame encode_segment(std::uint32_t id, std::uint8_t cmd, const std::uint8_t* bytes, std::size_t n);

}  // namespace sdo

// Object dictionary (docs/link.md lists types and access).
namespace od {
inline constexpr std::uint16_t kDeviceType = 0x1000;        // u32 ro
inline constexpr std::uint16_t kDeviceName = 0x1008;        // string ro (segmented upload)
inline constexpr std::uint16_t kConsumerHeartbeat = 0x1016; // sub 1: u32 (host node << 16 | ms) rw
inline constexpr std::uint16_t kProducerHeartbeat = 0x1017; // u16 ms rw
inline constexpr std::uint16_t kSupervisor = 0x2000;        // 1 state u8, 2 faults u32, 3 first cause u8, 4 latch count u32; ro
inline constexpr std::uint16_t kLinkCounters = 0x2001;      // sub = 1 + LinkCounter, u32 ro
inline constexpr std::uint16_t kAppCounters = 0x2003;       // sub = 1 + AppCounter, u32 ro
inline constexpr std::uint16_t kTiming = 0x2002;            // 1 ticks u32, 2 missed u32, 3 max wake latency us u32, 4 mean wake latency us u32, 5 link max frames per tick u32
inline constexpr std::uint16_t kTelemetryDivider = 0x2100;  // u16 rw, ticks per sample (0 = off)
inline constexpr std::uint16_t kStreamStaleMs = 0x2101;     // u16 rw
inline constexpr std::uint16_t kMaxFramesPerTick = 0x2102;  // u16 ro
inline constexpr std::uint16_t kSceneData = 0x2200;         // sub 1: domain wo (segmented download)
inline constexpr std::uint16_t kSceneStatus = 0x2201;       // 1 last verdict (abort code or 0) u32, 2 active CRC u32, 3 generation u32, 4 uploads refused u32
}  // namespace od

// Link counters, in od::kLinkCounters order (sub-index = 1 + value).
enum class LinkCounter : std::uint8_t {
  kRxFrames = 0,
  kTxFrames,
  kMalformedLines,
  kUnknownIds,
  kBadLengths,
  kSequenceGaps,
  kStaleStreams,
  kSdoAborts,
  kCrcErrors,
  kHeartbeatLost,
  kTxDropped,
  kRxOverruns,
  kBusOff,
  kErrorPassive,
  kNmtRefused,
  kBudgetExhausted,    // ticks that hit the frames-per-tick budget (more input waiting)
  kIoErrors,           // read/write system calls that failed
  kPdoNotOperational,  // a surface sample outside NMT operational (CiA 301: ignored)
  kSdoTimeouts,
  kCarrierLostFrames,  // frames lost while the board reports the line down (received and discarded, or not sent)
  kTimeBudgetExhausted,  // ticks whose receiving stopped at the time budget (kLinkRxBudgetNs)
  kAnswersSuppressed,    // answers to bad input not sent by their rate limit (BEL, SDO aborts)
  kOverridesRefused,     // scene uploads refused for asking admission_override (never taken over the link)
  kCount,
};
const char* to_string(LinkCounter c);

// The application's counters (drivers, rig I/O, haptics, PUMA), in od::kAppCounters order
// (sub-index = 1 + value): every timeout, error flag and clamp the firmware counted.
enum class AppCounter : std::uint8_t {
  kDriverTimeouts = 0,  // bounded polls that ran out (all cards)
  kDriverOverflows,     // ADC overflow / overrun flags
  kDriverOutOfRange,    // readings or commands outside a card's range
  kDriverNotReady,      // a card not ready when asked
  kDriverBadArgument,
  kDriverVerifyFailed,  // an init register read back wrong
  kReadErrors,          // rig I/O reads that returned an error
  kWriteErrors,
  kPsdSaturated,        // PSD samples beyond the sensor's range
  kFtInvalid,           // unusable F/T samples
  kLimitClamps,         // commands clamped to a rig limit
  kBadCommands,         // non-finite commands replaced by zero
  kCoilForceClamped,    // coil force commands clamped to 9.4 N / 5 A
  kCoilOutOfFieldTicks, // ticks with the coil out of the field (no current)
  kPassivityActiveTicks,
  kScenesInstalled,
  kScenesRefused,
  kSurfaceUpdates,      // streamed surface samples rendered
  kSurfaceStale,        // the stream went stale
  kPumaKinFaults,       // admittance targets the arm could not take
  kPumaFtFaults,
  kPumaOverspeed,
  kPumaLimitFaults,
  kPumaSaturations,     // control periods with a torque at its limit
  kPumaPowerOffReads,   // status reads with the arm's power off while commanded on
  kPumaPotMismatches,   // PUMA pot readings over the encoder's angle by more than the tolerance
  kCount,
};
const char* to_string(AppCounter c);

}  // namespace exo::link
