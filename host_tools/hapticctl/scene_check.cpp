#include "host_tools/hapticctl/scene_check.hpp"

#include <fstream>
#include <sstream>

#include "firmware/control/admission.hpp"
#include "firmware/control/scene_toml.hpp"

namespace hapticctl {

SceneCheck load_scene(const std::string& path) {
  SceneCheck c;
  std::ifstream in(path);
  if (!in) {
    c.message = path + ": cannot read the file";
    return c;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  exo::control::SceneParseError err;
  if (!exo::control::parse_scene_toml(text, path, c.scene, err)) {
    c.message = err.message.data();
    return c;
  }
  c.parsed = true;
  return c;
}

void check_scene_offline(SceneCheck& c) {
  if (!c.parsed) return;
  const exo::control::SceneError e = exo::control::validate(c.scene);
  if (!e.ok()) {
    c.message = std::string(e.primitive.data()) + "." + e.field.data() + ": " + e.reason.data();
    return;
  }
  // The firmware admits against a table of the same exact analysis; the host bisects per
  // primitive, so its verdict is never more lenient than the firmware's by more than the grid.
  const exo::control::SceneError a = exo::control::admit_exact(c.scene, exo::control::AdmissionConfig{}, nullptr);
  if (!a.ok()) {
    c.message = std::string(a.primitive.data()) + "." + a.field.data() + ": " + a.reason.data();
    return;
  }
  c.admitted = true;
  c.message = "scene '" + std::string(c.scene.name.data()) + "': " + std::to_string(c.scene.count) +
              " primitive(s), ranges ok, stable within the admission margin";
}

std::string json_escape(const std::string& s) {
  std::string o;
  for (char ch : s) {
    if (ch == '"' || ch == '\\') {
      o += '\\';
      o += ch;
    } else if (static_cast<unsigned char>(ch) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", ch);
      o += b;
    } else {
      o += ch;
    }
  }
  return o;
}

}  // namespace hapticctl
