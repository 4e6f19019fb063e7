// Scene files (TOML) -> Scene. Format: docs/scenes.md. Used by hapticctl (push, stability) and by
// the image's start-up options; never inside a task (the TOML library allocates).
//
// Every error names the file, the line (and column) and the field: unknown keys, wrong types,
// missing required fields and out-of-range values (validate() in scene.hpp) are all refused.
#pragma once
#include <array>
#include <cstdint>
#include <string_view>

#include "firmware/control/scene.hpp"

namespace exo::control {

struct SceneParseError {
  SceneError scene{};            // primitive, field, value and limit of the failure
  std::uint32_t line = 0;        // 1-based; 0 when unknown
  std::uint32_t column = 0;
  std::array<char, 256> message{};  // "<file>:<line>:<col>: <primitive>.<field>: <what>"
};

// Parses `text` (the file's contents; `source_name` names it in messages) into `out`.
// On failure returns false, fills `err`, and leaves `out` unspecified.
bool parse_scene_toml(std::string_view text, std::string_view source_name, Scene& out, SceneParseError& err);

}  // namespace exo::control
