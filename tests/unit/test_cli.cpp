// The image's command line: defaults, every option, and usage errors (exit code 2 in main).
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "firmware/app/cli.hpp"
#include "firmware/control/exo.hpp"
#include "firmware/control/puma_control.hpp"

namespace {

using exo::app::Options;
using exo::app::parse_args;
using exo::app::ParseResult;

struct Argv {
  std::vector<std::string> s;
  std::vector<char*> p;
  explicit Argv(std::vector<std::string> v) : s(std::move(v)) {
    s.insert(s.begin(), "exohaptics");
    for (auto& x : s) p.push_back(x.data());
  }
  int argc() { return static_cast<int>(p.size()); }
  char** argv() { return p.data(); }
};

// Options keep pointers into argv, as with a real argv: the Argv must outlive them.
ParseResult parse(std::vector<std::string> v, Options& o) {
  static std::vector<std::unique_ptr<Argv>> keep;
  keep.push_back(std::make_unique<Argv>(std::move(v)));
  Argv& a = *keep.back();
  std::FILE* sink = std::fopen("/dev/null", "w");
  const auto r = parse_args(a.argc(), a.argv(), o, nullptr, nullptr, sink);
  std::fclose(sink);
  return r;
}

TEST(Cli, ParsesEveryOption) {
  Options o;
  ASSERT_EQ(parse({"--duration", "2.5", "--lockstep", "--allow-non-rt", "--stats", "--stats-json", "s.json",
                   "--rt-priority", "70", "--cpu", "1", "--overrun-streak", "4", "--stall-ms", "20", "--link", "pty", "--no-mlock", "--puma-circle", "pd"},
                  o),
            ParseResult::kOk);
  EXPECT_DOUBLE_EQ(o.duration_s, 2.5);
  EXPECT_TRUE(o.lockstep);
  EXPECT_TRUE(o.allow_non_rt);
  EXPECT_TRUE(o.stats);
  EXPECT_STREQ(o.stats_json, "s.json");
  EXPECT_EQ(o.rt.priority, 70);
  EXPECT_EQ(o.rt.cpu, 1);
  EXPECT_EQ(o.overrun_streak, 4u);
  EXPECT_EQ(o.stall_ms, 20u);
  EXPECT_STREQ(o.link, "pty");
  EXPECT_FALSE(o.rt.lock_memory);
  EXPECT_EQ(o.puma_circle_mode, 2);  // CtMode::kJointPd
}

TEST(Cli, RejectsUnknownAndMalformedArguments) {
  Options o;
  EXPECT_EQ(parse({"--bogus"}, o), ParseResult::kError);
  EXPECT_EQ(parse({"--duration"}, o), ParseResult::kError);
  EXPECT_EQ(parse({"--duration", "abc"}, o), ParseResult::kError);
  EXPECT_EQ(parse({"--duration", "-1"}, o), ParseResult::kError);
  EXPECT_EQ(parse({"--cpu", "1x"}, o), ParseResult::kError);
  EXPECT_EQ(parse({"--overrun-streak", "0"}, o), ParseResult::kError);
  EXPECT_EQ(parse({"--stall-ms", "0"}, o), ParseResult::kError);
  EXPECT_EQ(parse({"--stats-json"}, o), ParseResult::kError);
  EXPECT_EQ(parse({"positional"}, o), ParseResult::kError);
  EXPECT_EQ(parse({"--puma-circle"}, o), ParseResult::kError);
  EXPECT_EQ(parse({"--puma-circle", "square"}, o), ParseResult::kError);
}

// The coil's commissioning signal (Fig. 2-2): a sine or a chirp within the coil's force range.
TEST(Cli, CoilTestSignal) {
  Options o;
  ASSERT_EQ(parse({"--coil-test", "sine:0.5:250"}, o), ParseResult::kOk);
  EXPECT_EQ(o.coil_test.kind, exo::control::ForceTestSignal::Kind::kSine);
  EXPECT_DOUBLE_EQ(o.coil_test.amp_n, 0.5);
  EXPECT_NEAR(o.coil_test.at(0.001), 0.5, 1e-12);  // a quarter period of 250 Hz
  Options c;
  ASSERT_EQ(parse({"--coil-test", "chirp:1:10:490:0.5"}, c), ParseResult::kOk);
  // f(t) = 10 + 960 t: the phase at 0.5 s is 10 * 0.5 + 480 * 0.25 = 125 cycles, then 490 Hz on.
  EXPECT_NEAR(c.coil_test.at(0.5 + 0.25 / 490.0), 1.0, 1e-9);
  for (const char* bad : {"sine:0.5", "sine:10:250", "sine:0.5:0", "sine:0.5:250:1", "chirp:1:10:490", "cosine:1:2",
                          "sine:nan:5", "sine:0.5:250x"}) {
    Options b;
    EXPECT_EQ(parse({"--coil-test", bad}, b), ParseResult::kError) << bad;
  }
  EXPECT_FALSE(Options{}.coil_test.on());
}

// The hand impedance test (Fig. 3-6): the tool oscillates along one base axis.
TEST(Cli, PumaSine) {
  Options o;
  ASSERT_EQ(parse({"--puma-sine", "z:0.03:6"}, o), ParseResult::kOk);
  EXPECT_EQ(o.puma_sine_axis, 2);
  EXPECT_DOUBLE_EQ(o.puma_sine_amp_m, 0.03);
  EXPECT_DOUBLE_EQ(o.puma_sine_hz, 6.0);
  for (const char* bad : {"w:0.01:3", "x:0.3:3", "x:0.01:30", "x:0:3", "x:0.01", "x:0.01:3:1", "x:0.01:3x"}) {
    Options b;
    EXPECT_EQ(parse({"--puma-sine", bad}, b), ParseResult::kError) << bad;
  }
  EXPECT_EQ(Options{}.puma_sine_axis, -1);
}

// --gain lowers a controller gain (never raises it: admission's arm model assumes the PUMA's
// defaults) and init hands it to the controllers' configurations.
TEST(Cli, GainsAreOnlyLoweredAndReachTheControllers) {
  Options o;
  ASSERT_EQ(parse({"--gain", "exo.kp1=200", "--gain", "puma.kv=30"}, o), ParseResult::kOk);
  exo::control::ExoTrackingParams exo{};
  exo::control::puma::CtConfig ct{};
  exo::app::apply_gains(o.gains, exo, ct, nullptr);
  EXPECT_DOUBLE_EQ(exo.kp_nm_per_m[0], 200.0);
  EXPECT_DOUBLE_EQ(exo.kp_nm_per_m[1], exo::control::ExoTrackingParams{}.kp_nm_per_m[1]);
  for (int j = 0; j < 6; ++j) {
    EXPECT_DOUBLE_EQ(ct.kv_per_s[j], 30.0);
    EXPECT_DOUBLE_EQ(ct.kp_per_s2[j], exo::control::puma::CtConfig{}.kp_per_s2[j]);
  }
  for (const char* bad : {"exo.kp1=800", "puma.kp=901", "exo.kp2=0", "puma.kv=-1", "puma.kv=nan", "puma.kd=10",
                          "exo.kp1", "exo.kp1=", "exo.kp1=10x", "=10"}) {
    Options b;
    EXPECT_EQ(parse({"--gain", bad}, b), ParseResult::kError) << bad;
    EXPECT_FALSE(b.gains.any()) << bad;
  }
  EXPECT_FALSE(Options{}.gains.any());
}

TEST(Cli, Defaults) {
  Options o;
  ASSERT_EQ(parse({}, o), ParseResult::kOk);
  EXPECT_DOUBLE_EQ(o.duration_s, 10.0);
  EXPECT_FALSE(o.lockstep);
  EXPECT_EQ(o.rt.priority, 80);
  EXPECT_EQ(o.rt.cpu, -1);
  EXPECT_EQ(o.link, nullptr);
  EXPECT_EQ(o.puma_circle_mode, -1);
}

}  // namespace
