// The scene's binary form for the SDO upload (od::kSceneData). Little-endian, field by field
// (never a memcpy of the struct), doubles as IEEE 754 binary64:
//   u32 magic "EXSC" | u16 version | u16 body length | body | u32 CRC-32 over everything before it
//   body: name[24] | u8 count | u8 admission_override | count x primitive
//   primitive: u8 kind | name[24] | the kind's fields in kFieldTable order (f64, Side as i8,
//   bool as u8 0/1)
// Field numbers (the low byte of a kSceneField abort code) are positions in the kind's table;
// the scene-level ones are kFieldScene*. The CRC covers the whole scene: a single flipped bit
// anywhere is refused before decoding.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/control/scene.hpp"

namespace exo::link {

inline constexpr std::uint32_t kSceneMagic = 0x43535845;  // "EXSC"
inline constexpr std::uint16_t kSceneVersion = 5;  // 2: wall.streamed; 3: the mass's wall; 4: its rotation; 5: its mode
inline constexpr std::size_t kSceneHeaderBytes = 8;
inline constexpr std::size_t kSceneMaxFields = 16;  // the longest kind (mass: 15 f64 and its mode), checked in scene_codec.cpp
inline constexpr std::size_t kScenePrimBytes = 1 + control::kNameLen + kSceneMaxFields * 8;
inline constexpr std::size_t kSceneMaxBytes =
    kSceneHeaderBytes + control::kNameLen + 2 + control::kMaxPrimitives * kScenePrimBytes + 4;

// Scene-level field numbers (primitive index 0xFF).
inline constexpr std::uint8_t kFieldSceneName = 0xF0;
inline constexpr std::uint8_t kFieldSceneCount = 0xF1;
inline constexpr std::uint8_t kFieldSceneKind = 0xF2;
inline constexpr std::uint8_t kFieldSceneLength = 0xF3;
inline constexpr std::uint8_t kFieldSceneOverride = 0xF4;
inline constexpr std::uint8_t kScenePrimNone = 0xFF;

struct SceneCodecError {
  enum class Kind : std::uint8_t { kNone, kTruncated, kMagic, kVersion, kCrc, kField };
  Kind kind = Kind::kNone;
  std::uint8_t prim = kScenePrimNone;  // primitive index or kScenePrimNone
  std::uint8_t field = 0;              // field number
  bool ok() const { return kind == Kind::kNone; }
};

// Returns the byte count written, 0 if cap is too small.
std::size_t serialize_scene(const control::Scene& s, std::uint8_t* out, std::size_t cap);
// Decodes and checks magic, version, length and CRC; field layout errors name the field.
// Does not run control::validate (the caller does, and maps its field with field_number()).
bool deserialize_scene(const std::uint8_t* p, std::size_t n, control::Scene& out, SceneCodecError& err);

// Field number of a named field of a kind (for validate()'s SceneError), 0xFE if unknown.
std::uint8_t field_number(control::PrimitiveKind k, const char* field_name);
// Name of a field number of a kind ("?" if none); scene-level numbers for any kind.
const char* field_name(control::PrimitiveKind k, std::uint8_t number);
// The 16-bit detail of a kSceneField abort code: primitive index << 8 | field number.
constexpr std::uint16_t scene_field_detail(std::uint8_t prim, std::uint8_t field) {
  return static_cast<std::uint16_t>((prim << 8) | field);
}

}  // namespace exo::link
