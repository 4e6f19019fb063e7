// Where the object dictionary's values live (od_table.hpp names them; link/od_access checks
// access, size and range before anything here runs).
#include <cstdio>

#include "board.hpp"
#include "firmware/app/link_task.hpp"

namespace exo::app {

using link::LinkCounter;
using link::od::Var;
namespace ab = link::sdo::abort_code;

namespace {
std::uint32_t sat32(std::uint64_t x) { return x > UINT32_MAX ? UINT32_MAX : static_cast<std::uint32_t>(x); }
}  // namespace

std::uint32_t LinkTask::link_errors() const {
  std::uint32_t sum = 0;
  for (LinkCounter c : {LinkCounter::kMalformedLines, LinkCounter::kUnknownIds, LinkCounter::kBadLengths,
                        LinkCounter::kSequenceGaps, LinkCounter::kStaleStreams, LinkCounter::kSdoAborts,
                        LinkCounter::kHeartbeatLost, LinkCounter::kTxDropped, LinkCounter::kRxOverruns,
                        LinkCounter::kBusOff, LinkCounter::kIoErrors, LinkCounter::kCarrierLostFrames,
                        LinkCounter::kOverridesRefused}) {
    const std::uint32_t v = counter(c);
    sum = sum > UINT32_MAX - v ? UINT32_MAX : sum + v;
  }
  return sum;
}

std::uint8_t LinkTask::error_register() const {
  return sup_ ? link::EmcyReporter::error_register(sup_->faults().bits) : 0;
}

void LinkTask::restore_app_params() {
  tdiv_ = link::telemetry_divider_for(spec_);
  stale_ms_ = link::kDefaultStaleMs;
}

std::uint32_t LinkTask::get(Var v, std::uint8_t arg) {
  const Fault first = sup_ ? sup_->first_cause() : Fault::kCount;
  switch (v) {
    case Var::kErrorRegister: return error_register();
    case Var::kErrorCount: return emcy_.history_count();
    case Var::kErrorField: return emcy_.history(arg);
    case Var::kHostHeartbeat: return nmt_.host_heartbeat_value();
    case Var::kHeartbeatMs: return nmt_.params().heartbeat_ms;
    case Var::kProductCode: return link::od::product_code(board::kName);
    case Var::kSupervisorState: return sup_ ? static_cast<std::uint32_t>(sup_->state()) : 0;
    case Var::kFaultBits: return sup_ ? sup_->faults().bits : 0;
    case Var::kFirstCause: return first == Fault::kCount ? 0xFFu : static_cast<std::uint32_t>(first);
    case Var::kLatchCount: return sup_ ? sup_->latch_count() : 0;
    case Var::kNmtState: return static_cast<std::uint32_t>(nmt_.state());
    case Var::kLinkErrors: return link_errors();
    case Var::kLinkCounter: return arg < static_cast<unsigned>(LinkCounter::kCount) ? counters_[arg].n : 0;
    case Var::kTdiv: return tdiv_;
    case Var::kStaleMs: return stale_ms_;
    default: return get_app(v, arg);
  }
}

std::uint32_t LinkTask::get_app(Var v, std::uint8_t arg) {
  switch (v) {
    case Var::kAppCounter: {
      std::uint32_t all[static_cast<unsigned>(link::AppCounter::kCount)] = {};
      if (app_counters_) app_counters_(app_ctx_, all);
      return arg < std::size(all) ? all[arg] : 0;
    }
    case Var::kTicks: return sat32(ticks_seen_);
    case Var::kMissedTicks: return sat32(missed_);
    case Var::kWakeMaxUs: return sat32(wake_max_ns_ / 1000u);
    case Var::kWakeMeanUs: return sat32(ticks_seen_ ? wake_sum_ns_ / ticks_seen_ / 1000u : 0u);
    case Var::kMaxFramesSeen: return max_frames_in_tick_;
    case Var::kVerdict: return scene_.verdict();
    case Var::kSceneCrc: return scene_.crc();
    case Var::kSceneGeneration: return scene_.generation();
    case Var::kScenesRefused: return scene_.refused();
    default: return 0;
  }
}

std::uint32_t LinkTask::set(Var v, std::uint8_t, std::uint32_t value) {
  switch (v) {
    case Var::kErrorCount: emcy_.clear_history(); return 0;  // the table allows only 0
    case Var::kHostHeartbeat: return nmt_.set_host_heartbeat(value);
    case Var::kHeartbeatMs: nmt_.set_heartbeat_ms(static_cast<std::uint16_t>(value)); return 0;
    case Var::kTdiv: tdiv_ = static_cast<std::uint16_t>(value); return 0;
    case Var::kStaleMs: stale_ms_ = static_cast<std::uint16_t>(value); return 0;
    default: return ab::kReadOnly;
  }
}

const char* LinkTask::get_string(Var v) {
  if (v == Var::kName) {
    if (!device_name_[0]) std::snprintf(device_name_, sizeof device_name_, "exohaptics %s", board::kName);
    return device_name_;
  }
  if (v == Var::kRefusal) return scene_.refusal();
  return nullptr;
}

std::uint32_t LinkTask::write_domain(Var v, const std::uint8_t* data, std::size_t n) {
  if (v != Var::kSceneBlob) return ab::kNoObject;
  const std::uint32_t code = scene_.accept(data, n, link::SceneOffer{port_.ctx, port_.offer_scene});
  if (code == ab::kCrc) count(LinkCounter::kCrcErrors);
  if (code == link::kAbortOverrideOverLink) count(LinkCounter::kOverridesRefused);
  return code;
}

}  // namespace exo::app
