// Error codes every layer returns instead of throwing. Callers count them: both types are
// [[nodiscard]], so a status dropped without a `(void)` and a reason does not compile (-Werror).
#pragma once
#include <cstdint>

namespace exo {

enum class [[nodiscard]] Status : std::uint8_t {
  kOk = 0,
  kTimeout,      // a bounded poll ran out
  kOverflow,     // a converter or FIFO reported overflow/overrun
  kOutOfRange,   // a value outside its documented range
  kNotReady,     // device not initialised / powered
  kIoError,      // the port backend failed
  kVerifyFailed, // a read-back did not match what init wrote
  kBadArgument,  // caller passed an invalid channel, size, ...
  kNoPermission, // missing privilege (EPERM/EACCES)
  kUnsupported,  // missing kernel feature (ENOSYS, EAFNOSUPPORT)
  kNotPresent,   // no card answers at its address: a probe read the floating bus (all ones)
};

constexpr const char* to_string(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kTimeout: return "timeout";
    case Status::kOverflow: return "overflow";
    case Status::kOutOfRange: return "out of range";
    case Status::kNotReady: return "not ready";
    case Status::kIoError: return "I/O error";
    case Status::kVerifyFailed: return "verify failed";
    case Status::kBadArgument: return "bad argument";
    case Status::kNoPermission: return "no permission";
    case Status::kUnsupported: return "unsupported";
    case Status::kNotPresent: return "no card answers";
  }
  return "?";
}

// A value together with the status that produced it. Trivially copyable, no heap.
template <class T>
struct [[nodiscard]] Result {
  T value{};
  Status status = Status::kOk;
  constexpr bool ok() const { return status == Status::kOk; }
};

}  // namespace exo
