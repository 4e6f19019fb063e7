#include "firmware/link/scene_upload.hpp"

#include <cstdio>

#include "firmware/link/frame.hpp"
#include "firmware/link/protocol.hpp"
#include "firmware/link/scene_codec.hpp"

namespace exo::link {

namespace ab = sdo::abort_code;

std::uint32_t SceneUpload::decode(const std::uint8_t* data, std::size_t n) {
  SceneCodecError e;
  if (deserialize_scene(data, n, incoming_, e)) return 0;
  switch (e.kind) {
    case SceneCodecError::Kind::kCrc:
      std::snprintf(refusal_, sizeof refusal_, "scene CRC-32 mismatch over %zu bytes", n);
      return ab::kCrc;
    case SceneCodecError::Kind::kMagic:
    case SceneCodecError::Kind::kVersion:
      std::snprintf(refusal_, sizeof refusal_, "not a version-%u scene blob", kSceneVersion);
      return ab::kSceneFormat;
    case SceneCodecError::Kind::kTruncated:
      std::snprintf(refusal_, sizeof refusal_, "scene blob length inconsistent (%zu bytes)", n);
      return ab::kLength;
    default:
      std::snprintf(refusal_, sizeof refusal_, "primitive %u field %s: bad encoding", e.prim,
                    field_name(control::PrimitiveKind::kWall, e.field));
      return ab::kSceneField | scene_field_detail(e.prim, e.field);
  }
}

std::uint32_t SceneUpload::check(const SceneOffer& offer) {
  const control::SceneError v = control::validate(incoming_);
  if (v.ok() && incoming_.admission_override) {
    // A test scene's licence to skip admission is the sim board's own scenario file's to give
    // (docs/scenes.md): whatever the board, nothing the host sends can ask for it.
    std::snprintf(refusal_, sizeof refusal_, "admission: %s.admission_override: %s", incoming_.name.data(),
                  control::kOverrideOverLinkRefusal);
    return kAbortOverrideOverLink;
  }
  control::SceneError a{};
  if (v.ok() && offer.offer) a = offer.offer(offer.ctx, incoming_);
  const control::SceneError& bad = !v.ok() ? v : a;
  if (bad.ok()) return 0;
  const control::PrimitiveKind kind =
      bad.index < incoming_.count ? incoming_.prims[bad.index].kind : control::PrimitiveKind::kWall;
  std::snprintf(refusal_, sizeof refusal_, "%s: %s.%s = %g: %s (limit %g)", !v.ok() ? "range" : "admission",
                bad.primitive.data(), bad.field.data(), bad.value, bad.reason.data(), bad.limit);
  return (!v.ok() ? ab::kSceneField : ab::kSceneAdmission) |
         scene_field_detail(bad.index, field_number(kind, bad.field.data()));
}

std::uint32_t SceneUpload::accept(const std::uint8_t* data, std::size_t n, const SceneOffer& offer) {
  std::uint32_t code = decode(data, n);
  if (code == 0) code = check(offer);
  verdict_ = code;
  if (code != 0) {
    ++refused_;
    return code;  // the running scene is untouched
  }
  scene_ = incoming_;
  ++generation_;
  crc_ = get_u32(data + n - 4);
  refusal_[0] = '\0';
  return 0;
}

}  // namespace exo::link
