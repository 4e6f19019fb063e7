// The scene upload's last step (object 0x2200:1, after the SDO server has the whole blob):
// CRC, magic and version, field decoding, the range checks (control::validate), the haptics
// admission (the offer callback), and only then the commit: the running scene is never
// half-replaced, and a refusal leaves it untouched, with the reason in words (0x2201:5). A scene
// asking for admission_override is refused here, before any admission: the override is never
// taken over the link (counted apart, LinkCounter::kOverridesRefused).
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/control/scene.hpp"
#include "firmware/link/protocol.hpp"
#include "firmware/link/scene_codec.hpp"

namespace exo::link {

// The answer to a scene asking for admission_override over the link (the scene's field 0xF4).
inline constexpr std::uint32_t kAbortOverrideOverLink =
    sdo::abort_code::kSceneAdmission | scene_field_detail(0xFF, kFieldSceneOverride);

struct SceneOffer {
  void* ctx = nullptr;
  // Admission; installs the scene at the next tick boundary when it returns ok. nullptr: validate() only.
  control::SceneError (*offer)(void* ctx, const control::Scene& s) = nullptr;
};

class SceneUpload {
 public:
  // 0 (committed) or the abort code (0x05040004 CRC, 0x0A01PPFF range, 0x0A02PPFF admission, ...).
  std::uint32_t accept(const std::uint8_t* data, std::size_t n, const SceneOffer& offer);
  const control::Scene& scene() const { return scene_; }  // the last admitted scene
  std::uint32_t generation() const { return generation_; }
  std::uint32_t crc() const { return crc_; }
  std::uint32_t verdict() const { return verdict_; }
  std::uint32_t refused() const { return refused_; }
  const char* refusal() const { return refusal_[0] ? refusal_ : "none"; }

 private:
  std::uint32_t decode(const std::uint8_t* data, std::size_t n);
  std::uint32_t check(const SceneOffer& offer);
  control::Scene scene_{};
  control::Scene incoming_{};  // decode target (static storage, not the task's stack)
  std::uint32_t generation_ = 0, crc_ = 0, verdict_ = 0, refused_ = 0;
  char refusal_[160] = "";
};

}  // namespace exo::link
