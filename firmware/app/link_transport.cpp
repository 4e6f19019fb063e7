// The link task's transport: the --link spec, opening the pty, serial line or CAN socket, and
// the goodbye at exit.
#include "firmware/app/link_task.hpp"

namespace exo::app {

using link::CanFrame;
using link::Function;
using link::NmtState;

void LinkTask::apply_spec() {
  sdo_.set_node(spec_.node);
  od_.set_node(spec_.node);
  link::CommParams p;
  p.host = spec_.host;
  nmt_.configure(spec_.node, p);
  restore_app_params();
  configured_ = true;
}

bool LinkTask::configure(const char* spec, std::FILE* err) {
  configured_ = false;
  if (!spec) return true;
  char why[128];
  if (!link::parse_link_spec(spec, spec_, why, sizeof why)) {
    std::fprintf(err, "exohaptics: --link %s: %s\n", spec, why);
    return false;
  }
  apply_spec();
  return true;
}

bool LinkTask::open(std::FILE* out, std::FILE* err) {
  if (!configured_) return true;  // no link requested
  Status st = Status::kOk;
  switch (spec_.kind) {
    case link::LinkSpec::Kind::kPty: {
      char path[96];
      st = slcan_.open_pty(path, sizeof path);
      if (st == Status::kOk) {
        std::fprintf(out, "exohaptics: link pty %s (node %u, SLCAN)\n", path, spec_.node);
        std::fflush(out);
        t_ = &slcan_;
      }
      break;
    }
    case link::LinkSpec::Kind::kSerial:
      st = slcan_.open_serial(spec_.path, spec_.baud);
      if (st == Status::kOk) t_ = &slcan_;
      break;
    case link::LinkSpec::Kind::kCan: {
      // This node's ids (any function code), NMT, and the host's heartbeat.
      const link::CanFilter f[3] = {{0x000, 0x7FF}, {spec_.node, 0x07F},
                                    {link::cob_id(Function::kHeartbeat, spec_.host), 0x7FF}};
      st = can_.open(spec_.path, f, 3);
      if (st == Status::kOk) t_ = &can_;
      break;
    }
    case link::LinkSpec::Kind::kNone: return true;
  }
  if (st != Status::kOk) {
    std::fprintf(err, "exohaptics: link %s: %s%s\n", spec_.path[0] ? spec_.path : "pty", to_string(st),
                 st == Status::kUnsupported ? " (this kernel has no SocketCAN: EAFNOSUPPORT)" : "");
    return false;
  }
  return true;
}

void LinkTask::attach(link::Transport& t, const link::LinkSpec& spec) {
  spec_ = spec;
  apply_spec();
  t_ = &t;
}

void LinkTask::close() {
  if (!t_) return;
  if (t_->ready()) {
    send(link::encode(link::Heartbeat{NmtState::kStopped}, spec_.node));
    t_->flush();
  }
  t_->close();
  t_ = nullptr;
}

}  // namespace exo::app
