#include "firmware/control/scene.hpp"

#include <cmath>
#include <cstring>

namespace exo::control {

void set_name(std::array<char, kNameLen>& dst, const char* src) {
  dst.fill('\0');
  if (!src) return;
  for (std::size_t i = 0; i + 1 < kNameLen && src[i]; ++i) dst[i] = src[i];
}

bool name_equals(const std::array<char, kNameLen>& a, const char* b) {
  return std::strncmp(a.data(), b, kNameLen) == 0;
}

void set_error(SceneError& e, Status st, std::uint8_t index, const char* prim, const char* field, double value,
               double limit, const char* reason) {
  e.status = st;
  e.index = index;
  set_name(e.primitive, prim);
  set_name(e.field, field);
  e.value = value;
  e.limit = limit;
  e.reason.fill('\0');
  if (reason) std::strncpy(e.reason.data(), reason, e.reason.size() - 1);
}

namespace {

using L = SceneLimits;

// One range rule: lo <= v <= hi and finite. Records the first failure only.
struct Checker {
  SceneError& e;
  std::uint8_t index;
  const char* prim;
  bool failed() const { return !e.ok(); }
  void range(const char* field, double v, double lo, double hi) {
    if (failed()) return;
    if (!std::isfinite(v)) {
      set_error(e, Status::kOutOfRange, index, prim, field, v, hi, "not a finite number");
    } else if (v < lo) {
      set_error(e, Status::kOutOfRange, index, prim, field, v, lo, "below its minimum");
    } else if (v > hi) {
      set_error(e, Status::kOutOfRange, index, prim, field, v, hi, "above its maximum");
    }
  }
  void side(const char* field, Side s) {
    if (failed()) return;
    if (s != Side::kBelow && s != Side::kAbove)
      set_error(e, Status::kBadArgument, index, prim, field, static_cast<double>(s), 1.0, "side is not below/above");
  }
  void less(const char* field, double a, double b, const char* reason) {
    if (failed()) return;
    if (!(a < b)) set_error(e, Status::kOutOfRange, index, prim, field, a, b, reason);
  }
};

void check(Checker& c, const Primitive& p) {
  switch (p.kind) {
    case PrimitiveKind::kWall:
      c.range("pos_m", p.wall.pos_m, -L::kMaxPosM, L::kMaxPosM);
      c.side("side", p.wall.side);
      c.range("k_npm", p.wall.k_npm, 0.0, L::kMaxStiffnessNpm);
      c.range("b_nspm", p.wall.b_nspm, 0.0, L::kMaxDampingNspm);
      break;
    case PrimitiveKind::kButton: {
      const ButtonParams& b = p.button;
      c.range("pos_m", b.pos_m, -L::kMaxPosM, L::kMaxPosM);
      c.side("side", b.side);
      c.range("f_init_n", b.f_init_n, 0.0, L::kMaxForceN);
      c.range("f_detent_n", b.f_detent_n, 0.0, L::kMaxForceN);
      c.range("f_drop_n", b.f_drop_n, 0.0, L::kMaxForceN);
      c.range("x2_m", b.x2_m, 1e-4, L::kMaxDepthM);
      c.range("x3_m", b.x3_m, 1e-4, L::kMaxDepthM);
      c.range("x4_m", b.x4_m, 1e-4, L::kMaxDepthM);
      c.less("x3_m", b.x2_m, b.x3_m, "x2_m must be below x3_m");
      c.less("x4_m", b.x3_m, b.x4_m, "x3_m must be below x4_m");
      c.range("k_stiff_npm", b.k_stiff_npm, 0.0, L::kMaxStiffnessNpm);
      c.range("b_nspm", b.b_nspm, 0.0, L::kMaxDampingNspm);
      if (!c.failed() && b.f_drop_n > b.f_detent_n)
        set_error(c.e, Status::kOutOfRange, c.index, c.prim, "f_drop_n", b.f_drop_n, b.f_detent_n,
                  "the drop must not exceed the detent force");
      break;
    }
    case PrimitiveKind::kYoyo:
      c.range("mass_kg", p.yoyo.mass_kg, L::kMinMassKg, L::kMaxMassKg);
      c.range("k_npm", p.yoyo.k_npm, 0.0, L::kMaxStiffnessNpm);
      c.range("b_nspm", p.yoyo.b_nspm, 0.0, L::kMaxDampingNspm);
      c.range("rest_offset_m", p.yoyo.rest_offset_m, -L::kMaxPosM, L::kMaxPosM);
      c.range("gravity_mps2", p.yoyo.gravity_mps2, -L::kMaxGravityMps2, L::kMaxGravityMps2);
      break;
    case PrimitiveKind::kMass:
      c.range("mass_kg", p.mass.mass_kg, L::kMinMassKg, L::kMaxMassKg);
      c.range("b_nspm", p.mass.b_nspm, 0.0, L::kMaxDampingNspm);
      c.range("gravity_mps2", p.mass.gravity_mps2, -L::kMaxGravityMps2, L::kMaxGravityMps2);
      c.range("max_speed_mps", p.mass.max_speed_mps, 0.0, L::kMaxSpeedMps);
      c.range("wall_nx", p.mass.wall_nx, -1.0, 1.0);
      c.range("wall_ny", p.mass.wall_ny, -1.0, 1.0);
      c.range("wall_nz", p.mass.wall_nz, -1.0, 1.0);
      c.range("wall_offset_m", p.mass.wall_offset_m, -L::kMaxPosM, L::kMaxPosM);
      c.range("wall_k_npm", p.mass.wall_k_npm, 0.0, L::kMaxStiffnessNpm);
      if (p.mass.inertia_kgm2 != 0.0) c.range("inertia_kgm2", p.mass.inertia_kgm2, L::kMinInertiaKgm2, L::kMaxInertiaKgm2);
      c.range("angular_b_nms", p.mass.angular_b_nms, 0.0, L::kMaxAngularDampingNms);
      c.range("max_angular_speed_radps", p.mass.max_angular_speed_radps, 0.0, L::kMaxAngularSpeedRadps);
      if (!c.failed() && static_cast<std::uint8_t>(p.mass.mode) >= static_cast<std::uint8_t>(MassMode::kCount))
        set_error(c.e, Status::kOutOfRange, c.index, c.prim, "mode", static_cast<double>(p.mass.mode),
                  static_cast<double>(MassMode::kCount) - 1, "unknown admittance mode");
      c.range("rate_b_nspm", p.mass.rate_b_nspm, L::kMinRateDampingNspm, L::kMaxRateDampingNspm);
      c.range("k_npm", p.mass.k_npm, L::kMinPositionStiffnessNpm, L::kMaxPositionStiffnessNpm);
      c.range("force_divider", p.mass.force_divider, 1.0, L::kMaxForceDivider);
      if (!c.failed() && p.mass.force_divider != std::floor(p.mass.force_divider))
        set_error(c.e, Status::kOutOfRange, c.index, c.prim, "force_divider", p.mass.force_divider,
                  std::floor(p.mass.force_divider), "must be a whole number of position updates");
      if (!c.failed() && p.mass.has_wall()) {
        const double n = std::sqrt(p.mass.wall_nx * p.mass.wall_nx + p.mass.wall_ny * p.mass.wall_ny +
                                   p.mass.wall_nz * p.mass.wall_nz);
        if (std::fabs(n - 1.0) > 0.01)
          set_error(c.e, Status::kOutOfRange, c.index, c.prim, "wall_nx", n, 1.0,
                    "the wall normal must be a unit vector (or zero: no wall)");
      }
      break;
    case PrimitiveKind::kClay:
      c.range("pos_m", p.clay.pos_m, -L::kMaxPosM, L::kMaxPosM);
      c.side("side", p.clay.side);
      c.range("k_npm", p.clay.k_npm, 0.0, L::kMaxStiffnessNpm);
      c.range("b_nspm", p.clay.b_nspm, 0.0, L::kMaxDampingNspm);
      c.range("yield_force_n", p.clay.yield_force_n, 0.0, L::kMaxForceN);
      c.range("stale_hold_s", p.clay.stale_hold_s, 0.0, L::kMaxStaleS);
      c.range("stale_fade_s", p.clay.stale_fade_s, 0.0, L::kMaxStaleS);
      break;
    case PrimitiveKind::kCount:
    default:
      set_error(c.e, Status::kBadArgument, c.index, c.prim, "kind", static_cast<double>(p.kind),
                static_cast<double>(PrimitiveKind::kCount) - 1.0, "unknown primitive kind");
      break;
  }
}

}  // namespace

SceneError validate(const Scene& s) {
  SceneError e{};
  if (s.count > kMaxPrimitives) {
    set_error(e, Status::kOutOfRange, 0xFF, "", "count", s.count, static_cast<double>(kMaxPrimitives),
              "too many primitives");
    return e;
  }
  if (s.name.back() != '\0') {
    set_error(e, Status::kBadArgument, 0xFF, "", "name", 0.0, 0.0, "scene name not terminated");
    return e;
  }
  for (std::uint8_t i = 0; i < s.count; ++i) {
    const Primitive& p = s.prims[i];
    if (p.name.back() != '\0' || p.name[0] == '\0') {
      set_error(e, Status::kBadArgument, i, "", "name", i, 0.0, "primitive name empty or not terminated");
      return e;
    }
    for (std::uint8_t j = 0; j < i; ++j) {
      if (name_equals(s.prims[j].name, p.name.data())) {
        set_error(e, Status::kBadArgument, i, p.name.data(), "name", i, j, "duplicate primitive name");
        return e;
      }
    }
    Checker c{e, i, p.name.data()};
    check(c, p);
    if (!e.ok()) return e;
  }
  return e;
}

}  // namespace exo::control
