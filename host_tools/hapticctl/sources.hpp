// Surface sources for `hapticctl stream SOURCE`:
//   csv:FILE                 rows "t_s,pos_m[,vel_mps]" (header line optional), played by time
//   sine:AMP_M:FREQ_HZ[:OFFSET_M]   pos = OFFSET + AMP sin(2 pi f t)
//   ramp:FROM_M:TO_M:DURATION_S     linear, then held at TO
//   clay[:FILE]              the clay model (host_tools/clay, when built in)
// make_surface_source throws std::runtime_error naming the spec's problem.
#pragma once
#include <memory>
#include <string>

#include "host_tools/surface/surface_source.hpp"

namespace hapticctl {

std::unique_ptr<SurfaceSource> make_surface_source(const std::string& spec);

}  // namespace hapticctl
