// isu_haptic board: the platform of the real rig (x86 port I/O). Constants (base addresses, channel maps,
// scale factors, limits) are in rig.hpp; this header is the board's runtime face to the app.
#pragma once
#include <cstdint>
#include <cstdio>

#include "firmware/core/status.hpp"
#include "firmware/ports/port_io.hpp"

namespace exo::board {

inline constexpr const char* kName = "isu_haptic";
// Board traits the app decides on (never the name): a person wears this rig's exoskeleton.
inline constexpr bool kSimulatedPlant = false;

class Platform {
 public:
  // Board options on the image's command line. Returns how many argv entries were consumed
  // at argv[i] (0: not a board option, -1: malformed; a message has been printed).
  int parse_option(int argc, char** argv, int i, std::FILE* err);
  static void print_usage(std::FILE* out);

  // Claims the cards' I/O regions. Fails with a plain message when port I/O is not allowed.
  Status open(std::FILE* err);
  ports::PortIo& io();
  // Called at the start of every tick with the scheduling clock's time.
  void on_tick(std::uint64_t now_ns) { (void)now_ns; }
  // The time the PUMA's joints were sampled: the TRC004's counters are live, so the scheduling
  // clock read right at the encoder read.
  std::uint64_t puma_sample_ns(std::uint64_t read_now_ns) const { return read_now_ns; }
  // The time the exoskeleton's encoders were sampled: the Tech-80's counters are live, read right
  // after the wake (the tick's first task), so the time given.
  std::uint64_t exo_sample_ns(std::uint64_t read_now_ns) const { return read_now_ns; }
  void close();

  // Generic accessors the sim board fills from its scenario; the rig has none of these.
  const char* default_scene() const { return nullptr; }
  double default_duration_s() const { return 0.0; }
  bool link_up() const { return true; }
  std::uint32_t scripted_host_ms() const { return 0; }  // the rig's host is a real one
  // No scripted operator on the rig: only the host's NMT start activates.
  bool operator_start_due(double t_s) const { (void)t_s; return false; }
  void idle(std::uint64_t ns_left) { (void)ns_left; }
};

}  // namespace exo::board
