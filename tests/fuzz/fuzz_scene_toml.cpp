// libFuzzer: the TOML scene parser (firmware/control/scene_toml.cpp, what `hapticctl check/push`
// and the image's --scene read). Invariants: a failure names a line and writes a message; a scene
// it accepts passes control::validate and survives the binary codec unchanged (what push sends).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "firmware/control/scene_toml.hpp"
#include "firmware/link/scene_codec.hpp"

using namespace exo;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static control::Scene scene, back;
  control::SceneParseError err;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  if (!control::parse_scene_toml(text, "fuzz.toml", scene, err)) {
    if (err.message[0] == '\0') std::abort();  // every refusal says where and what
    return 0;
  }
  if (!control::validate(scene).ok()) std::abort();
  static std::uint8_t blob[link::kSceneMaxBytes];
  const std::size_t n = link::serialize_scene(scene, blob, sizeof blob);
  link::SceneCodecError cerr;
  if (n == 0 || !link::deserialize_scene(blob, n, back, cerr)) std::abort();
  static std::uint8_t again[link::kSceneMaxBytes];
  if (link::serialize_scene(back, again, sizeof again) != n) std::abort();
  for (std::size_t i = 0; i < n; ++i)
    if (again[i] != blob[i]) std::abort();
  return 0;
}
