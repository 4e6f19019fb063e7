#include "tests/support/port_mock.hpp"

#include <gtest/gtest.h>

#include <cstdio>

namespace exo::test {

std::string to_string(const Transaction& t) {
  const char* k = "?";
  switch (t.kind) {
    case Transaction::Kind::kIn8: k = "in8"; break;
    case Transaction::Kind::kIn16: k = "in16"; break;
    case Transaction::Kind::kOut8: k = "out8"; break;
    case Transaction::Kind::kOut16: k = "out16"; break;
  }
  char buf[64];
  const bool is_in = t.kind == Transaction::Kind::kIn8 || t.kind == Transaction::Kind::kIn16;
  std::snprintf(buf, sizeof buf, "%s(0x%03x) %s 0x%04x", k, t.port, is_in ? "->" : "<-", t.value);
  return buf;
}

// An actual access: reads have no value yet, so only kind and port are shown.
std::string describe_access(const Transaction& t) {
  const std::string full = to_string(t);
  const bool is_in = t.kind == Transaction::Kind::kIn8 || t.kind == Transaction::Kind::kIn16;
  return is_in ? full.substr(0, full.find(" ->")) : full;
}

ScriptedPortMock::~ScriptedPortMock() {
  if (!verified_) verify(std::source_location::current());
}

ScriptedPortMock& ScriptedPortMock::add(Transaction t, unsigned times, Loc loc) {
  for (unsigned i = 0; i < times; ++i) steps_.push_back({t, loc});
  verified_ = false;
  return *this;
}

ScriptedPortMock& ScriptedPortMock::expect_out8(ports::Port p, std::uint8_t v, unsigned times, Loc loc) {
  return add({Transaction::Kind::kOut8, p, v}, times, loc);
}
ScriptedPortMock& ScriptedPortMock::expect_out16(ports::Port p, std::uint16_t v, unsigned times, Loc loc) {
  return add({Transaction::Kind::kOut16, p, v}, times, loc);
}
ScriptedPortMock& ScriptedPortMock::expect_in8(ports::Port p, std::uint8_t ret, unsigned times, Loc loc) {
  return add({Transaction::Kind::kIn8, p, ret}, times, loc);
}
ScriptedPortMock& ScriptedPortMock::expect_in16(ports::Port p, std::uint16_t ret, unsigned times, Loc loc) {
  return add({Transaction::Kind::kIn16, p, ret}, times, loc);
}

std::uint16_t ScriptedPortMock::take(Transaction actual) {
  log_.push_back(actual);
  const std::size_t step = next_;
  const bool is_in = actual.kind == Transaction::Kind::kIn8 || actual.kind == Transaction::Kind::kIn16;
  if (step >= steps_.size()) {
    ++errors_;
    ADD_FAILURE() << "port mock: step " << step + 1 << ": unexpected " << describe_access(actual)
                  << " after the end of the script (" << steps_.size() << " steps)";
    return 0xFFFF;  // what an empty ISA bus reads
  }
  const Step& s = steps_[step];
  ++next_;
  const bool match = s.t.kind == actual.kind && s.t.port == actual.port && (is_in || s.t.value == actual.value);
  if (!match) {
    ++errors_;
    ADD_FAILURE_AT(s.loc.file_name(), static_cast<int>(s.loc.line()))
        << "port mock: step " << step + 1 << ": expected " << to_string(s.t) << ", actual "
        << describe_access(actual);
  }
  return is_in ? s.t.value : 0;
}

std::uint8_t ScriptedPortMock::in8(ports::Port port) {
  return static_cast<std::uint8_t>(take({Transaction::Kind::kIn8, port, 0}));
}
std::uint16_t ScriptedPortMock::in16(ports::Port port) { return take({Transaction::Kind::kIn16, port, 0}); }
void ScriptedPortMock::out8(ports::Port port, std::uint8_t value) { (void)take({Transaction::Kind::kOut8, port, value}); }
void ScriptedPortMock::out16(ports::Port port, std::uint16_t value) { (void)take({Transaction::Kind::kOut16, port, value}); }

bool ScriptedPortMock::verify(Loc loc) {
  verified_ = true;
  bool ok = errors_ == 0;
  for (std::size_t i = next_; i < steps_.size(); ++i) {
    ok = false;
    ADD_FAILURE_AT(steps_[i].loc.file_name(), static_cast<int>(steps_[i].loc.line()))
        << "port mock: step " << i + 1 << ": expected " << to_string(steps_[i].t)
        << ", but the code under test stopped after " << next_ << " steps (verify at " << loc.file_name() << ":"
        << loc.line() << ")";
    if (i - next_ >= 4) {  // one line per missing step is plenty for the first few
      ADD_FAILURE() << "port mock: ... and " << steps_.size() - i - 1 << " more unconsumed steps";
      break;
    }
  }
  return ok;
}

}  // namespace exo::test
