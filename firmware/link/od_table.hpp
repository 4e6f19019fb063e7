// The object dictionary as ONE constexpr table. Everything that names an object comes from it:
// the SDO server's reads and writes (access, size and range checks and their abort codes,
// firmware/link/od_access.*), the EDS file (`make eds`, host_tools/hapticctl/cmd_od.cpp),
// docs/link.md's object table (generated, checked fresh) and hapticctl's names (`status`, `sdo`).
// Each entry says where its value lives: a Var the application glue answers for
// (firmware/app/link_od.cpp), or kConst (the table's default value, node-relative for COB-IDs).
#pragma once
#include <cstddef>
#include <cstdint>

namespace exo::link::od {

// CiA 301 data types (the EDS DataType numbers).
enum class Type : std::uint8_t { kU8 = 0x05, kU16 = 0x06, kU32 = 0x07, kString = 0x09, kDomain = 0x0F };
enum class Access : std::uint8_t { kRo, kWo, kRw, kConst };
// CiA 301 object codes (the EDS ObjectType numbers).
enum class Kind : std::uint8_t { kVar = 0x7, kArray = 0x8, kRecord = 0x9 };

constexpr std::uint8_t size_of(Type t) {
  return t == Type::kU8 ? 1 : t == Type::kU16 ? 2 : t == Type::kU32 ? 4 : 0;
}
constexpr bool readable(Access a) { return a != Access::kWo; }
constexpr bool writable(Access a) { return a == Access::kWo || a == Access::kRw; }
const char* to_string(Type t);    // "UNSIGNED8", ...
const char* to_string(Access a);  // "ro", "wo", "rw", "const" (the EDS AccessType words)

// Where a value lives. The application glue reads and writes these (arg: the position in an array).
enum class Var : std::uint8_t {
  kConst,            // the entry's default value
  kErrorRegister,    // 0x1001: OR of the latched faults' register bits
  kErrorCount,       // 0x1003:0
  kErrorField,       // 0x1003:1..: newest first
  kName,             // 0x1008
  kHostHeartbeat,    // 0x1016:1
  kHeartbeatMs,      // 0x1017
  kProductCode,
  kSupervisorState, kFaultBits, kFirstCause, kLatchCount, kNmtState, kLinkErrors,
  kLinkCounter, kAppCounter,
  kTicks, kMissedTicks, kWakeMaxUs, kWakeMeanUs, kMaxFramesSeen,
  kTdiv, kStaleMs,
  kSceneBlob, kVerdict, kSceneCrc, kSceneGeneration, kScenesRefused, kRefusal,
};

struct Object {
  std::uint16_t index;
  const char* name;  // EDS ParameterName
  Kind kind;
};

struct Entry {
  std::uint16_t index;
  std::uint8_t sub, sub_last;  // an array's elements share one entry: sub..sub_last
  const char* name;            // EDS ParameterName (arrays: the prefix, element names from element_name())
  Type type;
  Access access;
  Var var;
  std::uint32_t def = 0;       // DefaultValue (+ node id when node_relative)
  std::uint32_t min = 0, max = 0;  // writable objects: the range (checked before the glue sees the value)
  bool zero_off = false;       // writable: 0 is allowed outside [min, max] (0 = off)
  bool node_relative = false;  // def is $NODEID + def
  bool pdo = false;            // carried in a TPDO (the status TPDO or telemetry)
  const char* unit = "";
  const char* doc = "";        // one line for docs/link.md
};

inline constexpr std::uint8_t kErrorHistoryLen = 8;
inline constexpr std::uint8_t kLinkCounterCount = 23;  // = LinkCounter::kCount (static_assert in od_table.cpp)
inline constexpr std::uint8_t kAppCounterCount = 26;   // = AppCounter::kCount
inline constexpr std::uint32_t kProfileNone = 0;       // 0x1000: no CiA device profile fits a haptic rig
inline constexpr std::uint32_t kVendorId = 0;          // 0x1018:1: no CiA-assigned vendor ID [A]
inline constexpr std::uint32_t kRevision = 0x00020000; // 0x1018:3: link protocol 2.0 (major << 16 | minor)
inline constexpr std::uint32_t kSerialNumber = 0;      // 0x1018:4: the rig stores none [A]
inline constexpr std::uint16_t kDefaultTelemetryDivider = 10;  // the EDS's default (CAN); serial links use 20

inline constexpr Object kObjects[] = {
    {0x1000, "Device type", Kind::kVar},
    {0x1001, "Error register", Kind::kVar},
    {0x1003, "Pre-defined error field", Kind::kArray},
    {0x1008, "Manufacturer device name", Kind::kVar},
    {0x1014, "COB-ID EMCY", Kind::kVar},
    {0x1016, "Consumer heartbeat time", Kind::kArray},
    {0x1017, "Producer heartbeat time", Kind::kVar},
    {0x1018, "Identity object", Kind::kRecord},
    {0x1200, "SDO server parameter", Kind::kRecord},
    {0x2000, "Supervisor", Kind::kRecord},
    {0x2001, "Link counters", Kind::kArray},
    {0x2002, "Timing", Kind::kRecord},
    {0x2003, "Application counters", Kind::kArray},
    {0x2100, "Telemetry divider", Kind::kVar},
    {0x2101, "Stream staleness bound", Kind::kVar},
    {0x2102, "Frames per tick", Kind::kVar},
    {0x2200, "Scene upload", Kind::kRecord},
    {0x2201, "Scene status", Kind::kRecord},
};

namespace table {
using T = Type;
using A = Access;
using V = Var;
// clang-format off
inline constexpr Entry kEntries[] = {
  {0x1000, 0, 0, "Device type", T::kU32, A::kRo, V::kConst, kProfileNone, 0, 0, false, false, false, "", "0: no CiA device profile"},
  {0x1001, 0, 0, "Error register", T::kU8, A::kRo, V::kErrorRegister, 0, 0, 0, false, false, false, "", "OR of the latched faults' register bits; 0 exactly while nothing is latched"},
  {0x1003, 0, 0, "Number of errors", T::kU8, A::kRw, V::kErrorCount, 0, 0, 0, false, false, false, "", "EMCYs in the history; write 0 to clear"},
  {0x1003, 1, kErrorHistoryLen, "Standard error field", T::kU32, A::kRo, V::kErrorField, 0, 0, 0, false, false, false, "", "newest first: EMCY bytes 0-3 (code, register, kind)"},
  {0x1008, 0, 0, "Manufacturer device name", T::kString, A::kConst, V::kName, 0, 0, 0, false, false, false, "", "`exohaptics <board>`"},
  {0x1014, 0, 0, "COB-ID EMCY", T::kU32, A::kRo, V::kConst, 0x80, 0, 0, false, true, false, "", "0x80 + node"},
  {0x1016, 0, 0, "Highest sub-index supported", T::kU8, A::kConst, V::kConst, 1},
  {0x1016, 1, 1, "Consumer heartbeat time", T::kU32, A::kRw, V::kHostHeartbeat, 0x007F01F4, 0, 0x007FFFFF, false, false, false, "ms", "host node << 16 \\| timeout ms (0 = not watched, else >= 20; host != node)"},
  {0x1017, 0, 0, "Producer heartbeat time", T::kU16, A::kRw, V::kHeartbeatMs, 100, 10, 10000, true, false, false, "ms", "heartbeat period (0 = off, else 10..10000)"},
  {0x1018, 0, 0, "Highest sub-index supported", T::kU8, A::kConst, V::kConst, 4},
  {0x1018, 1, 1, "Vendor-ID", T::kU32, A::kRo, V::kConst, kVendorId, 0, 0, false, false, false, "", "0: no CiA-assigned vendor ID [A]"},
  {0x1018, 2, 2, "Product code", T::kU32, A::kRo, V::kProductCode, 1, 0, 0, false, false, false, "", "1 isu_haptic (the rig), 2 sim"},
  {0x1018, 3, 3, "Revision number", T::kU32, A::kRo, V::kConst, kRevision, 0, 0, false, false, false, "", "link protocol major << 16, minor in the low 16 bits"},
  {0x1018, 4, 4, "Serial number", T::kU32, A::kRo, V::kConst, kSerialNumber, 0, 0, false, false, false, "", "0: the rig stores none [A]"},
  {0x1200, 0, 0, "Highest sub-index supported", T::kU8, A::kConst, V::kConst, 2},
  {0x1200, 1, 1, "COB-ID client to server", T::kU32, A::kRo, V::kConst, 0x600, 0, 0, false, true, false, "", "0x600 + node"},
  {0x1200, 2, 2, "COB-ID server to client", T::kU32, A::kRo, V::kConst, 0x580, 0, 0, false, true, false, "", "0x580 + node"},
  {0x2000, 0, 0, "Highest sub-index supported", T::kU8, A::kConst, V::kConst, 6},
  {0x2000, 1, 1, "Supervisor state", T::kU8, A::kRo, V::kSupervisorState, 0, 0, 0, false, false, true, "", "0 INIT, 1 READY, 2 ACTIVE, 3 SAFE_STOP"},
  {0x2000, 2, 2, "Fault bits", T::kU32, A::kRo, V::kFaultBits, 0, 0, 0, false, false, true, "", "exo::Fault bits (fault.hpp)"},
  {0x2000, 3, 3, "First cause", T::kU8, A::kRo, V::kFirstCause, 0xFF, 0, 0, false, false, true, "", "exo::Fault of the first latched cause, 0xFF none"},
  {0x2000, 4, 4, "Latch count", T::kU32, A::kRo, V::kLatchCount, 0, 0, 0, false, false, false, "", "faults latched since start"},
  {0x2000, 5, 5, "NMT state", T::kU8, A::kRo, V::kNmtState, 0x7F, 0, 0, false, false, true, "", "the current NMT state (heartbeat byte)"},
  {0x2000, 6, 6, "Link errors", T::kU32, A::kRo, V::kLinkErrors, 0, 0, 0, false, false, true, "", "sum of the link's error counters (saturating)"},
  {0x2001, 0, 0, "Highest sub-index supported", T::kU8, A::kConst, V::kConst, kLinkCounterCount},
  {0x2001, 1, kLinkCounterCount, "link", T::kU32, A::kRo, V::kLinkCounter, 0, 0, 0, false, false, false, "", "link counters (`LinkCounter` order, protocol.hpp)"},
  {0x2002, 0, 0, "Highest sub-index supported", T::kU8, A::kConst, V::kConst, 5},
  {0x2002, 1, 1, "Ticks", T::kU32, A::kRo, V::kTicks, 0, 0, 0, false, false, false, "", "ticks the link task ran"},
  {0x2002, 2, 2, "Missed ticks", T::kU32, A::kRo, V::kMissedTicks, 0, 0, 0, false, false, false, "", "slots the executive skipped"},
  {0x2002, 3, 3, "Max wake latency", T::kU32, A::kRo, V::kWakeMaxUs, 0, 0, 0, false, false, false, "us", ""},
  {0x2002, 4, 4, "Mean wake latency", T::kU32, A::kRo, V::kWakeMeanUs, 0, 0, 0, false, false, false, "us", ""},
  {0x2002, 5, 5, "Max frames in a tick", T::kU32, A::kRo, V::kMaxFramesSeen, 0, 0, 0, false, false, false, "", "most frames the link handled in one tick"},
  {0x2003, 0, 0, "Highest sub-index supported", T::kU8, A::kConst, V::kConst, kAppCounterCount},
  {0x2003, 1, kAppCounterCount, "app", T::kU32, A::kRo, V::kAppCounter, 0, 0, 0, false, false, false, "", "application counters (`AppCounter` order, protocol.hpp)"},
  {0x2100, 0, 0, "Telemetry divider", T::kU16, A::kRw, V::kTdiv, kDefaultTelemetryDivider, 0, 60000, false, false, false, "ticks", "ticks per telemetry sample (0 = off; default 10 on CAN, 20 on serial)"},
  {0x2101, 0, 0, "Stream staleness bound", T::kU16, A::kRw, V::kStaleMs, 50, 1, 10000, false, false, false, "ms", "a surface stream older than this is stale"},
  {0x2102, 0, 0, "Frames per tick", T::kU16, A::kConst, V::kConst, 16, 0, 0, false, false, false, "", "frames the link handles per tick at most"},
  {0x2200, 0, 0, "Highest sub-index supported", T::kU8, A::kConst, V::kConst, 1},
  {0x2200, 1, 1, "Scene blob", T::kDomain, A::kWo, V::kSceneBlob, 0, 0, 0, false, false, false, "", "scene upload (segmented download, scene_codec.hpp)"},
  {0x2201, 0, 0, "Highest sub-index supported", T::kU8, A::kConst, V::kConst, 5},
  {0x2201, 1, 1, "Last verdict", T::kU32, A::kRo, V::kVerdict, 0, 0, 0, false, false, false, "", "0 or the abort code of the last upload"},
  {0x2201, 2, 2, "Active scene CRC", T::kU32, A::kRo, V::kSceneCrc, 0, 0, 0, false, false, false, "", "CRC-32 of the running scene"},
  {0x2201, 3, 3, "Scene generation", T::kU32, A::kRo, V::kSceneGeneration, 0, 0, 0, false, false, false, "", "admitted scenes"},
  {0x2201, 4, 4, "Scenes refused", T::kU32, A::kRo, V::kScenesRefused, 0, 0, 0, false, false, false, "", ""},
  {0x2201, 5, 5, "Last refusal", T::kString, A::kRo, V::kRefusal, 0, 0, 0, false, false, false, "", "the last refusal in words"},
};
// clang-format on
}  // namespace table
using table::kEntries;

// The entry holding (index, sub), nullptr if none. object_of: the object, nullptr if none.
const Entry* find(std::uint16_t index, std::uint8_t sub);
const Object* object_of(std::uint16_t index);
// The parameter name of one sub-index of an entry (array elements: "link rx_frames", ...).
// Written into buf (cap bytes); returns buf.
const char* element_name(const Entry& e, std::uint8_t sub, char* buf, std::size_t cap);
// The default value as a number for this node (node-relative COB-IDs resolved).
constexpr std::uint32_t default_for(const Entry& e, std::uint8_t node) { return e.def + (e.node_relative ? node : 0u); }
// 0x1018:2 for a board name.
std::uint32_t product_code(const char* board);

}  // namespace exo::link::od
