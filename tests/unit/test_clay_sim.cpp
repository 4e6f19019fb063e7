// The clay on the sim board, in process: the real image composition (App, its task table, the
// drivers over the emulated cards, the plant) runs scenarios/clay_dent.toml in lockstep (the hand carries
// the arm 20 cm across to the clay first, then the finger presses), and the
// clay source closes the loop as `hapticctl stream clay` does over the link: every 10 ms it reads
// the telemetry (finger position, velocity, actual coil force) and hands back the surface.
#include <gtest/gtest.h>

#if __has_include("emu/cards.hpp")
#include <cmath>
#include <filesystem>
#include <memory>
#include <vector>

#include "firmware/app/app.hpp"
#include "host_tools/clay/clay_config.hpp"
#include "host_tools/clay/clay_source.hpp"
#include "tests/support/sim_app.hpp"

using namespace exo;
using namespace exo::app;

namespace {

struct Row {
  double t_s, finger_m, surface_m, force_n;
  bool plastic;
};

TEST(ClaySim, GentlePressSpringsBackFirmPressLeavesTheExpectedDent) {
  auto a = std::make_unique<App>();
  ASSERT_TRUE(exo::test::open_on_sim(*a, "scenarios/clay_dent.toml"));
  clay::ClayParams p = clay::load_clay_params("scenes/clay_dent.toml");
  const std::filesystem::path png = std::filesystem::temp_directory_path() / "exo_clay_sim_test.png";
  p.png_path = png.string();
  auto src = std::make_unique<clay::ClaySource>(p);
  const double s0 = a->telemetry.surface_pos_m == 0.0 ? 0.010 : a->telemetry.surface_pos_m;
  const double g = p.axis_sign;  // +1: clay below its surface, -1: above (scenes/clay.toml)
  std::vector<Row> rows;
  std::uint16_t seq = 0;
  for (std::uint64_t k = 0; k < 12000; ++k) {
    exo::test::run_tick(*a, k, k == 0);
    if (k % 10 == 9) {  // 100 Hz, after the telemetry task has filled its sample
      const TelemetrySample& tl = a->telemetry;
      hapticctl::FingerFeedback fb{tl.time_s, tl.finger_pos_m, tl.finger_vel_mps, tl.force_act_n, true};
      double pos = 0, vel = 0;
      src->next(k * 1e-3, fb, pos, vel);
      a->haptics.set_surface(pos, vel, seq++, k * 1'000'000ull);
      rows.push_back({k * 1e-3, tl.finger_pos_m, pos, tl.force_act_n, src->model().last().plastic});
    }
  }
  // The whole run stays ACTIVE: the exoskeleton keeps the coil in the PSDs' range through the
  // plastic flow (the firm press moves at the hand's pace, scenarios/clay_dent.toml).
  ASSERT_EQ(a->supervisor.state(), SupervisorState::kActive) << to_string(a->supervisor.first_cause());
  // Depths into the clay (positive inward) of the finger and of the surface.
  const auto fd = [&](const Row& r) { return g * (s0 - r.finger_m); };
  const auto sd = [&](const Row& r) { return g * (s0 - r.surface_m); };
  double gentle_depth = 0, firm_depth = 0, after_gentle = 0;
  for (const Row& r : rows) {
    if (r.t_s < 6.5) gentle_depth = std::max(gentle_depth, fd(r));
    if (r.t_s >= 6.5) firm_depth = std::max(firm_depth, fd(r));
    if (r.t_s < 6.5) after_gentle = std::max(after_gentle, std::fabs(sd(r)));
  }
  const double fy_k = p.yield_force_n / p.stiffness_n_per_m;
  std::printf("clay sim: gentle press %.2f mm in, firm %.2f mm in, dent %.2f mm (expected %.2f)\n",
              1e3 * gentle_depth, 1e3 * firm_depth, 1e3 * sd(rows.back()), 1e3 * (firm_depth - fy_k));
  EXPECT_GT(gentle_depth, 0.0002);  // the gentle press touched the clay ...
  EXPECT_LT(gentle_depth, fy_k);    // ... below the yield depth
  EXPECT_LT(after_gentle, 1e-9);    // and the surface never moved (it springs back)
  EXPECT_GT(firm_depth, fy_k + 0.001);
  EXPECT_NEAR(sd(rows.back()), firm_depth - fy_k, 5e-4);
  // While the surface moves the coil force stays near the yield force (Fig. 5-16 (d)).
  double sum = 0;
  int n = 0;
  for (size_t i = 1; i < rows.size(); ++i)
    if (sd(rows[i]) > sd(rows[i - 1]) + 1e-7) sum += std::fabs(rows[i].force_n), ++n;
  ASSERT_GT(n, 5);
  EXPECT_NEAR(sum / n, p.yield_force_n, 0.2 * p.yield_force_n);
  src.reset();  // writes the PNG
  EXPECT_TRUE(std::filesystem::exists(png));
  std::filesystem::remove(png);
}

}  // namespace
#endif
