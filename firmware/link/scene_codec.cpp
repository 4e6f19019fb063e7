#include "firmware/link/scene_codec.hpp"

#include <cstring>

#include "firmware/link/crc32.hpp"
#include "firmware/link/frame.hpp"

namespace exo::link {
namespace {

using control::Primitive;
using control::PrimitiveKind;

enum class FieldType : std::uint8_t { kF64, kSide, kBool, kMode };

struct Field {
  const char* name;
  FieldType type;
  double* (*f64)(Primitive&);
  control::Side* (*side)(Primitive&);
  bool* (*flag)(Primitive&) = nullptr;
  control::MassMode* (*mode)(Primitive&) = nullptr;
};

#define EXO_F64(block, member) \
  Field { #member, FieldType::kF64, [](Primitive& p) -> double* { return &p.block.member; }, nullptr, nullptr }
#define EXO_SIDE(block) \
  Field { "side", FieldType::kSide, nullptr, [](Primitive& p) -> control::Side* { return &p.block.side; }, nullptr }
#define EXO_BOOL(block, member) \
  Field { #member, FieldType::kBool, nullptr, nullptr, [](Primitive& p) -> bool* { return &p.block.member; } }
#define EXO_MODE(block) \
  Field { "mode", FieldType::kMode, nullptr, nullptr, nullptr, [](Primitive& p) -> control::MassMode* { return &p.block.mode; } }

// The wire order of each kind's fields. Append-only per kind (the version number changes otherwise).
const Field kWall[] = {EXO_F64(wall, pos_m), EXO_SIDE(wall), EXO_F64(wall, k_npm), EXO_F64(wall, b_nspm),
                       EXO_BOOL(wall, streamed)};
const Field kButton[] = {EXO_F64(button, pos_m),       EXO_SIDE(button),         EXO_F64(button, f_init_n),
                         EXO_F64(button, f_detent_n),  EXO_F64(button, f_drop_n), EXO_F64(button, x2_m),
                         EXO_F64(button, x3_m),        EXO_F64(button, x4_m),     EXO_F64(button, k_stiff_npm),
                         EXO_F64(button, b_nspm)};
const Field kYoyo[] = {EXO_F64(yoyo, mass_kg), EXO_F64(yoyo, k_npm), EXO_F64(yoyo, b_nspm),
                       EXO_F64(yoyo, rest_offset_m), EXO_F64(yoyo, gravity_mps2)};
const Field kMass[] = {EXO_F64(mass, mass_kg), EXO_F64(mass, b_nspm), EXO_F64(mass, gravity_mps2),
                       EXO_F64(mass, max_speed_mps), EXO_F64(mass, wall_nx), EXO_F64(mass, wall_ny),
                       EXO_F64(mass, wall_nz), EXO_F64(mass, wall_offset_m), EXO_F64(mass, wall_k_npm),
                       EXO_F64(mass, inertia_kgm2), EXO_F64(mass, angular_b_nms),
                       EXO_F64(mass, max_angular_speed_radps), EXO_MODE(mass), EXO_F64(mass, rate_b_nspm),
                       EXO_F64(mass, k_npm), EXO_F64(mass, force_divider)};
const Field kClay[] = {EXO_F64(clay, pos_m),         EXO_SIDE(clay),           EXO_F64(clay, k_npm),
                       EXO_F64(clay, b_nspm),        EXO_F64(clay, yield_force_n), EXO_F64(clay, stale_hold_s),
                       EXO_F64(clay, stale_fade_s)};
static_assert(sizeof kMass / sizeof kMass[0] <= kSceneMaxFields && sizeof kButton / sizeof kButton[0] <= kSceneMaxFields,
              "kSceneMaxBytes must cover the longest kind");
#undef EXO_F64
#undef EXO_SIDE
#undef EXO_BOOL
#undef EXO_MODE

struct Table {
  const Field* f;
  std::size_t n;
};

Table table(PrimitiveKind k) {
  switch (k) {
    case PrimitiveKind::kWall: return {kWall, sizeof kWall / sizeof kWall[0]};
    case PrimitiveKind::kButton: return {kButton, sizeof kButton / sizeof kButton[0]};
    case PrimitiveKind::kYoyo: return {kYoyo, sizeof kYoyo / sizeof kYoyo[0]};
    case PrimitiveKind::kMass: return {kMass, sizeof kMass / sizeof kMass[0]};
    case PrimitiveKind::kClay: return {kClay, sizeof kClay / sizeof kClay[0]};
    case PrimitiveKind::kCount: break;
  }
  return {nullptr, 0};
}

struct Writer {
  std::uint8_t* p;
  std::size_t cap, n = 0;
  bool ok = true;
  void u8(std::uint8_t v) {
    if (n + 1 > cap) ok = false;
    else p[n++] = v;
  }
  void bytes(const char* s, std::size_t k) {
    for (std::size_t i = 0; i < k; ++i) u8(static_cast<std::uint8_t>(s[i]));
  }
  void f64(double v) {
    std::uint64_t u = 0;
    std::memcpy(&u, &v, 8);
    for (int i = 0; i < 8; ++i) u8(static_cast<std::uint8_t>(u >> (8 * i)));
  }
};

struct Reader {
  const std::uint8_t* p;
  std::size_t n, i = 0;
  bool has(std::size_t k) const { return i + k <= n; }
  std::uint8_t u8() { return p[i++]; }
  double f64() {
    std::uint64_t u = 0;
    for (int k = 0; k < 8; ++k) u |= static_cast<std::uint64_t>(p[i + static_cast<std::size_t>(k)]) << (8 * k);
    i += 8;
    double v;
    std::memcpy(&v, &u, 8);
    return v;
  }
};

}  // namespace

std::size_t serialize_scene(const control::Scene& s, std::uint8_t* out, std::size_t cap) {
  if (cap < kSceneHeaderBytes + 4 || s.count > control::kMaxPrimitives) return 0;
  Writer w{out, cap};
  w.n = kSceneHeaderBytes;
  w.bytes(s.name.data(), control::kNameLen);
  w.u8(s.count);
  w.u8(s.admission_override ? 1 : 0);
  for (std::size_t k = 0; k < s.count; ++k) {
    Primitive p = s.prims[k];
    const Table t = table(p.kind);
    w.u8(static_cast<std::uint8_t>(p.kind));
    w.bytes(p.name.data(), control::kNameLen);
    for (std::size_t i = 0; i < t.n; ++i) {
      if (t.f[i].type == FieldType::kF64) w.f64(*t.f[i].f64(p));
      else if (t.f[i].type == FieldType::kBool) w.u8(*t.f[i].flag(p) ? 1 : 0);
      else if (t.f[i].type == FieldType::kMode) w.u8(static_cast<std::uint8_t>(*t.f[i].mode(p)));
      else w.u8(static_cast<std::uint8_t>(static_cast<std::int8_t>(*t.f[i].side(p))));
    }
  }
  if (!w.ok || w.n + 4 > cap) return 0;
  const std::size_t body = w.n - kSceneHeaderBytes;
  put_u32(out, kSceneMagic);
  put_u16(out + 4, kSceneVersion);
  put_u16(out + 6, static_cast<std::uint16_t>(body));
  put_u32(out + w.n, crc32(out, w.n));
  return w.n + 4;
}

bool deserialize_scene(const std::uint8_t* p, std::size_t n, control::Scene& out, SceneCodecError& err) {
  auto fail = [&](SceneCodecError::Kind k, std::uint8_t prim = kScenePrimNone, std::uint8_t field = kFieldSceneLength) {
    err.kind = k;
    err.prim = prim;
    err.field = field;
    return false;
  };
  err = SceneCodecError{};
  if (n < kSceneHeaderBytes + 4) return fail(SceneCodecError::Kind::kTruncated);
  // The CRC first: nothing of a damaged blob is interpreted.
  if (crc32(p, n - 4) != get_u32(p + n - 4)) return fail(SceneCodecError::Kind::kCrc);
  if (get_u32(p) != kSceneMagic) return fail(SceneCodecError::Kind::kMagic);
  if (get_u16(p + 4) != kSceneVersion) return fail(SceneCodecError::Kind::kVersion);
  if (get_u16(p + 6) != n - kSceneHeaderBytes - 4) return fail(SceneCodecError::Kind::kTruncated);
  Reader r{p, n - 4, kSceneHeaderBytes};
  control::Scene s{};
  if (!r.has(control::kNameLen + 2)) return fail(SceneCodecError::Kind::kTruncated);
  for (std::size_t i = 0; i < control::kNameLen; ++i) s.name[i] = static_cast<char>(r.u8());
  if (s.name[control::kNameLen - 1] != '\0') return fail(SceneCodecError::Kind::kField, kScenePrimNone, kFieldSceneName);
  s.count = r.u8();
  if (s.count > control::kMaxPrimitives) return fail(SceneCodecError::Kind::kField, kScenePrimNone, kFieldSceneCount);
  const std::uint8_t ov = r.u8();
  if (ov > 1) return fail(SceneCodecError::Kind::kField, kScenePrimNone, kFieldSceneOverride);
  s.admission_override = ov == 1;
  for (std::uint8_t k = 0; k < s.count; ++k) {
    if (!r.has(1 + control::kNameLen)) return fail(SceneCodecError::Kind::kTruncated, k);
    const std::uint8_t kind = r.u8();
    if (kind >= static_cast<std::uint8_t>(PrimitiveKind::kCount)) return fail(SceneCodecError::Kind::kField, k, kFieldSceneKind);
    Primitive& pr = s.prims[k];
    pr.kind = static_cast<PrimitiveKind>(kind);
    for (std::size_t i = 0; i < control::kNameLen; ++i) pr.name[i] = static_cast<char>(r.u8());
    if (pr.name[control::kNameLen - 1] != '\0') return fail(SceneCodecError::Kind::kField, k, kFieldSceneName);
    const Table t = table(pr.kind);
    for (std::size_t i = 0; i < t.n; ++i) {
      const std::uint8_t fno = static_cast<std::uint8_t>(i);
      if (t.f[i].type == FieldType::kF64) {
        if (!r.has(8)) return fail(SceneCodecError::Kind::kTruncated, k, fno);
        *t.f[i].f64(pr) = r.f64();
      } else if (t.f[i].type == FieldType::kBool) {
        if (!r.has(1)) return fail(SceneCodecError::Kind::kTruncated, k, fno);
        const std::uint8_t b = r.u8();
        if (b > 1) return fail(SceneCodecError::Kind::kField, k, fno);
        *t.f[i].flag(pr) = b == 1;
      } else if (t.f[i].type == FieldType::kMode) {
        if (!r.has(1)) return fail(SceneCodecError::Kind::kTruncated, k, fno);
        const std::uint8_t m = r.u8();
        if (m >= static_cast<std::uint8_t>(control::MassMode::kCount)) return fail(SceneCodecError::Kind::kField, k, fno);
        *t.f[i].mode(pr) = static_cast<control::MassMode>(m);
      } else {
        if (!r.has(1)) return fail(SceneCodecError::Kind::kTruncated, k, fno);
        const std::int8_t sv = static_cast<std::int8_t>(r.u8());
        if (sv != 1 && sv != -1) return fail(SceneCodecError::Kind::kField, k, fno);
        *t.f[i].side(pr) = static_cast<control::Side>(sv);
      }
    }
  }
  if (r.i != r.n) return fail(SceneCodecError::Kind::kTruncated);
  out = s;
  return true;
}

std::uint8_t field_number(PrimitiveKind k, const char* name) {
  if (!name) return 0xFE;
  if (std::strcmp(name, "name") == 0) return kFieldSceneName;
  if (std::strcmp(name, "kind") == 0) return kFieldSceneKind;
  if (std::strcmp(name, "count") == 0 || std::strcmp(name, "primitive") == 0) return kFieldSceneCount;
  if (std::strcmp(name, "admission_override") == 0) return kFieldSceneOverride;
  const Table t = table(k);
  for (std::size_t i = 0; i < t.n; ++i)
    if (std::strcmp(t.f[i].name, name) == 0) return static_cast<std::uint8_t>(i);
  return 0xFE;
}

const char* field_name(PrimitiveKind k, std::uint8_t number) {
  switch (number) {
    case kFieldSceneName: return "name";
    case kFieldSceneCount: return "count";
    case kFieldSceneKind: return "kind";
    case kFieldSceneLength: return "length";
    case kFieldSceneOverride: return "admission_override";
    default: break;
  }
  const Table t = table(k);
  return number < t.n ? t.f[number].name : "?";
}

}  // namespace exo::link
