// The clay model as a surface source for `hapticctl stream clay[:FILE]` (dissertation section 5.3).
// The streamer calls next() at its rate with the latest telemetry; the source updates the NURBS clay
// at its own configured rate (30-100 Hz) and holds the surface in between.
#pragma once

#include <memory>
#include <string>

#include "host_tools/hapticctl/surface_source.hpp"

namespace clay {

// spec is "clay" (built-in defaults) or "clay:FILE" (a scene TOML file with a [clay] table, see
// docs/clay.md). Throws std::runtime_error with the file, line and field when the file is invalid.
std::unique_ptr<hapticctl::SurfaceSource> make_clay_source(const std::string& spec);

// True when spec names the clay source ("clay" or "clay:..."), for the streamer's factory.
bool is_clay_spec(const std::string& spec);

}  // namespace clay
