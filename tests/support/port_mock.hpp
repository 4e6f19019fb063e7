// Scripted port mock: a test lists the exact in/out transactions it expects (port, width,
// value written or value to return); the mock checks each access in order and fails with the
// step number, the expected and the actual transaction, and the test line that scripted the
// step. Unconsumed steps fail in verify() (called by the destructor too).
#pragma once
#include <cstdint>
#include <source_location>
#include <string>
#include <vector>

#include "firmware/ports/port_io.hpp"

namespace exo::test {

struct Transaction {
  enum class Kind : std::uint8_t { kIn8, kIn16, kOut8, kOut16 };
  Kind kind;
  ports::Port port;
  std::uint16_t value;  // written (out) or returned (in)
};
std::string to_string(const Transaction& t);
std::string describe_access(const Transaction& t);

class ScriptedPortMock final : public ports::PortIo {
 public:
  using Loc = std::source_location;
  ScriptedPortMock() = default;
  ScriptedPortMock(const ScriptedPortMock&) = delete;
  ScriptedPortMock& operator=(const ScriptedPortMock&) = delete;
  ~ScriptedPortMock() override;

  // Each adds `times` identical steps (polling loops), remembering the caller's line.
  ScriptedPortMock& expect_out8(ports::Port p, std::uint8_t v, unsigned times = 1, Loc loc = Loc::current());
  ScriptedPortMock& expect_out16(ports::Port p, std::uint16_t v, unsigned times = 1, Loc loc = Loc::current());
  ScriptedPortMock& expect_in8(ports::Port p, std::uint8_t ret, unsigned times = 1, Loc loc = Loc::current());
  ScriptedPortMock& expect_in16(ports::Port p, std::uint16_t ret, unsigned times = 1, Loc loc = Loc::current());

  std::uint8_t in8(ports::Port port) override;
  std::uint16_t in16(ports::Port port) override;
  void out8(ports::Port port, std::uint8_t value) override;
  void out16(ports::Port port, std::uint16_t value) override;

  // Fails (at each unconsumed step's line) if the script was not run to its end. Returns
  // true when every step was consumed and no access went wrong.
  bool verify(Loc loc = Loc::current());
  // Steps consumed so far / scripted in total.
  std::size_t consumed() const { return next_; }
  std::size_t scripted() const { return steps_.size(); }
  // Every access the code under test made, in order (for diagnostics and counting).
  const std::vector<Transaction>& log() const { return log_; }
  std::size_t errors() const { return errors_; }

 private:
  struct Step {
    Transaction t;
    std::source_location loc;
  };
  ScriptedPortMock& add(Transaction t, unsigned times, Loc loc);
  std::uint16_t take(Transaction actual);

  std::vector<Step> steps_;
  std::vector<Transaction> log_;
  std::size_t next_ = 0;
  std::size_t errors_ = 0;
  bool verified_ = false;
};

}  // namespace exo::test
