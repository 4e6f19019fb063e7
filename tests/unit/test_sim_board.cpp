// The sim board as a whole: scenario files (format and refusals), lockstep determinism, the
// zero-order hold, and every shipped fault scenario seen through the real drivers and the log.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#if __has_include("emu/cards.hpp")
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "board.hpp"
#include "tests/support/sim_standin.hpp"

namespace {
using exo::board::Platform;
using exo::sim::InjectedFault;

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string tmp_path(const std::string& name) { return ::testing::TempDir() + "exo_sim_" + name; }

// Runs a scenario for `ticks` 1 ms ticks with the stand-in firmware; returns the plant log.
struct SimRun {
  std::unique_ptr<Platform> plat = std::make_unique<Platform>();
  std::unique_ptr<exo::test::SimStandIn> fw;
  std::string log_path;

  bool open(const char* scenario, const std::string& log_name, const char* seed = nullptr) {
    std::string s = scenario;
    log_path = tmp_path(log_name);
    char a0[] = "img", a1[] = "--scenario", a3[] = "--plant-log", a5[] = "--seed";
    std::string seed_s = seed ? seed : "";
    char* argv[] = {a0, a1, s.data(), a3, log_path.data(), a5, seed_s.data()};
    const int argc = seed ? 7 : 5;
    for (int i = 1; i < argc;) {
      const int used = plat->parse_option(argc, argv, i, stderr);
      if (used <= 0) return false;
      i += used;
    }
    if (plat->open(stderr) != exo::Status::kOk) return false;
    fw = std::make_unique<exo::test::SimStandIn>(plat->io());
    plat->on_tick(0);
    return fw->init();
  }
  void ticks(std::uint64_t n) {
    for (std::uint64_t k = 0; k < n; ++k) {
      fw->tick();
      plat->idle(1'000'000);
      now_ns += 1'000'000;
      plat->on_tick(now_ns);
    }
  }
  std::string close() {
    plat->close();
    return slurp(log_path);
  }
  std::uint64_t now_ns = 0;
};

// ---- scenario format
struct ParseCase {
  const char* text;
  const char* expect;  // substring of the message: line:col and field
};

TEST(SimScenario, ErrorsNameFileLineAndField) {
  const ParseCase cases[] = {
      {"[scenario]\nname = \"x\"\n[bogus]\n", "t.toml:3:1: bogus: unknown section"},
      {"[plant.finger]\nmass_kg = \"heavy\"\n", "t.toml:2:11: finger.mass_kg: expected a number"},
      {"[plant.coil]\nturns = 100\nwires = 3\n", "t.toml:3:9: coil.wires: unknown plant parameter"},
      {"[plant.puma]\nq0_rad = [1, 2]\n", "t.toml:2:10: puma.q0_rad: expected an array of 6 numbers"},
      {"[plant]\nstep_s = 0.001\n", "plant.step_s: must be 1e-6 .. 1e-4 s"},
      {"[plant]\narm_step_s = 2.5e-4\n", "plant.arm_step_s: must be a whole number of plant.step_s"},
      {"[plant.puma]\nbias_every = 2.5\n", "puma.bias_every: must be a whole number 1 .. 10"},
      {"[plant.puma]\nmass_hold_rad = -1e-3\n", "puma.mass_hold_rad: must be 0 .. 0.01 rad"},
      {"[[intent.finger]]\nt_s = 2\npos_m = 0\n[[intent.finger]]\nt_s = 1\npos_m = 0\n", "intent.finger[1].t_s: keyframe times must not decrease"},
      {"[[intent.hand]]\nt_s = 0\nforce_n = [1,2,3]\n", "t.toml:3:11: intent.hand[0].force_n: unknown field"},
      {"[[fault]]\nkind = \"meltdown\"\nt_s = 1\n", "t.toml:2:8: fault[0].kind: unknown kind"},
      {"[[fault]]\nkind = \"encoder_glitch\"\nt_s = 1\ncard = \"exo\"\n", "fault[0].counts: encoder_glitch needs a non-zero counts"},
      {"[[fault]]\nkind = \"dac_ignored\"\nt_s = 1\ncard = \"ao\"\nchannel = 12\n", "t.toml:5:11: fault[0].channel: expected an integer 0..9"},
      {"[scenario]\nduration_s = -1\n", "t.toml:2:14: scenario.duration_s: must be > 0"},
      {"[scenario]\nstart_s = -0.5\n", "t.toml:2:11: scenario.start_s: must be between 0 and 1e6 s"},
      {"[telemetry]\ngroups = [\"finger\", \"lasers\"]\n", "telemetry.groups[1]: unknown group"},
      {"[host]\nheartbeat_ms = 600\n", "t.toml:2:16: host.heartbeat_ms: expected an integer 1..400"},
      {"[host]\nperiod_ms = 100\n", "t.toml:2:13: host.period_ms: unknown field"},
      {"[host]\n", "host.heartbeat_ms: missing"},
      {"[[fault]]\nkind = \"encoder_frozen\"\nt_s = 1\ncard = \"ao\"\n", "fault[0].card: encoder_frozen needs card"},
      {"[[fault]]\nkind = \"adc_stuck\"\nt_s = 1\nchannel = 3\n", "fault[0].channel: AT-MIO-16 input 0"},
      {"[scenario\nname = 1\n", "t.toml:1:"},
      {"[expect]\nfaults = []\n", "t.toml:1:1: expect.state: missing"},
      {"[expect]\nstate = \"ACTIVE\"\n", "expect.faults: missing"},
      {"[expect]\nstate = \"RUNNING\"\nfaults = []\n", "t.toml:2:9: expect.state: unknown state"},
      {"[expect]\nstate = \"SAFE_STOP\"\nfaults = [\"meltdown\"]\n", "t.toml:3:11: expect.faults[0]: unknown fault"},
      {"[expect]\nstate = \"ACTIVE\"\nfaults = []\n[[expect.figure]]\nlog = \"telemetry\"\ncolumn = \"force_act_n\"\nstat = \"median\"\n",
       "t.toml:7:8: expect.figure[0].stat: unknown stat"},
      {"[expect]\nstate = \"ACTIVE\"\nfaults = []\n[[expect.figure]]\nlog = \"telemetry\"\ncolumn = \"force_act_n\"\nstat = \"max\"\nvalue = 7\n",
       "expect.figure[0].tol: value and tol go together"},
      {"[expect]\nstate = \"ACTIVE\"\nfaults = []\n[[expect.figure]]\nlog = \"plant\"\ncolumn = \"Force\"\n", "t.toml:6:10: expect.figure[0].column: a column name is [a-z0-9_]"},
      {"[expect]\nstate = \"ACTIVE\"\nfaults = []\n[[expect.figure]]\nlog = \"plant\"\ncolumn = \"x\"\nstat = \"max\"\nat_least = 1\nfrom_s = 2\nto_s = 1\n",
       "expect.figure[0].to_s: must be > from_s"},
      {"[expect]\nstate = \"ACTIVE\"\nfaults = []\n[[expect.figure]]\nlog = \"plant\"\ncolumn = \"x\"\nstat = \"max\"\nderivative = 3\n",
       "t.toml:8:14: expect.figure[0].derivative: must be 0, 1 or 2"},
      {"[expect]\nstate = \"ACTIVE\"\nfaults = []\n[[expect.figure]]\nlog = \"plant\"\ncolumn = \"x\"\nstat = \"contacts\"\nmin_s = -1\n",
       "t.toml:8:9: expect.figure[0].min_s: must be >= 0"},
      {"[expect]\nstate = \"ACTIVE\"\nfaults = []\n[[expect.figure]]\nlog = \"plant\"\ncolumn = \"x\"\nstat = \"t_max\"\nsmooth_s = -1\n",
       "t.toml:8:12: expect.figure[0].smooth_s: must be >= 0"},
  };
  for (const auto& c : cases) {
    exo::sim::Plant plant;
    exo::sim::Scenario sc;
    exo::sim::ScenarioError err;
    EXPECT_FALSE(exo::sim::parse_scenario(c.text, std::strlen(c.text), "t.toml", plant, sc, err)) << c.text;
    EXPECT_NE(std::string(err.message.data()).find(c.expect), std::string::npos)
        << "got: " << err.message.data() << "\nwant: " << c.expect;
  }
}

TEST(SimScenario, OverridesIntentsAndFaultsReachThePlant) {
  const char* text =
      "[scenario]\nname = \"n\"\nscene = \"scenes/wall.toml\"\nduration_s = 3\nseed = 42\n"
      "[plant]\nstep_s = 5e-5\n[plant.finger]\nmass_kg = 0.03\n[plant.puma]\nfriction = false\nq0_rad = [0.1, -1.5, 1.5, 0, 0.2, 0]\n"
      "mass_hold_rad = 0\nbias_every = 1\n"
      "[[intent.finger]]\nt_s = 0\npos_m = 0\n[[intent.finger]]\nt_s = 1\nforce_n = 2\n"
      "[[fault]]\nkind = \"psd_saturation\"\nt_s = 0.5\nchannel = 1\n"
      "[telemetry]\nrate_hz = 50\ngroups = [\"finger\", \"faults\"]\n";
  exo::sim::Plant plant;
  exo::sim::Scenario sc;
  exo::sim::ScenarioError err;
  ASSERT_TRUE(exo::sim::parse_scenario(text, std::strlen(text), "t.toml", plant, sc, err)) << err.message.data();
  EXPECT_STREQ(sc.scene.data(), "scenes/wall.toml");
  EXPECT_EQ(sc.duration_s, 3.0);
  EXPECT_EQ(sc.seed, 42u);
  EXPECT_EQ(plant.p.step_s, 5e-5);
  EXPECT_EQ(plant.finger.p.mass_kg, 0.03);
  EXPECT_FALSE(plant.puma.p.friction);
  EXPECT_EQ(plant.puma.p.mass_hold_rad, 0.0);  // the exact step (the defaults are 1e-3 and 3)
  EXPECT_EQ(plant.puma.p.bias_every, 1u);
  EXPECT_EQ(plant.puma.s.q_rad[4], 0.2);
  EXPECT_TRUE(plant.finger_intent.force_mode(1.5));
  EXPECT_EQ(plant.finger_intent.value(1.5)[0], 2.0);
  ASSERT_EQ(plant.fault_count, 1u);
  EXPECT_EQ(plant.faults[0].kind, InjectedFault::kPsdSaturation);
  EXPECT_EQ(sc.log_rate_hz, 50.0);
}

TEST(SimScenario, EveryShippedScenarioLoadsAndNamesAnExistingScene) {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator("scenarios"))
    if (e.is_regular_file() && e.path().extension() == ".toml") files.push_back(e.path().string());
  ASSERT_GE(files.size(), 10u);
  for (const std::string& fs : files) {
    const char* f = fs.c_str();
    exo::sim::Plant plant;
    exo::sim::Scenario sc;
    exo::sim::ScenarioError err;
    ASSERT_TRUE(exo::sim::load_scenario(f, plant, sc, err)) << err.message.data();
    ASSERT_NE(sc.scene[0], '\0') << f;
    EXPECT_TRUE(sc.expect.present) << f << ": no [expect] table";
    EXPECT_TRUE(std::ifstream(sc.scene.data()).good()) << f << " -> " << sc.scene.data();
  }
}

// The scenario's scripted operator (start_s): once, at the first tick at or after its time; a
// scenario without it waits for the host, as the rig does.
TEST(SimPlatform, TheScriptedOperatorStartsOnceAtItsTime) {
  SimRun r;
  ASSERT_TRUE(r.open("scenarios/wall_push.toml", "start.csv"));
  EXPECT_TRUE(r.plat->operator_start_due(0.0));
  EXPECT_FALSE(r.plat->operator_start_due(0.001));
  r.close();
  SimRun w;
  ASSERT_TRUE(w.open("scenarios/clay_dent.toml", "nostart.csv"));  // driven by hapticctl
  EXPECT_FALSE(w.plat->operator_start_due(0.0));
  EXPECT_FALSE(w.plat->operator_start_due(100.0));
  w.close();
  const char* text = "[scenario]\nstart_s = 0.5\n";
  exo::sim::Plant plant;
  exo::sim::Scenario sc;
  exo::sim::ScenarioError err;
  ASSERT_TRUE(exo::sim::parse_scenario(text, std::strlen(text), "t.toml", plant, sc, err)) << err.message.data();
  EXPECT_EQ(sc.start_s, 0.5);
}

TEST(SimPlatform, DefaultsComeFromTheScenario) {
  SimRun r;
  ASSERT_TRUE(r.open("scenarios/wall_push.toml", "defaults.csv"));
  EXPECT_STREQ(r.plat->default_scene(), "scenarios/../scenes/wall.toml");  // from the file's folder
  EXPECT_EQ(r.plat->default_duration_s(), 10.0);
  EXPECT_TRUE(r.plat->link_up());
  r.close();
}

// ---- time
TEST(SimPlatform, PlantStepsAtTenKilohertzInLockstepAndHoldsTheDacs) {
  SimRun r;
  ASSERT_TRUE(r.open("scenarios/wall_push.toml", "zoh.csv"));
  EXPECT_EQ(r.plat->plant_steps(), 0u);
  // A coil command written during a tick reaches the plant at once and is held.
  ASSERT_EQ(r.fw->ao_.write_volts(exo::rig::kAoCoil, 1.0), exo::Status::kOk);
  EXPECT_NEAR(r.plat->plant().coil_current_cmd_a(), 1.0 * exo::rig::kCoilAmpAPerVolt, 20.0 / 4096 * exo::rig::kCoilAmpAPerVolt);
  r.plat->on_tick(1'000'000);
  EXPECT_EQ(r.plat->plant_steps(), 10u);
  EXPECT_NEAR(r.plat->plant().time_s(), 1e-3, 1e-15);
  EXPECT_NEAR(r.plat->plant().coil.s.current_a, 1.0 * exo::rig::kCoilAmpAPerVolt, 1e-3);
  r.plat->on_tick(1'000'000);  // the same time again: nothing to do
  EXPECT_EQ(r.plat->plant_steps(), 10u);
  r.plat->on_tick(1'250'000);  // real time, off the grid: steps whole 100 us, keeps the rest
  EXPECT_EQ(r.plat->plant_steps(), 12u);
  // The PUMA's encoders show the arm's state of its last 1 ms step (PlantParams::arm_step_s):
  // that step's time is the joints' sample time, whatever the clock said at the read.
  EXPECT_EQ(r.plat->puma_sample_ns(1'250'000), 1'000'000u);
  // The exoskeleton's encoders show the plant's last 100 us step.
  EXPECT_EQ(r.plat->exo_sample_ns(1'250'000), 1'200'000u);
  r.plat->on_tick(2'950'000);
  EXPECT_EQ(r.plat->puma_sample_ns(2'950'123), 2'000'000u);
  EXPECT_EQ(r.plat->exo_sample_ns(2'950'000), 2'900'000u);
  r.plat->on_tick(3'000'000);
  EXPECT_EQ(r.plat->puma_sample_ns(3'000'000), 3'000'000u) << "on the 1 ms grid (lockstep): the wake itself";
  EXPECT_EQ(r.plat->exo_sample_ns(3'000'000), 3'000'000u) << "on the 1 ms grid (lockstep): the wake itself";
  r.close();
}

// A late tick catches up at most 100 ms of plant steps (1,000 of 100 us), then jumps the plant's
// clock to the tick (one skip counted); a gap of exactly 100 ms is stepped whole, no skip.
TEST(SimPlatform, ALateTickCatchesUpAHundredMillisecondsThenJumps) {
  SimRun r;
  ASSERT_TRUE(r.open("scenarios/wall_push.toml", "catch_up.csv"));
  EXPECT_EQ(r.plat->plant_steps(), 0u);
  r.plat->on_tick(100'000'000);  // 100 ms late: all 1,000 steps
  EXPECT_EQ(r.plat->plant_steps(), 1'000u);
  EXPECT_EQ(r.plat->catch_up_skips(), 0u);
  r.plat->on_tick(350'050'000);  // 250.05 ms late: 1,000 steps, then the jump
  EXPECT_EQ(r.plat->plant_steps(), 2'000u);
  EXPECT_EQ(r.plat->catch_up_skips(), 1u);
  r.plat->on_tick(350'200'000);  // on from the tick itself: one step, the 50 us rest kept
  EXPECT_EQ(r.plat->plant_steps(), 2'001u);
  r.plat->on_tick(350'250'000);
  EXPECT_EQ(r.plat->plant_steps(), 2'002u);
  EXPECT_EQ(r.plat->catch_up_skips(), 1u);
  r.close();
}

// The TRC004's ADC channels 0-5 read the joints' pots (rig.hpp's line from the arm's true angle,
// kPumaPotNoiseV rms, the 12-bit word): the mean of 200 conversions within 3 standard errors plus
// half a step of the line, their spread within 30 % of the noise. A frozen encoder (the plant's
// encoder_frozen on the card) leaves its pot reading the joint: turned 0.1 rad, the count stays,
// the pot follows.
TEST(SimPlatform, TrcAdcReadsEachJointsPotAndAFrozenEncoderLeavesItAlone) {
  SimRun r;
  ASSERT_TRUE(r.open("scenarios/wall_push.toml", "pots.csv"));
  exo::sim::Plant& p = r.plat->plant();
  const double lsb = 16 * exo::drivers::trc004::kAdcVoltsPerLsb16;
  auto mean_sd = [&](unsigned j, double& sd) {
    double s1 = 0.0, s2 = 0.0;
    for (int k = 0; k < 200; ++k) {
      const auto w = r.fw->trc_.read_adc(j);
      EXPECT_TRUE(w.ok());
      const double v = exo::drivers::trc004::Trc004::adc_volts(w.value);
      s1 += v;
      s2 += v * v;
    }
    sd = std::sqrt(std::max(0.0, s2 / 200 - (s1 / 200) * (s1 / 200)));
    return s1 / 200;
  };
  for (unsigned j = 0; j < 6; ++j) {
    double sd = 0.0;
    const double m = mean_sd(j, sd);
    EXPECT_NEAR(m, exo::rig::pot_volts(j, p.puma.s.q_rad[j]), 3 * exo::rig::kPumaPotNoiseV / std::sqrt(200.0) + lsb / 2) << j;
    EXPECT_NEAR(sd, std::hypot(exo::rig::kPumaPotNoiseV, lsb / std::sqrt(12.0)), 0.3 * exo::rig::kPumaPotNoiseV) << j;
  }
  exo::sim::FaultSpec f{};
  f.kind = InjectedFault::kEncoderFrozen;
  f.card = exo::sim::Card::kTrc;
  f.channel = 0;
  f.t_s = p.time_s();
  p.faults[p.fault_count++] = f;
  r.plat->on_tick(1'000'000);
  const std::int64_t frozen = p.puma_encoder_counts(0);
  p.puma.s.q_rad[0] += 0.1;
  EXPECT_EQ(p.puma_encoder_counts(0), frozen);
  double sd = 0.0;
  EXPECT_NEAR(mean_sd(0, sd), exo::rig::pot_volts(0, p.puma.s.q_rad[0]), 3 * exo::rig::kPumaPotNoiseV / std::sqrt(200.0) + lsb / 2);
  r.close();
}

TEST(SimPlatform, TheSameScenarioAndSeedGiveABitIdenticalLog) {
  SimRun a, b, c;
  ASSERT_TRUE(a.open("scenarios/wall_push.toml", "det_a.csv"));
  ASSERT_TRUE(b.open("scenarios/wall_push.toml", "det_b.csv"));
  ASSERT_TRUE(c.open("scenarios/wall_push.toml", "det_c.csv", "2"));
  a.ticks(1500);
  b.ticks(1500);
  c.ticks(1500);
  const std::string la = a.close(), lb = b.close(), lc = c.close();
  EXPECT_GT(la.size(), 1000u);
  EXPECT_EQ(la, lb);
  EXPECT_NE(la, lc);  // another seed, other PSD noise: the log can tell
  EXPECT_EQ(a.fw->read_errors, 0u);
}

// ---- faults, through the drivers
double first_fault_time(const std::string& log) {
  std::istringstream in(log);
  std::string line;
  std::getline(in, line);  // header: fault_active_bits is the second last column
  while (std::getline(in, line)) {
    const auto last = line.rfind(',');
    const auto prev = line.rfind(',', last - 1);
    if (std::stoul(line.substr(prev + 1, last - prev - 1)) != 0) return std::stod(line.substr(0, line.find(',')));
  }
  return -1;
}

TEST(SimFaults, EncoderGlitchJumpsTheCountThenRecovers) {
  SimRun r;
  ASSERT_TRUE(r.open("scenarios/fault_encoder_glitch.toml", "f_enc.csv"));
  r.ticks(999);
  const auto before = r.fw->enc_.read(0).value;
  r.ticks(2);
  const auto during = r.fw->enc_.read(0).value;
  EXPECT_NEAR(static_cast<double>(during - before), 400.0, 40.0);
  r.ticks(10);
  EXPECT_NEAR(static_cast<double>(r.fw->enc_.read(0).value - before), 0.0, 40.0);
  EXPECT_DOUBLE_EQ(first_fault_time(r.close()), 1.0);
}

TEST(SimFaults, AdcThatNeverConvertsTimesOutInTheDriver) {
  SimRun r;
  ASSERT_TRUE(r.open("scenarios/fault_adc_no_convert.toml", "f_adc.csv"));
  r.ticks(999);
  EXPECT_EQ(r.fw->read_errors, 0u);
  r.ticks(3);
  EXPECT_GT(r.fw->mio_.counters().timeouts, 0u);
  EXPECT_EQ(r.fw->mio_.read(0).status, exo::Status::kTimeout);
  EXPECT_DOUBLE_EQ(first_fault_time(r.close()), 1.0);
}

TEST(SimFaults, PsdSaturationShowsTheRail) {
  SimRun r;
  ASSERT_TRUE(r.open("scenarios/fault_psd_saturation.toml", "f_psd.csv"));
  r.ticks(1001);
  const auto s = r.fw->mio_.read(exo::rig::kMioPsdProximal);
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(s.value.at_rail);  // the firmware's saturation test (rig_io) sees it
  EXPECT_GT(s.value.volts, exo::rig::kPsdSaturationV);
  r.ticks(600);  // over at 1.5 s: the reading is the true misalignment again
  const double truth_v = r.plat->plant().psd_error_m()[0] / exo::rig::kPsdMetresPerVolt[0];
  ASSERT_LT(std::fabs(truth_v), exo::rig::kPsdSaturationV);
  EXPECT_NEAR(r.fw->mio_.read(exo::rig::kMioPsdProximal).value.volts, truth_v, 0.02);
  EXPECT_DOUBLE_EQ(first_fault_time(r.close()), 1.0);
}

TEST(SimFaults, DacWritesAreIgnored) {
  SimRun r;
  ASSERT_TRUE(r.open("scenarios/fault_dac_ignored.toml", "f_dac.csv"));
  r.ticks(1001);
  const double held = r.plat->plant().coil_current_cmd_a();
  ASSERT_EQ(r.fw->ao_.write_volts(exo::rig::kAoCoil, 3.0), exo::Status::kOk);  // the driver cannot tell
  EXPECT_EQ(r.plat->plant().coil_current_cmd_a(), held);
  EXPECT_GT(r.plat->bus().ao.dropped_writes(), 0u);
  EXPECT_DOUBLE_EQ(first_fault_time(r.close()), 1.0);
}

TEST(SimFaults, FtStuckFreezesThenNeverReady) {
  SimRun r;
  ASSERT_TRUE(r.open("scenarios/fault_ft_stuck.toml", "f_ft.csv"));
  r.ticks(1001);
  const auto a = r.fw->ft_.read();
  r.ticks(300);
  const auto b = r.fw->ft_.read();
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a.value.raw, b.value.raw);  // frozen, noise and all
  r.ticks(400);                         // 1.7 s: no ready any more
  EXPECT_EQ(r.fw->ft_.read().status, exo::Status::kTimeout);
  EXPECT_DOUBLE_EQ(first_fault_time(r.close()), 1.0);
}

TEST(SimFaults, LinkSilenceDropsTheCarrier) {
  SimRun r;
  ASSERT_TRUE(r.open("scenarios/fault_link_silence.toml", "f_link.csv"));
  r.ticks(999);
  EXPECT_TRUE(r.plat->link_up());
  r.ticks(2);
  EXPECT_FALSE(r.plat->link_up());
  r.ticks(1000);
  EXPECT_TRUE(r.plat->link_up());
  EXPECT_DOUBLE_EQ(first_fault_time(r.close()), 1.0);
}

}  // namespace
#endif
