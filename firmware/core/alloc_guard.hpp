// Counts every heap allocation the image makes. Once armed (the executive is running),
// an allocation is a fault: the supervisor latches kAllocAfterStart when after_arm_count() > 0.
//
// Mechanism: operator new/delete are replaced (alloc_guard.cpp) and the malloc family is
// wrapped at link time (-Wl,--wrap=malloc,...; see the Makefile), so calls from our code,
// the C++ runtime and statically linked libc members are all counted.
#pragma once
#include <cstdint>

namespace exo::alloc_guard {

void arm();
void disarm();
bool armed();
std::uint64_t total_count();
std::uint64_t after_arm_count();
void reset_after_arm_count();  // tests only

}  // namespace exo::alloc_guard
