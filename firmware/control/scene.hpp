// THE SCENE FORMAT: what the firmware renders, as a fixed-capacity value type (no heap, trivially
// copyable), so that the link can serialise it field by field and a scene file parses into it.
//
// A scene is up to kMaxPrimitives primitives. Each primitive has one kind (one environment of the
// dissertation, chapter 5 and section 3.2.1) and the parameters of that kind only; the other
// kinds' parameter blocks are ignored. All values are SI. Positions are along the rendered axis
// (the finger's vertical axis, dissertation eq. 5.1), in the PUMA base frame.
//
// A scene is installed only after validate() (ranges, this file) and admission (stability limits,
// admission.hpp) both pass; see docs/scenes.md.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/core/status.hpp"

namespace exo::control {

inline constexpr std::size_t kMaxPrimitives = 8;
inline constexpr std::size_t kNameLen = 24;  // including the terminating NUL
// Why a scene asking for admission_override is refused when it comes from the host (the link
// refuses it, hapticctl check says so first): only a sim scenario's own scene file may ask.
inline constexpr const char* kOverrideOverLinkRefusal =
    "an admission override is honoured only from the sim board's own scenario file, never over the link";

enum class PrimitiveKind : std::uint8_t { kWall = 0, kButton = 1, kYoyo = 2, kMass = 3, kClay = 4, kCount = 5 };

constexpr const char* to_string(PrimitiveKind k) {
  switch (k) {
    case PrimitiveKind::kWall: return "wall";
    case PrimitiveKind::kButton: return "button";
    case PrimitiveKind::kYoyo: return "yoyo";
    case PrimitiveKind::kMass: return "mass";
    case PrimitiveKind::kClay: return "clay";
    case PrimitiveKind::kCount: break;
  }
  return "?";
}

// Orientation of a surface: the side the solid is on. kBelow: the solid fills x < surface and
// pushes the finger towards +x (the dissertation's walls: the finger comes down onto them).
enum class Side : std::int8_t { kBelow = 1, kAbove = -1 };

// Stiff wall (section 5.2.1): unilateral spring-damper, F = K p + B dp/dt for penetration p > 0.
struct WallParams {
  double pos_m = 0.0;
  Side side = Side::kBelow;
  double k_npm = 2000.0;
  double b_nspm = 0.0;
  // The surface stream moves it (pos_m until the first sample), with the clay's stale-surface
  // hold and fade (ClayParams' defaults).
  bool streamed = false;
};

// Push-button (section 5.2.2, Fig. 5-7). Depths d are measured from the button surface into it.
// Pushing: F rises linearly from f_init_n at d = 0 to f_detent_n at d = x2_m, stays there to x3_m,
// drops to f_drop_n until x4_m, then F = f_drop_n + k_stiff_npm (d - x4_m).
// Releasing (after a click, until d < x2): the drop is absent: F = f_drop_n from x4_m back to
// x2_m, where it jumps back up to the rising ramp (the "sticky" release).
// b_nspm adds a damping term on the finger velocity while in contact.
struct ButtonParams {
  double pos_m = 0.0;
  Side side = Side::kBelow;
  double f_init_n = 0.5;
  double f_detent_n = 3.0;
  double f_drop_n = 0.5;
  double x2_m = 0.004;
  double x3_m = 0.010;
  double x4_m = 0.012;
  double k_stiff_npm = 2000.0;
  double b_nspm = 0.0;
};

// Yo-yo (section 5.2.3, eq. 5.3): M xv'' + B xv' + K xv = B xf' + K xf, plus an optional constant
// gravity on the yo-yo mass; the finger feels the reaction -(K (xf - xv) + B (xf' - xv')).
// rest_offset_m: the spring's rest length (xv = xf - rest_offset at rest without gravity).
struct YoyoParams {
  double mass_kg = 0.05;
  double k_npm = 20.0;
  double b_nspm = 0.05;
  double rest_offset_m = 0.0;
  double gravity_mps2 = 0.0;  // along the rendered axis, e.g. -9.81
};

// The PUMA's admittance mode (section 3.2), chosen by the scene's mass primitive.
//   acceleration: the virtual mass below (eq. 3.4-3.8);
//   velocity: rate control, x' = F / rate_b_nspm, a = 0 (eq. 3.9, Fig. 3-14);
//   position: each control period the target is the measured position plus F / k_npm,
//     v = a = 0 (eq. 3.11-3.13, Fig. 3-15, 3-16);
//   dual_loop: position, the force sampled on every force_divider-th position update only
//     (Fig. 3-17(b), 3-18).
enum class MassMode : std::uint8_t { kAcceleration = 0, kVelocity = 1, kPosition = 2, kDualLoop = 3, kCount = 4 };

constexpr const char* to_string(MassMode m) {
  switch (m) {
    case MassMode::kAcceleration: return "acceleration";
    case MassMode::kVelocity: return "velocity";
    case MassMode::kPosition: return "position";
    case MassMode::kDualLoop: return "dual_loop";
    case MassMode::kCount: break;
  }
  return "?";
}

// Virtual mass for the PUMA's admittance mode (section 3.2.1, eq. 3.6-3.8): x'' = (F_h - B x')/M
// + g, speed limited (the dissertation restricts z to 0.5 m/s).
struct MassParams {
  double mass_kg = 5.0;
  double b_nspm = 0.0;
  double gravity_mps2 = 0.0;  // along base z (negative: down); 0 = zero-gravity space
  double max_speed_mps = 0.5;
  // An optional plane wall the mass cannot cross (Fig. 3-13): it stays where
  // n . (x - x_engage) <= wall_offset_m, n = (wall_nx, wall_ny, wall_nz) a unit vector in the PUMA
  // base frame, x_engage the tool's position when the admittance engaged; n = 0: no wall.
  // wall_k_npm = 0: perfectly plastic collision; > 0: also a spring reaction on the mass.
  double wall_nx = 0.0, wall_ny = 0.0, wall_nz = 0.0;
  double wall_offset_m = 0.0;
  double wall_k_npm = 0.0;
  bool has_wall() const { return wall_nx != 0.0 || wall_ny != 0.0 || wall_nz != 0.0; }
  // Rotational admittance (eq. 3.5): the hand's torque turns the grip as a rigid body of
  // principal inertia inertia_kgm2 about every axis, with angular damping angular_b_nms, up to
  // max_angular_speed_radps. inertia_kgm2 = 0: the orientation is held at the engage pose.
  double inertia_kgm2 = 0.0;
  double angular_b_nms = 0.0;
  double max_angular_speed_radps = 1.0;
  // The mode and its parameters (the other modes' are ignored); mass_kg, the walls and the
  // rotation act in the acceleration mode only, max_speed_mps in every mode.
  MassMode mode = MassMode::kAcceleration;
  double rate_b_nspm = 200.0;   // velocity: B of eq. 3.9
  double k_npm = 1e5;           // position, dual_loop: K of eq. 3.11 (1000 N/cm, Fig. 3-15)
  double force_divider = 3.0;   // dual_loop: position updates per force sample (an integer)
};

// Dynamic wall for the virtual clay (section 5.3.3): a spring-damper around a surface position
// streamed over the link. Below yield_force_n the wall is elastic; above it the surface gives way
// with the finger (plastic: the surface follows so that the force stays at the yield force).
// A surface older than stale_hold_s is held; from then on the force fades out linearly over
// stale_fade_s.
struct ClayParams {
  double pos_m = 0.0;  // initial surface position (until the first streamed update)
  Side side = Side::kBelow;
  double k_npm = 2000.0;
  double b_nspm = 0.0;
  double yield_force_n = 4.0;
  double stale_hold_s = 0.05;
  double stale_fade_s = 0.2;
};

struct Primitive {
  PrimitiveKind kind = PrimitiveKind::kWall;
  std::array<char, kNameLen> name{};
  WallParams wall{};
  ButtonParams button{};
  YoyoParams yoyo{};
  MassParams mass{};
  ClayParams clay{};
};

struct Scene {
  std::array<char, kNameLen> name{};
  std::uint8_t count = 0;
  std::array<Primitive, kMaxPrimitives> prims{};
  // Skips the stability admission (never the range checks or the force clamps). The firmware
  // honours it only when its own configuration allows overrides (test scenarios, e.g. a wall at
  // 1.2 K_max to show the guard catching it); otherwise such a scene is refused.
  bool admission_override = false;
};

// Why a scene was refused: which primitive, which field, the offending value and the limit.
struct SceneError {
  Status status = Status::kOk;
  std::uint8_t index = 0xFF;  // primitive index, 0xFF: the scene itself
  std::array<char, kNameLen> primitive{};
  std::array<char, kNameLen> field{};
  double value = 0.0;
  double limit = 0.0;
  std::array<char, 64> reason{};
  bool ok() const { return status == Status::kOk; }
};

// Range limits of the scene fields: everything the host can set is bounded here, so that no
// scene can ask for more than the hardware and the stability analysis can check.
struct SceneLimits {
  static constexpr double kMaxPosM = 2.0;            // |position| within the PUMA's reach
  static constexpr double kMaxStiffnessNpm = 20000.0;  // far above any admissible wall
  static constexpr double kMaxDampingNspm = 100.0;
  static constexpr double kMaxForceN = 9.4;          // the coil's force (dissertation eq. 2.1)
  static constexpr double kMinMassKg = 0.005;
  static constexpr double kMaxMassKg = 50.0;
  static constexpr double kMaxGravityMps2 = 20.0;
  static constexpr double kMaxSpeedMps = 1.0;
  static constexpr double kMinInertiaKgm2 = 0.005;   // a lighter body spins up too fast to follow
  static constexpr double kMaxInertiaKgm2 = 10.0;
  static constexpr double kMaxAngularDampingNms = 50.0;
  static constexpr double kMaxAngularSpeedRadps = 4.0;
  static constexpr double kMaxDepthM = 0.05;         // button strokes
  static constexpr double kMaxStaleS = 5.0;
  static constexpr double kMinRateDampingNspm = 10.0;     // the PUMA's rate control (eq. 3.9)
  static constexpr double kMaxRateDampingNspm = 20000.0;
  static constexpr double kMinPositionStiffnessNpm = 100.0;  // the PUMA's position modes (eq. 3.11)
  static constexpr double kMaxPositionStiffnessNpm = 1e7;
  static constexpr double kMaxForceDivider = 10.0;
};

// Name helpers (the name is truncated to kNameLen - 1 characters).
void set_name(std::array<char, kNameLen>& dst, const char* src);
bool name_equals(const std::array<char, kNameLen>& a, const char* b);

// Range and consistency checks (finite numbers, limits above, button depths ordered, names
// unique and non-empty). Returns the first violation.
SceneError validate(const Scene& s);

// Fills `e` (helper for validate, admission and the parser).
void set_error(SceneError& e, Status st, std::uint8_t index, const char* prim, const char* field, double value,
               double limit, const char* reason);

}  // namespace exo::control
