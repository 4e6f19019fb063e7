// The whole application on the sim board, on the virtual clock: no heap once the executive runs,
// and an allocation after start latches the fault.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "firmware/app/app.hpp"
#include "firmware/core/alloc_guard.hpp"
#include "firmware/exec/virtual_clock.hpp"

namespace {

using namespace exo;

struct Rig {
  app::App a;
  exec::VirtualClock clk;
  exec::Executive<app::App, app::kTaskCount> ex{app::kTaskTable, clk, clk, exec::ExecConfig{},
                                                 {&app::on_tick_start, &app::on_overrun}};
  bool up() {
    if (a.platform.open(stderr) != Status::kOk) return false;
    return app::init(a, stderr);
  }
};

TEST(AppStatic, NoAllocationOverTenThousandTicksAfterStart) {
  auto rig = std::make_unique<Rig>();  // the test may allocate before arming
  ASSERT_TRUE(rig->up());
  alloc_guard::reset_after_arm_count();
  const std::uint64_t before = alloc_guard::total_count();
  alloc_guard::arm();
  rig->ex.start();
  rig->ex.run(rig->a, 10'000);
  alloc_guard::disarm();
  EXPECT_EQ(rig->ex.counters().ticks_run, 10'000u);
  EXPECT_EQ(alloc_guard::after_arm_count(), 0u);
  EXPECT_EQ(alloc_guard::total_count(), before);
  EXPECT_FALSE(rig->a.supervisor.faults().has(Fault::kAllocAfterStart));
  rig->a.platform.close();
}

TEST(AppStatic, AnAllocationAfterStartLatchesSafeStop) {
  auto rig = std::make_unique<Rig>();
  ASSERT_TRUE(rig->up());
  alloc_guard::reset_after_arm_count();
  alloc_guard::arm();
  rig->ex.start();
  rig->ex.run(rig->a, 5);
  EXPECT_FALSE(rig->a.supervisor.safe_stop());
  {
    auto leak = std::make_unique<int>(42);  // stands for a task that allocates
    ASSERT_EQ(*leak, 42);
  }
  rig->ex.run(rig->a, 6);  // the next supervise task sees it
  alloc_guard::disarm();
  EXPECT_GE(alloc_guard::after_arm_count(), 1u);
  EXPECT_TRUE(rig->a.supervisor.safe_stop());
  EXPECT_TRUE(rig->a.supervisor.faults().has(Fault::kAllocAfterStart));
  EXPECT_EQ(rig->a.actuators.coil_current_a, 0.0);
  alloc_guard::reset_after_arm_count();
  rig->a.platform.close();
}

// Escapes pointers so that the compiler cannot elide a malloc/free pair.
void* volatile g_sink;

TEST(AllocGuard, CountsMallocFamilyAndNew) {
  const auto n0 = alloc_guard::total_count();
  void* p = std::malloc(16);
  g_sink = p;
  void* q = std::calloc(4, 4);
  g_sink = q;
  p = std::realloc(p, 64);
  g_sink = p;
  int* r = new int(1);
  g_sink = r;
  delete r;
  std::free(p);
  std::free(q);
  EXPECT_EQ(alloc_guard::total_count() - n0, 4u);
}

}  // namespace
