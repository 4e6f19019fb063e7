// hapticctl's offline scene checks, shared by push and check: parse the TOML with the firmware's
// parser (errors name file, line and field), range checks (control::validate), and the
// stability analysis the firmware's admission uses. Throws nothing.
#pragma once
#include <string>

#include "firmware/control/scene.hpp"

namespace hapticctl {

struct SceneCheck {
  bool parsed = false;
  bool admitted = false;
  std::string message;  // the first problem, or a one-line summary when admitted
  exo::control::Scene scene{};
};

SceneCheck load_scene(const std::string& path);             // parse only
void check_scene_offline(SceneCheck& c);                     // validate + stability
std::string json_escape(const std::string& s);

}  // namespace hapticctl
