#include "firmware/link/protocol.hpp"

#include "firmware/core/fault.hpp"

namespace exo::link {

// The fault table against the wire: every fault bit fits the status TPDO's and the telemetry's
// 16-bit fault fields and the EMCY's two detail bytes; a fault number is an EMCY kind below the
// link events' range; the table's CiA 301 codes and register bits are the link's.
static_assert(static_cast<unsigned>(Fault::kCount) <= 8 * sizeof(NodeStatus::fault_bits), "fault bits exceed the status TPDO");
static_assert(static_cast<unsigned>(Fault::kCount) <= 8 * sizeof(TelemetryFrames::fault_bits), "fault bits exceed the TPDO");
static_assert(static_cast<unsigned>(Fault::kCount) <= 16, "fault bits exceed the EMCY detail bytes 5-6");
static_assert(static_cast<unsigned>(Fault::kCount) < kEmcyKindLinkBase, "fault numbers overlap the link events' EMCY kinds");
static_assert(cia301::kOutputOverCurrent == emcy_code::kOutputOverCurrent && cia301::kVoltage == emcy_code::kVoltage &&
              cia301::kDeviceTemperature == emcy_code::kDeviceTemperature && cia301::kHardware == emcy_code::kHardware &&
              cia301::kSoftware == emcy_code::kSoftware && cia301::kDataSet == emcy_code::kDataSet &&
              cia301::kHeartbeatLost == emcy_code::kHeartbeatLost && cia301::kDeviceSpecific == emcy_code::kDeviceSpecific);
static_assert(cia301::kRegGeneric == error_register::kGeneric && cia301::kRegCurrent == error_register::kCurrent &&
              cia301::kRegVoltage == error_register::kVoltage && cia301::kRegTemperature == error_register::kTemperature &&
              cia301::kRegCommunication == error_register::kCommunication &&
              cia301::kRegManufacturer == error_register::kManufacturer);

CanFrame encode(const Heartbeat& h, std::uint8_t node) {
  CanFrame f = make_frame(cob_id(Function::kHeartbeat, node), 1);
  f.data[0] = static_cast<std::uint8_t>(h.nmt);
  return f;
}

bool decode(const CanFrame& f, Heartbeat& h) {
  if (f.len != 1 || f.remote) return false;
  h.nmt = static_cast<NmtState>(f.data[0]);
  return true;
}

CanFrame encode(const NodeStatus& s, std::uint8_t node) {
  CanFrame f = make_frame(cob_id(Function::kStatusTpdo, node), 8);
  f.data[0] = s.supervisor_state;
  f.data[1] = s.nmt_state;
  put_u16(&f.data[2], s.fault_bits);
  f.data[4] = s.first_cause;
  f.data[5] = s.scene_generation;
  put_u16(&f.data[6], s.link_errors);
  return f;
}

bool decode(const CanFrame& f, NodeStatus& s) {
  if (f.len != 8 || f.remote) return false;
  s.supervisor_state = f.data[0];
  s.nmt_state = f.data[1];
  s.fault_bits = get_u16(&f.data[2]);
  s.first_cause = f.data[4];
  s.scene_generation = f.data[5];
  s.link_errors = get_u16(&f.data[6]);
  return true;
}

CanFrame encode(const Emcy& e, std::uint8_t node) {
  CanFrame f = make_frame(cob_id(Function::kEmcy, node), 8);
  put_u16(&f.data[0], e.code);
  f.data[2] = e.error_register;
  f.data[3] = e.kind;
  f.data[4] = e.supervisor_state;
  for (int i = 0; i < 3; ++i) f.data[5 + i] = e.detail[i];
  return f;
}

bool decode(const CanFrame& f, Emcy& e) {
  if (f.len != 8 || f.remote) return false;
  e.code = get_u16(&f.data[0]);
  e.error_register = f.data[2];
  e.kind = f.data[3];
  e.supervisor_state = f.data[4];
  for (int i = 0; i < 3; ++i) e.detail[i] = f.data[5 + i];
  return true;
}

EmcyClass emcy_class_for_fault(std::uint8_t fault_number) {
  // The fault table (firmware/core/fault.hpp) is the one source of every fault's EMCY class.
  if (fault_number >= static_cast<unsigned>(Fault::kCount)) return {emcy_code::kGeneric, error_register::kGeneric};
  const FaultInfo& f = fault_info(static_cast<Fault>(fault_number));
  return {f.emcy_code, f.error_register};
}

EmcyClass emcy_class_for_link_event(LinkEvent e) {
  using namespace error_register;
  switch (e) {
    case LinkEvent::kBadLength: return {emcy_code::kPdoLength, kGeneric | kCommunication};
    case LinkEvent::kStaleStream: return {emcy_code::kRpdoTimeout, kGeneric | kCommunication};
    case LinkEvent::kBusOff: return {emcy_code::kBusOffRecovered, kGeneric | kCommunication};
    case LinkEvent::kErrorPassive: return {emcy_code::kErrorPassive, kGeneric | kCommunication};
    case LinkEvent::kRxOverrun: return {emcy_code::kCanOverrun, kGeneric | kCommunication};
    case LinkEvent::kTxDropped: return {emcy_code::kCanOverrun, kGeneric | kCommunication};
    case LinkEvent::kMalformedLine:
    case LinkEvent::kUnknownId:
    case LinkEvent::kSequenceGap:
    case LinkEvent::kNmtRefused:
    case LinkEvent::kCount: break;
  }
  return {emcy_code::kDeviceSpecific, kGeneric | kCommunication};
}

CanFrame encode(const SurfaceSample& s, std::uint8_t node) {
  CanFrame f = make_frame(cob_id(Function::kRpdo1, node), 8);
  put_i32(&f.data[0], to_scaled<std::int32_t>(s.pos_m, kPosLsbM));
  put_i16(&f.data[4], to_scaled<std::int16_t>(s.vel_mps, kVelLsbMps));
  put_u16(&f.data[6], s.seq);
  return f;
}

bool decode(const CanFrame& f, SurfaceSample& s) {
  if (f.len != 8 || f.remote) return false;
  s.pos_m = from_scaled(get_i32(&f.data[0]), kPosLsbM);
  s.vel_mps = from_scaled(get_i16(&f.data[4]), kVelLsbMps);
  s.seq = get_u16(&f.data[6]);
  return true;
}

CanFrame encode_host_sync(std::uint32_t tick, std::uint8_t node) {
  CanFrame f = make_frame(cob_id(Function::kRpdo2, node), 4);
  put_u32(&f.data[0], tick);
  return f;
}

bool decode_host_sync(const CanFrame& f, std::uint32_t& tick) {
  if (f.len != 4 || f.remote) return false;
  tick = get_u32(&f.data[0]);
  return true;
}

void encode(const TelemetryFrames& t, std::uint8_t node, CanFrame (&out)[kTelemetryFrameCount]) {
  CanFrame& p1 = out[0];
  p1 = make_frame(cob_id(Function::kTpdo1, node), 8);
  put_i32(&p1.data[0], to_scaled<std::int32_t>(t.finger_pos_m, kPosLsbM));
  put_i32(&p1.data[4], to_scaled<std::int32_t>(t.surface_pos_m, kPosLsbM));
  CanFrame& p2 = out[1];
  p2 = make_frame(cob_id(Function::kTpdo2, node), 8);
  put_i16(&p2.data[0], to_scaled<std::int16_t>(t.finger_vel_mps, kVelLsbMps));
  put_i16(&p2.data[2], to_scaled<std::int16_t>(t.force_cmd_n, kForceLsbN));
  put_i16(&p2.data[4], to_scaled<std::int16_t>(t.force_act_n, kForceLsbN));
  put_i16(&p2.data[6], to_scaled<std::int16_t>(t.coil_current_act_a, kCurrentLsbA));
  CanFrame& p4 = out[2];
  p4 = make_frame(cob_id(Function::kTpdo4, node), 8);
  put_i16(&p4.data[0], to_scaled<std::int16_t>(t.passivity_energy_j, kEnergyLsbJ));
  put_i16(&p4.data[2], to_scaled<std::int16_t>(t.passivity_damping_nspm, kDampingLsbNspm));
  put_i16(&p4.data[4], to_scaled<std::int16_t>(t.coil_current_cmd_a, kCurrentLsbA));
  put_u16(&p4.data[6], t.surface_seq);
  CanFrame& p3 = out[3];
  p3 = make_frame(cob_id(Function::kTpdo3, node), 8);
  put_u32(&p3.data[0], t.tick);
  p3.data[4] = t.supervisor_state;
  p3.data[5] = t.nmt_state;
  put_u16(&p3.data[6], t.fault_bits);
}

int decode_telemetry(const CanFrame& f, std::uint8_t node, TelemetryFrames& t) {
  if (f.extended || node_of(f.id) != node) return 0;
  const std::uint32_t fn = function_of(f.id);
  int which = 0;
  if (fn == static_cast<std::uint32_t>(Function::kTpdo1)) which = 1;
  else if (fn == static_cast<std::uint32_t>(Function::kTpdo2)) which = 2;
  else if (fn == static_cast<std::uint32_t>(Function::kTpdo3)) which = 3;
  else if (fn == static_cast<std::uint32_t>(Function::kTpdo4)) which = 4;
  else return 0;
  if (f.len != 8 || f.remote) return -1;
  const std::uint8_t* d = f.data.data();
  switch (which) {
    case 1:
      t.finger_pos_m = from_scaled(get_i32(d), kPosLsbM);
      t.surface_pos_m = from_scaled(get_i32(d + 4), kPosLsbM);
      break;
    case 2:
      t.finger_vel_mps = from_scaled(get_i16(d), kVelLsbMps);
      t.force_cmd_n = from_scaled(get_i16(d + 2), kForceLsbN);
      t.force_act_n = from_scaled(get_i16(d + 4), kForceLsbN);
      t.coil_current_act_a = from_scaled(get_i16(d + 6), kCurrentLsbA);
      break;
    case 3:
      t.tick = get_u32(d);
      t.supervisor_state = d[4];
      t.nmt_state = d[5];
      t.fault_bits = get_u16(d + 6);
      break;
    default:
      t.passivity_energy_j = from_scaled(get_i16(d), kEnergyLsbJ);
      t.passivity_damping_nspm = from_scaled(get_i16(d + 2), kDampingLsbNspm);
      t.coil_current_cmd_a = from_scaled(get_i16(d + 4), kCurrentLsbA);
      t.surface_seq = get_u16(d + 6);
      break;
  }
  return which;
}

namespace sdo {

const char* abort_text(std::uint32_t code) {
  switch (code & 0xFFFF0000u) {
    case abort_code::kSceneField: return "scene refused: a field is out of range or inconsistent";
    case abort_code::kSceneAdmission: return "scene refused by admission (stability/safety check)";
    case abort_code::kSceneFormat: return "scene refused: unknown format or version";
    default: break;
  }
  switch (code) {
    case abort_code::kToggle: return "toggle bit not alternated (segment lost or repeated)";
    case abort_code::kTimeout: return "SDO protocol timed out";
    case abort_code::kUnknownCommand: return "command specifier not valid or unknown";
    case abort_code::kCrc: return "CRC error";
    case abort_code::kOutOfMemory: return "out of memory (transfer larger than the buffer)";
    case abort_code::kWriteOnly: return "attempt to read a write-only object";
    case abort_code::kReadOnly: return "attempt to write a read-only object";
    case abort_code::kNoObject: return "object does not exist";
    case abort_code::kLength: return "data type does not match, length mismatch";
    case abort_code::kNoSubIndex: return "sub-index does not exist";
    case abort_code::kRange: return "value range of parameter exceeded";
    case abort_code::kValueTooHigh: return "value of parameter written too high";
    case abort_code::kValueTooLow: return "value of parameter written too low";
    case abort_code::kGeneral: return "general error";
    case abort_code::kDeviceState: return "not possible in the present device state";
    default: return "unknown abort code";
  }
}

CanFrame encode_sdo(std::uint32_t id, std::uint8_t cmd, std::uint16_t index, std::uint8_t sub, std::uint32_t data) {
  CanFrame f = make_frame(id, 8);
  f.data[0] = cmd;
  put_u16(&f.data[1], index);
  f.data[3] = sub;
  put_u32(&f.data[4], data);
  return f;
}

CanFrame encode_abort(std::uint32_t id, std::uint16_t index, std::uint8_t sub, std::uint32_t code) {
  return encode_sdo(id, kCsAbort, index, sub, code);
}

CanFrame encode_segment(std::uint32_t id, std::uint8_t cmd, const std::uint8_t* bytes, std::size_t n) {
  CanFrame f = make_frame(id, 8);
  f.data[0] = cmd;
  for (std::size_t i = 0; i < n && i < 7; ++i) f.data[1 + i] = bytes[i];
  return f;
}

}  // namespace sdo

const char* to_string(AppCounter c) {
  switch (c) {
    case AppCounter::kDriverTimeouts: return "driver_timeouts";
    case AppCounter::kDriverOverflows: return "driver_overflows";
    case AppCounter::kDriverOutOfRange: return "driver_out_of_range";
    case AppCounter::kDriverNotReady: return "driver_not_ready";
    case AppCounter::kDriverBadArgument: return "driver_bad_argument";
    case AppCounter::kDriverVerifyFailed: return "driver_verify_failed";
    case AppCounter::kReadErrors: return "read_errors";
    case AppCounter::kWriteErrors: return "write_errors";
    case AppCounter::kPsdSaturated: return "psd_saturated";
    case AppCounter::kFtInvalid: return "ft_invalid";
    case AppCounter::kLimitClamps: return "limit_clamps";
    case AppCounter::kBadCommands: return "bad_commands";
    case AppCounter::kCoilForceClamped: return "coil_force_clamped";
    case AppCounter::kCoilOutOfFieldTicks: return "coil_out_of_field_ticks";
    case AppCounter::kPassivityActiveTicks: return "passivity_active_ticks";
    case AppCounter::kScenesInstalled: return "scenes_installed";
    case AppCounter::kScenesRefused: return "scenes_refused";
    case AppCounter::kSurfaceUpdates: return "surface_updates";
    case AppCounter::kSurfaceStale: return "surface_stale";
    case AppCounter::kPumaKinFaults: return "puma_kin_faults";
    case AppCounter::kPumaFtFaults: return "puma_ft_faults";
    case AppCounter::kPumaOverspeed: return "puma_overspeed";
    case AppCounter::kPumaLimitFaults: return "puma_limit_faults";
    case AppCounter::kPumaSaturations: return "puma_saturations";
    case AppCounter::kPumaPowerOffReads: return "puma_power_off_reads";
    case AppCounter::kPumaPotMismatches: return "puma_pot_mismatches";
    case AppCounter::kCount: break;
  }
  return "?";
}

const char* to_string(LinkCounter c) {
  switch (c) {
    case LinkCounter::kRxFrames: return "rx_frames";
    case LinkCounter::kTxFrames: return "tx_frames";
    case LinkCounter::kMalformedLines: return "malformed_lines";
    case LinkCounter::kUnknownIds: return "unknown_ids";
    case LinkCounter::kBadLengths: return "bad_lengths";
    case LinkCounter::kSequenceGaps: return "sequence_gaps";
    case LinkCounter::kStaleStreams: return "stale_streams";
    case LinkCounter::kSdoAborts: return "sdo_aborts";
    case LinkCounter::kCrcErrors: return "crc_errors";
    case LinkCounter::kHeartbeatLost: return "heartbeat_lost";
    case LinkCounter::kTxDropped: return "tx_dropped";
    case LinkCounter::kRxOverruns: return "rx_overruns";
    case LinkCounter::kBusOff: return "bus_off";
    case LinkCounter::kErrorPassive: return "error_passive";
    case LinkCounter::kNmtRefused: return "nmt_refused";
    case LinkCounter::kBudgetExhausted: return "budget_exhausted";
    case LinkCounter::kIoErrors: return "io_errors";
    case LinkCounter::kPdoNotOperational: return "pdo_not_operational";
    case LinkCounter::kSdoTimeouts: return "sdo_timeouts";
    case LinkCounter::kCarrierLostFrames: return "carrier_lost_frames";
    case LinkCounter::kTimeBudgetExhausted: return "time_budget_exhausted";
    case LinkCounter::kAnswersSuppressed: return "answers_suppressed";
    case LinkCounter::kOverridesRefused: return "overrides_refused";
    case LinkCounter::kCount: break;
  }
  return "?";
}

}  // namespace exo::link
