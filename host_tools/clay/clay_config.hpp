// Reading the clay's parameters from the [clay] table of a scene TOML file (docs/clay.md).
// Other tables of the file (the firmware's scene) are left to their own parser.
#pragma once

#include <string>
#include <string_view>

#include "host_tools/clay/clay_model.hpp"

namespace clay {

// Throws std::runtime_error "FILE:LINE: clay.FIELD: reason" on a syntax error, an unknown key in
// [clay], a wrong type or an out-of-range value. A file without [clay] gives the defaults.
ClayParams parse_clay_params(std::string_view toml_text, const std::string& source_name);
ClayParams load_clay_params(const std::string& path);

}  // namespace clay
