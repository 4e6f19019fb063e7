#include "host_tools/hapticctl/scene_check.hpp"

#include "firmware/control/admission.hpp"
#include "firmware/control/scene_toml.hpp"
#include "firmware/core/text_file.hpp"

namespace hapticctl {

SceneCheck load_scene(const std::string& path) {
  SceneCheck c;
  std::string text;
  char why[320];
  if (!exo::read_text_file(path.c_str(), text, why, sizeof why)) {
    c.message = why;
    return c;
  }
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
  if (c.scene.admission_override) {  // the link refuses it before admission (scene_upload.cpp)
    c.message = std::string(c.scene.name.data()) + ".admission_override: " + exo::control::kOverrideOverLinkRefusal;
    return;
  }
  // The firmware's admission itself, on the image's table: check, push and the image agree.
  const exo::control::SceneError a = exo::control::admit(c.scene, exo::control::image_admission_table(), nullptr);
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
